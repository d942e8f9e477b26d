"""A batch's summary: per-controller counts and metric distributions, as CSV, Markdown, figures.

Written under the batch's output folder::

    summary.csv, summary.md                     :func:`summarize`, :func:`summary_markdown`
    summary_by_grid.csv                         the same per controller and grid value (a sweep
                                                with a [grid] only; also in summary.md)
    figures/distributions.png                   box plots per controller and grid value
    figures/min_gap_m_vs_<parameter>.png        min gap against each varied numeric parameter

"Finished" is a run with status ``ok``: it ran to its end, a collision included; the statistics
are over the finished runs.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from acc_sumo.figures.labels import INDEX_PARAMS, grid_parameters, parameter_label, unit_of
from acc_sumo.metrics import METRIC_INFO
from acc_sumo.studies.batch.storage import (
    PARAM_PREFIX,
    STATUSES,
    collect_results,
    write_text_atomic,
)

__all__ = [
    "FIGURES_DIR",
    "SUMMARY_STATS",
    "column_units",
    "parameter_file_name",
    "summarize",
    "summarize_by_grid",
    "summary_markdown",
    "varied_parameters",
    "write_summary",
]

FIGURES_DIR = "figures"
"""Folder of the batch figures."""
SUMMARY_STATS: tuple[tuple[str, str, str | float], ...] = (
    ("min_gap_m", "p5", 5.0),
    ("min_gap_m", "p50", 50.0),
    ("min_gap_m", "p95", 95.0),
    ("min_ttc_s", "p5", 5.0),
    ("min_ttc_s", "p50", 50.0),
    ("max_decel_mps2", "p50", 50.0),
    ("max_abs_jerk_mps3", "p50", 50.0),
    ("max_abs_jerk_mps3", "p95", 95.0),
    ("rms_jerk_mps3", "p50", 50.0),
    ("energy_drawn_wh", "mean", "mean"),
    ("solve_time_median_us", "median", 50.0),
)
"""Summary columns ``<metric>_<name>``: percentile (or ``"mean"``) over a group's ok runs,
ignoring missing values (``min_ttc_s`` is ``None`` when the ego never closed in)."""
COUNT_COLUMNS: dict[str, str] = {
    "runs": "runs of the group",
    "ok": "finished runs (ran to their end, a collision included)",
    "failed": "runs that raised an error",
    "timeout": "runs stopped at their wall-clock limit",
    "collision_rate": "share of the finished runs that collided",
}
"""What each count column of the summary holds."""
STAT_WORDS = {"p5": "5th percentile", "p50": "median", "p95": "95th percentile"}
"""The statistic names of :data:`SUMMARY_STATS` in words (others as they are)."""


def summarize(
    results: pd.DataFrame | str | os.PathLike[str], by: Sequence[str] = ()
) -> pd.DataFrame:
    """One row per controller (per controller and sensors if a batch mixes sensors), and per
    value of the columns ``by`` (e.g. the grid parameters, :func:`summarize_by_grid`).

    Columns: ``runs``, ``ok``, ``failed``, ``timeout``, ``collision_rate`` (share of the ok runs
    that collided), then :data:`SUMMARY_STATS` over the ok runs (a metric absent from every row,
    e.g. solve times without an MPC run, is left out). ``results`` is a results table, or an
    output folder whose rows are collected first.
    """
    if not isinstance(results, pd.DataFrame):
        results = collect_results(results)
    groups = [*_group_columns(results), *by]
    stats = [(m, n, how) for m, n, how in SUMMARY_STATS if m in results.columns]
    summary_rows = []
    for names, group in results.groupby(groups, sort=True) if len(results) else []:
        names = names if isinstance(names, tuple) else (names,)
        row: dict[str, Any] = dict(zip(groups, names, strict=True))
        summary_rows.append({**row, **_group_summary(group, stats)})
    columns = [*groups, "runs", *STATUSES, "collision_rate"] + [f"{m}_{n}" for m, n, _ in stats]
    return pd.DataFrame(summary_rows, columns=columns)


def summarize_by_grid(results: pd.DataFrame) -> pd.DataFrame:
    """:func:`summarize` per controller and grid value (the sweep's ``[grid]`` parameters,
    :func:`~acc_sumo.figures.labels.grid_parameters`); an empty table without a grid."""
    grid = grid_parameters(results)
    if not grid:
        return pd.DataFrame()
    return summarize(results, by=grid)


def column_units(columns: Sequence[str]) -> dict[str, str]:
    """The unit of each summary column (``""``: a count; ``-``: the collision rate, a share)."""
    units = {}
    for column in columns:
        if column == "collision_rate":
            units[column] = "-"
            continue
        metric = _stat_metric(column)
        units[column] = unit_of(metric) if metric else unit_of(column.removeprefix(PARAM_PREFIX))
    return units


def _stat_metric(column: str) -> str | None:
    """The metric of a :data:`SUMMARY_STATS` column (``min_gap_m_p5`` -> ``min_gap_m``)."""
    for metric, name, _how in SUMMARY_STATS:
        if column == f"{metric}_{name}":
            return metric
    return None


def _group_summary(group: pd.DataFrame, stats: list[tuple[str, str, str | float]]) -> dict:
    """Counts by status, collision rate and ``stats`` of one group of rows."""
    ok = group[group["status"] == "ok"]
    row: dict[str, Any] = {"runs": len(group)}
    for status in STATUSES:
        row[status] = int((group["status"] == status).sum())
    collided = ok["collision"].astype(bool) if "collision" in ok else pd.Series([], dtype=bool)
    row["collision_rate"] = float(collided.mean()) if len(collided) else None
    for metric, name, how in stats:
        values = pd.to_numeric(ok[metric], errors="coerce").dropna().to_numpy(dtype=float)
        if not len(values):
            row[f"{metric}_{name}"] = None
        elif how == "mean":
            row[f"{metric}_{name}"] = float(values.mean())
        else:
            row[f"{metric}_{name}"] = float(np.percentile(values, how))
    return row


def _group_columns(results: pd.DataFrame) -> list[str]:
    """``controller``, plus ``sensors`` when the batch has more than one."""
    if "sensors" in results.columns and results["sensors"].nunique() > 1:
        return ["controller", "sensors"]
    return ["controller"]


def _cell(value: Any, decimals: int) -> str:
    """One Markdown cell: numbers to ``decimals``, missing values as ``-``."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, bool | np.bool_):
        return str(bool(value))
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return f"{float(value):.{decimals}f}"
    return str(value).replace("|", "/")


