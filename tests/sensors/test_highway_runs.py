"""The default (highway) perception in real SUMO runs: what a highway ACC must see
(docs/decisions.md, "The highway fusion rule").

Each scenario is built in code; the numbers they check are stated in the test names. With the
paper's Eq. (8) as the only rule, every one of them failed: a stopped car became the target at
15-20 m, a lead's cut-out ended in a collision, steady following had 15 phantom braking events
in 10 minutes and the Fig. 8 approach lost its target for 2.6 s.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from shipped_runs import SCENARIOS, SHIPPED, shipped_run

from acc_sumo.scenario import load_scenario, parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario

HIGHWAY_CONTROLLERS = ["constant", "dynamic"]
"""The MPCs, which must pass with the default sensors."""
REQUIRED_RANGE_M = 120.0
"""A car in the ego's lane is a valid fused target at 120 m or more (ESR: 174 m)."""
ACQUISITION_STEPS = 10
"""Steps (0.5 s) a target present at t = 0 may take to be confirmed: 5 radar cycles of
validity plus the sensors' latency."""
SAME_OBJECT_M = 3.0
"""The fused target is the true in-path car when its gap is within this of the truth."""
PAPER_RULE_FILES = [
    "stop_and_go/paper_table3.toml",
    "experiment/paper_fig12.toml",
    "fusion/person_crossing.toml",
]
"""The paper's low-speed experiment (Table 3, Fig. 10-13), run with the paper's Eq. (8)."""


def road(duration_s: float, speed_mps: float) -> dict:
    """A straight two-lane road long enough for ``duration_s`` at ``speed_mps``."""
    return {"lanes": 2, "length_m": max(3000.0, speed_mps * duration_s + 600.0)}


def stopped_car(gap_m: float, speed_mps: float = 22.0, seed: int = 1) -> dict:
    """The ego at ``speed_mps`` (also its set speed) toward a car standing ``gap_m`` ahead."""
    return {
        "title": f"stopped car {gap_m:g} m ahead",
        "duration_s": 15.0,
        "seed": seed,
        "road": road(15.0, speed_mps),
        "ego": {"speed_mps": speed_mps, "set_speed_mps": speed_mps},
        "vehicles": [{"id": "car", "lane": 0, "gap_m": gap_m, "speed_mps": 0.0}],
    }


def cut_out() -> dict:
    """Following a lead at 22 m/s and 25 m; at 0.5 s it moves to the next lane in 2 s and
    reveals a car standing 160 m ahead of the ego. (A later cut-out is not possible in SUMO:
    its lead brakes for the stopped car before it has left the lane.)"""
    return {
        "title": "cut-out reveals a stopped car",
        "duration_s": 15.0,
        "road": road(15.0, 22.0),
        "ego": {"speed_mps": 22.0, "set_speed_mps": 22.0},
        "vehicles": [
            {
                "id": "lead",
                "lane": 0,
                "gap_m": 25.0,
                "speed_mps": 22.0,
                "lane_changes": [{"at_s": 0.5, "to_lane": 1, "duration_s": 2.0}],
            },
            {"id": "car", "lane": 0, "gap_m": 160.0, "speed_mps": 0.0},
        ],
    }


def first_target_range_m(trace: pd.DataFrame, vehicle_id: str) -> float:
    """True gap at the first step where perception hands the controller ``vehicle_id``."""
    seen = (
        (trace["target_id"] == vehicle_id)
        & trace["gap_meas_m"].notna()
        & ((trace["gap_meas_m"] - trace["gap_m"]).abs() < SAME_OBJECT_M)
    )
    return float(trace.loc[seen, "gap_m"].iloc[0]) if seen.any() else math.nan


def run(data: dict, controller: str = "dynamic"):
    return run_scenario(parse_scenario(data), SimulationSettings(controller=controller))


@pytest.mark.parametrize("controller", HIGHWAY_CONTROLLERS)
def test_approach_a_stopped_car_from_22_mps_at_80_m_without_collision(controller):
    result = run(stopped_car(80.0), controller)
    assert not result.metrics["collision"], result.metrics["min_gap_m"]
    assert result.metrics["final_speed_mps"] < 0.5


@pytest.mark.parametrize("controller", HIGHWAY_CONTROLLERS)
def test_a_cut_out_revealing_a_stopped_car_ends_without_collision(controller):
    result = run(cut_out(), controller)
    assert not result.metrics["collision"], result.metrics["min_gap_m"]
    assert first_target_range_m(result.trace, "car") >= 100.0


SEEDS = [1, 2, 3, 4, 5]
"""Five sensor noise draws of each approach."""


