"""Controller comparison figure in the layout of the paper's Fig. 7 and Fig. 8.

Five panels over one shared time axis (each with its own time tick labels), every controller's
run overlaid in its own colour: (a) speed ``v_ego`` (and the lead's ``v_lead``, dash-dotted),
(b) acceleration ``a_ego``, (c) inter distance ``gap`` with each run's safe distance ``d_safe``
(dashed), (d) distance error ``dd``, (e) the weights ``Q_d``, ``Q_v``, ``Q_a`` of every MPC run:
fuzzy-scheduled for the ``dynamic`` MPC, constant lines for a constant-weight MPC (one line style
per run). A run that collided is marked on every panel: a vertical line at the time of the
collision and a cross labelled "collision with <id>". The sixth cell of the 3 x 2 grid is the key
(colours, line styles). Drawn from the runs' trace tables alone (README "Outputs"):
:func:`comparison_figure` draws it, :func:`plot_comparison` writes it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from acc_sumo.figures.style import (
    COLLISION_LINE,
    COLLISION_MARK,
    controller_styles,
    mark_collision,
    note,
    save_png,
)

EGO_LINE = {"linewidth": 1.6, "linestyle": "-"}
"""Line of the ego's own signals (``v_ego``, ``a_ego``, ``gap``, ``dd``)."""
LEAD_LINE = {"linewidth": 1.1, "linestyle": "-.", "alpha": 0.85}
"""Line of the lead's speed ``v_lead`` in panel (a), per run when the runs saw different leads."""
SAFE_LINE = {"linewidth": 1.1, "linestyle": "--", "alpha": 0.85}
"""Line of each run's safe distance ``d_safe`` in panel (c)."""
COMMON_LEAD = {"color": "0.35", "linewidth": 1.3, "linestyle": "-.", "label": "lead v_lead"}
"""The lead's speed, drawn once when it is the same in every run."""
WEIGHT_STYLE: dict[str, dict] = {
    "Q_d": {"color": "tab:red", "label": "Q_d (distance)"},
    "Q_v": {"color": "tab:purple", "label": "Q_v (speed)"},
    "Q_a": {"color": "tab:gray", "label": "Q_a (acceleration)"},
}
"""Line colour and label of each MPC weight in panel (e)."""
WEIGHT_RUN_STYLES: tuple[str, ...] = ("-", "--", ":", "-.")
"""Line style of each MPC run's weights in panel (e), in the order of the runs."""
PANELS: dict[str, dict[str, str]] = {
    "speed": {"title": "(a) speed", "ylabel": "speed v [m/s]"},
    "accel": {"title": "(b) acceleration", "ylabel": "acceleration a_ego [m/s²]"},
    "gap": {"title": "(c) inter distance", "ylabel": "distance [m]"},
    "dd": {"title": "(d) distance error", "ylabel": "dd = gap - d_safe [m]"},
    "weights": {"title": "(e) MPC weights", "ylabel": "weight [-]"},
}
"""Title (with the paper's panel letter) and y label, with unit, of each panel."""
SIGNALS: dict[str, str] = {
    "speed": "v_ego_mps",
    "accel": "a_ego_mps2",
    "gap": "gap_m",
    "dd": "dd_m",
}
"""The ego's trace column drawn in each of panels (a)-(d) (where a collision is marked)."""
WEIGHTS = ("Q_d", "Q_v", "Q_a")
"""The MPC's weight columns of a trace."""


def _same_lead(traces: Mapping[str, pd.DataFrame]) -> bool:
    """Whether every run saw the same lead speed at the same times (then it is drawn once)."""
    frames = list(traces.values())
    first = frames[0]
    for other in frames[1:]:
        if len(other) != len(first):
            return False
        if not np.allclose(other["t_s"], first["t_s"]):
            return False
        if not np.allclose(other["v_lead_mps"], first["v_lead_mps"], atol=1e-6, equal_nan=True):
            return False
    return True


def _draw_key(key, styles: dict[str, dict], lead_once: bool) -> None:
    """The sixth grid cell: which colour is which controller, which line is which signal."""
    key.axis("off")
    controllers = [
        key.plot([], [], color=style["color"], linewidth=3.0, label=style["label"])[0]
        for style in styles.values()
    ]
    lead = COMMON_LEAD if lead_once else {"color": "0.2", **LEAD_LINE}
    lines = [
        key.plot([], [], color="0.2", **EGO_LINE, label="ego: v_ego, a_ego, gap, dd")[0],
        key.plot([], [], **{**lead, "label": "lead speed v_lead (a)"})[0],
        key.plot([], [], color="0.2", **SAFE_LINE, label="safe distance d_safe (c), per run")[0],
        key.plot(
            [], [], color="0.2", **COLLISION_LINE, **COLLISION_MARK, label="collision (time, where)"
        )[0],
    ]
    if controllers:
        first = key.legend(
            handles=controllers,
            title="controller",
            loc="upper left",
            fontsize=11,
            title_fontsize=11,
            frameon=False,
        )
        key.add_artist(first)
    # beside the controllers, not below them: five or more controllers would overlap it
    key.legend(
        handles=lines,
        title="line",
        loc="upper left",
        bbox_to_anchor=(0.42, 1.0),
        fontsize=10,
        title_fontsize=11,
        frameon=False,
    )


def plot_comparison(traces: Mapping[str, pd.DataFrame], path: str | Path, title: str = "") -> Path:
    """Paper Fig. 7/8 layout (:func:`comparison_figure`) written as a PNG to ``path`` (parent
    folders created); returns the path."""
    return save_png(comparison_figure(traces, title), path)


