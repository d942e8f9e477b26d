"""Authority, takeover requests and AEB in real SUMO runs."""

from __future__ import annotations

import numpy as np
import pytest

from acc_sumo.scenario import parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario


def _stopped_car(gap_m: float, speed_mps: float = 25.0, **safety) -> dict:
    data = {
        "title": "stopped car ahead",
        "duration_s": 15.0,
        "ego": {"speed_mps": speed_mps, "set_speed_mps": speed_mps},
        "vehicles": [{"id": "stopped", "lane": 0, "gap_m": gap_m, "speed_mps": 0.0}],
    }
    return {**data, "safety": safety} if safety else data


def test_paper_profile_passes_the_demand_on_unchanged():
    result = run_scenario(
        parse_scenario(_stopped_car(60.0)),
        SimulationSettings("dynamic", sensors="ideal", authority="paper", aeb=False),
    )
    trace = result.trace
    np.testing.assert_array_equal(trace["a_des_mps2"], trace["a_demand_mps2"])
    beyond = int((~trace["a_demand_mps2"].between(-5.0, 5.0)).sum())
    assert result.metrics["steps_beyond_authority"] == beyond > 0


def test_production_profile_bounds_the_command_and_raises_a_takeover_request():
    scenario = parse_scenario(_stopped_car(60.0, authority="production"))
    result = run_scenario(scenario, SimulationSettings("dynamic", sensors="ideal", aeb=False))
    trace, metrics = result.trace, result.metrics
    assert trace["a_des_mps2"].min() >= -5.0 - 1e-9
    fast = trace[trace["v_ego_mps"] > 20.0]
    assert (fast["a_des_mps2"] >= -3.5 - 1e-9).all() and (fast["a_des_mps2"] <= 2.0 + 1e-9).all()
    assert (trace["a_demand_mps2"] < trace["a_des_mps2"] - 1e-6).any()
    assert metrics["tor_events"] >= 1 and trace["tor"].any()
    assert metrics["steps_beyond_authority"] > 0


def test_the_command_line_flag_beats_the_scenario_table():
    scenario = parse_scenario(_stopped_car(150.0, authority="production"))
    result = run_scenario(scenario, SimulationSettings("lqr", sensors="ideal", authority="paper"))
    np.testing.assert_array_equal(result.trace["a_des_mps2"], result.trace["a_demand_mps2"])


def _impact_speed(result) -> float | None:
    hit = result.trace[result.trace["collision"]]
    return float(hit["v_ego_mps"].iloc[0]) if len(hit) else None


def test_aeb_avoids_what_the_production_acc_alone_hits():
    """From 15 m/s a stopped car 30 m ahead needs 3.75 m/s^2 at once; the production ACC's
    ramp (5 m/s^3 at low speed) and its -5 m/s^2 floor come too late and it touches the car; the
    AEB's partial braking (required deceleration 3.9 m/s^2 from the start) avoids the
    collision."""
    settings = SimulationSettings("dynamic", sensors="ideal")
    alone_data = _stopped_car(30.0, 15.0, authority="production", aeb=False)
    alone = run_scenario(parse_scenario(alone_data), settings)
    assert alone.metrics["collision"] and alone.metrics["aeb_activations"] is None
    with_aeb = run_scenario(
        parse_scenario(_stopped_car(30.0, 15.0, authority="production", aeb=True)), settings
    )
    metrics, trace = with_aeb.metrics, with_aeb.trace
    assert not metrics["collision"] and metrics["min_gap_m"] > 0.1
    assert metrics["aeb_activations"] >= 1 and metrics["fcw_time_s"] is not None
    assert {0, 2} <= set(trace["aeb_stage"])  # the threat is there at once: no FCW-only phase
    assert metrics["fcw_time_s"] <= trace[trace["aeb_stage"] >= 2]["t_s"].iloc[0]


def test_aeb_begins_where_the_production_authority_ends():
    """From 25 m/s, 80 m to a stopped car: the production ACC alone cannot stop (its 3.5 m/s^2
    and its ramp; a takeover request is raised) and hits the car. The required deceleration is
    25^2 / (2 * 79) = 3.96 m/s^2 from the start, beyond what that authority gives (3.5 m/s^2):
    the AEB's partial stage brakes at once and avoids the collision, where a trigger on plain
    TTC (1.6 s, 40 m) only cut the impact speed."""
    settings = SimulationSettings("dynamic", sensors="ideal", authority="production")
    alone = run_scenario(parse_scenario(_stopped_car(80.0, aeb=False)), settings)
    with_aeb = run_scenario(parse_scenario(_stopped_car(80.0, aeb=True)), settings)
    assert alone.metrics["tor_events"] >= 1 and _impact_speed(alone) is not None
    trace = with_aeb.trace
    assert _impact_speed(with_aeb) is None and with_aeb.metrics["min_gap_m"] > 0.5
    first_braking = trace[trace["aeb_stage"] >= 2].iloc[0]
    assert first_braking["t_s"] < 0.5 and with_aeb.metrics["aeb_activations"] >= 1


@pytest.mark.parametrize("aeb", [False, True])
def test_aeb_stage_is_always_in_the_trace(aeb):
    settings = SimulationSettings("lqr", sensors="ideal", aeb=aeb)
    trace = run_scenario(parse_scenario(_stopped_car(150.0)), settings).trace
    assert "aeb_stage" in trace.columns
