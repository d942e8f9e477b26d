"""The co-simulation with real SUMO: placement of the ego, ground truth, traffic behaviour."""

from __future__ import annotations

import numpy as np
import pytest
from shipped_runs import shipped_run

from acc_sumo.scenario import RoadSpec, parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario
from acc_sumo.traffic.road import NetworkBuildError, build_network, is_complete_network


@pytest.mark.parametrize(
    "scenario",
    ["cut_in/paper_fig7.toml", "approach/paper_fig8.toml", "stop_and_go/lead_stop_and_go.toml"],
)
def test_sumo_ego_position_equals_plant_within_1cm_at_every_step(scenario):
    trace = shipped_run(scenario).trace
    error = (trace["x_ego_sumo_m"] - trace["x_ego_m"]).abs()
    assert error.max() < 0.01, f"max |x_sumo - x_plant| = {error.max():.4f} m"


def test_true_gap_comes_from_sumo_and_matches_kinematics():
    """Lead at constant 25 m/s from 100 m: gap(t) = 100 + 25 t - (x_ego(t) - x_ego(0))."""
    trace = shipped_run("approach/paper_fig8.toml").trace
    expected = 100.0 + 25.0 * trace["t_s"] - (trace["x_ego_m"] - trace["x_ego_m"].iloc[0])
    error = (trace["gap_m"] - expected).abs().max()
    assert error < 1e-6, f"gap differs from kinematics by {error:.2e} m"
    assert np.allclose(trace["v_lead_mps"], 25.0)


def test_lead_follows_its_speed_profile():
    trace = shipped_run("stop_and_go/lead_stop_and_go.toml").trace
    profile_t = [0, 5, 15, 20, 30, 40, 50, 55, 65]
    profile_v = [10, 10, 0, 0, 10, 10, 0, 0, 10]
    expected = np.interp(trace["t_s"], profile_t, profile_v)
    error = np.abs(trace["v_lead_mps"] - expected).max()
    assert error < 1e-6, f"lead speed off its profile by {error:.3g} m/s"


def test_cut_in_moves_laterally_over_its_duration():
    trace = shipped_run("cut_in/paper_fig7.toml").trace
    lateral = trace["lateral_lead_m"].dropna()
    assert (np.diff(lateral.to_numpy()) <= 1e-9).all(), "lateral offset must decrease"
    # in path from 1.6 m (body overlap), centred at the end: 1.6 m of the 3.5 m change
    in_path_s = trace.loc[lateral.index, "t_s"]
    centred = in_path_s[lateral.abs() < 1e-6].iloc[0]
    entered = in_path_s.iloc[0]
    lateral_speed = (lateral.iloc[0] - 0.0) / (centred - entered)
    assert lateral_speed == pytest.approx(3.5 / 2.0, rel=0.1)
    assert 6.9 <= entered <= 7.2, f"cut-in entered the path at {entered} s"


def test_network_is_cached_by_content(network_cache):
    road = RoadSpec(lanes=3, length_m=1234.0)
    first = build_network(road, network_cache)
    mtime = first.stat().st_mtime_ns
    again = build_network(road, network_cache)
    assert again == first and again.stat().st_mtime_ns == mtime
    other = build_network(RoadSpec(lanes=2, length_m=1234.0), network_cache)
    assert other != first
    text = first.read_text()
    assert 'id="road_2"' in text and 'length="1234.00"' in text


def test_collision_ends_the_run_and_is_reported():
    scenario = parse_scenario(
        {
            "title": "ram a parked car",
            "duration_s": 20.0,
            "ego": {"speed_mps": 25.0, "set_speed_mps": 25.0},
            "vehicles": [{"id": "parked", "lane": 0, "gap_m": 10.0, "speed_mps": 0.0}],
        }
    )
    result = run_scenario(scenario, SimulationSettings())
    assert result.metrics["collision"] is True
    assert result.metrics["ended_by"] == "collision"
    assert result.trace["collision"].iloc[-1]
    assert result.metrics["sim_time_s"] < 5.0
    assert result.metrics["min_gap_m"] <= 0.0
    assert result.trace["target_id"].iloc[-1] == "parked"
    assert result.metrics["collision_with"] == "parked"
    assert result.metrics["collision_t_s"] == pytest.approx(result.metrics["sim_time_s"])