def comparison_figure(traces: Mapping[str, pd.DataFrame], title: str = "") -> Figure:
    """Paper Fig. 7/8 layout: panels (a)-(e) with every controller's trace overlaid.

    ``traces`` maps a controller name to its run's trace table; order sets the legend order.
    """
    styles = controller_styles(list(traces))
    figure = Figure(figsize=(12.0, 10.0), layout="constrained")
    axes, key = _panels(figure)
    lead_once = bool(traces) and _same_lead(traces)
    for name, trace in traces.items():
        _draw_run(axes, trace, styles[name]["color"], lead_once)
    if lead_once:
        first = next(iter(traces.values()))
        axes["speed"].plot(first["t_s"], first["v_lead_mps"], **COMMON_LEAD)
    axes["dd"].axhline(0.0, color="0.5", linewidth=0.8)
    _draw_weights(axes["weights"], traces, styles)
    for name, trace in traces.items():
        _mark_collision(axes, trace, styles[name]["color"])
    if not traces:
        for name in ("speed", "accel", "gap", "dd"):
            note(axes[name], "no successful run")
    _label_panels(axes)
    _draw_key(key, styles, lead_once)
    figure.suptitle(title or "Controllers compared (cf. paper Fig. 7-8)", fontsize=13)
    return figure


def _panels(figure: Figure) -> tuple[dict, object]:
    """The five panels of :data:`PANELS` over one shared time axis, and the key's cell."""
    grid = figure.add_gridspec(3, 2)
    speed = figure.add_subplot(grid[0, 0])
    axes = {
        "speed": speed,
        "accel": figure.add_subplot(grid[0, 1], sharex=speed),
        "gap": figure.add_subplot(grid[1, 0], sharex=speed),
        "dd": figure.add_subplot(grid[1, 1], sharex=speed),
        "weights": figure.add_subplot(grid[2, 0], sharex=speed),
    }
    return axes, figure.add_subplot(grid[2, 1])


def _draw_run(axes: dict, trace: pd.DataFrame, colour: str, lead_once: bool) -> None:
    """One controller's signals in panels (a)-(d)."""
    t = trace["t_s"]
    for panel, column in SIGNALS.items():
        axes[panel].plot(t, trace[column], color=colour, **EGO_LINE)
    if not lead_once:
        axes["speed"].plot(t, trace["v_lead_mps"], color=colour, **LEAD_LINE)
    axes["gap"].plot(t, trace["d_safe_m"], color=colour, **SAFE_LINE)


def _mark_collision(axes: dict, trace: pd.DataFrame, colour: str) -> None:
    """On every panel a vertical line at the run's collision; in panels (a)-(d) also a cross
    on its signal labelled "collision with <id>" (:func:`.style.mark_collision`)."""
    for panel, ax in axes.items():
        mark_collision(ax, trace, colour, SIGNALS.get(panel))


def _draw_weights(panel, traces: Mapping[str, pd.DataFrame], styles: dict[str, dict]) -> None:
    """Panel (e): ``Q_d``, ``Q_v``, ``Q_a`` of every run that logs them (the MPCs), a colour
    per weight and a line style per run; a constant-weight MPC's are constant lines, their
    values written on them (:func:`_constant_weights`)."""
    runs = [name for name, trace in traces.items() if set(WEIGHTS) <= set(trace.columns)]
    if not runs:
        note(panel, "no MPC run")
        return
    handles, constants = [], {}
    for name, linestyle in zip(runs, WEIGHT_RUN_STYLES * len(runs), strict=False):
        trace = traces[name]
        for column, style in WEIGHT_STYLE.items():
            panel.plot(trace["t_s"], trace[column], linewidth=1.6, linestyle=linestyle, **style)
        for value, columns in _constant_weights(trace).items():
            constants.setdefault(value, []).append(
                f"{' = '.join(columns)} ({styles[name]['label']})"
            )
        handles.append(
            Line2D([], [], color="0.2", linestyle=linestyle, label=styles[name]["label"])
        )
    t0_s = min(float(traces[name]["t_s"].iloc[0]) for name in runs if len(traces[name]))
    for value, texts in constants.items():
        panel.annotate(
            f"{value:g}: " + "; ".join(texts),
            (t0_s, value),
            xytext=(4, 3),
            textcoords="offset points",
            fontsize=8,
            color="0.2",
        )
    panel.margins(y=0.15)
    colours = [Line2D([], [], linewidth=1.6, **style) for style in WEIGHT_STYLE.values()]
    panel.legend(handles=colours + (handles if len(runs) > 1 else []), loc="best", fontsize=9)


def _constant_weights(trace: pd.DataFrame) -> dict[float, list[str]]:
    """A constant-weight run's weights by value (``{10.0: ["Q_d", "Q_v"], 25.0: ["Q_a"]}``);
    empty when any weight changes (the dynamic MPC) or the trace is empty."""
    values = {column: trace[column].dropna().unique() for column in WEIGHTS}
    if trace.empty or any(len(v) != 1 for v in values.values()):
        return {}
    by_value: dict[float, list[str]] = {}
    for column, value in values.items():
        by_value.setdefault(float(value[0]), []).append(column)
    return by_value


def _label_panels(axes: dict) -> None:
    """Titles, y labels and, on every panel, time tick labels and the time label."""
    for name, ax in axes.items():
        ax.set_title(PANELS[name]["title"], loc="left", fontweight="bold")
        ax.set_ylabel(PANELS[name]["ylabel"])
        ax.set_xlabel("time t [s]")
        ax.tick_params(labelbottom=True)
        ax.grid(True, alpha=0.3)
