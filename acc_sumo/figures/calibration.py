"""Figures of ``acc-sumo calibrate``: the score against ``r``, and each scored metric against
``r`` with the paper's printed value drawn as a line (:mod:`acc_sumo.studies.calibrate`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from acc_sumo.figures.style import controller_styles, save_png

Panel = tuple[str, Sequence[str], Sequence[Sequence[float]]]
"""``(title, [constant column, dynamic column], [constant's printed values, dynamic's])``."""
CONTROLLERS = ("constant", "dynamic")
"""The two MPCs, in the order of a panel's columns."""


def plot_score_vs_r(
    r: Sequence[float],
    score: Sequence[float],
    chosen: float,
    path: str | Path,
    keeps_claims: Sequence[bool] | None = None,
    r_label: str = "relaxation coefficient r (Eq. 22)",
) -> Path:
    """The calibration score (mean |ln(ours/paper)|) against ``r``, the chosen ``r`` marked;
    with ``keeps_claims``, the values of ``r`` that lose a required claim drawn hollow (the
    choice skips them)."""
    figure = Figure(figsize=(6.4, 3.8))
    axes = figure.subplots()
    keeps = [True] * len(r) if keeps_claims is None else [bool(k) for k in keeps_claims]
    values = pd.DataFrame({"score": list(score), "keeps": keeps}, index=list(r)).sort_index()
    finite = values[values["score"].map(math.isfinite)]
    axes.plot(finite.index, finite["score"], color="black", zorder=1)
    held, lost = finite[finite["keeps"]], finite[~finite["keeps"]]
    axes.scatter(held.index, held["score"], color="black", zorder=2, label="keeps the claims")
    if len(lost):
        axes.scatter(
            lost.index,
            lost["score"],
            facecolors="white",
            edgecolors="black",
            zorder=2,
            label="loses a required claim",
        )
    axes.axvline(chosen, color="tab:red", linestyle="--", label=f"chosen r = {chosen:g}")
    axes.axvline(1.0, color="grey", linestyle=":", label="literal r = 1")
    axes.set_xscale("log")
    axes.set_xlabel(f"{r_label}, log scale")
    axes.set_ylabel("score: mean |ln(ours / paper)|")
    axes.set_title("Score against the paper's 16 printed MPC numbers", fontsize="medium")
    axes.grid(True, alpha=0.3)
    axes.legend(loc="best", fontsize="small")
    figure.tight_layout()
    return save_png(figure, path)


def plot_metrics_vs_r(
    table: pd.DataFrame,
    panels: Sequence[Panel],
    chosen: float,
    path: str | Path,
    r_label: str = "r",
) -> Path:
    """One panel per scored metric: constant and dynamic MPC against ``r`` (log axis), the
    paper's printed values as horizontal lines in the controller's colour (two dashed lines
    where the paper prints alternatives)."""
    cols = 4
    rows = math.ceil(len(panels) / cols)
    figure = Figure(figsize=(3.4 * cols, 2.8 * rows))
    grid = figure.subplots(rows, cols, squeeze=False)
    styles = controller_styles(list(CONTROLLERS))
    data = table.sort_values("r")
    for axes, (title, columns, printed) in zip(grid.ravel(), panels, strict=False):
        for controller, column, values in zip(CONTROLLERS, columns, printed, strict=True):
            colour = styles[controller].get("color")
            axes.plot(data["r"], data[column], marker=".", label=controller, color=colour)
            for value in values:
                style = "--" if len(values) > 1 else "-"
                axes.axhline(value, color=colour, linestyle=style, alpha=0.5, linewidth=1.0)
        axes.axvline(chosen, color="tab:red", linestyle=":", linewidth=1.0)
        axes.set_xscale("log")
        axes.set_title(title, fontsize="small")
        axes.grid(True, alpha=0.3)
    for axes in grid.ravel()[len(panels) :]:
        axes.set_visible(False)
    grid[0, 0].legend(fontsize="x-small")
    figure.suptitle(f"Ours (points) against {r_label}; the paper's value (lines); chosen r (red)")
    figure.tight_layout()
    return save_png(figure, path)
