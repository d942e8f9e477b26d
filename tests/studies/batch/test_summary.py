"""A batch's summary table and its Markdown, from a results table alone."""

from __future__ import annotations

import pandas as pd
import pytest

from acc_sumo.studies.batch.summary import (
    parameter_file_name,
    summarize,
    summary_markdown,
    varied_parameters,
)


@pytest.fixture
def results() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "key": ["a", "b", "c", "d"],
            "controller": ["lqr", "lqr", "lqr", "dynamic"],
            "sensors": ["ideal"] * 4,
            "status": ["ok", "ok", "failed", "ok"],
            "param.sample": [0, 1, 0, 0],
            "param.vehicles[0].gap_m": [30.0, 40.0, 30.0, 30.0],
            "collision": [False, True, None, False],
            "min_gap_m": [2.0, 4.0, None, 6.0],
            "min_ttc_s": [None, None, None, 3.0],
        }
    )


def test_one_row_per_controller_over_its_ok_runs(results):
    summary = summarize(results).set_index("controller")
    assert summary.loc["lqr", ["runs", "ok", "failed", "timeout"]].tolist() == [3, 2, 1, 0]
    assert summary.loc["lqr", "collision_rate"] == 0.5
    assert summary.loc["lqr", "min_gap_m_p50"] == 3.0
    assert pd.isna(summary.loc["lqr", "min_ttc_s_p5"])  # no lqr run closed in
    assert summary.loc["dynamic", "min_ttc_s_p50"] == 3.0
    assert "energy_drawn_wh_mean" not in summary.columns  # no run reports it


def test_markdown_has_a_header_a_rule_and_a_row_per_controller(results):
    summary = summarize(results)
    lines = summary_markdown(summary).splitlines()
    assert lines[0] == "| " + " | ".join(summary.columns) + " |"
    assert set(lines[1]) == {"|", "-"}
    cells = [cell.strip() for cell in lines[2].strip("|").split("|")]
    assert cells[:6] == ["dynamic", "1", "1", "0", "0", "0.000"]
    assert len(lines) == 2 + len(summary)


def test_varied_parameters_leave_out_the_run_numbers(results):
    assert varied_parameters(results) == ["param.vehicles[0].gap_m"]
    assert parameter_file_name("param.vehicles[0].gap_m") == "vehicles0.gap_m"
