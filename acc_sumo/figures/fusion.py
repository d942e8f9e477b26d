"""Fusion figure (paper Fig. 10-11): radar, camera and fused estimates of one object vs truth.

Drawn from a run's trace table alone (columns ``ref_*``, ``radar_*``, ``camera_*``,
``fused_*`` written by the fused perception), with the gates that decide where each source's
data stop (:class:`FusionGates`, built from the run's sensor settings): the preprocessing gate of
both chains (a detection outside it is dropped) and the fusion rule's region for a radar track
no camera track matches (the paper's Eq. (8) box, or the highway rule's corridor). A collision
is marked on both panels.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from acc_sumo.figures.style import mark_collision, save_png
from acc_sumo.sensors.fusion import FusionParams
from acc_sumo.sensors.perception import make_fusion_rule
from acc_sumo.sensors.settings import SensorSettings

SOURCE_STYLE = {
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
GATE_STYLE = {
    "preprocess": {"color": "0.25", "linestyle": "--", "linewidth": 1.1},
    "fusion": {"color": "tab:orange", "linestyle": ":", "linewidth": 1.6},
}
"""Lines of the preprocessing gate and of the fusion rule's region (both panels)."""
GATE_VIEW_MARGIN = 0.5
"""A gate further than this share of the data's span outside the data is left out of the
view (a 150 m range gate would squash a crossing 20 m ahead); its legend entry stays."""


@dataclass(frozen=True)
class FusionGates:
    """Where a run's perception keeps data, in the vehicle frame (ego front bumper, +x ahead,
    +y left)."""

    long_gate_m: tuple[float, float]
    """Preprocessing gate on x of both chains (``SensorSettings.long_gate_m``): a detection is
    kept only strictly inside."""
    lat_gate_m: tuple[float, float]
    """Preprocessing gate on y of both chains (``SensorSettings.lat_gate_m``)."""
    rule: str
    """The fusion rule (``SensorSettings.fusion_rule``)."""
    keep_long_m: tuple[float, float] | None
    """x range in which the rule keeps a radar track that no camera track matches: Eq. (8)'s
    box for the paper's rule; ``None`` (any range the radar covers) for the highway rule."""
    keep_lat_m: tuple[float, float]
    """y range of the same: Eq. (8)'s box, or the highway rule's corridor."""
    keep_label: str
    """What the rule calls that region (``FusionRule.region_label``)."""

    @classmethod
    def of(cls, sensors: SensorSettings, fusion: FusionParams | None = None) -> FusionGates:
        """The gates of a run with ``sensors`` and the fusion parameters ``fusion`` (default:
        the perception's, ``FusionParams()``)."""
        rule = make_fusion_rule(sensors, fusion)
        keep_long, keep_lat = rule.unmatched_radar_region()
        return cls(
            sensors.long_gate_m,
            sensors.lat_gate_m,
            rule.name,
            keep_long,
            keep_lat,
            rule.region_label,
        )

    def lines(self, axis: str) -> list[tuple[str, tuple[float, ...], str]]:
        """``(kind, values, label)`` of the gate lines on ``axis`` (``"x"`` or ``"y"``)."""
        gate, keep = (
            (self.long_gate_m, self.keep_long_m)
            if axis == "x"
            else (self.lat_gate_m, self.keep_lat_m)
        )
        lines = [("preprocess", gate, f"preprocessing gate {axis} in ({gate[0]:g}, {gate[1]:g}) m")]
        if keep is not None:
            label = (
                f"unmatched radar kept: {self.keep_label} {axis} in ({keep[0]:g}, {keep[1]:g}) m"
            )
            lines.append(("fusion", keep, label))
        return lines


def plot_fusion(
    trace: pd.DataFrame, path: str | Path, title: str = "", gates: FusionGates | None = None
) -> Path:
    """:func:`fusion_figure` written as a PNG to ``path`` (parent folders created)."""
    return save_png(fusion_figure(trace, title, gates), path)


def fusion_figure(trace: pd.DataFrame, title: str = "", gates: FusionGates | None = None) -> Figure:
    """Lateral and longitudinal position of the reference object over time, per source, with
    the run's ``gates`` (:meth:`FusionGates.of` its scenario's sensors) that explain where the
    data stop; ``None`` draws none (a trace does not say which settings made it)."""
    figure = Figure(figsize=(10, 7.0), layout="constrained")
    lateral, longitudinal = figure.subplots(2, 1, sharex=True)
    for source, style in SOURCE_STYLE.items():
        lateral.plot(trace["t_s"], trace[f"{source}_y_m"], **style)
        longitudinal.plot(trace["t_s"], trace[f"{source}_x_m"], **style)
    if gates is not None:
        _draw_gates(lateral, gates.lines("y"))
        _draw_gates(longitudinal, gates.lines("x"))
    lateral.set_ylabel("lateral position y [m] (left +)")
    longitudinal.set_ylabel("longitudinal distance x [m]")
    longitudinal.set_xlabel("time t [s]")
    for axes, column in ((lateral, "ref_y_m"), (longitudinal, "ref_x_m")):
        mark_collision(axes, trace, "tab:red", column)
        axes.legend(loc="best", fontsize=8)
        axes.grid(alpha=0.3)
    lateral.tick_params(labelbottom=True)
    figure.suptitle(title or "Radar, camera and fused target vs truth (cf. paper Fig. 10-11)")
    return figure


def _draw_gates(axes, lines: list[tuple[str, tuple[float, ...], str]]) -> None:
    """Each gate as two horizontal lines (one legend entry), the view kept on the data."""
    low, high = axes.get_ylim()
    margin = GATE_VIEW_MARGIN * (high - low)
    shown = [low, high]
    for kind, values, label in lines:
        for i, value in enumerate(values):
            axes.axhline(value, label=label if i == 0 else None, **GATE_STYLE[kind])
            if low - margin <= value <= high + margin:
                shown.append(value)
    span = max(shown) - min(shown)
    axes.set_ylim(min(shown) - 0.05 * span, max(shown) + 0.05 * span)
