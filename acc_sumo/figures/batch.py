"""Figures of a batch of runs, drawn from its results table alone (one row per run).

:func:`plot_distributions` shows, per controller and grid value, the distribution over the
finished runs (status ``ok``: ran to their end, collisions included) of the safety and comfort
numbers (box plots with every run as a dot, every collision as a cross);
:func:`plot_against_parameter` one metric against one varied parameter, a colour per
controller. :func:`distributions_figure` and :func:`parameter_figure` draw them
(``matplotlib.figure.Figure``, Agg canvas, no pyplot state) with the controller colours of
:mod:`acc_sumo.figures.style`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from acc_sumo.figures.labels import (
    GRID_INDEX,
    PARAM_PREFIX,
    collided,
    grid_parameters,
    grid_point_labels,
    parameter_label,
)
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
"""Per-controller median across runs at each value of a grid parameter, sorted on the value."""
COLLISION_STYLE = {
    "marker": "X",
    "color": "tab:red",
    "edgecolors": "black",
    "linewidths": 0.8,
    "s": 70.0,
    "zorder": 4,
}
"""A run that collided: a red cross edged in black, over the boxes and dots."""


def metric_label(metric: str) -> str:
    """Axis label of a metric: its :data:`METRIC_INFO` label and unit, else its key."""
    info = METRIC_INFO.get(metric)
    if info is None:
        return metric
    return f"{info.label} [{info.unit}]" if info.unit else info.label


def _ok_runs(results: pd.DataFrame) -> pd.DataFrame:
    """The finished runs (status ``ok``: ran to their end, a collision included)."""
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


@dataclass(frozen=True)
class _Box:
    """One box of :func:`distributions_figure`: a controller's finished runs at a grid point."""

    controller: str
    label: str
    """Grid point (its values), or ``""`` without a grid."""
    position: float
    runs: pd.DataFrame


def _boxes(finished: pd.DataFrame, controllers: list[str], grid: list[str]) -> list[_Box]:
    """One box per controller and grid value, grouped by controller (a gap between groups)."""
    labels = grid_point_labels(finished, grid)
    points = sorted(labels) or [None]
    boxes = []
    for c, name in enumerate(controllers):
        mine = finished[finished["controller"].astype(str) == name]
        for g, point in enumerate(points):
            runs = mine if point is None else mine[mine[GRID_INDEX] == point]
            label = "" if point is None else labels[point]
            boxes.append(_Box(name, label, c * (len(points) + 1) + g, runs))
    return boxes


def distributions_figure(results: pd.DataFrame, title: str = "") -> Figure:
    """Per controller (and per grid value when the sweep has a ``[grid]``), box plots of
    :data:`DISTRIBUTION_METRICS` over the finished runs (2 x 2).

    Each run is a dot (jittered sideways), a run that collided a :data:`COLLISION_STYLE` cross,
    counted in the legend; missing values (``min_ttc_s`` when the ego never closed in) are left
    out and the number of runs with a value is written under each box.
    """
    controllers = _controllers(results)
    finished = _ok_runs(results)
    grid = grid_parameters(finished)
    boxes = _boxes(finished, controllers, grid)
    figure = Figure(figsize=(11.0 + 0.4 * max(0, len(boxes) - 6), 8.5), layout="constrained")
    rng = np.random.default_rng(0)  # fixed jitter: the same table draws the same figure
    for axes, metric in zip(figure.subplots(2, 2).flat, DISTRIBUTION_METRICS, strict=True):
        axes.set_title(metric, loc="left", fontweight="bold")
        axes.set_ylabel(metric_label(metric))
        axes.grid(True, axis="y", alpha=0.3)
        if metric not in finished.columns or not controllers:
            note(axes, f"no {metric} values")
            continue
        _draw_boxes(axes, metric, boxes, rng)
        if grid:
            axes.set_xlabel(" / ".join(parameter_label(c) for c in grid))
    _distribution_legend(figure, results, controllers, bool(grid))
    n_collided = int(collided(finished).sum())
    figure.suptitle(
        title
        or f"Batch: distributions over {len(finished)} finished runs of {len(results)} "
        f"({n_collided} collided)",
        fontsize=13,
    )
    return figure


def _draw_boxes(axes, metric: str, boxes: list[_Box], rng: np.random.Generator) -> None:
    """Each box with its runs as jittered dots (collisions as crosses), ``n`` under each."""
    styles = controller_styles(list(dict.fromkeys(box.controller for box in boxes)))
    drawn = []
    for box in boxes:
        values = pd.to_numeric(box.runs[metric], errors="coerce")
        keep = values.notna()
        if keep.any():
            drawn.append((box, values[keep], collided(box.runs)[keep]))
    if drawn:
        faces = axes.boxplot(
            [v.to_numpy(dtype=float) for _, v, _ in drawn],
            positions=[box.position for box, _, _ in drawn],
            **BOX_STYLE,
        )
        for patch, (box, _, _) in zip(faces["boxes"], drawn, strict=True):
            patch.set_facecolor(styles[box.controller]["color"])
            patch.set_alpha(BOX_ALPHA)
        for box, values, hit in drawn:
            x = box.position + rng.uniform(-JITTER, JITTER, len(values))
            colour = styles[box.controller]["color"]
            axes.scatter(x[~hit.to_numpy()], values[~hit], color=colour, **DOT_STYLE)
            if hit.any():
                axes.scatter(x[hit.to_numpy()], values[hit], **COLLISION_STYLE)
    else:
        note(axes, "no values in the finished runs")
    ticks = []
    for box in boxes:
        n = int(pd.to_numeric(box.runs[metric], errors="coerce").notna().sum())
        ticks.append(
            f"{box.label}\nn={n}" if box.label else f"{styles[box.controller]['label']}\n(n = {n})"
        )
    axes.set_xticks([box.position for box in boxes], ticks)
    axes.set_xlim(-0.6, boxes[-1].position + 0.6)


