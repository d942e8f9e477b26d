"""Longitudinal vehicle dynamics, paper Eq. (3), (4) and the inverse model Eq. (27)-(29).

Pure functions of ``VehicleParams`` and the signals: no state, no I/O. Speeds, torques and
pressures may be floats or numpy arrays (broadcast elementwise).

Force balance (Eq. 3, driving; Eq. 4, braking), written as one sum in the plant::

    delta m a = eta T i0 / r - K_b P - (m g f cos th + 0.5 C_D A rho_A v^2 + m g sin th)
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from acc_sumo.vehicle.params import ActuatorParams, VehicleParams

__all__ = [
    "ScalarModel",
    "aero_drag_n",
    "brake_acceleration_mps2",
    "brake_force_n",
    "coasting_acceleration_mps2",
    "drive_acceleration_mps2",
    "drive_force_n",
    "feedforward_pressure_kpa",
    "feedforward_torque_nm",
    "grade_force_n",
    "motor_torque_limit_nm",
    "resistance_force_n",
    "rolling_resistance_n",
]

FloatOrArray = float | npt.NDArray[np.float64]


# --- forces (one named term per force, Eq. 3-4) --------------------------------------------------


def rolling_resistance_n(p: VehicleParams) -> float:
    """Rolling resistance ``m g f cos(theta)`` (Eq. 3-4)."""
    return p.mass_kg * p.gravity_mps2 * p.rolling_resistance_coeff * float(np.cos(p.road_grade_rad))


def aero_drag_n(p: VehicleParams, v_mps: FloatOrArray) -> FloatOrArray:
    """Aerodynamic drag ``0.5 C_D A rho_A v^2`` (Eq. 3-4), still air."""
    return 0.5 * p.drag_coeff * p.frontal_area_m2 * p.air_density_kgpm3 * np.square(v_mps)


def grade_force_n(p: VehicleParams) -> float:
    """Grade resistance ``m g sin(theta)`` (Eq. 3-4), positive uphill."""
    return p.mass_kg * p.gravity_mps2 * float(np.sin(p.road_grade_rad))


def resistance_force_n(p: VehicleParams, v_mps: FloatOrArray) -> FloatOrArray:
    """Total driving resistance: rolling + aerodynamic + grade (Eq. 3-4)."""
    return rolling_resistance_n(p) + aero_drag_n(p, v_mps) + grade_force_n(p)


def drive_force_n(p: VehicleParams, torque_nm: FloatOrArray) -> FloatOrArray:
    """Tractive force at the wheels ``eta T_e i0 / r`` (left side of Eq. 3)."""
    return p.drivetrain_efficiency * np.asarray(torque_nm) * p.final_drive_ratio / p.wheel_radius_m


def brake_force_n(p: VehicleParams, pressure_kpa: FloatOrArray) -> FloatOrArray:
    """Brake force ``K_b P`` (Eq. 4)."""
    return p.brake_gain_n_per_kpa * np.asarray(pressure_kpa)


# --- forward model -------------------------------------------------------------------------------


def drive_acceleration_mps2(
    p: VehicleParams, torque_nm: FloatOrArray, v_mps: FloatOrArray
) -> FloatOrArray:
    """Acceleration under motor torque, Eq. (3) solved for a.

    ``eta T i0 / r = m g f cos th + 0.5 C_D A rho_A v^2 + m g sin th + delta m a``.
    """
    return (drive_force_n(p, torque_nm) - resistance_force_n(p, v_mps)) / (
        p.rotational_mass_factor * p.mass_kg
    )


def brake_acceleration_mps2(
    p: VehicleParams, pressure_kpa: FloatOrArray, v_mps: FloatOrArray
) -> FloatOrArray:
    """Acceleration under brake pressure, Eq. (4).

    ``delta m a = -(K_b P + m g f cos th + 0.5 C_D A rho_A v^2 + m g sin th)``. Valid while the
    car moves (v > 0); the plant handles standstill.
    """
    return -(brake_force_n(p, pressure_kpa) + resistance_force_n(p, v_mps)) / (
        p.rotational_mass_factor * p.mass_kg
    )


def coasting_acceleration_mps2(p: VehicleParams, v_mps: FloatOrArray) -> FloatOrArray:
    """Coasting acceleration a_r, the drive/brake switch threshold, Eq. (29).

    ``a_r = -g f cos th - g sin th - C_D A rho_A v^2 / (2 m)``. We divide the resistance by
    ``delta m`` (the paper writes m, with delta = 1, so identical) so that a_r is exactly the
    acceleration of Eq. (3)/(4) with zero torque and zero pressure, which is what the threshold
    means.
    """
    return -resistance_force_n(p, v_mps) / (p.rotational_mass_factor * p.mass_kg)


# --- inverse model (feed-forward) ----------------------------------------------------------------


def feedforward_torque_nm(
    p: VehicleParams, a_des_mps2: FloatOrArray, v_mps: FloatOrArray
) -> FloatOrArray:
    """Motor torque that yields a_des at v, Eq. (27).

    ``T_des = r (delta m a + m g f cos th + 0.5 C_D A rho_A v^2 + m g sin th) / (i0 eta)``
    (the paper writes m a, i.e. delta = 1). Not clipped: negative below a_r; the caller clips.
    """
    inertial_n = p.rotational_mass_factor * p.mass_kg * np.asarray(a_des_mps2)
    return (
        p.wheel_radius_m
        * (inertial_n + resistance_force_n(p, v_mps))
        / (p.final_drive_ratio * p.drivetrain_efficiency)
    )


def feedforward_pressure_kpa(
    p: VehicleParams, a_des_mps2: FloatOrArray, v_mps: FloatOrArray
) -> FloatOrArray:
    """Brake pressure that yields a_des at v, Eq. (28).

    The paper writes ``P_des = |-m a - 0.5 C_D A rho_A v^2 - m g sin th - m g f cos th| / K_b``;
    ``max(0, .)`` equals ``|.|`` where a_des <= a_r and asks for no pressure inside the hysteresis
    band above a_r (see docs/decisions.md, "Brake feed-forward clipped at zero").
    """
    inertial_n = p.rotational_mass_factor * p.mass_kg * np.asarray(a_des_mps2)
    return np.maximum(0.0, -inertial_n - resistance_force_n(p, v_mps)) / p.brake_gain_n_per_kpa


# --- actuator envelope ---------------------------------------------------------------------------


def motor_torque_limit_nm(p: VehicleParams, act: ActuatorParams, v_mps: float) -> float:
    """Motor torque envelope ``min(T_max, P_max / omega)`` with motor speed ``omega = v i0 / r``."""
    omega_radps = v_mps * p.final_drive_ratio / p.wheel_radius_m
    if omega_radps <= 0.0:
        return act.motor_torque_max_nm
    return min(act.motor_torque_max_nm, act.motor_power_max_w / omega_radps)


# --- the same equations for one vehicle and plain-float inputs ----------------------------------
class ScalarModel:
    """Eq. (3)-(4) and (27)-(29) for one vehicle and scalar inputs, in plain floats with the same
    operations in the same order as the functions above, so equal to them to the bit, and faster
    than numpy on scalars (see docs/decisions.md, "Scalar force model beside the numpy
    functions"). The speed-independent forces are computed once."""

    def __init__(self, vehicle: VehicleParams) -> None:
        self.vehicle = vehicle
        self._rolling_n = rolling_resistance_n(vehicle)
        self._grade_n = grade_force_n(vehicle)
        self._drag_n_per_mps2 = float(aero_drag_n(vehicle, 1.0))
        self._inertia_kg = vehicle.rotational_mass_factor * vehicle.mass_kg

    def resistance_force_n(self, v_mps: float) -> float:
        """:func:`resistance_force_n`."""
        return self._rolling_n + self._drag_n_per_mps2 * (v_mps * v_mps) + self._grade_n

    def net_force_n(self, torque_nm: float, pressure_kpa: float, v_mps: float) -> float:
        """``drive_force_n - brake_force_n - resistance_force_n`` (Eq. 3-4 as one sum)."""
        p = self.vehicle
        drive_n = p.drivetrain_efficiency * torque_nm * p.final_drive_ratio / p.wheel_radius_m
        brake_n = p.brake_gain_n_per_kpa * pressure_kpa
        return float(drive_n - brake_n - self.resistance_force_n(v_mps))

    def coasting_acceleration_mps2(self, v_mps: float) -> float:
        """:func:`coasting_acceleration_mps2`."""
        return float(-self.resistance_force_n(v_mps) / self._inertia_kg)

    def feedforward_torque_nm(self, a_des_mps2: float, v_mps: float) -> float:
        """:func:`feedforward_torque_nm`."""
        p = self.vehicle
        inertial_n = self._inertia_kg * a_des_mps2
        return float(
            p.wheel_radius_m
            * (inertial_n + self.resistance_force_n(v_mps))
            / (p.final_drive_ratio * p.drivetrain_efficiency)
        )

    def feedforward_pressure_kpa(self, a_des_mps2: float, v_mps: float) -> float:
        """:func:`feedforward_pressure_kpa` (finite inputs)."""
        inertial_n = self._inertia_kg * a_des_mps2
        resistance_n = self.resistance_force_n(v_mps)
        return float(max(0.0, -inertial_n - resistance_n) / self.vehicle.brake_gain_n_per_kpa)
