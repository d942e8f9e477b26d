"""Fusion figure (paper Fig. 10-11): radar, camera and fused estimates of one object vs truth.

Drawn from a run's trace table alone (columns ``ref_*``, ``radar_*``, ``camera_*``,
``fused_*`` written by the fused perception).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from acc_sumo.figures.style import save_png

STYLE = {
    "ref": {"color": "black", "linewidth": 2.2, "label": "truth"},
    "radar": {
        "color": "tab:red",
        "marker": ".",
        "linestyle": "none",
        "markersize": 3,
        "label": "radar (preprocessed)",
    },
    "camera": {
        "color": "tab:blue",
        "marker": ".",
        "linestyle": "none",
        "markersize": 3,
        "label": "camera (preprocessed)",
    },
    "fused": {"color": "tab:green", "linewidth": 1.4, "label": "fused"},
}
"""Line style per source (plot styling as data)."""


def plot_fusion(trace: pd.DataFrame, path: str | Path, title: str = "") -> Path:
    """:func:`fusion_figure` written as a PNG to ``path`` (parent folders created)."""
    return save_png(fusion_figure(trace, title), path)


def fusion_figure(trace: pd.DataFrame, title: str = "") -> Figure:
    """Lateral and longitudinal position of the reference object over time, per source."""
    figure = Figure(figsize=(10, 6.5), layout="constrained")
    lateral, longitudinal = figure.subplots(2, 1, sharex=True)
    for source, style in STYLE.items():
        lateral.plot(trace["t_s"], trace[f"{source}_y_m"], **style)
        longitudinal.plot(trace["t_s"], trace[f"{source}_x_m"], **style)
    lateral.set_ylabel("lateral position y [m] (left +)")
    longitudinal.set_ylabel("longitudinal distance x [m]")
    longitudinal.set_xlabel("time t [s]")
    lateral.legend(loc="best", fontsize=8)
    for axes in (lateral, longitudinal):
        axes.grid(alpha=0.3)
    figure.suptitle(title or "Radar, camera and fused target vs truth (cf. paper Fig. 10-11)")
    return figure
