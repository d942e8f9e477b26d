"""The bench's fail-safes in the controller, in real SUMO runs, in both profiles: the command
stays inside the vehicle's capability and is released once its demand is gone, a likely ghost
costs a bounded speed, a QP failure falls back to the LQR, a near-to-far target jump is never a
reason to accelerate."""

from __future__ import annotations

from pathlib import Path

import pytest

from acc_sumo.controller.capability import CapabilityParams
from acc_sumo.scenario import load_scenario, parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario

CONTROLLERS = ("lqr", "constant", "dynamic")
PROFILES = ("paper", "production")
MANEUVERS = Path(__file__).resolve().parents[2] / "scenarios" / "maneuvers"
GHOST_START_S, GHOST_S, GHOST_AT_M, V_FREE_MPS = 5.0, 1.5, 60.0, 30.0
GHOST_SPEED_LOSS_MPS = {"production": 5.0, "paper": 13.0}
"""Speed a 1.5 s ghost at 60 m may cost at 30 m/s: the report's 5 m/s in production (measured
4.35 m/s); in the paper profile, whose commands pass unlimited, the braking up to the ghost's
end and the 0.15 s it must stay away (measured 12.2 m/s), never a standstill
(docs/decisions.md, "Likely ghosts: a stationary target that vanishes unseen to move")."""


def _run(data: dict, controller: str, profile: str, sensors: str = "fusion"):
    settings = SimulationSettings(controller, sensors=sensors, profile=profile)
    return run_scenario(parse_scenario(data), settings)


def _ghost_on_a_free_road() -> dict:
    ghost = {"kind": "ghost_target", "start_s": GHOST_START_S, "duration_s": GHOST_S}
    return {
        "title": "a 1.5 s ghost 60 m ahead on a free road",
        "duration_s": 20.0,  # time to regain 12 m/s at the cruise law's 1.5 m/s^2
        "ego": {"speed_mps": V_FREE_MPS, "set_speed_mps": V_FREE_MPS},
        "faults": [{**ghost, "magnitude": GHOST_AT_M}],
    }


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_long_ghost_costs_a_bounded_speed_and_is_released_at_once(controller, profile):
    result = _run(_ghost_on_a_free_road(), controller, profile)
    trace, metrics = result.trace, result.metrics
    loss = V_FREE_MPS - trace["v_ego_mps"].min()
    assert loss <= GHOST_SPEED_LOSS_MPS[profile], f"speed lost to the ghost {loss:.2f} m/s"
    assert metrics["likely_ghosts"] == 1 and metrics["lost_targets"] == 0
    after = trace[trace["t_s"] >= GHOST_START_S + GHOST_S + 1.5]
    assert after["a_demand_mps2"].min() >= 0.0  # released within 1.5 s of its end
    assert trace["v_ego_mps"].iloc[-1] >= V_FREE_MPS - 1.0


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_the_command_never_exceeds_what_the_vehicle_can_do(controller):
    result = _run(_ghost_on_a_free_road(), controller, "paper")  # the laws ask -20..-27 m/s^2
    decel_max = CapabilityParams().decel_max_mps2
    assert result.trace["a_demand_mps2"].min() >= -decel_max - 1e-9
    assert result.metrics["capability_limited_steps"] > 0


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_real_stationary_car_is_still_stopped_for(controller, profile):
    scenario = load_scenario(MANEUVERS / "ncap_ad_stationary_80kmh.toml")
    result = run_scenario(scenario, SimulationSettings(controller, profile=profile))
    assert not result.metrics["collision"] and result.metrics["likely_ghosts"] == 0
    assert result.trace["v_ego_mps"].iloc[-1] <= 0.5


def _lead_brakes_during_a_qp_failure() -> dict:
    braking = [[0.0, 20.0], [8.0, 20.0], [13.0, 0.0]]  # 4 m/s^2 from 20 m/s
    return {
        "title": "a 1.5 s QP failure while the lead brakes at 4 m/s^2",
        "duration_s": 20.0,
        "ego": {"speed_mps": 20.0, "set_speed_mps": 30.0},
        "vehicles": [
            {"id": "lead", "lane": 0, "gap_m": 24.0, "speed_mps": 20.0, "speed_profile": braking}
        ],
        "faults": [{"kind": "qp_failure", "start_s": 8.0, "duration_s": 1.5}],
    }


@pytest.mark.parametrize("sensors", ["ideal", "fusion"])
@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("controller", ["constant", "dynamic"])
def test_a_qp_failure_while_the_lead_brakes_falls_back_to_the_lqr(controller, profile, sensors):
    result = _run(_lead_brakes_during_a_qp_failure(), controller, profile, sensors)
    metrics = result.metrics
    assert not metrics["collision"], f"min gap {metrics['min_gap_m']:.2f} m"
    assert metrics["solver_explicit_steps"] >= 29 and metrics["solver_holds"] == 0
    assert metrics["min_gap_m"] >= 1.5


def _near_lead_lost_with_a_far_car_ahead() -> dict:
    """Queueing at 5 m/s 9 m behind a car, another 45 m ahead; the near car is lost for 0.5 s
    (as in the sensors' near field) and the far one becomes the target."""
    vanish = {"kind": "target_vanishes", "start_s": 8.0, "duration_s": 0.5}
    return {
        "title": "near-to-far target jump",
        "duration_s": 14.0,
        "ego": {"speed_mps": 5.0, "set_speed_mps": 20.0},
        "vehicles": [
            {"id": "near", "lane": 0, "gap_m": 7.0, "speed_mps": 5.0},
            {"id": "far", "lane": 0, "gap_m": 45.0, "speed_mps": 5.0},
        ],
        "faults": [vanish],
    }


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_jump_from_a_near_target_to_a_far_one_is_no_reason_to_accelerate(controller, profile):
    result = _run(_near_lead_lost_with_a_far_car_ahead(), controller, profile, sensors="ideal")
    trace = result.trace
    before = trace.loc[trace["t_s"] < 8.0, "a_demand_mps2"].iloc[-1]
    window = trace[(trace["t_s"] >= 8.0) & (trace["t_s"] < 9.0)]
    rise = window["a_demand_mps2"].max() - max(before, 0.0)
    assert rise <= 1e-9, f"the command rose by {rise:.3f} m/s^2 after the jump"
    assert result.metrics["target_jump_steps"] > 0 and not result.metrics["collision"]
