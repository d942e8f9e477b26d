"""Controller comparison figure in the layout of the paper's Fig. 7 and Fig. 8.

Five panels over one shared time axis, every controller's run overlaid in its own colour:
(a) speed ``v_ego`` (and the lead's ``v_lead``, dashed), (b) acceleration ``a_ego``, (c) inter
distance ``gap`` with each run's safe distance ``d_safe`` (dashed), (d) distance error ``dd``,
(e) the fuzzy-scheduled weights ``Q_d``, ``Q_v``, ``Q_a`` of the ``dynamic`` MPC; the sixth cell
of the 3 x 2 grid is the key (colours, line styles). Drawn from the runs' trace tables alone
(README "Outputs"): :func:`comparison_figure` draws it, :func:`plot_comparison` writes it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from acc_sumo.figures.style import controller_styles, note, save_png

EGO_LINE = {"linewidth": 1.6, "linestyle": "-"}
"""Line of the ego's own signals (``v_ego``, ``a_ego``, ``gap``, ``dd``)."""
REFERENCE_LINE = {"linewidth": 1.1, "linestyle": "--", "alpha": 0.85}
"""Line of the reference each run is compared with (``v_lead``, ``d_safe``)."""
COMMON_LEAD = {"color": "0.35", "linewidth": 1.3, "linestyle": "--", "label": "lead v_lead"}
"""The lead's speed, drawn once when it is the same in every run."""
WEIGHT_STYLE: dict[str, dict] = {
    "Q_d": {"color": "tab:red", "label": "Q_d (distance)"},
    "Q_v": {"color": "tab:purple", "label": "Q_v (speed)"},
    "Q_a": {"color": "tab:gray", "label": "Q_a (acceleration)"},
}
"""Line colour and label of each MPC weight in panel (e)."""
WEIGHTS_OF = "dynamic"
"""Controller whose weights panel (e) shows."""
PANELS: dict[str, dict[str, str]] = {
    "speed": {"title": "(a) speed", "ylabel": "speed v [m/s]"},
    "accel": {"title": "(b) acceleration", "ylabel": "acceleration a_ego [m/s²]"},
    "gap": {"title": "(c) inter distance", "ylabel": "distance [m]"},
    "dd": {"title": "(d) distance error", "ylabel": "dd = gap - d_safe [m]"},
    "weights": {"title": f"(e) weights of the {WEIGHTS_OF} MPC", "ylabel": "weight [-]"},
}
"""Title (with the paper's panel letter) and y label, with unit, of each panel."""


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
    lead = COMMON_LEAD if lead_once else {"color": "0.2", **REFERENCE_LINE}
    reference = {"color": "0.2", **REFERENCE_LINE}
    lines = [
        key.plot([], [], color="0.2", **EGO_LINE, label="ego: v_ego, a_ego, gap, dd")[0],
        key.plot([], [], **{**lead, "label": "lead speed v_lead (a)"})[0],
        key.plot([], [], **reference, label="safe distance d_safe (c), per run")[0],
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
    key.legend(handles=lines, title="line", loc="lower left", fontsize=10, frameon=False)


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
    _draw_weights(axes["weights"], traces.get(WEIGHTS_OF))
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
    axes["speed"].plot(t, trace["v_ego_mps"], color=colour, **EGO_LINE)
    if not lead_once:
        axes["speed"].plot(t, trace["v_lead_mps"], color=colour, **REFERENCE_LINE)
    axes["accel"].plot(t, trace["a_ego_mps2"], color=colour, **EGO_LINE)
    axes["gap"].plot(t, trace["gap_m"], color=colour, **EGO_LINE)
    axes["gap"].plot(t, trace["d_safe_m"], color=colour, **REFERENCE_LINE)
    axes["dd"].plot(t, trace["dd_m"], color=colour, **EGO_LINE)


def _draw_weights(panel, trace: pd.DataFrame | None) -> None:
    """Panel (e): the fuzzy-scheduled weights of the :data:`WEIGHTS_OF` run, if there is one."""
    if trace is None or not {"Q_d", "Q_v", "Q_a"} <= set(trace.columns):
        note(panel, f"no {WEIGHTS_OF} MPC run")
        return
    for column, style in WEIGHT_STYLE.items():
        panel.plot(trace["t_s"], trace[column], linewidth=1.6, **style)
    panel.legend(loc="best", fontsize=9)


def _label_panels(axes: dict) -> None:
    """Titles and y labels of :data:`PANELS`; time tick labels on each column's bottom panel."""
    for name, ax in axes.items():
        ax.set_title(PANELS[name]["title"], loc="left", fontweight="bold")
        ax.set_ylabel(PANELS[name]["ylabel"])
        ax.grid(True, alpha=0.3)
    for name in ("speed", "accel", "gap"):
        axes[name].tick_params(labelbottom=False)
    for name in ("dd", "weights"):
        axes[name].set_xlabel("time t [s]")
        axes[name].tick_params(labelbottom=True)
