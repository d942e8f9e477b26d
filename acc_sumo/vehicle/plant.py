"""Electric-vehicle plant: actuators (dead time, lag, limits) and Eq. (3)-(4), integrated in time.

Signal flow inside one substep of ``substep_s``::

    command -> dead-time FIFO -> clip to limits -> first-order lag -> force balance -> (v, x)

Integration scheme, fixed substep h, commands held over each substep: the actuator lags are
solved exactly (``u_{k+1} = u_k + (1 - exp(-h / tau)) (u_target - u_k)``) and the force uses their
exact mean over the substep, so the lag is neither advanced nor delayed by h; speed by explicit
Euler, ``v_{k+1} = max(0, v_k + h a_k)``; position by the trapezoid
``x_{k+1} = x_k + h (v_k + v_{k+1}) / 2`` (exact for constant acceleration). First order in h
only through the speed dependence of the drag (see docs/decisions.md, "Plant integration
scheme").
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Literal

from acc_sumo.checks import require
from acc_sumo.signals import Timing
from acc_sumo.vehicle import dynamics
from acc_sumo.vehicle.params import ActuatorParams, VehicleParams

__all__ = ["Actuator", "ActuatorCommand", "ElectricVehiclePlant", "PlantState"]

Actuator = Literal["drive", "brake"]

_STEP_TOLERANCE = 1e-9


@dataclass(frozen=True)
class PlantState:
    """Host-vehicle state returned by the plant."""

    x_m: float
    """x_h, position of the front bumper along the road."""
    v_mps: float
    """v_h, speed, >= 0 (no reversing)."""
    a_mps2: float
    """a_h, acceleration from the force balance at this state (what an ideal IMU reads)."""
    torque_nm: float
    """T_e, actual motor torque (after dead time, lag and limits)."""
    brake_pressure_kpa: float
    """P, actual brake pressure (after dead time, lag and limits)."""


@dataclass(frozen=True)
class ActuatorCommand:
    """Lower-controller output: commanded motor torque and brake pressure.

    The plant applies both commands as given (after its dead time, lags and limits); ``actuator``
    records which one the lower controller chose and is informational for the plant.
    """

    torque_nm: float
    """T_des, commanded motor torque (Eq. 27 + PID); the plant clips it to [0, limit]."""
    brake_pressure_kpa: float
    """P_des, commanded brake pressure (Eq. 28 + PID); the plant clips it to [0, P_max]."""
    actuator: Actuator
    """Active actuator chosen by the drive/brake switch (Eq. 29)."""

    def __post_init__(self) -> None:
        require(self.actuator in ("drive", "brake"), self, "actuator", "'drive' or 'brake'")
        require(math.isfinite(self.torque_nm), self, "torque_nm", "finite")
        require(math.isfinite(self.brake_pressure_kpa), self, "brake_pressure_kpa", "finite")


class ElectricVehiclePlant:
    """Longitudinal plant of the host EV: Eq. (3)-(4) behind lagged, delayed, limited actuators.

    Parameters
    ----------
    vehicle
        Table 2 vehicle data.
    actuators
        Dead time, lags and limits of motor and brake (open in the paper, see ``ActuatorParams``).
    substep_s
        Fixed integration step h; ``step`` durations must be integer multiples of it.

    Notes
    -----
    - Motor torque is limited to ``0 <= T <= min(T_max, P_max / omega)``, ``omega = v i0 / r``
      (no regenerative braking); pressure to ``0 <= P <= P_max``. The limit is applied to the lag
      target and, as speed rises, to the actual torque.
    - Total force ``F = eta T i0 / r - K_b P - resistances``, ``a = F / (delta m)``: Eq. (3) when
      only the motor acts, Eq. (4) when only the brake acts.
    - No reversing: v never goes below 0. At standstill, if the net force would push the car
      backwards (brake, rolling resistance, or an uphill grade), a = 0 and v stays 0 (static
      friction / holding brake).
    - The dead time is rounded to the nearest multiple of ``substep_s``.
    """

    def __init__(
        self,
        vehicle: VehicleParams = VehicleParams(),  # noqa: B008 (frozen, immutable default)
        actuators: ActuatorParams = ActuatorParams(),  # noqa: B008
        timing: Timing = Timing(),  # noqa: B008
    ) -> None:
        self.timing = timing
        substep_s = timing.plant_substep_s
        self.vehicle = vehicle
        self.actuators = actuators
        self.substep_s = substep_s
        self._n_dead = round(actuators.dead_time_s / substep_s)
        self._alpha_motor = _lag_factor(substep_s, actuators.motor_time_constant_s)
        self._alpha_brake = _lag_factor(substep_s, actuators.brake_time_constant_s)
        self._mean_motor = _mean_lag_factor(substep_s, actuators.motor_time_constant_s)
        self._mean_brake = _mean_lag_factor(substep_s, actuators.brake_time_constant_s)
        self._fifo: deque[tuple[float, float]] = deque()
        self._forces = dynamics.ScalarModel(vehicle)  # Eq. (3)-(4) in plain floats
        self._state = self.reset(0.0, 0.0)

    @property
    def state(self) -> PlantState:
        """Current state."""
        return self._state

    def reset(self, x_m: float, v_mps: float) -> PlantState:
        """Start at ``x_m``, ``v_mps`` in steady state (constant speed, a = 0).

        The actuators (and the commands already in the dead-time FIFO) hold the torque that
        balances the resistance at ``v_mps``, so a cruise starts without a transient; on a downhill
        grade that needs braking, the brake pressure holds instead. At v = 0 both are zero. If the
        steady torque exceeds the limits it is clipped and the car starts to decelerate.
        """
        if not (math.isfinite(x_m) and math.isfinite(v_mps)) or v_mps < 0.0:
            raise ValueError(f"need finite x_m and v_mps >= 0, got x_m={x_m}, v_mps={v_mps}")
        p = self.vehicle
        torque_nm, pressure_kpa = 0.0, 0.0
        if v_mps > 0.0:
            resistance_n = float(dynamics.resistance_force_n(p, v_mps))
            if resistance_n >= 0.0:
                torque_nm = float(dynamics.feedforward_torque_nm(p, 0.0, v_mps))
                torque_nm = min(torque_nm, dynamics.motor_torque_limit_nm(p, self.actuators, v_mps))
            else:
                pressure_kpa = min(
                    float(dynamics.feedforward_pressure_kpa(p, 0.0, v_mps)),
                    self.actuators.brake_pressure_max_kpa,
                )
        self._fifo = deque([(torque_nm, pressure_kpa)] * self._n_dead)
        self._state = PlantState(
            x_m=float(x_m),
            v_mps=float(v_mps),
            a_mps2=self._acceleration_mps2(torque_nm, pressure_kpa, v_mps),
            torque_nm=torque_nm,
            brake_pressure_kpa=pressure_kpa,
        )
        return self._state

    def step(self, command: ActuatorCommand, duration_s: float | None = None) -> PlantState:
        """Hold ``command`` for ``duration_s`` (default: one control period of the timing; an
        integer multiple of ``substep_s``), integrate."""
        if duration_s is None:
            duration_s = self.timing.step_s
        n_sub = duration_s / self.substep_s
        n = round(n_sub)
        if n < 1 or abs(n_sub - n) > _STEP_TOLERANCE * max(1.0, n_sub):
            raise ValueError(
                f"duration_s={duration_s} must be a positive integer multiple of "
                f"substep_s={self.substep_s}"
            )
        h = self.substep_s
        p, act = self.vehicle, self.actuators
        s = self._state
        x, v, torque, pressure = s.x_m, s.v_mps, s.torque_nm, s.brake_pressure_kpa
        cmd = (float(command.torque_nm), float(command.brake_pressure_kpa))
        for _ in range(n):
            # Dead time: the command applied now entered the FIFO n_dead substeps ago.
            self._fifo.append(cmd)
            torque_cmd, pressure_cmd = self._fifo.popleft()
            # Limits on the lag targets, then first-order lags.
            torque_target = min(max(torque_cmd, 0.0), dynamics.motor_torque_limit_nm(p, act, v))
            pressure_target = min(max(pressure_cmd, 0.0), act.brake_pressure_max_kpa)
            torque_mean = torque + self._mean_motor * (torque_target - torque)
            pressure_mean = pressure + self._mean_brake * (pressure_target - pressure)
            torque += self._alpha_motor * (torque_target - torque)
            pressure += self._alpha_brake * (pressure_target - pressure)
            # Force balance with the substep's mean actuation; Euler on v, never below standstill;
            # trapezoid on x.
            a = self._acceleration_mps2(torque_mean, pressure_mean, v)
            v_new = max(0.0, v + h * a)
            x += 0.5 * h * (v + v_new)
            v = v_new
            # Keep the actual torque inside the power envelope at the new speed.
            torque = min(torque, dynamics.motor_torque_limit_nm(p, act, v))
        self._state = PlantState(
            x_m=x,
            v_mps=v,
            a_mps2=self._acceleration_mps2(torque, pressure, v),
            torque_nm=torque,
            brake_pressure_kpa=pressure,
        )
        return self._state

    def _acceleration_mps2(self, torque_nm: float, pressure_kpa: float, v_mps: float) -> float:
        """``a = (drive - brake - resistances) / (delta m)``; 0 at standstill if F would be < 0."""
        p = self.vehicle
        force_n = self._forces.net_force_n(torque_nm, pressure_kpa, v_mps)
        if v_mps <= 0.0 and force_n < 0.0:
            return 0.0
        return force_n / (p.rotational_mass_factor * p.mass_kg)


def _lag_factor(h_s: float, tau_s: float) -> float:
    """Exact discretisation of a first-order lag over h: ``1 - exp(-h / tau)`` (1 if tau = 0)."""
    return 1.0 if tau_s <= 0.0 else 1.0 - math.exp(-h_s / tau_s)


def _mean_lag_factor(h_s: float, tau_s: float) -> float:
    """Weight of the lag's mean over h: ``u_mean = u_k + w (u_target - u_k)``.

    ``w = 1 - (tau / h) (1 - exp(-h / tau))``: the exact time average of the exponential response
    to a target held over the substep (w -> 1 for tau -> 0, w -> 1/2 for tau >> h).
    """
    return 1.0 if tau_s <= 0.0 else 1.0 - (tau_s / h_s) * (1.0 - math.exp(-h_s / tau_s))
