"""Figures of a batch of runs, drawn from its results table alone (one row per run).

:func:`plot_distributions` shows, per controller, the distribution over the ok runs of the
safety and comfort numbers (box plots with every run as a dot); :func:`plot_against_parameter`
one metric against one varied parameter, a colour per controller. :func:`distributions_figure`
and :func:`parameter_figure` draw them (``matplotlib.figure.Figure``, Agg canvas, no pyplot
state) with the controller colours of :mod:`acc_sumo.figures.style`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from acc_sumo.figures.style import CONTROLLER_STYLE, controller_styles, note, save_png
from acc_sumo.metrics import METRIC_INFO

DISTRIBUTION_METRICS: tuple[str, ...] = (
    "min_gap_m",
    "min_ttc_s",
    "max_decel_mps2",
    "max_abs_jerk_mps3",
)
"""Panels of :func:`plot_distributions`, in reading order (2 x 2)."""
BOX_STYLE = {
    "widths": 0.55,
    "showfliers": False,
    "patch_artist": True,
    "medianprops": {"color": "black", "linewidth": 1.6},
    "whiskerprops": {"color": "0.3"},
    "capprops": {"color": "0.3"},
}
"""Box plots: box = quartiles, whiskers = 1.5 IQR, median black; outliers shown as dots."""
BOX_ALPHA = 0.35
"""Opacity of the box face (the run dots stay readable over it)."""
DOT_STYLE = {"s": 14.0, "alpha": 0.7, "linewidths": 0.0, "zorder": 3}
"""One dot per run, over the boxes and in the scatter."""
JITTER = 0.12
"""Half-width of the horizontal spread of the run dots around the box centre [box widths]."""
SCATTER_MARKERS: tuple[str, ...] = ("o", "s", "^", "D", "v", "P", "X")
"""Marker per controller in the scatter (in plotting order), so overlapping runs stay apart."""
SCATTER_SIZE = 30.0
"""Marker area of the scatter [pt^2]."""
ZERO_LINE = {"color": "0.5", "linewidth": 0.8}
"""Horizontal line at 0 when the values cross it (e.g. a negative min gap is a collision)."""
MEDIAN_LINE = {"linewidth": 1.4, "alpha": 0.9}
"""Per-controller median across runs at each parameter value (gridded parameters only)."""
MAX_MEDIAN_LEVELS = 15
"""A parameter with at most this many distinct values is a grid: its medians are joined."""


def metric_label(metric: str) -> str:
    """Axis label of a metric: its :data:`METRIC_INFO` label and unit, else its key."""
    info = METRIC_INFO.get(metric)
    if info is None:
        return metric
    return f"{info.label} [{info.unit}]" if info.unit else info.label


def _ok_runs(results: pd.DataFrame) -> pd.DataFrame:
    if "status" not in results.columns:
        return results
    return results[results["status"] == "ok"]


def _controllers(results: pd.DataFrame) -> list[str]:
    """Controllers of the table: those of :data:`CONTROLLER_STYLE` in its order, then the
    others in order of first appearance."""
    if "controller" not in results.columns:
        return []
    present = list(dict.fromkeys(results["controller"].astype(str)))
    known = [name for name in CONTROLLER_STYLE if name in present]
    return known + [name for name in present if name not in known]


def plot_distributions(results: pd.DataFrame, path: str | Path, title: str = "") -> Path:
    """:func:`distributions_figure` written as a PNG to ``path`` (parent folders created)."""
    return save_png(distributions_figure(results, title), path)


def distributions_figure(results: pd.DataFrame, title: str = "") -> Figure:
    """Per controller, box plots of :data:`DISTRIBUTION_METRICS` over the ok runs (2 x 2).

    Each run is a dot (jittered sideways); missing values (``min_ttc_s`` when the ego never
    closed in) are left out and the number of runs with a value is written under each box.
    """
    controllers = _controllers(results)
    ok = _ok_runs(results)
    figure = Figure(figsize=(11.0, 8.0), layout="constrained")
    rng = np.random.default_rng(0)  # fixed jitter: the same table draws the same figure
    for axes, metric in zip(figure.subplots(2, 2).flat, DISTRIBUTION_METRICS, strict=True):
        axes.set_title(metric, loc="left", fontweight="bold")
        axes.set_ylabel(metric_label(metric))
        axes.grid(True, axis="y", alpha=0.3)
        if metric not in ok.columns or not controllers:
            note(axes, f"no {metric} values")
            continue
        _draw_boxes(axes, ok, metric, controllers, rng)
    counts = results["status"].value_counts() if "status" in results.columns else {}
    n_ok = int(counts.get("ok", len(results)))
    figure.suptitle(
        title or f"Batch: distributions over {n_ok} ok runs of {len(results)}", fontsize=13
    )
    return figure


def _draw_boxes(
    axes, ok: pd.DataFrame, metric: str, controllers: list[str], rng: np.random.Generator
) -> None:
    """One box per controller with a value, its runs as jittered dots, ``n`` under each."""
    styles = controller_styles(controllers)
    labels, drawn = [], []
    for position, name in enumerate(controllers):
        column = ok.loc[ok["controller"].astype(str) == name, metric]
        values = pd.to_numeric(column, errors="coerce").dropna().to_numpy(dtype=float)
        labels.append(f"{styles[name]['label']}\n(n = {len(values)})")
        if len(values):
            drawn.append((position, values))
    if drawn:
        boxes = axes.boxplot([v for _, v in drawn], positions=[p for p, _ in drawn], **BOX_STYLE)
        for patch, (position, _) in zip(boxes["boxes"], drawn, strict=True):
            patch.set_facecolor(styles[controllers[position]]["color"])
            patch.set_alpha(BOX_ALPHA)
        for position, values in drawn:
            x = position + rng.uniform(-JITTER, JITTER, len(values))
            colour = styles[controllers[position]]["color"]
            axes.scatter(x, values, color=colour, **DOT_STYLE)
    else:
        note(axes, "no values in the ok runs")
    axes.set_xticks(range(len(controllers)), labels)
    axes.set_xlim(-0.6, len(controllers) - 0.4)


def plot_against_parameter(
    results: pd.DataFrame, param_column: str, metric: str, path: str | Path, title: str = ""
) -> Path:
    """:func:`parameter_figure` written as a PNG to ``path`` (parent folders created)."""
    return save_png(parameter_figure(results, param_column, metric, title), path)


def parameter_figure(
    results: pd.DataFrame, param_column: str, metric: str, title: str = ""
) -> Figure:
    """Scatter of ``metric`` against the varied parameter ``param_column``, over the ok runs.

    One colour and marker per controller; when the parameter takes few values (a grid, at most
    :data:`MAX_MEDIAN_LEVELS`), each controller's median at every value is joined by a line.
    """
    ok = _ok_runs(results)
    figure = Figure(figsize=(8.0, 5.5), layout="constrained")
    axes = figure.subplots()
    parameter = param_column.removeprefix("param.")
    low, high = float("inf"), float("-inf")
    if param_column in ok.columns and metric in ok.columns:
        low, high = _draw_scatter(axes, ok, param_column, metric, _controllers(results))
    if low < 0.0 < high:
        axes.axhline(0.0, **ZERO_LINE)
    if low <= high:
        axes.legend(title="controller", loc="best", fontsize=10)
    else:
        note(axes, f"no ok run with both {parameter} and {metric}")
    axes.set_xlabel(parameter)
    axes.set_ylabel(metric_label(metric))
    axes.grid(True, alpha=0.3)
    axes.set_title(
        title or f"{metric_label(metric)} against {parameter}", loc="left", fontweight="bold"
    )
    return figure


def _draw_scatter(
    axes, ok: pd.DataFrame, param_column: str, metric: str, controllers: list[str]
) -> tuple[float, float]:
    """Each controller's runs (and medians on a grid); the range of the plotted values
    (``(inf, -inf)`` when nothing was plotted)."""
    styles = controller_styles(controllers)
    gridded = pd.to_numeric(ok[param_column], errors="coerce").nunique() <= MAX_MEDIAN_LEVELS
    low, high = float("inf"), float("-inf")
    for index, name in enumerate(controllers):
        mine = ok[ok["controller"].astype(str) == name]
        x = pd.to_numeric(mine[param_column], errors="coerce")
        y = pd.to_numeric(mine[metric], errors="coerce")
        keep = x.notna() & y.notna()
        if not keep.any():
            continue
        colour = styles[name]["color"]
        axes.scatter(
            x[keep],
            y[keep],
            color=colour,
            label=styles[name]["label"],
            marker=SCATTER_MARKERS[index % len(SCATTER_MARKERS)],
            **{**DOT_STYLE, "s": SCATTER_SIZE},
        )
        low, high = min(low, float(y[keep].min())), max(high, float(y[keep].max()))
        if gridded:
            medians = y[keep].groupby(x[keep]).median().sort_index()
            axes.plot(medians.index, medians.to_numpy(), color=colour, **MEDIAN_LINE)
    return low, high
