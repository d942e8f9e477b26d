"""ElectricVehiclePlant: Eq. (3)-(4) behind dead time, lags and limits, integrated in time."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from acc_sumo.vehicle import dynamics as dyn
from acc_sumo.vehicle.params import ActuatorParams, VehicleParams
from acc_sumo.vehicle.plant import ActuatorCommand, ElectricVehiclePlant, PlantState

P = VehicleParams()
ACT = ActuatorParams()
#: Near-ideal actuators: settle within a few hundredths of a second.
FAST = dataclasses.replace(
    ACT, motor_time_constant_s=0.01, brake_time_constant_s=0.01, dead_time_s=0.02
)
COAST = ActuatorCommand(torque_nm=0.0, brake_pressure_kpa=0.0, actuator="drive")


def drive(torque_nm: float) -> ActuatorCommand:
    return ActuatorCommand(torque_nm=torque_nm, brake_pressure_kpa=0.0, actuator="drive")


def brake(pressure_kpa: float) -> ActuatorCommand:
    return ActuatorCommand(torque_nm=0.0, brake_pressure_kpa=pressure_kpa, actuator="brake")


def run(plant: ElectricVehiclePlant, command: ActuatorCommand, t_s: float, dt_s: float = 0.05):
    """Hold ``command`` for ``t_s`` in control periods of ``dt_s``; return the states."""
    return [plant.step(command, dt_s) for _ in range(round(t_s / dt_s))]


def coast_rhs(_t: float, y: np.ndarray, torque_nm: float = 0.0) -> list[float]:
    """ODE of the coasting car, written from Table 2 independently of the package."""
    _x, v = y
    a = (0.92 * torque_nm * 4.1 / 0.225 - 250 * 9.81 * 0.018 - 0.5 * 0.3 * 1.2 * 1.206 * v**2) / 250
    return [v, a]


def test_reset_is_steady_cruise() -> None:
    plant = ElectricVehiclePlant()
    s0 = plant.reset(10.0, 25.0)
    assert s0.a_mps2 == pytest.approx(0.0, abs=1e-12)
    assert s0.brake_pressure_kpa == 0.0
    assert dyn.drive_acceleration_mps2(P, s0.torque_nm, 25.0) == pytest.approx(0.0, abs=1e-12)
    hold = drive(s0.torque_nm)
    s = run(plant, hold, 10.0)[-1]
    assert s.v_mps == pytest.approx(25.0, abs=1e-9)
    assert s.x_m == pytest.approx(10.0 + 250.0, abs=1e-6)
    assert plant.state is s


def test_reset_at_standstill_has_no_actuation() -> None:
    s = ElectricVehiclePlant().reset(0.0, 0.0)
    assert (s.torque_nm, s.brake_pressure_kpa, s.a_mps2) == (0.0, 0.0, 0.0)


def test_coast_down_matches_ode() -> None:
    """Zero commands on ideal actuators: v(t), x(t) match solve_ivp of the coasting ODE."""
    ideal = dataclasses.replace(
        ACT, motor_time_constant_s=0.0, brake_time_constant_s=0.0, dead_time_s=0.0
    )
    plant = ElectricVehiclePlant(actuators=ideal)
    plant.reset(0.0, 20.0)
    states = run(plant, COAST, 10.0)
    ref = solve_ivp(coast_rhs, (0, 10.0), [0.0, 20.0], rtol=1e-11, atol=1e-11)
    x_ref, v_ref = ref.y[:, -1]
    s = states[-1]
    print(
        f"coast-down 20 m/s, 10 s: dv={20 - s.v_mps:.4f} m/s, "
        f"|v err|={abs(s.v_mps - v_ref):.2e} m/s, |x err|={abs(s.x_m - x_ref):.2e} m"
    )
    assert 20.0 - v_ref > 4.0  # the drop is large enough to be a meaningful check
    assert s.v_mps == pytest.approx(v_ref, abs=1e-3)
    assert s.x_m == pytest.approx(x_ref, abs=5e-3)
    assert s.a_mps2 == pytest.approx(coast_rhs(0, np.array([0.0, s.v_mps]))[1], abs=1e-12)


def test_coast_down_through_default_actuators_matches_ode() -> None:
    """From steady cruise, a zero command is delayed by the dead time, then decays with tau_m."""
    plant = ElectricVehiclePlant()
    torque0 = plant.reset(0.0, 20.0).torque_nm
    dead, tau = ACT.dead_time_s, ACT.motor_time_constant_s

    def rhs(t: float, y: np.ndarray) -> list[float]:
        torque = torque0 if t < dead else torque0 * math.exp(-(t - dead) / tau)
        return coast_rhs(t, y, torque)

    ref = solve_ivp(rhs, (0, 6.0), [0.0, 20.0], rtol=1e-11, atol=1e-11, max_step=0.01)
    s = run(plant, COAST, 6.0)[-1]
    print(f"lagged coast: |v err|={abs(s.v_mps - ref.y[1, -1]):.2e} m/s")
    assert s.torque_nm == pytest.approx(torque0 * math.exp(-(6.0 - dead) / tau), rel=1e-9)
    assert s.v_mps == pytest.approx(ref.y[1, -1], abs=1e-3)
    assert s.x_m == pytest.approx(ref.y[0, -1], abs=5e-3)


def test_dead_time_delays_the_command() -> None:
    plant = ElectricVehiclePlant()
    s0 = plant.reset(0.0, 15.0)
    s = plant.step(drive(80.0), ACT.dead_time_s)
    assert s.torque_nm == s0.torque_nm  # nothing yet
    s = plant.step(drive(80.0), plant.substep_s)
    expected = s0.torque_nm + (80.0 - s0.torque_nm) * (
        1 - math.exp(-plant.substep_s / ACT.motor_time_constant_s)
    )
    assert s.torque_nm == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("torque_nm", [20.0, 60.0])
def test_constant_torque_gives_equation_3(torque_nm: float) -> None:
    plant = ElectricVehiclePlant(actuators=FAST)
    plant.reset(0.0, 10.0)
    for s in run(plant, drive(torque_nm), 2.0)[10:]:  # after dead time and lag
        assert s.torque_nm == pytest.approx(torque_nm, abs=1e-9)
        expected = (0.92 * torque_nm * 4.1 / 0.225 - dyn.resistance_force_n(P, s.v_mps)) / 250.0
        assert s.a_mps2 == pytest.approx(expected, abs=1e-9)


def test_acceleration_is_equation_3_with_actual_torque_during_lag() -> None:
    plant = ElectricVehiclePlant()
    plant.reset(0.0, 10.0)
    for s in run(plant, drive(50.0), 2.0):
        assert s.a_mps2 == pytest.approx(
            dyn.drive_acceleration_mps2(P, s.torque_nm, s.v_mps), abs=1e-12
        )


@pytest.mark.parametrize("pressure_kpa", [200.0, 800.0])
def test_constant_pressure_gives_equation_4(pressure_kpa: float) -> None:
    plant = ElectricVehiclePlant(actuators=FAST)
    plant.reset(0.0, 25.0)
    for s in run(plant, brake(pressure_kpa), 2.0)[10:]:
        assert s.brake_pressure_kpa == pytest.approx(pressure_kpa, abs=1e-9)
        assert s.torque_nm == pytest.approx(0.0, abs=1e-9)
        expected = -(1.635 * pressure_kpa + dyn.resistance_force_n(P, s.v_mps)) / 250.0
        assert s.a_mps2 == pytest.approx(expected, abs=1e-9)


def test_no_reversing_under_hard_braking() -> None:
    plant = ElectricVehiclePlant()
    plant.reset(0.0, 2.0)
    states = run(plant, brake(1500.0), 4.0)
    v = np.array([s.v_mps for s in states])
    x = np.array([s.x_m for s in states])
    assert v.min() >= 0.0
    stopped = np.flatnonzero(v == 0.0)
    assert stopped.size > 0, "the car never stopped"
    first = stopped[0]
    assert np.all(v[first:] == 0.0), "the car moved again after stopping"
    assert np.all(np.diff(x) >= 0.0)
    assert np.all(x[first:] == x[first]), "x kept increasing at standstill"
    assert all(s.a_mps2 == 0.0 for s in states[first:])
    # Within the reaction (dead time + brake lag) plus a 5 m/s^2 stop.
    assert 0.0 < x[first] < 2.0 * (ACT.dead_time_s + ACT.brake_time_constant_s) + 2.0**2 / 10.0


def test_standstill_holds_on_uphill_grade() -> None:
    plant = ElectricVehiclePlant(vehicle=dataclasses.replace(P, road_grade_rad=0.05))
    plant.reset(0.0, 0.0)
    s = run(plant, COAST, 2.0)[-1]
    assert (s.v_mps, s.x_m, s.a_mps2) == (0.0, 0.0, 0.0)


def test_drive_from_standstill_moves_forward() -> None:
    plant = ElectricVehiclePlant(actuators=FAST)
    plant.reset(0.0, 0.0)
    s = run(plant, drive(30.0), 1.0)[-1]
    assert s.v_mps > 0.0 and s.x_m > 0.0


def test_huge_torque_is_clipped_to_torque_max_at_low_speed() -> None:
    plant = ElectricVehiclePlant(actuators=FAST)
    plant.reset(0.0, 1.0)
    s = run(plant, drive(1e6), 0.3)[-1]
    assert s.torque_nm == pytest.approx(ACT.motor_torque_max_nm, rel=1e-9)


def test_huge_torque_is_clipped_to_power_max_at_high_speed() -> None:
    plant = ElectricVehiclePlant(actuators=FAST)
    plant.reset(0.0, 40.0)
    for s in run(plant, drive(1e6), 1.0)[5:]:
        omega_radps = s.v_mps * 4.1 / 0.225
        assert s.torque_nm * omega_radps == pytest.approx(ACT.motor_power_max_w, rel=1e-6)
        assert s.torque_nm < ACT.motor_torque_max_nm


def test_pressure_and_negative_torque_are_clipped() -> None:
    plant = ElectricVehiclePlant(actuators=FAST)
    plant.reset(0.0, 30.0)
    s = run(plant, ActuatorCommand(-50.0, 1e9, "brake"), 0.3)[-1]
    assert s.brake_pressure_kpa == pytest.approx(ACT.brake_pressure_max_kpa, rel=1e-9)
    assert s.torque_nm == pytest.approx(0.0, abs=1e-9)
    s = run(plant, ActuatorCommand(0.0, -10.0, "brake"), 0.5)[-1]
    assert s.brake_pressure_kpa == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("duration_s", [0.0, 0.0125, -0.05, 0.0049])
def test_step_duration_must_be_multiple_of_substep(duration_s: float) -> None:
    plant = ElectricVehiclePlant()
    with pytest.raises(ValueError, match="multiple"):
        plant.step(COAST, duration_s)


def test_step_accepts_float_multiples() -> None:
    plant = ElectricVehiclePlant()
    plant.reset(0.0, 10.0)
    assert isinstance(plant.step(COAST, 0.1), PlantState)
    assert isinstance(plant.step(COAST, 3 * 0.005), PlantState)


def test_command_validation() -> None:
    with pytest.raises(ValueError, match="actuator"):
        ActuatorCommand(0.0, 0.0, "coast")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="finite"):
        ActuatorCommand(math.nan, 0.0, "drive")
