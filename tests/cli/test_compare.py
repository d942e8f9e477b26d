"""``acc-sumo compare``: its inputs checked before any run."""

from __future__ import annotations

from shipped_runs import SCENARIOS

from acc_sumo.cli import main


def test_compare_rejects_an_unknown_controller(capsys):
    code = main(
        [
            "compare",
            str(SCENARIOS / "cut_in/paper_fig7.toml"),
            "--controllers",
            "lqr,pid",
            "--quiet",
        ]
    )
    assert code == 2 and "pid" in capsys.readouterr().err