def _table(summary: pd.DataFrame, decimals: int) -> list[str]:
    """A summary table in Markdown, each header cell with its unit (``min_gap_m_p5 [m]``)."""
    units = column_units(list(summary.columns))
    cells = []
    for column in summary.columns:
        name = column.removeprefix(PARAM_PREFIX)
        cells.append(f"{name} [{units[column]}]" if units[column] else name)
    header = "| " + " | ".join(cells) + " |"
    rule = "|" + "|".join("---" for _ in summary.columns) + "|"
    body = [
        "| " + " | ".join(_cell(v, decimals) for v in row) + " |"
        for row in summary.astype(object).itertuples(index=False)
    ]
    return [header, rule, *body]


def _column_notes(summary: pd.DataFrame) -> list[str]:
    """One line per column of ``summary``: what it holds, with its unit."""
    lines = []
    for column in summary.columns:
        metric = _stat_metric(column)
        if column in COUNT_COLUMNS:
            lines.append(f"- `{column}`: {COUNT_COLUMNS[column]}")
        elif metric is not None:
            name = column.removeprefix(f"{metric}_")
            info = METRIC_INFO.get(metric)
            what = info.label if info is not None else metric
            unit = f" [{unit_of(metric)}]" if unit_of(metric) else ""
            lines.append(
                f"- `{column}`{unit}: {STAT_WORDS.get(name, name)} of {what} over the finished runs"
            )
        elif column.startswith(PARAM_PREFIX):
            name = column.removeprefix(PARAM_PREFIX)
            lines.append(f"- `{name}`: {parameter_label(column)}, a value of the sweep's [grid]")
    return lines


def summary_markdown(
    summary: pd.DataFrame, decimals: int = 3, by_grid: pd.DataFrame | None = None
) -> str:
    """``summary.md``: the summary as a Markdown table (numbers to ``decimals``, missing values
    as ``-``, units in the header), what each column holds, and ``by_grid``
    (:func:`summarize_by_grid`) as a second table when it has rows."""
    lines = [
        "# Batch summary",
        "",
        "One row per controller. The statistics are over the finished runs (status `ok`: the "
        "run reached its end, a collision included).",
        "",
        *_table(summary, decimals),
        "",
        "Columns:",
        "",
        *_column_notes(summary),
    ]
    if by_grid is not None and not by_grid.empty:
        grid = [column for column in by_grid.columns if column.startswith(PARAM_PREFIX)]
        lines += [
            "",
            "## Per grid value",
            "",
            "One row per controller and value of "
            + ", ".join(f"`{c.removeprefix(PARAM_PREFIX)}` ({parameter_label(c)})" for c in grid)
            + ".",
            "",
            *_table(by_grid, decimals),
        ]
    return "\n".join(lines) + "\n"


def varied_parameters(results: pd.DataFrame) -> list[str]:
    """The ``param.*`` columns that are numeric and take more than one value, except the run
    numbers (:data:`INDEX_PARAMS`)."""
    columns = []
    for column in results.columns:
        if not column.startswith(PARAM_PREFIX) or column in INDEX_PARAMS:
            continue
        values = pd.to_numeric(results[column], errors="coerce")
        if values.notna().all() and values.nunique() > 1:
            columns.append(column)
    return sorted(columns)


def parameter_file_name(column: str) -> str:
    """A parameter column in a file name: ``param.vehicles[0].gap_m`` -> ``vehicles0.gap_m``."""
    name = re.sub(r"\[(\d+)\]", r"\1", column.removeprefix(PARAM_PREFIX))
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def write_summary(out: str | os.PathLike[str], results: pd.DataFrame) -> dict[str, Path]:
    """Write ``summary.csv``, ``summary.md`` (and ``summary_by_grid.csv`` for a sweep with a
    grid) and the figures; return the written paths by name."""
    from acc_sumo.figures.batch import plot_against_parameter, plot_distributions

    out = Path(out)
    summary, by_grid = summarize(results), summarize_by_grid(results)
    paths = {"summary.csv": out / "summary.csv", "summary.md": out / "summary.md"}
    write_text_atomic(summary.to_csv(index=False), paths["summary.csv"])
    if not by_grid.empty:
        paths["summary_by_grid.csv"] = out / "summary_by_grid.csv"
        write_text_atomic(by_grid.to_csv(index=False), paths["summary_by_grid.csv"])
    write_text_atomic(summary_markdown(summary, by_grid=by_grid), paths["summary.md"])
    figures = out / FIGURES_DIR
    paths["distributions"] = plot_distributions(results, figures / "distributions.png")
    for column in varied_parameters(results):
        path = figures / f"min_gap_m_vs_{parameter_file_name(column)}.png"
        paths[column] = plot_against_parameter(results, column, "min_gap_m", path)
    return paths
