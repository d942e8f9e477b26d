"""Every fault kind injected in a real SUMO run, and the ACC's response to it."""

from __future__ import annotations

import numpy as np
import pytest

from acc_sumo.scenario import parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario

START, DURATION = 8.0, 1.5


def _following(faults: list[dict], lead_profile=None, duration_s: float = 20.0) -> dict:
    """Steady following at 20 m/s with a 30 m/s set speed: losing the target would make a
    naive ACC accelerate toward it."""
    lead = {"id": "lead", "lane": 0, "gap_m": 24.0, "speed_mps": 20.0}
    if lead_profile:
        lead["speed_profile"] = lead_profile
    return {
        "title": "following with a fault",
        "duration_s": duration_s,
        "ego": {"speed_mps": 20.0, "set_speed_mps": 30.0},
        "vehicles": [lead],
        "faults": faults,
    }


def _fault(kind: str, **extra) -> dict:
    return {"kind": kind, "start_s": START, "duration_s": DURATION, **extra}


def _run(data: dict, controller: str = "dynamic", sensors: str = "fusion"):
    return run_scenario(parse_scenario(data), SimulationSettings(controller, sensors=sensors))


def _window(trace, after_s: float = 0.0):
    t = trace["t_s"]
    return trace[(t >= START) & (t < START + DURATION + after_s)]


def _never_accelerates_toward_the_lead(trace, after_s: float) -> None:
    v_start = float(trace.loc[trace["t_s"] >= START, "v_ego_mps"].iloc[0])
    assert _window(trace, after_s)["v_ego_mps"].max() <= v_start + 0.3


@pytest.mark.parametrize("sensors", ["ideal", "fusion"])
def test_host_state_nan_never_reaches_the_law_and_the_run_goes_on(sensors):
    result = _run(_following([_fault("host_state_nan")]), sensors=sensors)
    trace, metrics = result.trace, result.metrics
    fault_steps = len(_window(trace))
    assert metrics["invalid_input_steps"] >= fault_steps
    assert np.isfinite(trace["a_des_mps2"]).all()
    held = _window(trace)["a_demand_mps2"].to_numpy()
    assert np.ptp(held) == 0.0  # the last command is held
    assert metrics["ended_by"] == "duration" and not metrics["collision"]
    assert metrics["faults_injected"] == 1


@pytest.mark.parametrize("controller", ["constant", "dynamic"])
def test_a_qp_failure_falls_back_to_the_lqr_and_is_counted(controller):
    result = _run(_following([_fault("qp_failure")]), controller, sensors="ideal")
    window = _window(result.trace)
    assert result.metrics["solver_failures"] >= len(window) - 1
    assert result.metrics["solver_explicit_steps"] >= len(window) - 1
    assert result.metrics["solver_holds"] == 0
    assert window["solver_status"].iloc[1:].str.startswith("lqr(daqp:injected_failure").all()
    assert not result.metrics["collision"]


def test_a_qp_failure_does_not_apply_to_the_lqr():
    result = _run(_following([_fault("qp_failure")]), "lqr", sensors="ideal")
    assert result.metrics["solver_failures"] == 0 and result.metrics["faults_injected"] == 1


@pytest.mark.parametrize("sensors", ["ideal", "fusion"])
def test_a_vanished_target_makes_the_host_slow_gently_not_accelerate(sensors):
    result = _run(_following([_fault("target_vanishes", duration_s=3.0)]), sensors=sensors)
    trace, metrics = result.trace, result.metrics
    _never_accelerates_toward_the_lead(trace, after_s=1.5)
    assert metrics["lost_targets"] >= 1 and (trace["failsafe"] == "lost_target").any()
    lost = trace[trace["failsafe"] == "lost_target"]
    # the ACC's demand: the production authority's jerk limit ramps what it passes on
    assert lost["a_demand_mps2"].max() <= 1e-9 and lost["a_demand_mps2"].min() >= -2.0
    end = trace[trace["t_s"] > START + 3.0 + 2.0]
    assert (end["mode"] == "follow").any() and not metrics["collision"]


def test_a_frozen_target_is_detected_as_stale_and_never_used_as_fresh():
    result = _run(_following([_fault("radar_frozen", duration_s=3.0)]), sensors="ideal")
    trace, metrics = result.trace, result.metrics
    assert metrics["stale_measurement_steps"] > 0
    stale = trace[trace["failsafe"] == "stale"]
    assert stale["t_s"].min() == pytest.approx(START + 0.3, abs=0.11)
    _never_accelerates_toward_the_lead(trace, after_s=1.0)
    assert not metrics["collision"]


@pytest.mark.parametrize("kind", ["sensors_blackout", "radar_blackout", "camera_blackout"])
def test_a_blackout_with_ideal_sensing_loses_the_target_safely(kind):
    result = _run(_following([_fault(kind, duration_s=3.0)]), sensors="ideal")
    _never_accelerates_toward_the_lead(result.trace, after_s=1.5)
    assert result.metrics["lost_targets"] >= 1 and not result.metrics["collision"]


