"""Parameters of the electric-vehicle plant and its lower controller.

Vehicle data are the paper's Table 2 (Wu et al., MSSP 2024). Actuator lags and limits and the PID
anti-windup are not given in the paper (SPEC section 11, "open"); each choice is stated, with its
reason, in the docstring of its field. Vary parameters with ``dataclasses.replace``.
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

    The paper gives K_b = 1.635 without a unit for the pressure P. We take P in kPa, so K_b is in
    N/kPa: a full 1 g stop of the 250 kg car needs about 1500 kPa = 15 bar, a plausible hydraulic
    brake pressure (bar or MPa would give absurd pressures of 1500 bar or 1.5 GPa)."""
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

    +4.9 m/s^2 at 35 m/s needs about 58 kW at the motor shaft (1.54 kN at the wheel / eta);
    80 kW keeps the power limit from binding up to about 48 m/s at that acceleration. A 60 kW
    limit would bind within a few percent of the paper's Fig. 8 peak."""
    motor_time_constant_s: float = 0.60
    """First-order lag of the motor torque, tau_m (after the dead time).

    Chosen with the brake lag and the dead time so that the closed lower loop fits
    K_L / (T_L s + 1), T_L = 0.53 s: with tau_m = 0.6 s drive steps of +0.5 to +2 m/s^2 from a
    15 m/s cruise fit K = 1.00-1.01, T = 0.53-0.55 s, overshoot under 0.3 %. The fitted T is
    shorter than tau_m + dead time because the drive PID's proportional part (5 N*m per m/s^2
    against the inverse model's 15 N*m per m/s^2) speeds the rise up. Issue 14: before the
    transit condition of the anti-windup (``LowerControllerParams.anti_windup``) the integrator
    made drive steps overshoot by 24 % (K = 1.13), and tau_m = 0.8 s gave the same fitted T; with
    the overshoot gone, tau_m = 0.8 s would fit T = 0.68-0.71 s (+30 %), so tau_m was refitted to
    0.6 s. An electric motor alone responds in tens of ms; tau_m stands for the whole torque path
    that the paper's K_L, T_L identification lumps together. It also sets how fast drive torque is
    released on a switch to the brake."""
    brake_pressure_max_kpa: float = 1500.0
    """Maximum brake pressure: K_b P_max = 2.45 kN, about 1 g on the 250 kg car (-5.5 m/s^2 needs
    about 840 kPa)."""
    brake_time_constant_s: float = 0.30
    """First-order lag of the brake pressure, tau_b (hydraulic build-up; after the dead time).

    Shorter than tau_m because the PID in kPa is weak against the brake's feed-forward gain
    (5 kPa vs. m / K_b = 153 kPa per m/s^2): the brake loop is nearly open, so its response time
    is the actuators' own (brake build-up plus release of the drive torque). With tau_b = 0.3 s,
    brake steps of -1 and -2 m/s^2 from a 15 m/s cruise fit T = 0.50 and 0.45 s (0.55 and 0.47 s
    with tau_m = 0.8 s and the integrator of before issue 14)."""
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
    """Drive/brake switch and PID of the lower controller (paper Sec. 4, Eq. 27-29, SPEC 7).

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
    """Delta a, half-width of the drive/brake hysteresis band around a_r (Eq. 29, SPEC 7)."""
    anti_windup: AntiWindup = "conditional"
    """Anti-windup (open in the paper; issue 14, item 4). Conditional integration: the integrator
    is not advanced while

    - the command is clipped at an actuator limit and the error would drive it further into the
      limit (saturation windup), or
    - the feed-forward is still in transit: the acceleration it should deliver by now, by the
      controller's copy of the actuator model (dead time, then the active actuator's lag, from
      ``ActuatorParams``), differs from a_des by more than ``transit_band_mps2``.

    The second condition is the one that matters on a step: the command is never clipped by a
    0.5-2 m/s^2 step, yet the error integrated during the 0.1 s dead time and the 0.8 s torque lag
    (about 0.9 A (m/s^2) s, i.e. 13.5 N*m per m/s^2 of step against the feed-forward's 15) made
    drive steps overshoot by 24 %. Back-calculation was measured too and rejected: its tracking
    term is zero unless the command saturates, and tracking a dynamic actuator model instead
    bleeds the integrator by the feed-forward's own transit (21 % overshoot, slow settling).

    "limits": only the saturation condition (the behaviour before issue 14, kept for comparison,
    ``acc_sumo.figures.lower_loop``). "none": plain integration, for tests."""
    transit_band_mps2: float = 0.05
    """Band of the transit condition of ``anti_windup="conditional"``: integrate only while
    |a_des - a_model| <= this, a_model being the acceleration the feed-forward should deliver by
    now through the modelled dead time and lag (open; half the switch band). A model mismatch (a
    40 % heavier car) is still integrated out once the model says the command has arrived; a
    band of 0.1 gives the same step responses within 1.5 %."""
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
