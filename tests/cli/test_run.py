"""``acc-sumo run``: outputs on disk, the summary, and one clear line for every bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from shipped_runs import SCENARIOS

from acc_sumo.cli import main

VALID = """\
title = "t"
duration_s = 2.0
[ego]
speed_mps = 10.0
set_speed_mps = 12.0
[[vehicles]]
id = "lead"
lane = 0
gap_m = 30.0
speed_mps = 10.0
"""


def test_run_writes_trace_and_metrics(tmp_path):
    out = tmp_path / "fig7"
    completed = subprocess.run(
        [
            sys.executable,
            "-m",
            "acc_sumo",
            "run",
            str(SCENARIOS / "cut_in/paper_fig7.toml"),
            "--controller",
            "lqr",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert completed.returncode == 0, completed.stderr
    trace = pd.read_parquet(out / "trace.parquet")
    metrics = json.loads((out / "metrics.json").read_text())
    assert len(trace) == 401 and trace["t_s"].iloc[-1] == pytest.approx(20.0)
    for key in [
        "collision",
        "min_gap_m",
        "min_ttc_s",
        "max_accel_mps2",
        "max_decel_mps2",
        "max_abs_jerk_mps3",
        "max_speed_mps",
        "final_speed_mps",
        "wall_time_s",
    ]:
        assert key in metrics
    assert metrics["min_gap_m"] == pytest.approx(trace["gap_m"].min())
    assert (out / "scenario.toml").read_text() == (SCENARIOS / "cut_in/paper_fig7.toml").read_text()


def _replace(old: str, new: str) -> str:
    assert old in VALID
    return VALID.replace(old, new)


BAD_SCENARIOS = {
    "malformed_toml": ('title = "t\n', "", "not valid TOML"),
    "unknown_key": (_replace("gap_m = 30.0", "gap = 30.0"), "vehicles[0]", "did you mean 'gap_m'"),
    "wrong_type": (
        _replace("[ego]\nspeed_mps = 10.0", '[ego]\nspeed_mps = "fast"'),
        "ego.speed_mps",
        "expected a number",
    ),
    "missing_key": (_replace("set_speed_mps = 12.0\n", ""), "ego", "set_speed_mps"),
    "zero_duration": (_replace("duration_s = 2.0", "duration_s = 0.0"), "duration_s", ""),
    "negative_step": (
        _replace("duration_s = 2.0", "duration_s = 2.0\nstep_s = -0.05"),
        "step_s",
        "",
    ),
    "lane_missing": (_replace("lane = 0", "lane = 2"), "vehicles[0].lane", "does not exist"),
    "overlap_at_t0": (_replace("gap_m = 30.0", "gap_m = -1.0"), "vehicles[0].gap_m", "overlap"),
    "profile_not_increasing": (
        VALID + "speed_profile = [[0.0, 10.0], [5.0, 12.0], [4.0, 12.0]]\n",
        "vehicles[0].speed_profile",
        "increasing",
    ),
    "negative_speed": (
        _replace("gap_m = 30.0\nspeed_mps = 10.0", "gap_m = 30.0\nspeed_mps = -1.0"),
        "vehicles[0].speed_mps",
        "",
    ),
    "unknown_profile": (
        _replace("[ego]", '[safety]\nprofile = "race"\n[ego]'),
        "safety.profile",
        "unknown profile 'race' (choose one of: paper, production)",
    ),
}


@pytest.mark.parametrize("name", sorted(BAD_SCENARIOS))
def test_bad_scenario_gives_one_line_naming_file_and_key(name, tmp_path, capsys):
    text, key, fragment = BAD_SCENARIOS[name]
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    code = main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(path) in lines[0] and key in lines[0] and fragment in lines[0], lines[0]
    assert not (tmp_path / "out" / "trace.parquet").exists()


def test_missing_scenario_file(tmp_path, capsys):
    code = main(["run", str(tmp_path / "nope.toml"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "nope.toml" in err and "not found" in err


def test_unwritable_out_dir_fails_before_simulating(tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    scenario = tmp_path / "ok.toml"
    scenario.write_text(VALID)
    code = main(["run", str(scenario), "--out", str(blocker / "sub"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "--out" in err and "cannot write" in err


def test_exit_code_and_no_traceback_from_a_real_process(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(_replace("gap_m = 30.0", "gap = 30.0"))
    completed = subprocess.run(
        [sys.executable, "-m", "acc_sumo", "run", str(path), "--quiet"],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert completed.returncode == 2
    assert "Traceback" not in completed.stderr
    assert completed.stderr.count("\n") == 1
    assert Path(tmp_path / "results").exists() is False


@pytest.mark.parametrize("weights", ["nan,1,1", "inf,1,1", "1e308,1,1", "1,-1,1", "1,1"])
def test_weights_that_would_break_the_qp_are_refused(weights, tmp_path, capsys):
    scenario = tmp_path / "s.toml"
    scenario.write_text(VALID)
    with pytest.raises(SystemExit) as exit_info:
        main(["run", str(scenario), "--controller", "constant", "--weights", weights])
    assert exit_info.value.code == 2
    assert "--weights" in capsys.readouterr().err


def test_run_into_the_scenarios_own_folder(tmp_path, capsys):
    """``run D/scenario.toml --out D`` writes its outputs and keeps the scenario file (with
    ``--force``: D holds a file acc-sumo did not write, the scenario)."""
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(VALID)
    assert main(["run", str(scenario), "--out", str(tmp_path), "--quiet"]) == 2
    assert "acc-sumo did not write (scenario.toml)" in capsys.readouterr().err
    assert main(["run", str(scenario), "--out", str(tmp_path), "--quiet", "--force"]) == 0
    assert scenario.read_text() == VALID
    assert (tmp_path / "trace.parquet").exists() and (tmp_path / "metrics.json").exists()


def test_an_unusable_network_cache_is_one_line(tmp_path, capsys, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("ACC_SUMO_CACHE", str(blocker))
    scenario = tmp_path / "s.toml"
    road = "duration_s = 2.0\n[road]\nlength_m = 777.0"
    scenario.write_text(VALID.replace("duration_s = 2.0", road))
    assert main(["run", str(scenario), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "cannot use the network cache" in err and err.count("\n") == 1


def test_run_says_what_ran_and_names_a_collision(tmp_path, capsys):
    scenario = tmp_path / "s.toml"
    parked = VALID.replace("gap_m = 30.0\nspeed_mps = 10.0", "gap_m = 3.0\nspeed_mps = 0.0")
    scenario.write_text(parked)
    assert main(["run", str(scenario), "--out", str(tmp_path / "o"), "--sensors", "ideal"]) == 0
    out = capsys.readouterr().out
    assert "controller lqr, sensors ideal, preset simulation" in out
    assert "s simulated in" in out
    assert "COLLISION with lead at t =" in out


PAPER_PINNED = '[safety]\nprofile = "paper"\n'
"""A scenario's ``[safety]`` table pinning the paper profile."""


@pytest.mark.parametrize(
    ("pinned", "option", "expected"),
    [
        ("", [], "production"),
        (PAPER_PINNED, [], "paper"),
        (PAPER_PINNED, ["--profile", "production"], "production"),
    ],
    ids=["default", "scenario", "command-line"],
)
def test_run_prints_and_records_its_profile(pinned, option, expected, tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(_replace("[ego]", pinned + "[ego]"))
    out = tmp_path / "out"
    assert main(["run", str(path), "--sensors", "ideal", "--out", str(out), *option]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert f"profile {expected}," in first, first
    assert json.loads((out / "metrics.json").read_text())["profile"] == expected
