"""A batch's summary: per-controller counts and metric distributions, as CSV, Markdown, figures.

Written under the batch's output folder::

    summary.csv, summary.md                     :func:`summarize`, :func:`summary_markdown`
    figures/distributions.png                   box plots per controller
    figures/min_gap_m_vs_<parameter>.png        min gap against each varied numeric parameter
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from acc_sumo.studies.batch.storage import PARAM_PREFIX, collect_results, write_text_atomic
from acc_sumo.studies.batch.worker import STATUSES

FIGURES_DIR = "figures"
"""Folder of the batch figures."""
INDEX_PARAMS: tuple[str, ...] = ("param.sample", "param.grid_index", "param.seed")
"""Parameter columns that number the runs or their noise realisation rather than describe
them (never plotted against)."""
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


def summarize(results: pd.DataFrame | str | os.PathLike[str]) -> pd.DataFrame:
    """One row per controller (per controller and sensors if a batch mixes sensors).

    Columns: ``runs``, ``ok``, ``failed``, ``timeout``, ``collision_rate`` (share of the ok runs
    that collided), then :data:`SUMMARY_STATS` over the ok runs (a metric absent from every row,
    e.g. solve times without an MPC run, is left out). ``results`` is a results table, or an
    output folder whose rows are collected first.
    """
    if not isinstance(results, pd.DataFrame):
        results = collect_results(results)
    groups = _group_columns(results)
    stats = [(m, n, how) for m, n, how in SUMMARY_STATS if m in results.columns]
    summary_rows = []
    for names, group in results.groupby(groups, sort=True) if len(results) else []:
        names = names if isinstance(names, tuple) else (names,)
        row: dict[str, Any] = dict(zip(groups, names, strict=True))
        summary_rows.append({**row, **_group_summary(group, stats)})
    columns = [*groups, "runs", *STATUSES, "collision_rate"] + [f"{m}_{n}" for m, n, _ in stats]
    return pd.DataFrame(summary_rows, columns=columns)


def _group_summary(group: pd.DataFrame, stats: list[tuple[str, str, str | float]]) -> dict:
    """Counts by status, collision rate and ``stats`` of one group of rows."""
    ok = group[group["status"] == "ok"]
    row: dict[str, Any] = {"runs": len(group)}
    for status in STATUSES:
        row[status] = int((group["status"] == status).sum())
    collided = ok["collision"].astype(bool) if "collision" in ok else pd.Series([], bool)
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


def summary_markdown(summary: pd.DataFrame, decimals: int = 3) -> str:
    """The summary as a Markdown table (numbers to ``decimals``, missing values as ``-``)."""
    header = "| " + " | ".join(summary.columns) + " |"
    rule = "|" + "|".join("---" for _ in summary.columns) + "|"
    body = [
        "| " + " | ".join(_cell(v, decimals) for v in row) + " |"
        for row in summary.astype(object).itertuples(index=False)
    ]
    return "\n".join([header, rule, *body]) + "\n"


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
    """Write ``summary.csv``, ``summary.md`` and the figures; return the written paths by name."""
    from acc_sumo.figures.batch import plot_against_parameter, plot_distributions

    out = Path(out)
    summary = summarize(results)
    paths = {"summary.csv": out / "summary.csv", "summary.md": out / "summary.md"}
    write_text_atomic(summary.to_csv(index=False), paths["summary.csv"])
    write_text_atomic(summary_markdown(summary), paths["summary.md"])
    figures = out / FIGURES_DIR
    paths["distributions"] = plot_distributions(results, figures / "distributions.png")
    for column in varied_parameters(results):
        path = figures / f"min_gap_m_vs_{parameter_file_name(column)}.png"
        paths[column] = plot_against_parameter(results, column, "min_gap_m", path)
    return paths