def test_a_stopped_car_becomes_the_fused_target_at_120_m_or_more():
    """A car standing in the lane is confirmed by the radar alone (the camera sees 80 m).

    The radar's lateral error at 150 m (0.82 m: azimuth and the reflection point wandering
    across the car's rear, correlated over a second) keeps a centred car outside the 1 m
    stationary band now and then: over 40 draws, 95 % are confirmed at 120 m or more, the
    worst at 103 m. So: at least 4 of these 5 draws at 120 m or more, none below 90 m.
    """
    ranges = []
    for seed in SEEDS:
        result = run(stopped_car(200.0, seed=seed))
        assert not result.metrics["collision"]
        ranges.append(first_target_range_m(result.trace, "car"))
    assert sum(r >= REQUIRED_RANGE_M for r in ranges) >= 4, ranges
    assert min(ranges) >= 90.0, ranges


@pytest.mark.parametrize("seed", SEEDS)
def test_a_slower_moving_car_becomes_the_fused_target_at_120_m_or_more(seed):
    data = stopped_car(200.0, speed_mps=30.0, seed=seed)
    data["vehicles"][0]["speed_mps"] = 20.0
    result = run(data)
    assert first_target_range_m(result.trace, "car") >= REQUIRED_RANGE_M


def steady_following(duration_s: float) -> dict:
    """The ego at 24 m/s behind a lead holding 24 m/s, near the safe distance."""
    return {
        "title": "steady following at 24 m/s",
        "duration_s": duration_s,
        "road": road(duration_s, 24.0),
        "ego": {"speed_mps": 24.0, "set_speed_mps": 30.0},
        "vehicles": [{"id": "lead", "lane": 0, "gap_m": 28.0, "speed_mps": 24.0}],
    }


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2])  # seed 2: a camera reading 5.5 m short made a 2nd car
def test_ten_minutes_of_steady_following_without_phantom_braking(seed):
    metrics = run({**steady_following(600.0), "seed": seed}).metrics
    assert metrics["phantom_brake_events"] == 0
    assert metrics["false_target_steps"] == 0
    assert metrics["missed_target_steps"] <= ACQUISITION_STEPS
    assert metrics["max_decel_mps2"] > -1.5


def test_steady_following_sees_no_roadside_pole_as_a_target():
    result = run(steady_following(60.0))
    trace = result.trace
    error = (trace["v_rel_meas_mps"] - (trace["v_lead_mps"] - trace["v_ego_mps"])).abs()
    assert error.max() < 1.5, f"largest relative-speed error {error.max():.2f} m/s"
    assert result.metrics["phantom_brake_events"] == 0
    # only while the lead's tracks are being confirmed after t = 0 (5 radar cycles + delay)
    assert result.metrics["missed_target_steps"] <= ACQUISITION_STEPS


def test_fig8_approach_keeps_its_target_while_closing():
    trace = shipped_run("approach/paper_fig8.toml", "dynamic", "fusion").trace
    acquired = trace["t_s"] >= trace.loc[trace["gap_meas_m"].notna(), "t_s"].iloc[0]
    lost = trace[acquired & trace["gap_meas_m"].isna()]
    assert lost.empty, f"target lost at {lost['t_s'].tolist()[:5]} s"
    v_rel_true = trace["v_lead_mps"] - trace["v_ego_mps"]
    error = (trace["v_rel_meas_mps"] - v_rel_true)[acquired].abs()
    worst = error.idxmax()
    assert error.max() < 1.5, f"v_rel error {error.max():.2f} m/s at {trace['t_s'][worst]} s"
    # the ideal sensor's dynamic MPC demands at most -2.6 m/s^2 here; -17 was a phantom
    assert trace["a_des_mps2"].min() > -4.0


@pytest.mark.parametrize("relative", PAPER_RULE_FILES)
def test_the_paper_low_speed_experiment_runs_the_paper_rule(relative):
    assert load_scenario(SCENARIOS / relative).sensors.fusion_rule == "paper"


def test_every_other_shipped_scenario_runs_the_highway_rule():
    others = [p for p in SHIPPED if f"{p.parent.name}/{p.name}" not in PAPER_RULE_FILES]
    assert others
    assert {load_scenario(p).sensors.fusion_rule for p in others} == {"highway"}


def test_the_default_rule_is_the_highway_rule():
    assert parse_scenario(stopped_car(80.0)).sensors.fusion_rule == "highway"
    data = stopped_car(80.0)
    data["sensors"] = {"fusion_rule": "paper"}
    assert parse_scenario(data).sensors.fusion_rule == "paper"


def test_the_paper_rule_still_sees_a_stopped_car_late():
    """Eq. (8) kept exactly: unmatched radar beyond 20 m is clutter, as the paper wrote it."""
    data = stopped_car(80.0)
    data["sensors"] = {"fusion_rule": "paper"}
    trace = run(data).trace
    assert first_target_range_m(trace, "car") < 30.0
    assert np.isfinite(trace["gap_meas_m"]).any()
