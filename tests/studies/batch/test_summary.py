"""A batch's summary table and its Markdown, from a results table alone."""

from __future__ import annotations

import pandas as pd
import pytest

from acc_sumo.studies.batch.summary import (
    parameter_file_name,
    summarize,
    summarize_by_grid,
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


def _tables(text: str) -> list[list[str]]:
    """The Markdown tables of ``text``, each as its lines."""
    tables, current = [], []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(current)
            current = []
    return tables


def test_markdown_has_units_a_rule_and_a_row_per_controller(results):
    summary = summarize(results)
    (lines,) = _tables(summary_markdown(summary))
    header = [cell.strip() for cell in lines[0].strip("|").split("|")]
    assert header[:6] == ["controller", "runs", "ok", "failed", "timeout", "collision_rate [-]"]
    assert "min_gap_m_p5 [m]" in header and "min_ttc_s_p50 [s]" in header
    assert set(lines[1]) == {"|", "-"}
    cells = [cell.strip() for cell in lines[2].strip("|").split("|")]
    assert cells[:6] == ["dynamic", "1", "1", "0", "0", "0.000"]
    assert len(lines) == 2 + len(summary)


def test_markdown_says_what_each_column_holds(results):
    text = summary_markdown(summarize(results))
    assert "- `min_gap_m_p5` [m]: 5th percentile of min inter distance over the finished runs" in (
        text
    )
    assert "- `ok`: finished runs (ran to their end, a collision included)" in text


def test_a_breakdown_per_grid_value(results):
    grid = results.assign(
        **{"param.grid_index": [0, 0, 1, 1], "param.vehicles[0].gap_m": [30.0, 30.0, 40.0, 40.0]}
    )
    by_grid = summarize_by_grid(grid)
    assert by_grid[["controller", "param.vehicles[0].gap_m", "runs", "ok"]].values.tolist() == [
        ["dynamic", 40.0, 1, 1],
        ["lqr", 30.0, 2, 2],
        ["lqr", 40.0, 1, 0],
    ]
    text = summary_markdown(summarize(grid), by_grid=by_grid)
    assert "## Per grid value" in text
    _, per_grid = _tables(text)
    header = [cell.strip() for cell in per_grid[0].strip("|").split("|")]
    assert header[:3] == ["controller", "vehicles[0].gap_m [m]", "runs"]
    assert len(per_grid) == 2 + 3
    assert summarize_by_grid(results).empty  # no grid index: no breakdown


def test_varied_parameters_leave_out_the_run_numbers(results):
    assert varied_parameters(results) == ["param.vehicles[0].gap_m"]
    assert parameter_file_name("param.vehicles[0].gap_m") == "vehicles0.gap_m"
