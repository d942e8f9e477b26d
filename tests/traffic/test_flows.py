"""Background traffic ([[flows]]) on the generated highway: SUMO's own vehicles."""

from __future__ import annotations

import pytest

from acc_sumo.scenario import ScenarioError, parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario
from acc_sumo.traffic.sumo import SumoTraffic

BUSY = {
    "title": "background traffic",
    "duration_s": 40.0,
    "seed": 3,
    "road": {"lanes": 3, "length_m": 5000.0},
    "ego": {"speed_mps": 25.0, "set_speed_mps": 28.0, "lane": 1},
    "flows": [
        {
            "id": "bg",
            "lanes": [0, 1, 2],
            "vehicles_per_hour": 900,
            "speed_mps": 28.0,
            "speed_dev": 0.1,
            "car_follow_model": "Krauss",
            "lane_change": True,
        }
    ],
}


def test_a_seeded_background_traffic_run_is_identical_twice():
    runs = [run_scenario(parse_scenario(BUSY), SimulationSettings("dynamic")) for _ in range(2)]
    first, second = (r.metrics for r in runs)
    varying = {"wall_time_s", "solve_time_median_us", "solve_time_p99_us"}
    assert {k: v for k, v in first.items() if k not in varying} == {
        k: v for k, v in second.items() if k not in varying
    }
    assert runs[0].trace["gap_m"].equals(runs[1].trace["gap_m"])


def test_flow_vehicles_are_in_the_truth_with_their_bodies():
    scenario = parse_scenario(BUSY)
    with SumoTraffic(scenario) as traffic:
        truth = traffic.start()
        x, v = scenario.ego_start_m, 25.0
        for _ in range(400):
            x += v * 0.05
            truth = traffic.step(x, v)
    flow_vehicles = [veh for veh in truth.vehicles if veh.id.startswith("bg_lane")]
    assert len(flow_vehicles) >= 3
    assert {veh.length_m for veh in flow_vehicles} == {4.5}
    assert {veh.lane for veh in flow_vehicles} >= {0, 2}


@pytest.mark.parametrize("model", ["Krauss", "IDM"])
def test_a_sumo_follower_brakes_behind_a_braking_ego(model):
    """The ego (moved by moveToXY) cruises at 20 m/s, then at 30 s brakes at 6 m/s^2 to a stop:
    SUMO's follower sees it, brakes, and does not run into it."""
    data = {
        "title": "follower",
        "duration_s": 45.0,
        "road": {"lanes": 1, "length_m": 3000.0},
        "ego": {"speed_mps": 20.0, "set_speed_mps": 20.0},
        "flows": [
            {
                "id": "bg",
                "lanes": [0],
                "vehicles_per_hour": 1800,
                "speed_mps": 28.0,
                "speed_dev": 0.0,
                "car_follow_model": model,
                "lane_change": False,
                "end_s": 3.0,
            }
        ],
    }
    scenario = parse_scenario(data)
    ego_length = scenario.ego.length_m
    closest_before_braking, closest = float("inf"), float("inf")
    with SumoTraffic(scenario) as traffic:
        traffic.start()
        x, v = scenario.ego_start_m, 20.0
        for k in range(1, 850):
            t = 0.05 * k
            v = max(0.0, v - 6.0 * 0.05) if t > 30.0 else v
            x += v * 0.05
            truth = traffic.step(x, v)
            assert not truth.collisions, f"collision at {t:.2f} s"
            behind = [
                -(veh.gap_m + veh.length_m) - ego_length for veh in truth.vehicles if veh.gap_m < 0
            ]
            if behind:
                closest = min(closest, min(behind))
                if t <= 30.0:
                    closest_before_braking = min(closest_before_braking, min(behind))
    assert closest_before_braking < 50.0  # a follower was there when the ego braked
    assert closest > 0.0  # and it never touched the ego


def test_a_flow_on_a_lane_that_does_not_exist_is_refused():
    bad = {**BUSY, "flows": [{**BUSY["flows"][0], "lanes": [0, 3]}]}
    with pytest.raises(ScenarioError, match=r"flows\[0\]\.lanes\[1\].*lane 3 does not exist"):
        parse_scenario(bad)


def test_an_unknown_car_following_model_is_refused_with_the_choices():
    bad = {**BUSY, "flows": [{**BUSY["flows"][0], "car_follow_model": "Kraus"}]}
    with pytest.raises(ScenarioError, match="did you mean 'Krauss'"):
        parse_scenario(bad)
