"""Lower controller: drive/brake switch, inverse-model feed-forward, PID (Sec. 4, Eq. 27-29).

``a_des`` (from the upper controller) -> switch on a_r(v) (Eq. 29) -> feed-forward torque (Eq. 27)
or pressure (Eq. 28) + PID on ``e = a_des - a_h`` -> ``ActuatorCommand`` for the plant.
"""

from __future__ import annotations

import math
from collections import deque

from acc_sumo.signals import Timing
from acc_sumo.vehicle import dynamics
from acc_sumo.vehicle.params import ActuatorParams, LowerControllerParams, VehicleParams
from acc_sumo.vehicle.plant import Actuator, ActuatorCommand

__all__ = ["LowerController"]


class LowerController:
    """Turn a desired acceleration into a motor-torque or brake-pressure command.

    Parameters
    ----------
    vehicle
        Table 2 data used by the inverse model (Eq. 27-29).
    params
        PID gains, hysteresis band and anti-windup choices.
    actuators
        Limits the command is clipped to (torque, power, pressure).

    Notes
    -----
    Switch (Sec. 4, Fig. 6): with the coasting acceleration a_r(v) of Eq. (29), change to the
    motor when ``a_des > a_r + band``, to the brake when ``a_des < a_r - band``, otherwise keep the
    current actuator. The first step picks drive if ``a_des >= a_r`` else brake.

    PID in actuator units (the paper does not say where the PID output enters):
    ``T = T_ff + (K_p e + K_i int e + K_d de/dt)`` when driving and
    ``P = P_ff - (K_p e + K_i int e + K_d de/dt)`` when braking (a car decelerating too little,
    e < 0, gets more pressure); so the gains are a gentle correction around the feed-forward (see
    docs/decisions.md, "PID output in the actuator's own unit").

    Anti-windup (``LowerControllerParams.anti_windup``): the integrator is not advanced while the
    unclipped command lies beyond a limit and the error pushes it further out, nor while a
    first-order model of the actuator path (dead time, then the active actuator's lag) says the
    feed-forward has not yet arrived within ``transit_band_mps2`` of a_des (see
    docs/decisions.md, "Anti-windup: conditional integration with a transit condition"). On a
    drive/brake switch the integrator and the derivative memory are reset: the integral is in
    N*m or kPa and cannot be handed to the other actuator.

    The command for the inactive actuator is 0 (drive -> pressure 0, brake -> torque 0).
    """

    def __init__(
        self,
        vehicle: VehicleParams = VehicleParams(),  # noqa: B008 (frozen, immutable default)
        params: LowerControllerParams = LowerControllerParams(),  # noqa: B008
        actuators: ActuatorParams = ActuatorParams(),  # noqa: B008
        timing: Timing = Timing(),  # noqa: B008
    ) -> None:
        self.timing = timing
        self.vehicle = vehicle
        self.params = params
        self.actuators = actuators
        self._actuator: Actuator | None = None
        self._integral = 0.0
        self._prev_error: float | None = None
        self._transit: deque[float] = deque()
        self._a_model: float | None = None
        self._forces = dynamics.ScalarModel(vehicle)
        self.reset()

    @property
    def actuator(self) -> Actuator | None:
        """Actuator chosen at the last step (None after ``reset``, before the first step)."""
        return self._actuator

    @property
    def integral(self) -> float:
        """Integrator state, int e dt in (m/s^2) s (for logging)."""
        return self._integral

    def reset(self) -> None:
        """Forget the actuator choice, the integrator and the derivative memory."""
        self._actuator = None
        self._integral = 0.0
        self._prev_error = None
        self._transit = deque()
        self._a_model = None
        self._last: ActuatorCommand | None = None
        self.invalid_steps = 0

    @property
    def model_acceleration_mps2(self) -> float | None:
        """Acceleration the feed-forward should deliver by now through the modelled dead time and
        lag (None before the first step): the transit condition of the anti-windup."""
        return self._a_model

    def _in_transit(self, a_des_mps2: float, a_mps2: float, actuator: Actuator) -> bool:
        """Advance the actuator-path model one control period; True while the feed-forward is
        still on its way (|a_des - a_model| > transit band).

        The model starts at the measured acceleration (what the actuators deliver now), delays
        a_des by the dead time (rounded to control periods) and lags it with the active actuator's
        time constant, discretised exactly over the period."""
        dt_s, act = self.timing.step_s, self.actuators
        if self._a_model is None:
            self._transit = deque([a_mps2] * round(act.dead_time_s / dt_s))
            self._a_model = a_mps2
        self._transit.append(a_des_mps2)
        target = self._transit.popleft()
        tau_s = act.motor_time_constant_s if actuator == "drive" else act.brake_time_constant_s
        alpha = 1.0 if tau_s <= 0.0 else 1.0 - math.exp(-dt_s / tau_s)
        self._a_model += alpha * (target - self._a_model)
        return abs(a_des_mps2 - self._a_model) > self.params.transit_band_mps2

    def _switch(self, a_des_mps2: float, v_mps: float) -> Actuator:
        """Drive/brake switch with hysteresis around the coasting acceleration (Eq. 29); the
        integrator and derivative memory are reset on a switch."""
        c = self.params
        a_r = self._scalar_forces().coasting_acceleration_mps2(v_mps)
        previous = self._actuator
        if previous is None:
            actuator: Actuator = "drive" if a_des_mps2 >= a_r else "brake"
        elif a_des_mps2 > a_r + c.switch_band_mps2:
            actuator = "drive"
        elif a_des_mps2 < a_r - c.switch_band_mps2:
            actuator = "brake"
        else:
            actuator = previous
        if previous is not None and actuator != previous and c.reset_integrator_on_switch:
            self._integral = 0.0
            self._prev_error = None
        self._actuator = actuator
        return actuator

    def step(self, a_des_mps2: float, v_mps: float, a_mps2: float) -> ActuatorCommand:
        """One control period: switch, feed-forward, PID, clip.

        Parameters
        ----------
        a_des_mps2
            Desired acceleration from the upper controller.
        v_mps, a_mps2
            Measured host speed and acceleration.

        The integrator and derivative step is the control period of the timing.
        """
        if not (math.isfinite(v_mps) and math.isfinite(a_mps2) and math.isfinite(a_des_mps2)):
            return self._hold()  # a measurement the PID cannot use: hold (fail-safe)
        dt_s = self.timing.step_s
        p, c = self.vehicle, self.params
        v = max(0.0, float(v_mps))
        actuator = self._switch(a_des_mps2, v)
        in_transit = self._in_transit(float(a_des_mps2), float(a_mps2), actuator)

        # PID on the acceleration error, output in the active actuator's unit.
        error = float(a_des_mps2) - float(a_mps2)
        derivative = 0.0 if self._prev_error is None else (error - self._prev_error) / dt_s
        self._prev_error = error
        integral_next = self._integral + error * dt_s

        forces = self._scalar_forces()
        if actuator == "drive":
            feedforward = forces.feedforward_torque_nm(a_des_mps2, v)
            upper = dynamics.motor_torque_limit_nm(p, self.actuators, v)
            sign = 1.0  # more torque when accelerating too little
        else:
            feedforward = forces.feedforward_pressure_kpa(a_des_mps2, v)
            upper = self.actuators.brake_pressure_max_kpa
            sign = -1.0  # more pressure when decelerating too little

        def command(integral: float) -> float:
            return feedforward + sign * (c.kp * error + c.ki * integral + c.kd * derivative)

        raw = command(integral_next)
        # Conditional integration: freeze the integrator if integrating pushes deeper into a limit
        # or, with "conditional", while the feed-forward is still in transit.
        winding_up = (raw > upper and sign * error > 0.0) or (raw < 0.0 and sign * error < 0.0)
        freeze = c.anti_windup != "none" and winding_up
        if freeze or (c.anti_windup == "conditional" and in_transit):
            raw = command(self._integral)
        else:
            self._integral = integral_next
        value = min(max(raw, 0.0), upper)

        if actuator == "drive":
            self._last = ActuatorCommand(torque_nm=value, brake_pressure_kpa=0.0, actuator="drive")
        else:
            self._last = ActuatorCommand(torque_nm=0.0, brake_pressure_kpa=value, actuator="brake")
        return self._last

    def _scalar_forces(self) -> dynamics.ScalarModel:
        """The inverse model in plain floats for :attr:`vehicle` (made anew if it was replaced)."""
        if self._forces.vehicle is not self.vehicle:
            self._forces = dynamics.ScalarModel(self.vehicle)
        return self._forces

    def _hold(self) -> ActuatorCommand:
        """The last command, unchanged (no torque before the first one): a step whose host
        speed or acceleration reads NaN or infinity is bridged, not fed to the PID."""
        self.invalid_steps += 1
        return self._last or ActuatorCommand(
            torque_nm=0.0, brake_pressure_kpa=0.0, actuator="drive"
        )
