"""What every figure shares: the controller colours (plot styling as data) and the PNG writer.

Each figure module draws a ``matplotlib.figure.Figure`` with the Agg canvas (no display, no
pyplot state) in a ``*_figure`` function, which tests inspect, and writes it with
:func:`save_png` in a ``plot_*`` function, which the studies and the CLI call.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

DPI = 120
"""Resolution of the written PNGs [dots per inch]."""
CONTROLLER_STYLE: dict[str, dict] = {
    "lqr": {"color": "tab:blue", "label": "LQR"},
    "constant": {"color": "tab:orange", "label": "constant MPC"},
    "dynamic": {"color": "tab:green", "label": "dynamic MPC"},
}
"""Colour and legend label per controller; the same in every panel of every figure."""
EXTRA_COLOURS: tuple[str, ...] = ("tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")
"""Colours of controllers not in :data:`CONTROLLER_STYLE`, in order of appearance."""
COLLISION_LINE = {"linewidth": 1.2, "linestyle": ":", "alpha": 0.9}
"""Vertical line at the time of a run's collision, in the run's colour, on every time panel."""
COLLISION_MARK = {"marker": "X", "markersize": 10, "markeredgecolor": "black", "zorder": 5}
"""Cross on the run's signal at the time of its collision."""


def controller_styles(controllers: list[str]) -> dict[str, dict]:
    """Colour and label of each controller: :data:`CONTROLLER_STYLE`, else the next extra colour."""
    styles: dict[str, dict] = {}
    extra = iter(EXTRA_COLOURS * (1 + len(controllers) // len(EXTRA_COLOURS)))
    for name in controllers:
        styles[name] = CONTROLLER_STYLE.get(name) or {"color": next(extra), "label": name}
    return styles


def note(axes, text: str) -> None:
    """Grey text in the middle of an empty panel (what is missing)."""
    axes.text(0.5, 0.5, text, transform=axes.transAxes, ha="center", va="center", color="0.4")


def save_png(figure: Figure, path: str | Path) -> Path:
    """Write ``figure`` as a PNG to ``path`` (parent folders created) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=DPI, format="png")
    return path


def collision_time(trace: pd.DataFrame) -> tuple[float, str] | None:
    """``(t_s, who)`` of a trace's first collided step (its ``collision`` and
    ``collision_with`` columns), or ``None`` when the run did not collide."""
    if "collision" not in trace.columns or trace.empty:
        return None
    hit = trace["collision"].to_numpy(dtype=bool)
    if not hit.any():
        return None
    first = int(np.argmax(hit))
    who = str(trace["collision_with"].iloc[first]) if "collision_with" in trace.columns else ""
    return float(trace["t_s"].iloc[first]), who or "the target"


def mark_collision(axes, trace: pd.DataFrame, colour: str, column: str | None = None) -> None:
    """Mark the run's collision on a time panel: a vertical line at its time and, with the
    ``column`` drawn there, a cross on that signal labelled "collision with <id>" (else the
    label at the top of the line). Nothing when the run did not collide."""
    collision = collision_time(trace)
    if collision is None:
        return
    t_s, who = collision
    axes.axvline(t_s, color=colour, **COLLISION_LINE)
    text = {"color": colour, "fontsize": 9, "fontweight": "bold"}
    value = trace.loc[trace["t_s"] == t_s, column].iloc[0] if column else None
    if value is None or not np.isfinite(value):
        axes.annotate(
            f"collision with {who}",
            (t_s, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(4, -12),
            textcoords="offset points",
            **text,
        )
        return
    axes.plot([t_s], [value], color=colour, linestyle="none", **COLLISION_MARK)
    axes.annotate(
        f"collision with {who}", (t_s, value), xytext=(6, 6), textcoords="offset points", **text
    )
