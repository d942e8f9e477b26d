"""``acc-sumo batch``: a bad sweep file and a used folder are one line each."""

from __future__ import annotations

from shipped_runs import SCENARIOS

from acc_sumo.cli import main


def test_batch_bad_sweep_file_is_one_line(tmp_path, capsys):
    sweep = tmp_path / "bad.toml"
    sweep.write_text('title = "x"\nscenario = "nope.toml"\ncontrollers = ["lqr"]\n')
    code = main(["batch", str(sweep), "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "bad.toml" in err and "scenario" in err


def test_batch_refuses_a_used_folder_without_resume(tmp_path, capsys):
    (tmp_path / "out" / "runs").mkdir(parents=True)
    (tmp_path / "out" / "runs" / "0123456789abcdef.json").write_text("{}")
    code = main(
        ["batch", str(SCENARIOS / "sweeps/cut_in.toml"), "--out", str(tmp_path / "out"), "--quiet"]
    )
    assert code == 2 and "--resume" in capsys.readouterr().err


SHORT_BASE = """\
title = "Short follow"
duration_s = 2.0
[road]
lanes = 1
length_m = 500.0
[ego]
speed_mps = 18.0
set_speed_mps = 25.0
[[vehicles]]
id = "lead"
lane = 0
gap_m = 30.0
speed_mps = 15.0
"""


def test_batch_runs_in_the_profile_of_its_option(tmp_path, capsys):
    """``--profile`` reaches every run: the rows (the runs' metrics) record it; without it the
    base scenario's unpinned runs are production."""
    import pandas as pd

    (tmp_path / "base.toml").write_text(SHORT_BASE)
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(
        'title = "t"\nscenario = "base.toml"\ncontrollers = ["lqr"]\nsensors = "ideal"\n'
    )
    for option, expected in (([], "production"), (["--profile", "paper"], "paper")):
        out = tmp_path / f"out_{expected}"
        argv = ["batch", str(sweep), "--out", str(out), "--workers", "1", "--quiet", *option]
        assert main(argv) == 0, capsys.readouterr().err
        rows = pd.read_parquet(out / "results.parquet")
        assert list(rows["profile"]) == [expected]
