"""Eq. (3), (4), (27)-(29): forward and inverse longitudinal model."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from acc_sumo.vehicle import dynamics as dyn
from acc_sumo.vehicle.params import ActuatorParams, VehicleParams

P = VehicleParams()
SPEEDS_MPS = [0.0, 5.0, 15.0, 20.0, 35.0]


def coast_down_mps2(v_mps: float) -> float:
    """Written out from Table 2: a = -(m g f + 0.5 C_D A rho v^2) / m on a flat road."""
    return -(250.0 * 9.81 * 0.018 + 0.5 * 0.30 * 1.2 * 1.206 * v_mps**2) / 250.0


@pytest.mark.parametrize("v_mps", SPEEDS_MPS)
def test_coast_down_is_analytic(v_mps: float) -> None:
    expected = coast_down_mps2(v_mps)
    assert dyn.coasting_acceleration_mps2(P, v_mps) == pytest.approx(expected, abs=1e-9)
    assert dyn.drive_acceleration_mps2(P, 0.0, v_mps) == pytest.approx(expected, abs=1e-9)
    assert dyn.brake_acceleration_mps2(P, 0.0, v_mps) == pytest.approx(expected, abs=1e-9)


def test_forces_have_table_2_magnitudes() -> None:
    assert dyn.rolling_resistance_n(P) == pytest.approx(250.0 * 9.81 * 0.018)
    assert dyn.aero_drag_n(P, 30.0) == pytest.approx(0.5 * 0.30 * 1.2 * 1.206 * 900.0)
    assert dyn.grade_force_n(P) == 0.0
    assert dyn.resistance_force_n(P, 30.0) == pytest.approx(
        dyn.rolling_resistance_n(P) + dyn.aero_drag_n(P, 30.0)
    )
    # Eq. (3): 100 N*m at the motor gives eta i0 / r * 100 = 1676 N at the wheels.
    assert dyn.drive_force_n(P, 100.0) == pytest.approx(0.92 * 4.1 / 0.225 * 100.0)
    assert dyn.brake_force_n(P, 1000.0) == pytest.approx(1635.0)


def test_uphill_grade_decelerates_more() -> None:
    uphill = dataclasses.replace(P, road_grade_rad=0.05)
    expected = -9.81 * (0.018 * np.cos(0.05) + np.sin(0.05)) - 0.5 * 0.3 * 1.2 * 1.206 * 100 / 250
    assert dyn.coasting_acceleration_mps2(uphill, 10.0) == pytest.approx(expected, abs=1e-12)


def test_drive_and_brake_match_equations_3_and_4() -> None:
    v, torque, pressure = 12.0, 40.0, 500.0
    res = 250.0 * 9.81 * 0.018 + 0.5 * 0.30 * 1.2 * 1.206 * v**2
    assert dyn.drive_acceleration_mps2(P, torque, v) == pytest.approx(
        (0.92 * torque * 4.1 / 0.225 - res) / 250.0, abs=1e-12
    )
    assert dyn.brake_acceleration_mps2(P, pressure, v) == pytest.approx(
        -(1.635 * pressure + res) / 250.0, abs=1e-12
    )


def test_functions_accept_arrays() -> None:
    v = np.array(SPEEDS_MPS)
    a = dyn.coasting_acceleration_mps2(P, v)
    assert isinstance(a, np.ndarray)
    np.testing.assert_allclose(a, [coast_down_mps2(x) for x in SPEEDS_MPS], atol=1e-12)
    torque = dyn.feedforward_torque_nm(P, np.full_like(v, 1.0), v)
    np.testing.assert_allclose(dyn.drive_acceleration_mps2(P, torque, v), 1.0, atol=1e-12)


@pytest.mark.parametrize("v_mps", SPEEDS_MPS)
@pytest.mark.parametrize("a_mps2", [-0.1, 0.0, 0.5, 2.0, 4.9])
def test_feedforward_torque_round_trip(a_mps2: float, v_mps: float) -> None:
    torque = dyn.feedforward_torque_nm(P, a_mps2, v_mps)
    assert dyn.drive_acceleration_mps2(P, torque, v_mps) == pytest.approx(a_mps2, abs=1e-12)


@pytest.mark.parametrize("v_mps", SPEEDS_MPS)
@pytest.mark.parametrize("a_mps2", [-1.5, -3.0, -5.5])  # all below a_r(35 m/s) = -1.24
def test_feedforward_pressure_round_trip(a_mps2: float, v_mps: float) -> None:
    pressure = dyn.feedforward_pressure_kpa(P, a_mps2, v_mps)
    assert pressure > 0.0
    assert dyn.brake_acceleration_mps2(P, pressure, v_mps) == pytest.approx(a_mps2, abs=1e-12)


def test_rotational_mass_factor_enters_both_ways() -> None:
    heavy = dataclasses.replace(P, rotational_mass_factor=1.08)
    torque = dyn.feedforward_torque_nm(heavy, 1.5, 20.0)
    assert dyn.drive_acceleration_mps2(heavy, torque, 20.0) == pytest.approx(1.5, abs=1e-12)
    assert torque > dyn.feedforward_torque_nm(P, 1.5, 20.0)


def test_feedforward_pressure_is_zero_above_coasting() -> None:
    """Eq. (28)'s |.| would give positive pressure for a_des > a_r (inside the band)."""
    v = 20.0
    a_r = dyn.coasting_acceleration_mps2(P, v)
    assert dyn.feedforward_pressure_kpa(P, a_r + 0.05, v) == 0.0
    assert dyn.feedforward_pressure_kpa(P, a_r, v) == pytest.approx(0.0, abs=1e-9)
    # In the braking region max(0, .) and |.| agree.
    a_des = a_r - 1.0
    paper = abs(-250.0 * a_des - dyn.resistance_force_n(P, v)) / 1.635
    assert dyn.feedforward_pressure_kpa(P, a_des, v) == pytest.approx(paper, rel=1e-12)


def test_motor_torque_envelope() -> None:
    act = ActuatorParams(motor_torque_max_nm=100.0, motor_power_max_w=60_000.0)
    assert dyn.motor_torque_limit_nm(P, act, 0.0) == 100.0
    assert dyn.motor_torque_limit_nm(P, act, 5.0) == 100.0
    omega_radps = 40.0 * 4.1 / 0.225
    assert dyn.motor_torque_limit_nm(P, act, 40.0) == pytest.approx(60_000.0 / omega_radps)
