"""The near field in real SUMO runs: a car at the bumper is kept, never swapped for the one
ahead of it (docs/decisions.md, "Near field: keep the target at the bumper").

A car cuts in from the left lane 5.5 m ahead at 18.2 m/s while the ego (20 m/s, constant MPC)
follows a car about 25 m ahead; the gap to the cutting-in car falls to a few centimetres. With
the run's seed the radar's and the camera's ranges of it reach 0 m there, the 0 m gate drops
them, and before the keeper the fused target jumped from -0.02 m to the car 25.1 m ahead for
0.3 s (2.95-3.20 s).
"""

from __future__ import annotations

import math

import pandas as pd
import pytest

from acc_sumo.scenario import parse_scenario
from acc_sumo.sensors.ideal import enters_corridor
from acc_sumo.sensors.near_field import NearFieldKeeper, NearFieldParams
from acc_sumo.sensors.types import FusedObject
from acc_sumo.simulation import SimulationSettings, run_scenario

NEAR_M = 2.0
"""A target nearer than this is in the near field (``NearFieldParams.near_field_m``)."""
FAR_M = 20.0
"""A fused gap beyond this, right after a near one, is the car ahead of the near one."""


def cut_in_to_the_bumper(seed: int = 16) -> dict:
    """The ego follows ``lead`` at 20 m/s; ``cut`` (18.2 m/s) moves in from the left lane,
    5.5 m ahead at the start, and ends a few centimetres from the ego's bumper."""
    return {
        "title": "cut-in that ends at the bumper",
        "duration_s": 8.0,
        "seed": seed,
        "road": {"lanes": 2, "length_m": 3000.0},
        "ego": {"speed_mps": 20.0, "set_speed_mps": 20.0, "lane": 0},
        "vehicles": [
            {"id": "lead", "lane": 0, "gap_m": 25.0, "speed_mps": 20.0},
            {
                "id": "cut",
                "lane": 1,
                "gap_m": 5.5,
                "speed_mps": 18.2,
                "lane_changes": [{"at_s": 0.5, "to_lane": 0, "duration_s": 2.0}],
            },
        ],
    }


def near_to_far_jumps(trace: pd.DataFrame) -> list[tuple[float, float, float]]:
    """``(t, previous gap, gap)`` of every step whose fused gap jumps from below NEAR_M to
    beyond FAR_M (or to nothing) while the cutting-in car is the true in-path road user."""
    jumps = []
    previous = math.nan
    for t_s, ref_id, gap_m in zip(trace.t_s, trace.ref_id, trace.gap_meas_m, strict=True):
        if ref_id == "cut" and previous < NEAR_M and not gap_m <= FAR_M:
            jumps.append((t_s, previous, gap_m))
        previous = gap_m
    return jumps


@pytest.mark.parametrize("profile", ["paper", "production"])
def test_a_car_at_the_bumper_is_kept_and_never_a_reason_to_accelerate(profile):
    scenario = parse_scenario(cut_in_to_the_bumper())
    settings = SimulationSettings(controller="constant", profile=profile, aeb=False)
    result = run_scenario(scenario, settings)
    trace = result.trace
    assert trace.gap_m[trace.ref_id == "cut"].min() < 0.35, "the scenario must reach 0.35 m"
    assert near_to_far_jumps(trace) == []
    seen = trace.index >= trace.index[trace.gap_meas_m < NEAR_M].min()
    close = trace[seen & (trace.ref_id == "cut") & (trace.gap_m < NEAR_M)]
    assert close.a_des_mps2.max() <= 0.0, close.loc[close.a_des_mps2.idxmax(), ["t_s", "gap_m"]]
    assert result.metrics["dropped_near_field_kept"] > 0


@pytest.mark.parametrize(
    ("lateral_m", "speed_mps", "horizon_s", "expected"),
    [
        (1.5, 0.0, 0.0, True),  # overlaps now
        (-1.5, 0.0, 0.0, True),
        (2.6, -1.0, 0.0, False),  # the paper's rule: no anticipation
        (2.6, -1.0, 2.0, True),  # 1.0 m to go at 1 m/s: within 2 s
        (-2.6, 1.0, 2.0, True),  # from the right
        (2.6, 1.0, 2.0, False),  # moving away
        (3.0, -0.5, 2.0, False),  # 1.4 m at 0.5 m/s: 2.8 s
    ],
)
def test_enters_corridor(lateral_m, speed_mps, horizon_s, expected):
    assert enters_corridor(lateral_m, speed_mps, 1.6, horizon_s) is expected


def _car(x_m: float, y_m: float = 0.0, vx_mps: float = -1.0, radar_id: int = 1):
    return FusedObject(x_m=x_m, y_m=y_m, vx_mps=vx_mps, source="radar", radar_id=radar_id)


def test_the_keeper_predicts_a_lost_near_target_and_releases_it_when_it_leaves():
    keeper = NearFieldKeeper(NearFieldParams(), corridor_half_width_m=1.6)
    far = _car(25.0, vx_mps=0.0, radar_id=2)
    assert keeper.check([], _car(0.5), False, 0.0, 20.0) == (_car(0.5), False)
    kept, held = keeper.check([far], far, False, 0.1, 20.0)  # the near car is unseen
    assert held and kept.radar_id == 1 and kept.x_m == pytest.approx(0.4)
    kept, held = keeper.check([far], far, False, 1.0, 20.0)
    assert held and kept.x_m == 0.0  # closing at 1 m/s: floored at the bumper
    gone = _car(-0.2, y_m=2.0)  # its track, behind the 0 m gate, outside the corridor
    assert keeper.check([gone, far], far, False, 1.1, 20.0) == (far, False)
    assert keeper.check([far], far, False, 4.0, 20.0) == (far, False)


def test_the_keeper_lets_the_car_go_once_the_ego_has_fallen_back():
    keeper = NearFieldKeeper(NearFieldParams(), corridor_half_width_m=1.6)
    far = _car(25.0, vx_mps=0.0, radar_id=2)
    keeper.check([], _car(1.0, vx_mps=0.0), False, 0.0, 20.0)
    # the ego at 19 m/s, the car at 20 m/s: 1 m + 1 m/s * 1.1 s is beyond the near field
    assert keeper.check([far], far, False, 0.5, 19.0)[1]
    assert keeper.check([far], far, False, 1.1, 19.0) == (far, False)
