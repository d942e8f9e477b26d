"""LowerController: drive/brake switch (Eq. 29), feed-forward (Eq. 27-28), PID, and the closed
lower loop against the first-order model K_L / (T_L s + 1) the MPC assumes (Eq. 9-10)."""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable

import numpy as np
import pytest
from scipy.optimize import curve_fit

from acc_sumo.signals import Timing
from acc_sumo.vehicle import dynamics as dyn
from acc_sumo.vehicle.lower_controller import LowerController
from acc_sumo.vehicle.params import ActuatorParams, LowerControllerParams, VehicleParams
from acc_sumo.vehicle.plant import ElectricVehiclePlant

P = VehicleParams()
ACT = ActuatorParams()
DT_S = 0.05  # control period of the paper's upper and lower controllers (20 Hz)
K_L, T_L = 0.98, 0.53  # Eq. (9)-(10)


def closed_loop(
    a_des: Callable[[float, float], float],
    v0_mps: float,
    t_s: float,
    params: LowerControllerParams | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Run LowerController + plant at DT_S; ``a_des(t, v)``; return t, a, v, actuator arrays."""
    plant = ElectricVehiclePlant()
    ctrl = LowerController(params=params or LowerControllerParams(), timing=Timing(DT_S))
    s = plant.reset(0.0, v0_mps)
    rows = []
    for k in range(round(t_s / DT_S)):
        cmd = ctrl.step(a_des(k * DT_S, s.v_mps), s.v_mps, s.a_mps2)
        s = plant.step(cmd, DT_S)
        rows.append(((k + 1) * DT_S, s.a_mps2, s.v_mps, cmd.actuator))
    t, a, v, actuator = zip(*rows, strict=True)
    return np.array(t), np.array(a), np.array(v), list(actuator)


def first_order_step(t: np.ndarray, gain: float, tau_s: float) -> np.ndarray:
    return gain * (1.0 - np.exp(-t / tau_s))


@pytest.mark.parametrize(
    "amplitude_mps2",
    [0.5, 1.0, 2.0, -1.0, -2.0],
    ids=["drive+0.5", "drive+1.0", "drive+2.0", "brake-1.0", "brake-2.0"],
)
def test_lower_loop_is_roughly_first_order(amplitude_mps2: float) -> None:
    """Step a_des 0 -> A from a steady 15 m/s cruise; fit K (1 - exp(-t / T)) to a_h / A."""
    t, a, _v, actuator = closed_loop(lambda _t, _v: amplitude_mps2, 15.0, 5.0)
    assert actuator[-1] == ("drive" if amplitude_mps2 > 0 else "brake")
    (gain, tau_s), _ = curve_fit(first_order_step, t, a / amplitude_mps2, p0=(1.0, 0.5))
    rms = np.sqrt(np.mean((a / amplitude_mps2 - first_order_step(t, gain, tau_s)) ** 2))
    print(
        f"step {amplitude_mps2:+.1f} m/s^2: K={gain:.3f} (K_L={K_L}), T={tau_s:.3f} s "
        f"(T_L={T_L}), rms residual {rms:.3f}, overshoot {np.max(a / amplitude_mps2):.3f}"
    )
    assert gain == pytest.approx(K_L, rel=0.3), f"K={gain:.3f} vs K_L={K_L}"
    assert tau_s == pytest.approx(T_L, rel=0.3), f"T={tau_s:.3f} s vs T_L={T_L} s"
    # The loop settles on a_des: the integrator removes the steady error.
    assert a[-1] == pytest.approx(amplitude_mps2, rel=0.05)


def test_no_chatter_inside_the_band() -> None:
    """a_des wanders +/-0.05 m/s^2 around a_r(v), inside the 0.1 band: at most one switch."""

    def a_des(t: float, v: float) -> float:
        return float(dyn.coasting_acceleration_mps2(P, v)) + 0.05 * math.sin(2 * math.pi * t)

    *_, actuator = closed_loop(a_des, 15.0, 10.0)
    switches = sum(a != b for a, b in itertools.pairwise(actuator))
    assert switches <= 1, f"{switches} drive/brake switches in 10 s"


def test_without_band_it_would_chatter() -> None:
    """The chatter test can fail: with a zero band the same a_des switches many times."""

    def a_des(t: float, v: float) -> float:
        return float(dyn.coasting_acceleration_mps2(P, v)) + 0.05 * math.sin(2 * math.pi * t)

    no_band = LowerControllerParams(switch_band_mps2=0.0)
    *_, actuator = closed_loop(a_des, 15.0, 10.0, params=no_band)
    assert sum(a != b for a, b in itertools.pairwise(actuator)) > 5


def test_switch_thresholds_and_hysteresis() -> None:
    v = 20.0
    a_r = float(dyn.coasting_acceleration_mps2(P, v))
    ctrl = LowerController()
    assert ctrl.actuator is None
    sequence = [
        (a_r + 0.01, "drive"),  # first step: a_des >= a_r -> drive
        (a_r - 0.09, "drive"),  # inside the band: keep
        (a_r - 0.11, "brake"),  # below a_r - band: brake
        (a_r + 0.09, "brake"),  # inside the band: keep
        (a_r + 0.11, "drive"),  # above a_r + band: drive
    ]
    for a_des, expected in sequence:
        cmd = ctrl.step(a_des, v, a_des)
        assert cmd.actuator == expected == ctrl.actuator, f"a_des - a_r = {a_des - a_r:+.2f}"
    ctrl.reset()
    assert ctrl.step(a_r - 0.01, v, a_r).actuator == "brake"


def test_feedforward_only_when_error_is_zero() -> None:
    v = 18.0
    ctrl = LowerController()
    cmd = ctrl.step(1.2, v, 1.2)
    assert cmd.torque_nm == pytest.approx(dyn.feedforward_torque_nm(P, 1.2, v), rel=1e-12)
    assert cmd.brake_pressure_kpa == 0.0
    ctrl.reset()
    cmd = ctrl.step(-2.0, v, -2.0)
    assert cmd.brake_pressure_kpa == pytest.approx(
        dyn.feedforward_pressure_kpa(P, -2.0, v), rel=1e-12
    )
    assert cmd.torque_nm == 0.0


LIMITS_ONLY = LowerControllerParams(anti_windup="limits")
"""The PID without the transit condition: its arithmetic on a single step (the transit condition
would hold the integrator on a first step whose a_des differs from the measured a_h)."""


def test_pid_acts_in_actuator_units_with_the_right_sign() -> None:
    v, kp, ki = 18.0, 5.0, 15.0
    # Driving, accelerating 0.2 m/s^2 too little: T = T_ff + Kp e + Ki e dt.
    cmd = LowerController(params=LIMITS_ONLY).step(1.0, v, 0.8)
    expected = dyn.feedforward_torque_nm(P, 1.0, v) + kp * 0.2 + ki * 0.2 * DT_S
    assert cmd.torque_nm == pytest.approx(expected, rel=1e-12)
    # Braking, decelerating 0.2 m/s^2 too little (e = -0.2): more pressure.
    cmd = LowerController(params=LIMITS_ONLY).step(-2.0, v, -1.8)
    expected = dyn.feedforward_pressure_kpa(P, -2.0, v) + kp * 0.2 + ki * 0.2 * DT_S
    assert cmd.brake_pressure_kpa == pytest.approx(expected, rel=1e-12)


def test_commands_are_clipped_to_actuator_limits() -> None:
    ctrl = LowerController()
    cmd = ctrl.step(50.0, 5.0, 0.0)
    assert cmd.torque_nm == ACT.motor_torque_max_nm
    cmd = ctrl.step(50.0, 40.0, 0.0)
    assert cmd.torque_nm == pytest.approx(dyn.motor_torque_limit_nm(P, ACT, 40.0))
    cmd = ctrl.step(-50.0, 20.0, 0.0)
    assert cmd.brake_pressure_kpa == ACT.brake_pressure_max_kpa


@pytest.mark.parametrize("a_des_mps2", [50.0, -50.0], ids=["torque-limit", "pressure-limit"])
def test_conditional_integration_prevents_windup(a_des_mps2: float) -> None:
    def saturate(params: LowerControllerParams) -> float:
        ctrl = LowerController(params=params)
        for _ in range(40):
            ctrl.step(a_des_mps2, 20.0, 0.0)
        return ctrl.integral

    assert saturate(LowerControllerParams()) == 0.0
    plain = saturate(LowerControllerParams(anti_windup="none"))
    assert plain == pytest.approx(a_des_mps2 * 40 * DT_S)


def test_integrator_is_reset_on_actuator_switch() -> None:
    v = 20.0
    a_r = float(dyn.coasting_acceleration_mps2(P, v))
    ctrl = LowerController(params=LIMITS_ONLY)
    for _ in range(10):
        ctrl.step(1.0, v, 0.8)  # drive, error +0.2 accumulates
    assert ctrl.integral > 0.0
    ctrl.step(a_r - 0.5, v, a_r - 0.5)  # switch to brake with zero error
    assert ctrl.actuator == "brake"
    assert ctrl.integral == 0.0
    keep_params = LowerControllerParams(anti_windup="limits", reset_integrator_on_switch=False)
    keep = LowerController(params=keep_params)
    for _ in range(10):
        keep.step(1.0, v, 0.8)
    before = keep.integral
    keep.step(a_r - 0.5, v, a_r - 0.5)
    assert keep.integral == pytest.approx(before)


def test_rejects_bad_control_period() -> None:
    with pytest.raises(ValueError, match="step_s"):
        LowerController(timing=Timing(step_s=0.0))


def test_stops_from_low_speed_without_reversing() -> None:
    _t, a, v, actuator = closed_loop(lambda _t, _v: -3.0, 5.0, 4.0)
    assert v.min() >= 0.0 and v[-1] == 0.0 and a[-1] == 0.0
    assert actuator[-1] == "brake"


def test_model_mismatch_is_integrated_out_when_driving() -> None:
    """Plant 40 % heavier than the controller's model: the drive PID still reaches a_des."""
    heavy = dataclasses.replace(P, mass_kg=350.0)
    plant = ElectricVehiclePlant(vehicle=heavy)
    ctrl = LowerController()
    s = plant.reset(0.0, 15.0)
    for _ in range(160):
        s = plant.step(ctrl.step(1.0, s.v_mps, s.a_mps2), DT_S)
    assert s.a_mps2 == pytest.approx(1.0, abs=0.02)


def test_integrator_steps_with_the_timings_control_period():
    """The PID's dt is the control period the controller was built with (one Timing)."""
    v, kp, ki = 15.0, LowerControllerParams().kp, LowerControllerParams().ki
    slow = LowerController(params=LIMITS_ONLY, timing=Timing(step_s=0.1)).step(1.0, v, 0.8)
    expected = dyn.feedforward_torque_nm(P, 1.0, v) + kp * 0.2 + ki * 0.2 * 0.1
    assert slow.torque_nm == pytest.approx(expected)


# --- overshoot and the transit condition of the anti-windup ------------------------------------

SATURATION_ONLY = (
    LowerControllerParams(anti_windup="limits"),
    dataclasses.replace(ACT, motor_time_constant_s=0.8),
)
"""The lower loop without the transit condition: integrator frozen at the actuator limits only,
tau_m = 0.8 s (see docs/decisions.md, "Anti-windup: conditional integration with a transit
condition")."""
SWITCHES = {
    "drive+1->brake-2": (lambda t, _v: 1.0 if t < 5.0 else -2.0, 15.0, 10.0, 5.0),
    "brake-2->drive+1": (lambda t, _v: -2.0 if t < 3.0 else 1.0, 20.0, 8.0, 3.0),
}


def step_overshoot(t: np.ndarray, a: np.ndarray, before: float, after: float, at_s: float) -> float:
    """How far a goes beyond ``after`` (in the step's direction) once a_des has stepped from
    ``before`` to ``after`` at ``at_s``, as a fraction of the step."""
    direction = math.copysign(1.0, after - before)
    return max(0.0, float(np.max(direction * (a[t > at_s] - after)))) / abs(after - before)


def closed_loop_with(config, a_des, v0_mps: float, t_s: float):
    """``closed_loop`` with a lower-controller and actuator configuration (plant and controller
    share the actuator parameters)."""
    lower, actuators = config
    plant = ElectricVehiclePlant(actuators=actuators)
    ctrl = LowerController(params=lower, actuators=actuators, timing=Timing(DT_S))
    s = plant.reset(0.0, v0_mps)
    t, a = [], []
    for k in range(round(t_s / DT_S)):
        s = plant.step(ctrl.step(a_des(k * DT_S, s.v_mps), s.v_mps, s.a_mps2), DT_S)
        t.append((k + 1) * DT_S)
        a.append(s.a_mps2)
    return np.array(t), np.array(a)


@pytest.mark.parametrize("amplitude_mps2", [0.5, 1.0, 2.0, -1.0, -2.0])
def test_steps_do_not_overshoot(amplitude_mps2: float) -> None:
    """Steps from a 15 m/s cruise: under 1 % overshoot (the feed-forward is right, so nothing
    should be integrated while it is on its way through the dead time and lag)."""
    t, a, _v, _act = closed_loop(lambda _t, _v: amplitude_mps2, 15.0, 5.0)
    share = step_overshoot(t, a, 0.0, amplitude_mps2, 0.0)
    assert share < 0.01, f"{100 * share:.1f} % overshoot"


@pytest.mark.parametrize("amplitude_mps2", [0.5, 1.0, 2.0])
def test_drive_steps_overshoot_without_the_transit_condition(amplitude_mps2: float) -> None:
    """The overshoot test can fail: the loop as it was (integrator frozen only at the limits)
    overshoots drive steps by more than 20 % (it was about 24 %)."""
    t, a = closed_loop_with(SATURATION_ONLY, lambda _t, _v: amplitude_mps2, 15.0, 5.0)
    assert step_overshoot(t, a, 0.0, amplitude_mps2, 0.0) > 0.20


@pytest.mark.parametrize("case", list(SWITCHES))
def test_drive_brake_switches_do_not_overshoot(case: str) -> None:
    """Across a drive/brake switch the new actuator's step is under 1 % overshoot; without
    the transit condition the brake -> drive switch overshoots by about 20 % of the 3 m/s^2 step."""
    a_des, v0, t_s, at_s = SWITCHES[case]
    before, after = a_des(0.0, v0), a_des(t_s, v0)
    t, a, _v, _act = closed_loop(a_des, v0, t_s)
    assert step_overshoot(t, a, before, after, at_s) < 0.01
    t, a = closed_loop_with(SATURATION_ONLY, a_des, v0, t_s)
    assert step_overshoot(t, a, before, after, at_s) > (0.10 if after > 0 else 0.02)


def test_integrator_waits_for_the_feedforward_then_integrates() -> None:
    """While the modelled actuator path has not delivered a_des the integrator holds; once it has,
    a persistent error (here a_h stuck 0.2 below a_des) is integrated."""
    ctrl = LowerController()
    ctrl.step(1.0, 15.0, 0.0)
    assert ctrl.integral == 0.0 and ctrl.model_acceleration_mps2 == pytest.approx(0.0)
    for _ in range(round(0.5 / DT_S)):
        ctrl.step(1.0, 15.0, 0.8)
    assert ctrl.integral == 0.0, "integrated during the dead time and lag"
    for _ in range(round(4.0 / DT_S)):
        ctrl.step(1.0, 15.0, 0.8)
    assert ctrl.model_acceleration_mps2 == pytest.approx(1.0, abs=0.05)
    assert ctrl.integral > 0.2 * 1.0, "never integrated after the feed-forward arrived"


def test_transit_condition_can_be_switched_off() -> None:
    ctrl = LowerController(params=LIMITS_ONLY)
    for _ in range(10):
        ctrl.step(1.0, 15.0, 0.0)
    assert ctrl.integral == pytest.approx(10 * 1.0 * DT_S)


def test_transit_band_must_be_non_negative() -> None:
    with pytest.raises(ValueError, match="transit_band_mps2"):
        LowerControllerParams(transit_band_mps2=-0.1)
