"""Fuzzy weight scheduler figures: membership functions (paper Fig. 3), output surfaces (Fig. 4).

:func:`membership_figure` and :func:`surfaces_figure` draw them (``matplotlib.figure.Figure``, Agg
canvas, no pyplot state); the ``plot_*`` functions write them as PNGs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from acc_sumo.controller.fuzzy import (
    INPUTS,
    OUTPUTS,
    FuzzyParams,
    FuzzyWeightScheduler,
    membership,
    set_shapes,
)
from acc_sumo.figures.style import save_png

AXIS_LABELS: dict[str, str] = {
    "dd": "dd [m]",
    "dv": "dv [m/s]",
    "w_d": "w_d [-]",
    "w_v": "w_v [-]",
    "w_a": "w_a [-]",
}
"""Axis label of each fuzzy variable, with its unit."""
TITLES: dict[str, str] = {
    "dd": "distance error dd",
    "dv": "relative speed dv",
    "w_d": "weight factor w_d",
    "w_v": "weight factor w_v",
    "w_a": "weight factor w_a",
}
"""Panel title of each fuzzy variable."""
SURFACE_VIEW: tuple[float, float] = (28.0, -60.0)
"""``(elevation, azimuth)`` [deg] of every output surface, the same for all three so their
axes read alike (``dd`` increasing to the right, ``dv`` away from the viewer; matplotlib's and
MATLAB's default orientation): the rise of ``w_d`` towards negative ``dd`` and of ``w_a`` towards
positive ``dv`` are both in view."""
SET_COLOURS: tuple[str, ...] = ("#1f77b4", "#2ca02c", "#7f7f7f", "#ff7f0e", "#d62728")
"""Line colour of the sets of a variable, from the most negative/tiny to the most positive/large."""


def _label_position(kind: str, p: tuple[float, ...], lo: float, hi: float) -> float:
    """Where a set's name goes on the x axis: the triangle's peak, or inside the sigmoid's end."""
    if kind == "tri":
        return p[1]
    centre, slope = p
    end = lo if slope < 0 else hi
    return 0.5 * (centre + end)


def plot_membership_functions(path: str | Path, params: FuzzyParams | None = None) -> Path:
    """:func:`membership_figure` written as a PNG to ``path`` (parent folders created)."""
    return save_png(membership_figure(params), path)


def membership_figure(params: FuzzyParams | None = None) -> Figure:
    """Paper Fig. 3: the sets of ``dd``, ``dv`` (top) and ``w_d``, ``w_v``, ``w_a`` (bottom)."""
    params = params or FuzzyParams()
    fig = Figure(figsize=(12.0, 6.8), layout="constrained")
    grid = fig.add_gridspec(2, 6)
    slots = [grid[0, 0:3], grid[0, 3:6], grid[1, 0:2], grid[1, 2:4], grid[1, 4:6]]
    for slot, variable in zip(slots, INPUTS + OUTPUTS, strict=True):
        ax = fig.add_subplot(slot)
        lo, hi = params.universe(variable)
        x = np.linspace(lo, hi, 601)
        mu = membership(variable, x, params)
        shapes = set_shapes(variable, params)
        # Five input sets use every colour; the four output sets skip the middle (grey) one.
        colours = SET_COLOURS if len(shapes) == 5 else tuple(SET_COLOURS[i] for i in (0, 1, 3, 4))
        for (label, kind, p), colour in zip(shapes, colours, strict=True):
            ax.plot(x, mu[label], color=colour, linewidth=2.0)
            ax.text(
                _label_position(kind, p, lo, hi),
                1.04,
                label,
                color=colour,
                ha="center",
                va="bottom",
                fontsize=11,
                fontweight="bold",
            )
        ax.set_xlim(lo, hi)
        ax.set_ylim(0.0, 1.18)
        ax.set_yticks([0.0, 0.25, 0.5, 0.75, 1.0])
        ax.set_xlabel(AXIS_LABELS[variable])
        ax.set_ylabel("membership [-]")
        ax.set_title(TITLES[variable])
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fuzzy weight scheduler: membership functions (cf. paper Fig. 3)")
    return fig


def plot_output_surfaces(
    path: str | Path, params: FuzzyParams | None = None, grid: int = 61
) -> Path:
    """:func:`surfaces_figure` written as a PNG to ``path`` (parent folders created)."""
    return save_png(surfaces_figure(params, grid), path)


def surfaces_figure(params: FuzzyParams | None = None, grid: int = 61) -> Figure:
    """Paper Fig. 4: ``w_d``, ``w_v``, ``w_a`` over ``(dd, dv)`` as 3-D surfaces.

    ``grid`` points per input axis.
    """
    params = params or FuzzyParams()
    if grid < 2:
        raise ValueError(f"grid must be >= 2: {grid}")
    scheduler = FuzzyWeightScheduler(params)
    dd = np.linspace(*params.universe("dd"), grid)
    dv = np.linspace(*params.universe("dv"), grid)
    dd_mesh, dv_mesh = np.meshgrid(dd, dv)
    surfaces = scheduler.weights_grid(dd_mesh, dv_mesh)
    fig = Figure(figsize=(15.0, 5.4))
    for j, (variable, surface) in enumerate(zip(OUTPUTS, surfaces, strict=True)):
        ax = fig.add_subplot(1, 3, j + 1, projection="3d")
        lo, hi = params.universe(variable)
        ax.plot_surface(
            dd_mesh,
            dv_mesh,
            surface,
            cmap="viridis",
            vmin=lo,
            vmax=hi,
            rstride=1,
            cstride=1,
            linewidth=0.0,
            antialiased=True,
        )
        ax.set_zlim(lo, hi)
        ax.set_xticks(np.linspace(dd[0], dd[-1], 5))
        ax.set_yticks(np.linspace(dv[0], dv[-1], 5))
        ax.set_xlabel(AXIS_LABELS["dd"], labelpad=6)
        ax.set_ylabel(AXIS_LABELS["dv"], labelpad=6)
        ax.set_zlabel(AXIS_LABELS[variable], labelpad=6)
        ax.set_title(variable, fontsize=13, pad=0)
        ax.view_init(*SURFACE_VIEW)
        ax.set_box_aspect(None, zoom=0.88)
    fig.suptitle("Fuzzy weight scheduler: output surfaces (cf. paper Fig. 4)")
    fig.subplots_adjust(left=0.03, right=0.99, bottom=0.03, top=0.93, wspace=0.12)
    return fig
