"""The paper's MPC controllers in the closed loop: weights, solvers, metrics."""

from __future__ import annotations

import numpy as np
import pytest
from shipped_runs import SCENARIOS, shipped_run

from acc_sumo.cli import main
from acc_sumo.controller.soft_constraints import family_names
from acc_sumo.scenario import load_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario

MPC_COLUMNS = [
    "Q_d",
    "Q_v",
    "Q_a",
    "solve_time_us",
    "solver_status",
    "solver_fallback",
    *(f"slack_{family}" for family in family_names()),
]


@pytest.mark.parametrize("controller", ["constant", "dynamic"])
def test_cut_in_without_collision(controller):
    result = shipped_run("cut_in/paper_fig7.toml", controller)
    trace, metrics = result.trace, result.metrics
    assert not metrics["collision"]
    assert set(MPC_COLUMNS) <= set(trace.columns)
    assert trace["v_ego_mps"].iloc[-1] == pytest.approx(15.0, abs=0.7)
    follow = trace[trace["mode"] == "follow"]
    moves = np.diff(follow["a_des_mps2"].to_numpy())
    assert np.isfinite(moves).all()
    assert metrics["solver_failures"] == 0
    assert metrics["solve_time_median_us"] > 0
    for family in family_names():
        assert 0.0 <= metrics[f"soft_{family}_active_fraction"] <= 1.0


def test_constant_weights_are_the_presets():
    trace = shipped_run("cut_in/paper_fig7.toml", "constant").trace
    follow = trace[trace["mode"] == "follow"]
    assert (follow[["Q_d", "Q_v", "Q_a"]].to_numpy() == [5.0, 5.0, 5.0]).all()


def test_dynamic_weights_react_to_the_cut_in_like_fig_7e():
    trace = shipped_run("cut_in/paper_fig7.toml", "dynamic").trace
    follow = trace[trace["mode"] == "follow"]
    start = follow["t_s"].iloc[0]
    transient = follow[follow["t_s"] < start + 1.0]
    settled = follow[follow["t_s"] > 18.0]
    assert transient["Q_d"].max() > settled["Q_d"].mean() + 1.0, "Q_d should rise at the cut-in"
    assert transient["Q_a"].min() < settled["Q_a"].mean() - 0.5, "Q_a should fall at the cut-in"


def test_dynamic_q_d_stays_low_while_the_gap_is_large_like_fig_8e():
    trace = shipped_run("approach/paper_fig8.toml", "dynamic").trace
    far = trace[trace["dd_m"] > 20.0]
    near = trace[trace["dd_m"].abs() < 1.0]
    assert len(far) > 20 and len(near) > 20
    assert far["Q_d"].max() < 0.6 * near["Q_d"].median()
    assert (far["Q_a"] > far["Q_d"]).all() and (far["Q_v"] > far["Q_d"]).all()


def test_both_back_ends_give_the_same_closed_loop():
    scenario = load_scenario(SCENARIOS / "cut_in/paper_fig7.toml")
    runs = {
        solver: run_scenario(scenario, SimulationSettings(controller="dynamic", solver=solver))
        for solver in ("osqp", "daqp")
    }
    difference = np.abs(runs["osqp"].trace["a_des_mps2"] - runs["daqp"].trace["a_des_mps2"])
    assert difference.max() < 1e-3, f"a_des differs by {difference.max():.2e} m/s^2"


def test_explicit_constant_weights_from_the_command_line(tmp_path):
    import pandas as pd

    out = tmp_path / "w"
    code = main(
        [
            "run",
            str(SCENARIOS / "cut_in/paper_fig7.toml"),
            "--controller",
            "constant",
            "--weights",
            "10,10,25",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == 0
    follow = pd.read_parquet(out / "trace.parquet").query("mode == 'follow'")
    assert (follow[["Q_d", "Q_v", "Q_a"]].to_numpy() == [10.0, 10.0, 25.0]).all()


def test_weights_flag_needs_the_constant_controller(tmp_path, capsys):
    code = main(
        [
            "run",
            str(SCENARIOS / "cut_in/paper_fig7.toml"),
            "--controller",
            "lqr",
            "--weights",
            "10,10,25",
            "--out",
            str(tmp_path),
            "--quiet",
        ]
    )
    assert code == 2
    assert "--controller constant" in capsys.readouterr().err


def test_malformed_weights_are_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "run",
                str(SCENARIOS / "cut_in/paper_fig7.toml"),
                "--controller",
                "constant",
                "--weights",
                "10,ten",
            ]
        )
    assert exit_info.value.code == 2
    assert "Q_d,Q_v,Q_a" in capsys.readouterr().err
