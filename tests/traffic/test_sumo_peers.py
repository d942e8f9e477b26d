"""SUMO's own car-following models as peers in the same harness."""

from __future__ import annotations

import numpy as np
import pytest

from acc_sumo.controller import CONTROLLERS, SUMO_PEERS
from acc_sumo.scenario import parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario


def _following(**ego_model) -> dict:
    ego = {"speed_mps": 20.0, "set_speed_mps": 25.0, "sumo_model": ego_model}
    return {
        "title": "follow a 20 m/s lead",
        "duration_s": 40.0,
        "ego": ego,
        "vehicles": [{"id": "lead", "lane": 0, "gap_m": 40.0, "speed_mps": 20.0}],
    }


def test_every_sumo_peer_is_a_controller():
    assert set(SUMO_PEERS) <= set(CONTROLLERS)
    assert {"sumo-acc", "sumo-cacc", "sumo-idm", "sumo-eidm", "sumo-krauss"} == set(SUMO_PEERS)


@pytest.mark.parametrize("controller", sorted(SUMO_PEERS))
def test_a_sumo_peer_drives_the_ego_and_follows_without_collision(controller):
    result = run_scenario(parse_scenario(_following()), SimulationSettings(controller))
    trace, metrics = result.trace, result.metrics
    assert not metrics["collision"] and metrics["ended_by"] == "duration"
    assert metrics["controller"] == controller and metrics["sensors"] == "sumo"
    assert trace["v_ego_mps"].iloc[-1] == pytest.approx(20.0, abs=1.0)  # it follows the lead
    assert np.isnan(trace["a_des_mps2"]).all()  # no controller of ours
    assert {"t_s", "gap_m", "v_lead_mps", "mode", "jerk_mps3", "collision"} <= set(trace.columns)
    np.testing.assert_allclose(
        np.diff(trace["x_ego_m"]), trace["v_ego_mps"].iloc[1:] * 0.05, atol=0.05
    )


def test_the_scenario_sets_the_sumo_models_parameters():
    """IDM's time gap ``tau``: a longer one keeps a longer steady gap."""
    short = run_scenario(parse_scenario(_following(tau=1.0)), SimulationSettings("sumo-idm"))
    long = run_scenario(parse_scenario(_following(tau=2.0)), SimulationSettings("sumo-idm"))
    gap_short, gap_long = short.trace["gap_m"].iloc[-1], long.trace["gap_m"].iloc[-1]
    assert gap_long > gap_short + 10.0


def test_compare_puts_the_sumo_peers_beside_the_papers_controllers(tmp_path):
    from shipped_runs import SCENARIOS

    from acc_sumo.studies.compare import compare

    controllers = ["lqr", "dynamic", "sumo-acc", "sumo-idm"]
    settings = SimulationSettings(sensors="ideal")
    result = compare([SCENARIOS / "cut_in/paper_fig7.toml"], controllers, tmp_path, settings)
    comparison = result.scenarios["paper_fig7"]
    assert all(run.ok for run in comparison.runs.values())
    assert set(controllers) <= set(comparison.table.columns)
    assert comparison.figure_path.is_file()
