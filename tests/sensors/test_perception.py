"""Radar + camera + fusion in the closed loop with real SUMO (the paper's Fig. 10-11 claims)."""

from __future__ import annotations

import pytest
from shipped_runs import SCENARIOS, SHIPPED, shipped_run

from acc_sumo.cli import main
from acc_sumo.scenario import load_scenario, parse_scenario
from acc_sumo.sensors.perception import FUSION_RULE_FACTORIES, FusedPerception
from acc_sumo.sensors.settings import FUSION_RULES
from acc_sumo.signals import HostState, TrafficTruth
from acc_sumo.simulation import SimulationSettings, run_scenario

FUSION_CASES = ["fusion/person_crossing.toml", "cut_in/paper_fig7.toml"]


@pytest.mark.parametrize("relative", FUSION_CASES, ids=["person_crossing", "cut_in"])
def test_fusion_beats_each_sensor_like_fig_11(relative):
    metrics = shipped_run(relative, "lqr", "fusion").metrics
    report = {k: round(v, 3) for k, v in metrics.items() if "rmse" in k or "lost" in k}
    # lateral: the camera's strength; the fused target must beat the radar's
    assert metrics["fused_lat_rmse_m"] < metrics["radar_lat_rmse_m"], report
    assert metrics["fused_lat_rmse_m"] < metrics["radar_raw_lat_rmse_m"], report
    # longitudinal: the radar's strength; the fused target must beat the camera's
    assert metrics["fused_long_rmse_m"] < metrics["camera_long_rmse_m"], report
    assert metrics["fused_long_rmse_m"] < metrics["camera_raw_long_rmse_m"], report
    # fewer lost frames than either sensor on its own
    assert metrics["fused_lost_fraction"] < metrics["radar_raw_lost_fraction"], report
    assert metrics["fused_lost_fraction"] < metrics["camera_raw_lost_fraction"], report


def test_the_controller_sees_the_measurement_not_the_truth():
    trace = shipped_run("cut_in/paper_fig7.toml", "lqr", "fusion").trace
    follow = trace[trace["mode"] == "follow"]
    difference = (follow["gap_meas_m"] - follow["gap_m"]).dropna()
    assert len(difference) > 100
    assert 0.01 < difference.abs().mean() < 1.5, "measured gap: noisy but close to the truth"
    # the controller's distance error is built from the measured gap
    used = follow["dd_m"] + follow["d_safe_m"]
    measured = follow["gap_meas_m"]
    assert ((used - measured).abs()[measured.notna()] < 1e-9).all()


CONTROLLERS = ["lqr", "constant", "dynamic"]


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_scenarios_without_collision_on_the_default_sensors(path, controller):
    relative = f"{path.parent.name}/{path.name}"
    metrics = shipped_run(relative, controller, "fusion").metrics
    assert not metrics["collision"], f"{relative} with {controller}"
    assert metrics["ended_by"] == "duration"


def test_a_silent_camera_does_not_stop_the_run():
    scenario = load_scenario(SCENARIOS / "stop_and_go/paper_table3.toml")
    data = {
        "title": "camera silent",
        "duration_s": 6.0,
        "ego": {"speed_mps": 0.0, "set_speed_mps": 5.0},
        "vehicles": [{"id": "target", "lane": 0, "gap_m": 14.0, "speed_mps": 0.0}],
        "sensors": {"camera": {"frame_loss_probability": 1.0}},
    }
    silent = parse_scenario(data)
    assert silent.sensors.camera.frame_loss_probability == 1.0
    result = run_scenario(silent, SimulationSettings())
    assert result.metrics["ended_by"] == "duration"
    assert result.metrics["camera_raw_lost_fraction"] is None  # never seen
    assert result.metrics["radar_lost_fraction"] is not None
    assert scenario.sensors != silent.sensors


BAD_SENSORS = {
    "unknown_key": ("[sensors.radar]\nperiod = 0.05\n", "sensors.radar", "did you mean"),
    "wrong_type": ('[sensors.camera]\nrange_m = "far"\n', "sensors.camera.range_m", "number"),
    "bad_weather": ('[sensors]\nweather = "snow"\n', "sensors", "weather"),
    "bad_probability": (
        "[sensors.radar]\ndetection_probability = 1.5\n",
        "sensors.radar",
        "detection_probability",
    ),
    "bad_gate": ("[sensors]\nlong_gate_m = [30.0, 0.0]\n", "sensors", "long_gate_m"),
    "bad_fusion_rule": ('[sensors]\nfusion_rule = "eq8"\n', "sensors", "fusion_rule"),
}


@pytest.mark.parametrize("name", sorted(BAD_SENSORS))
def test_bad_sensor_settings_are_one_clear_line(name, tmp_path, capsys):
    text, key, fragment = BAD_SENSORS[name]
    path = tmp_path / f"{name}.toml"
    base = (SCENARIOS / "approach/paper_fig8.toml").read_text()  # a file without [sensors]
    path.write_text(base + "\n" + text)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and key in err and fragment in err, err


def test_fusion_figure_command(tmp_path, capsys):
    out = tmp_path / "fusion"
    assert (
        main(["fusion-figure", str(SCENARIOS / "fusion/person_crossing.toml"), "--out", str(out)])
        == 0
    )
    assert (out / "fusion.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "fused_lat_rmse_m" in capsys.readouterr().out


def test_every_fusion_rule_name_has_a_rule():
    assert sorted(FUSION_RULE_FACTORIES) == sorted(FUSION_RULES)


@pytest.mark.parametrize("rule", FUSION_RULES)
def test_roadside_clutter_never_becomes_a_target(rule):
    """Poles every 40 m beside the road reach the radar, and neither rule makes them a target:
    Eq. (8) drops unmatched radar beyond 20 m, the highway rule confirms a never-moving track
    only inside the 1 m stationary band."""
    scenario = parse_scenario(
        {
            "title": "empty road with poles",
            "duration_s": 20.0,
            "ego": {"speed_mps": 20.0, "set_speed_mps": 25.0},
            "sensors": {"fusion_rule": rule},
        }
    )
    result = run_scenario(scenario, SimulationSettings())
    assert scenario.sensors.radar.clutter_spacing_m > 0
    assert (result.trace["mode"] == "cruise").all()
    assert result.trace["gap_meas_m"].isna().all()
    assert result.metrics["false_target_steps"] == 0
    # the radar does report them, some far poles even inside the ego's corridor (azimuth noise
    # at 150 m is 0.65 m), and still no target
    perception = FusedPerception(scenario.sensors, seed=1, ego_width_m=1.4)
    clutter_tracks, in_corridor = 0, 0
    for k in range(200):
        t_s = 0.05 * k
        truth = TrafficTruth(
            t_s=t_s, x_ego_m=20.0 * t_s, vehicles=(), pedestrians=(), collisions=()
        )
        assert perception.observe(truth, HostState(20.0 * t_s, 20.0, 0.0)) is None
        clutter_tracks += len(perception.radar.tracks)
        in_corridor += sum(abs(track.y_m) < 1.6 for track in perception.radar.tracks)
    assert clutter_tracks > 50
    assert in_corridor > 0
