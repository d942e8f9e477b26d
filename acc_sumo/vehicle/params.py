"""Parameters of the electric-vehicle plant and its lower controller.

Vehicle data are the paper's Table 2 (Wu et al., MSSP 2024). Actuator lags and limits and the PID
anti-windup are not given in the paper; each choice is stated in the docstring of its field, its
evidence in docs/decisions.md. Vary parameters with ``dataclasses.replace``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from acc_sumo.checks import check_finite, require

__all__ = ["ActuatorParams", "AntiWindup", "LowerControllerParams", "VehicleParams"]

AntiWindup = Literal["conditional", "limits", "none"]


@dataclass(frozen=True)
class VehicleParams:
    """Longitudinal model of the host electric vehicle, paper Table 2 and Eq. (3)-(4)."""

    mass_kg: float = 250.0
    """m, vehicle mass (Table 2)."""
    drivetrain_efficiency: float = 0.92
    """eta, mechanical efficiency from motor to wheel (Table 2, Eq. 3), in (0, 1]."""
    final_drive_ratio: float = 4.1
    """i0, final drive (reducer) ratio, motor speed / wheel speed (Table 2, Eq. 3)."""
    wheel_radius_m: float = 0.225
    """r, rolling radius of the wheel (Table 2, Eq. 3)."""
    frontal_area_m2: float = 1.2
    """A, frontal area for aerodynamic drag (Table 2, Eq. 3-4)."""
    air_density_kgpm3: float = 1.206
    """rho_A, air density (Table 2, Eq. 3-4)."""
    brake_gain_n_per_kpa: float = 1.635
    """K_b, brake force per unit brake pressure (Table 2, Eq. 4).

    Table 2 gives no unit for the pressure P; in kPa a full 1 g stop of the 250 kg car needs about
    1500 kPa = 15 bar, a plausible hydraulic pressure (see docs/decisions.md, "Brake pressure in
    kPa")."""
    rolling_resistance_coeff: float = 0.018
    """f, rolling resistance coefficient (Table 2, Eq. 3-4, 29)."""
    drag_coeff: float = 0.30
    """C_D, aerodynamic drag coefficient (Table 2, Eq. 3-4, 29)."""
    rotational_mass_factor: float = 1.0
    """delta, rotating-mass conversion factor, >= 1 (Eq. 3-4; the paper uses delta = 1)."""
    gravity_mps2: float = 9.81
    """g, gravitational acceleration (Eq. 3-4, 29)."""
    road_grade_rad: float = 0.0
    """theta, road grade angle, positive uphill (Eq. 3-4, 29; flat road in all paper cases)."""

    def __post_init__(self) -> None:
        check_finite(self)
        require(self.mass_kg > 0.0, self, "mass_kg", "> 0")
        require(0.0 < self.drivetrain_efficiency <= 1.0, self, "drivetrain_efficiency", "in (0, 1]")
        require(self.final_drive_ratio > 0.0, self, "final_drive_ratio", "> 0")
        require(self.wheel_radius_m > 0.0, self, "wheel_radius_m", "> 0")
        require(self.frontal_area_m2 >= 0.0, self, "frontal_area_m2", ">= 0")
        require(self.air_density_kgpm3 >= 0.0, self, "air_density_kgpm3", ">= 0")
        require(self.brake_gain_n_per_kpa > 0.0, self, "brake_gain_n_per_kpa", "> 0")
        require(self.rolling_resistance_coeff >= 0.0, self, "rolling_resistance_coeff", ">= 0")
        require(self.drag_coeff >= 0.0, self, "drag_coeff", ">= 0")
        require(self.rotational_mass_factor >= 1.0, self, "rotational_mass_factor", ">= 1")
        require(self.gravity_mps2 > 0.0, self, "gravity_mps2", "> 0")
        require(abs(self.road_grade_rad) < math.pi / 4, self, "road_grade_rad", "in (-pi/4, pi/4)")


@dataclass(frozen=True)
class ActuatorParams:
    """Motor and brake actuators between the lower controller and Eq. (3)-(4) (open in the paper).

    The paper's Simulink/CarSim model shows no actuator saturation, and its simulations reach about
    +4.9 m/s^2 near 35 m/s (Fig. 8) and -5.5 m/s^2 (Fig. 7). The limits are therefore chosen
    finite but with margin above those demands. The lags are chosen so that the closed lower loop
    (``LowerController`` + ``ElectricVehiclePlant`` at 20 Hz) from a_des to the host acceleration
    fits K_L / (T_L s + 1) with K_L = 0.98, T_L = 0.53 s, the model the MPC assumes (Eq. 9-10); see
    ``tests/vehicle/test_lower_controller.py`` for the identification.
    """

    motor_torque_max_nm: float = 120.0
    """Peak motor torque, T_e <= T_max (no regenerative braking: T_e >= 0).

    +4.9 m/s^2 at 35 m/s needs about 92 N*m (Eq. 3, Table 2), +6 m/s^2 at low speed about 90 N*m;
    120 N*m leaves roughly 30 % margin for the PID's transient overshoot."""
    motor_power_max_w: float = 80_000.0
    """Peak motor power, T_e * omega_motor <= P_max with omega_motor = v i0 / r.

    +4.9 m/s^2 at 35 m/s (Fig. 8) needs about 58 kW at the motor shaft; 80 kW keeps the limit from
    binding there (see docs/decisions.md, "Motor power limit 80 kW")."""
    motor_time_constant_s: float = 0.60
    """First-order lag of the motor torque, tau_m (after the dead time).

    Chosen with the brake lag and the dead time so that the closed lower loop fits
    K_L / (T_L s + 1), T_L = 0.53 s (Eq. 9-10); it stands for the whole torque path, not the motor
    alone (see docs/decisions.md, "Motor torque lag tau_m = 0.6 s")."""
    brake_pressure_max_kpa: float = 1500.0
    """Maximum brake pressure: K_b P_max = 2.45 kN, about 1 g on the 250 kg car (-5.5 m/s^2 needs
    about 840 kPa)."""
    brake_time_constant_s: float = 0.30
    """First-order lag of the brake pressure, tau_b (hydraulic build-up; after the dead time).

    Shorter than tau_m: the PID in kPa is weak against the brake's feed-forward gain, so the brake
    loop is nearly open and responds as fast as the actuators (see docs/decisions.md, "Brake
    pressure lag tau_b = 0.3 s")."""
    dead_time_s: float = 0.10
    """Pure transport delay of both commands (CAN bus, computation), a FIFO in the plant.

    Rounded to the nearest multiple of the plant substep."""

    def __post_init__(self) -> None:
        check_finite(self)
        require(self.motor_torque_max_nm > 0.0, self, "motor_torque_max_nm", "> 0")
        require(self.motor_power_max_w > 0.0, self, "motor_power_max_w", "> 0")
        require(self.motor_time_constant_s >= 0.0, self, "motor_time_constant_s", ">= 0")
        require(self.brake_pressure_max_kpa > 0.0, self, "brake_pressure_max_kpa", "> 0")
        require(self.brake_time_constant_s >= 0.0, self, "brake_time_constant_s", ">= 0")
        require(self.dead_time_s >= 0.0, self, "dead_time_s", ">= 0")


@dataclass(frozen=True)
class LowerControllerParams:
    """Drive/brake switch and PID of the lower controller (paper Sec. 4, Eq. 27-29, Fig. 6).

    The PID acts on e = a_des - a_h, and its output is in the active actuator's own unit (N*m when
    driving, kPa when braking), see ``LowerController``.
    """

    kp: float = 5.0
    """K_p, proportional gain: N*m (drive) or kPa (brake) per m/s^2 of error (paper Sec. 4)."""
    ki: float = 15.0
    """K_i, integral gain: N*m (drive) or kPa (brake) per (m/s^2 * s) (paper Sec. 4)."""
    kd: float = 0.0
    """K_d, derivative gain: N*m or kPa per m/s^3 (paper Sec. 4: 0)."""
    switch_band_mps2: float = 0.1
    """Delta a, half-width of the drive/brake hysteresis band around a_r (Eq. 29, Fig. 6)."""
    anti_windup: AntiWindup = "conditional"
    """Anti-windup (open in the paper). ``conditional``: the integrator is not advanced while the
    command is clipped at a limit and the error drives it further in, nor while the feed-forward
    is still in transit through the modelled dead time and lag (see docs/decisions.md,
    "Anti-windup: conditional integration with a transit condition"). ``limits``: only the
    saturation condition, kept for comparison (``acc_sumo.figures.lower_loop``). ``none``: plain
    integration."""
    transit_band_mps2: float = 0.05
    """Band of the transit condition of ``anti_windup="conditional"``: integrate only while
    |a_des - a_model| <= this, a_model being the acceleration the feed-forward should deliver by
    now (open in the paper; half the switch band)."""
    reset_integrator_on_switch: bool = True
    """Zero the integrator on a drive/brake switch (open in the paper). The two actuators have
    different units and the feed-forward carries the new actuator, so there is nothing meaningful
    to hand over; a stale N*m integral must not become kPa."""

    def __post_init__(self) -> None:
        check_finite(self)
        require(self.kp >= 0.0, self, "kp", ">= 0")
        require(self.ki >= 0.0, self, "ki", ">= 0")
        require(self.kd >= 0.0, self, "kd", ">= 0")
        require(self.switch_band_mps2 >= 0.0, self, "switch_band_mps2", ">= 0")
        require(
            self.anti_windup in ("conditional", "limits", "none"),
            self,
            "anti_windup",
            "'conditional', 'limits' or 'none'",
        )
        require(self.transit_band_mps2 >= 0.0, self, "transit_band_mps2", ">= 0")