def _distribution_legend(
    figure: Figure, results: pd.DataFrame, controllers: list[str], grid: bool
) -> None:
    """Below the panels: the controller colours (with a grid, where the ticks name the grid
    values) and the collisions, counted per controller."""
    finished = _ok_runs(results)
    hit = collided(finished)
    styles = controller_styles(controllers)
    handles = []
    if grid:
        handles += [
            Patch(color=styles[c]["color"], alpha=0.6, label=styles[c]["label"])
            for c in controllers
        ]
    per = [
        f"{styles[c]['label']} {int(hit[finished['controller'].astype(str) == c].sum())}"
        for c in controllers
    ]
    text = f"collided: {int(hit.sum())} of {len(finished)} finished runs ({', '.join(per)})"
    handles.append(Line2D([], [], linestyle="none", label=text, **_collision_marker()))
    figure.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=10)


def _collision_marker() -> dict:
    """:data:`COLLISION_STYLE` as ``Line2D`` keywords (for a legend entry)."""
    return {
        "marker": COLLISION_STYLE["marker"],
        "markerfacecolor": COLLISION_STYLE["color"],
        "markeredgecolor": COLLISION_STYLE["edgecolors"],
        "markersize": 8.0,
    }


def plot_against_parameter(
    results: pd.DataFrame, param_column: str, metric: str, path: str | Path, title: str = ""
) -> Path:
    """:func:`parameter_figure` written as a PNG to ``path`` (parent folders created)."""
    return save_png(parameter_figure(results, param_column, metric, title), path)


def parameter_figure(
    results: pd.DataFrame, param_column: str, metric: str, title: str = ""
) -> Figure:
    """Scatter of ``metric`` against the varied parameter ``param_column``, over the finished
    runs, one colour and marker per controller, collisions as :data:`COLLISION_STYLE` crosses.

    Only a grid parameter (:func:`~acc_sumo.figures.labels.grid_parameters`: the sweep's
    ``[grid]`` sets it, one value per grid point) has each controller's median at every value
    joined by a line, in the order of the values; a random draw's points stay points (a line
    through them would show a dependence that the draws do not have).
    """
    ok = _ok_runs(results)
    figure = Figure(figsize=(8.0, 5.5), layout="constrained")
    axes = figure.subplots()
    parameter = param_column.removeprefix(PARAM_PREFIX)
    low, high = float("inf"), float("-inf")
    if param_column in ok.columns and metric in ok.columns:
        joined = param_column in grid_parameters(ok)
        low, high = _draw_scatter(axes, ok, param_column, metric, _controllers(results), joined)
    if low < 0.0 < high:
        axes.axhline(0.0, **ZERO_LINE)
    if low <= high:
        axes.legend(title="controller", loc="best", fontsize=10)
    else:
        note(axes, f"no finished run with both {parameter} and {metric}")
    axes.set_xlabel(f"{parameter_label(param_column)}\n(sweep key {parameter})")
    axes.set_ylabel(metric_label(metric))
    axes.grid(True, alpha=0.3)
    axes.set_title(
        title or f"{metric_label(metric)} against {parameter_label(param_column)}",
        loc="left",
        fontweight="bold",
    )
    return figure


def _draw_scatter(
    axes, ok: pd.DataFrame, param_column: str, metric: str, controllers: list[str], joined: bool
) -> tuple[float, float]:
    """Each controller's runs (and, when ``joined``, its medians per value, sorted on the
    value); the range of the plotted values (``(inf, -inf)`` when nothing was plotted)."""
    styles = controller_styles(controllers)
    low, high = float("inf"), float("-inf")
    for index, name in enumerate(controllers):
        mine = ok[ok["controller"].astype(str) == name]
        x = pd.to_numeric(mine[param_column], errors="coerce")
        y = pd.to_numeric(mine[metric], errors="coerce")
        keep = x.notna() & y.notna()
        if not keep.any():
            continue
        hit = collided(mine) & keep
        colour = styles[name]["color"]
        marker = SCATTER_MARKERS[index % len(SCATTER_MARKERS)]
        axes.scatter(
            x[keep & ~hit],
            y[keep & ~hit],
            color=colour,
            label=styles[name]["label"],
            marker=marker,
            **{**DOT_STYLE, "s": SCATTER_SIZE},
        )
        if hit.any():
            label = f"{styles[name]['label']}: collided ({int(hit.sum())})"
            axes.scatter(x[hit], y[hit], label=label, **{**COLLISION_STYLE, "color": colour})
        low, high = min(low, float(y[keep].min())), max(high, float(y[keep].max()))
        if joined:
            medians = y[keep].groupby(x[keep]).median().sort_index()
            axes.plot(medians.index.to_numpy(), medians.to_numpy(), color=colour, **MEDIAN_LINE)
    return low, high
