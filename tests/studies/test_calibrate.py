"""``acc-sumo calibrate``: the score on hand-made numbers, a tiny grid in real SUMO, bad input."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

from acc_sumo.cli import main
from acc_sumo.studies.calibrate import choose, plan
from acc_sumo.studies.paper.reference import FIG8_MAX_SPEEDS_MPS, PAPER_FIG7, PAPER_TABLE3
from acc_sumo.studies.paper.score import TERMS, score, term_error


def printed(term) -> float:
    return term.paper[0]


def test_the_score_has_the_16_printed_mpc_numbers():
    assert len(TERMS) == 16
    assert {t.controller for t in TERMS} == {"constant", "dynamic"}
    by_column = {t.column: t for t in TERMS}
    assert by_column["fig7.min_gap_m.dynamic"].paper == (PAPER_FIG7["min_gap_m"]["dynamic"],)
    assert by_column["table3.max_abs_jerk_mps3.constant"].paper == (
        PAPER_TABLE3["max_abs_jerk_mps3"]["constant"],
    )
    assert by_column["fig8.max_speed_mps.constant"].paper == FIG8_MAX_SPEEDS_MPS


def test_score_of_hand_made_numbers():
    exact = {t.column: printed(t) for t in TERMS}
    assert score(exact) == 0.0
    # every number off by a factor e (or 1/e) scores exactly 1
    off = {t.column: printed(t) * (math.e if i % 2 else 1 / math.e) for i, t in enumerate(TERMS)}
    assert score(off) == pytest.approx(1.0)
    # one term off by a factor 2: ln 2 / 16
    one = dict(exact, **{"fig7.min_gap_m.dynamic": 2 * 10.4})
    assert score(one) == pytest.approx(math.log(2) / 16)


def test_fig8_max_speed_takes_the_printed_value_that_fits():
    speeds = FIG8_MAX_SPEEDS_MPS
    assert term_error(38.0, speeds) == 0.0
    assert term_error(35.1, speeds) == 0.0
    assert term_error(36.0, speeds) == pytest.approx(math.log(36.0 / 35.1))
    assert term_error(40.0, speeds) == pytest.approx(math.log(40.0 / 38.0))


def test_a_wrong_sign_zero_or_missing_number_is_infinitely_wrong():
    assert term_error(4.0, (-4.0,)) == math.inf
    assert term_error(0.0, (0.54,)) == math.inf
    assert term_error(None, (0.54,)) == math.inf
    assert term_error(math.nan, (0.54,)) == math.inf
    assert score({}) == math.inf


def test_choose_keeps_the_claims_before_the_score():
    table = pd.DataFrame(
        {
            "r": [1.0, 0.5, 0.2],
            "score": [0.5, 0.2, 0.3],
            "fig7_fig8_hold": [True, True, True],
            "table3_max_jerk_seeds_held": [0, 4, 8],
            "table3_seeds": [10, 10, 10],
        }
    )
    chosen, constrained = choose(table)
    assert constrained and chosen["r"] == 0.2  # 0.5 scores better but loses the jerk claim
    table["table3_max_jerk_seeds_held"] = 0
    chosen, constrained = choose(table)
    assert not constrained and chosen["r"] == 0.5


def test_calibrate_on_a_tiny_grid(tmp_path, capsys):
    out = tmp_path / "calibration"
    args = ["--grid", "1,0.1", "--seeds", "1", "--workers", "2", "--quiet"]
    code = main(["calibrate", "--out", str(out), *args])
    assert code == 0, capsys.readouterr().err
    printed_out = capsys.readouterr().out
    assert "chosen r = " in printed_out
    for name in ("calibration.csv", "calibration.parquet", "calibration.md", "chosen.json"):
        assert (out / name).is_file(), name
    for name in ("score_vs_r.png", "metrics_vs_r.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = pd.read_parquet(out / "calibration.parquet").set_index("r")
    assert list(table.index) == [1.0, 0.1]
    assert table["score"].map(math.isfinite).all()
    # physics: stiffer soft limits (r = 0.1, 100 times the cost) let the MPCs accelerate less
    # in the approach and brake less hard in the cut-in
    for c in ("constant", "dynamic"):
        assert (
            table.loc[0.1, f"fig8.max_accel_mps2.{c}"] < table.loc[1.0, f"fig8.max_accel_mps2.{c}"]
        )
        assert (
            table.loc[0.1, f"fig7.max_decel_mps2.{c}"] > table.loc[1.0, f"fig7.max_decel_mps2.{c}"]
        )
    chosen = json.loads((out / "chosen.json").read_text())
    assert chosen["r"] in (1.0, 0.1) and chosen["grid"] == [1.0, 0.1]
    assert chosen["score"] == pytest.approx(table.loc[chosen["r"], "score"])
    # the score in the table is the score of its own numbers
    row = table.loc[0.1]
    assert row["score"] == pytest.approx(score({t.column: row[t.column] for t in TERMS}))


def test_with_output_r_the_grid_relaxes_only_the_input_families():
    from acc_sumo.controller.mpc import SLACK_FAMILIES

    for output_r, expected_output in ((None, 0.3), (1.0, 1.0)):
        specs = plan([0.3], seeds=2, output_r=output_r)
        mpcs = [s.mpc for s in specs if s.controller != "lqr"]
        assert mpcs and len(mpcs) == 2 * (2 + 2)  # fig7, fig8, table3 at 2 seeds; 2 MPCs
        for mpc in mpcs:
            r = {f: mpc.relaxation_scale(f) for f in SLACK_FAMILIES}
            assert r["du"] == r["u"] == 0.3
            assert r["dd"] == r["dv"] == r["v"] == expected_output
        assert all(s.mpc is None for s in specs if s.controller == "lqr")


@pytest.mark.parametrize(
    "args",
    [
        ["--grid", "0,0.5"],
        ["--grid", "-1"],
        ["--grid", "0.5,0.5"],
        ["--seeds", "0"],
        ["--output-r", "0"],
        ["--output-r", "nan"],
    ],
    ids=["zero", "negative", "repeated", "no-seeds", "output-zero", "output-nan"],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args):
    code = main(["calibrate", "--out", str(tmp_path / "out"), "--quiet", *args])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("acc-sumo: error: --")


def test_a_grid_that_is_not_numbers_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["calibrate", "--out", str(tmp_path / "out"), "--grid", "1,abc"])
    assert stop.value.code == 2
    assert "--grid" in capsys.readouterr().err
