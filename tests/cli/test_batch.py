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
