"""Cut-in anticipation in real SUMO runs (docs/decisions.md, "Cut-in anticipation: a 2 s
lateral horizon").

An R157-style cut-in: the ego at 60 km/h on a free lane, a car 20 km/h slower in the next lane
starts a lane change toward the ego at 1 m/s when the time to collision (gap / closing speed)
is 2 s, 11.1 m ahead. Its body overlaps the ego's corridor 1.95 s later, 0.3-0.4 m ahead: under
the paper's in-path rule (before anticipation) the fused target never appeared before the
collision and the ideal one appeared at the overlap, and every controller collided.
"""

from __future__ import annotations

import math

import pandas as pd
import pytest

from acc_sumo.scenario import parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario

V_EGO_MPS = 60.0 / 3.6
V_CUT_IN_MPS = 40.0 / 3.6
LANE_WIDTH_M = 3.5
LANE_CHANGE_AT_S = 1.0
EARLY_S = 1.0
"""The cut-in is the target at least this long before its body overlaps the corridor."""
DRIFT_BRAKING_LIMIT_MPS2 = 0.5
"""Hardest braking a neighbour that drifts toward the line and returns may cause, when its time
to the corridor stays above the horizon (decision "Cut-in anticipation: a 2 s lateral
horizon")."""


def neighbour(ttc_s: float, lane_changes: list[dict]) -> dict:
    """The ego at 60 km/h, alone in its lane; a car 20 km/h slower in the left lane whose gap
    is ``ttc_s`` times the closing speed at ``LANE_CHANGE_AT_S``."""
    closing_mps = V_EGO_MPS - V_CUT_IN_MPS
    return {
        "title": "R157-style neighbour",
        "duration_s": 8.0,
        "seed": 1,
        "road": {"lanes": 2, "length_m": 3000.0},
        "ego": {"speed_mps": V_EGO_MPS, "set_speed_mps": V_EGO_MPS, "lane": 0},
        "vehicles": [
            {
                "id": "cut",
                "lane": 1,
                "gap_m": closing_mps * (ttc_s + LANE_CHANGE_AT_S),
                "speed_mps": V_CUT_IN_MPS,
                "lane_changes": lane_changes,
            }
        ],
    }


def r157_cut_in(lateral_mps: float = 1.0) -> dict:
    """The cut-in at TTC 2 s and ``lateral_mps``."""
    change = {"at_s": LANE_CHANGE_AT_S, "to_lane": 0, "duration_s": LANE_WIDTH_M / lateral_mps}
    return neighbour(2.0, [change])


def drift(amplitude_m: float = 0.5, lateral_mps: float = 0.5) -> dict:
    """The neighbour drifts ``amplitude_m`` toward the line at ``lateral_mps`` and returns
    (a lane change begun and taken back), passed by the ego at TTC 3 s."""
    toward = {"at_s": LANE_CHANGE_AT_S, "to_lane": 0, "duration_s": LANE_WIDTH_M / lateral_mps}
    duration_s = amplitude_m / lateral_mps
    back = {"at_s": LANE_CHANGE_AT_S + duration_s, "to_lane": 1, "duration_s": duration_s}
    return neighbour(3.0, [toward, back])


def first_time(trace: pd.DataFrame, rows: pd.Series) -> float:
    """Time of the first row of ``rows`` (NaN if none)."""
    times = trace.t_s[rows]
    return float(times.iloc[0]) if len(times) else math.nan


@pytest.mark.parametrize("sensors", ["fusion", "ideal"])
def test_a_cut_in_is_the_target_before_its_body_overlaps(sensors):
    settings = SimulationSettings(controller="dynamic", profile="production", sensors=sensors)
    trace = run_scenario(parse_scenario(r157_cut_in()), settings).trace
    overlap_s = first_time(trace, trace.ref_id == "cut")
    target_s = first_time(trace, trace.gap_meas_m.notna())
    assert target_s <= overlap_s - EARLY_S, (target_s, overlap_s)


def test_the_dynamic_mpc_avoids_the_r157_cut_in_without_the_aeb_braking():
    """The production profile, but for the authority: the paper's bounds (see the next test)."""
    settings = SimulationSettings(controller="dynamic", profile="production", authority="paper")
    metrics = run_scenario(parse_scenario(r157_cut_in()), settings).metrics
    assert not metrics["collision"]
    assert metrics["aeb_activations"] == 0


@pytest.mark.parametrize("controller", ["dynamic", "lqr", "constant"])
def test_the_r157_cut_in_is_avoided_in_the_production_profile_without_the_aeb(controller):
    """ISO 15622's authority with its jerk bounded as a 1 s average and braking onto the new
    target unramped (decision "Authority: jerk as a 1 s average"); before, every controller
    collided (-0.003 m) and the AEB braked."""
    settings = SimulationSettings(controller=controller, profile="production")
    metrics = run_scenario(parse_scenario(r157_cut_in()), settings).metrics
    assert not metrics["collision"]
    assert metrics["aeb_activations"] == 0
    assert metrics["min_gap_m"] > 1.5, metrics["min_gap_m"]


@pytest.mark.parametrize("sensors", ["fusion", "ideal"])
def test_a_neighbour_that_drifts_toward_the_line_and_returns_causes_no_braking(sensors):
    settings = SimulationSettings(controller="dynamic", profile="production", sensors=sensors)
    trace = run_scenario(parse_scenario(drift()), settings).trace
    assert trace.a_des_mps2.min() >= -DRIFT_BRAKING_LIMIT_MPS2