def test_a_radar_bias_shifts_the_measured_gap_by_its_magnitude():
    result = _run(_following([_fault("radar_bias", magnitude=2.0)]), sensors="ideal")
    window = _window(result.trace)
    error = (window["gap_meas_m"] - window["gap_m"]).to_numpy()
    assert np.median(error) == pytest.approx(2.0, abs=0.05)
    assert not result.metrics["collision"]


def test_a_latency_spike_delays_the_measurement():
    braking = [[0.0, 20.0], [START, 20.0], [START + 3.0, 14.0]]
    data = _following([_fault("latency_spike", magnitude=0.3)], lead_profile=braking)
    window = _window(run_scenario(parse_scenario(data), SimulationSettings(sensors="ideal")).trace)
    late = window[window["t_s"] > START + 0.4]
    assert ((late["gap_meas_m"] - late["gap_m"]) > 0.1).mean() > 0.8  # the gap shrinks, late


def test_a_ghost_with_ideal_sensing_replaces_a_farther_target():
    data = _following([_fault("ghost_target", magnitude=15.0, duration_s=0.2)])
    result = run_scenario(parse_scenario(data), SimulationSettings("dynamic", sensors="ideal"))
    window = _window(result.trace)
    assert (window["gap_meas_m"].iloc[:3] == 15.0).all()


def test_a_sensors_blackout_with_fusion_never_accelerates_toward_the_lead():
    result = _run(_following([_fault("sensors_blackout", duration_s=3.0)]))
    _never_accelerates_toward_the_lead(result.trace, after_s=1.5)
    assert result.metrics["lost_targets"] >= 1 and not result.metrics["collision"]


def test_a_radar_blackout_leaves_the_camera_target_and_the_host_keeps_following():
    result = _run(_following([_fault("radar_blackout", duration_s=3.0)]))
    window = _window(result.trace)
    assert (window["mode"] == "follow").mean() > 0.9
    assert window["v_ego_mps"].max() <= 20.0 + 0.6  # the lead's speed, not the set speed
    assert not result.metrics["collision"]


def test_a_camera_blackout_leaves_the_radar_target():
    result = _run(_following([_fault("camera_blackout", duration_s=3.0)]))
    window = _window(result.trace)
    assert window["gap_meas_m"].notna().mean() > 0.9
    _never_accelerates_toward_the_lead(result.trace, after_s=0.0)


@pytest.mark.parametrize("kind", ["radar_frozen", "camera_frozen"])
def test_frozen_sensor_frames_are_detected_and_never_used_as_fresh(kind):
    result = _run(_following([_fault(kind, duration_s=3.0)]))
    sensor = kind.split("_")[0]
    assert result.metrics[f"dropped_{sensor}_frozen_frames"] >= 30
    _never_accelerates_toward_the_lead(result.trace, after_s=1.0)
    assert not result.metrics["collision"]


def test_a_radar_bias_with_fusion_shifts_the_fused_gap():
    result = _run(_following([_fault("radar_bias", magnitude=2.0)]))
    window = _window(result.trace)
    error = (window["gap_meas_m"] - window["gap_m"]).iloc[5:].median()
    assert 1.2 < error < 2.3  # Eq. 7 weighs the radar 0.8 (the camera is unbiased)


def test_a_latency_spike_with_fusion_delays_the_measurement():
    """The lead brakes while both sensors deliver 0.3 s late: the measured gap lags the
    closing true gap by about the closing speed times the delay (0.1 m here)."""
    braking = [[0.0, 20.0], [START, 20.0], [START + 3.0, 14.0]]

    def error(faults):
        trace = _run(_following(faults, lead_profile=braking)).trace
        late = trace[(trace["t_s"] > START + 0.5) & (trace["t_s"] < START + DURATION)]
        return (late["gap_meas_m"] - late["gap_m"]).mean()

    assert error([_fault("latency_spike", magnitude=0.3)]) - error([]) > 0.08


GHOST_IGNORED_UP_TO_S = 0.5
"""A ghost lasting up to this long (the highway rule's 10-cycle confirmation of a stationary
radar object) makes the ACC brake not at all; a longer one is, to the radar, a stopped car."""


@pytest.mark.parametrize("controller", ["lqr", "dynamic"])
def test_a_short_ghost_target_produces_no_braking(controller):
    data = {
        "title": "ghost on a free road",
        "duration_s": 14.0,
        "ego": {"speed_mps": 25.0, "set_speed_mps": 25.0},
        "faults": [_fault("ghost_target", duration_s=GHOST_IGNORED_UP_TO_S, magnitude=40.0)],
    }
    result = _run(data, controller)
    window = _window(result.trace, after_s=2.0)
    assert window["a_des_mps2"].min() >= -0.1
    assert result.metrics["phantom_brake_events"] == 0