def test_run_ends_cleanly_at_the_end_of_the_road():
    scenario = parse_scenario(
        {
            "title": "short road",
            "duration_s": 30.0,
            "road": {"lanes": 1, "length_m": 300.0},
            "ego": {"speed_mps": 25.0, "set_speed_mps": 25.0},
        }
    )
    result = run_scenario(scenario, SimulationSettings())
    assert result.metrics["ended_by"] == "end_of_road"
    assert not result.metrics["collision"]
    assert result.trace["x_ego_m"].iloc[-1] == pytest.approx(300.0, abs=5.0 + 25.0 * 0.05)


def test_a_truncated_cached_network_is_rebuilt(tmp_path):
    road = RoadSpec(lanes=2, length_m=900.0)
    cached = build_network(road, tmp_path)
    whole = cached.read_text()
    cached.write_text(whole[: len(whole) // 2])  # a build killed half-way, a partial copy
    assert not is_complete_network(cached)
    again = build_network(road, tmp_path)
    assert again == cached and is_complete_network(again)
    assert len(again.read_text()) == len(whole)  # rebuilt whole (only the time stamp differs)


def test_an_unusable_cache_folder_is_one_clear_error(tmp_path):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    with pytest.raises(NetworkBuildError, match="cannot use the network cache") as error:
        build_network(RoadSpec(lanes=2, length_m=901.0), blocker / "networks")
    assert "\n" not in str(error.value) and "ACC_SUMO_CACHE" in str(error.value)


def test_a_lead_brakes_as_hard_as_its_profile_asks():
    """A 10 m/s^2 stop is driven at 10 m/s^2, not silently capped at SUMO's default 6."""
    scenario = parse_scenario(
        {
            "title": "hard stop",
            "duration_s": 4.0,
            "ego": {"speed_mps": 20.0, "set_speed_mps": 20.0},
            "vehicles": [
                {
                    "id": "lead",
                    "lane": 0,
                    "gap_m": 80.0,
                    "speed_mps": 20.0,
                    "speed_profile": [[0.0, 20.0], [1.0, 20.0], [3.0, 0.0]],
                }
            ],
        }
    )
    trace = run_scenario(scenario, SimulationSettings(sensors="ideal")).trace
    at = trace.set_index(trace["t_s"].round(2))["v_lead_mps"]
    assert at[2.0] == pytest.approx(10.0, abs=0.6)
    assert at[3.1] == pytest.approx(0.0, abs=0.1)


def _cut_in(gap_m: float, truck_speed_mps: float) -> dict:
    return {
        "title": "truck cut-in",
        "duration_s": 6.0,
        "road": {"lanes": 2},
        "ego": {"speed_mps": 25.0, "set_speed_mps": 25.0},
        "vehicles": [
            {
                "id": "truck",
                "lane": 1,
                "gap_m": gap_m,
                "speed_mps": truck_speed_mps,
                "length_m": 12.0,
                "width_m": 2.5,
                "lane_changes": [{"at_s": 0.5, "to_lane": 0, "duration_s": 1.5}],
            }
        ],
    }


def test_a_lane_change_into_occupied_space_is_an_event_and_the_collision_names_the_truck():
    """A truck merging 10 m ahead at 10 m/s below the ego's speed takes the ego's space: the
    scripted move still happens, and the trace and the metrics report it."""
    result = run_scenario(parse_scenario(_cut_in(10.0, 15.0)), SimulationSettings(sensors="ideal"))
    trace, metrics = result.trace, result.metrics
    assert metrics["lane_changes_into_occupied"] == 1
    starts = trace[trace["lane_change_into_occupied"] != ""]
    assert list(starts["lane_change_into_occupied"]) == ["truck"]
    assert starts["t_s"].iloc[0] == pytest.approx(0.55, abs=0.06)
    if metrics["collision"]:
        assert metrics["collision_with"] == "truck"
        assert metrics["collision_t_s"] == pytest.approx(trace["t_s"][trace["collision"]].iloc[0])


def test_a_lane_change_into_free_space_is_no_event():
    result = run_scenario(parse_scenario(_cut_in(60.0, 25.0)), SimulationSettings(sensors="ideal"))
    assert result.metrics["lane_changes_into_occupied"] == 0
    assert result.metrics["collision_with"] is None
