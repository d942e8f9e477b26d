"""The fusion figure (paper Fig. 10-11), checked through its matplotlib objects."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from acc_sumo.figures.fusion import SOURCE_STYLE, FusionGates, fusion_figure, plot_fusion
from acc_sumo.sensors.settings import SensorSettings

PAPER_SENSORS = SensorSettings(long_gate_m=(0.0, 30.0), lat_gate_m=(-3.0, 3.0), fusion_rule="paper")
"""The sensing of the paper's person-crossing experiment (``scenarios/fusion``)."""


@pytest.fixture
def crossing() -> pd.DataFrame:
    """A person crossing 20 m ahead, seen by each source with its own offset."""
    t = np.arange(0.0, 6.0, 0.05)
    columns = {"t_s": t}
    for offset, source in enumerate(SOURCE_STYLE):
        columns[f"{source}_x_m"] = 20.0 - t + 0.1 * offset
        columns[f"{source}_y_m"] = -3.0 + t + 0.05 * offset
    return pd.DataFrame(columns)


def test_two_panels_one_line_per_source_with_units(crossing):
    figure = fusion_figure(crossing, "crossing")
    lateral, longitudinal = figure.axes
    assert lateral.get_ylabel() == "lateral position y [m] (left +)"
    assert longitudinal.get_ylabel() == "longitudinal distance x [m]"
    assert longitudinal.get_xlabel() == "time t [s]"
    for axes, axis in ((lateral, "y"), (longitudinal, "x")):
        lines = axes.get_lines()[: len(SOURCE_STYLE)]  # the gates follow
        assert [line.get_label() for line in lines] == [s["label"] for s in SOURCE_STYLE.values()]
        for line, source in zip(lines, SOURCE_STYLE, strict=True):
            np.testing.assert_array_equal(line.get_ydata(), crossing[f"{source}_{axis}_m"])
    legend = [text.get_text() for text in lateral.get_legend().get_texts()]
    assert legend[:4] == ["truth", "radar (preprocessed)", "camera (preprocessed)", "fused"]
    assert figure.get_suptitle() == "crossing"


def test_plot_fusion_writes_the_png(crossing, tmp_path):
    path = plot_fusion(crossing, tmp_path / "nested" / "fusion.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _gate_values(axes) -> dict[str, list[float]]:
    """Label -> the y values of the horizontal lines of a gate (first line carries the label)."""
    found: dict[str, list[float]] = {}
    label = None
    for line in axes.get_lines()[len(SOURCE_STYLE) :]:
        if not line.get_label().startswith("_"):
            label = line.get_label()
        found.setdefault(label, []).append(float(line.get_ydata()[0]))
    return found


def test_the_gates_that_stop_the_data_are_drawn(crossing):
    figure = fusion_figure(crossing, "crossing", FusionGates.of(PAPER_SENSORS))
    lateral, longitudinal = figure.axes
    assert _gate_values(lateral) == {
        "preprocessing gate y in (-3, 3) m": [-3.0, 3.0],
        "unmatched radar kept: Eq. (8) box y in (-0.8, 0.8) m": [-0.8, 0.8],
    }
    assert _gate_values(longitudinal) == {
        "preprocessing gate x in (0, 30) m": [0.0, 30.0],
        "unmatched radar kept: Eq. (8) box x in (0, 20) m": [0.0, 20.0],
    }
    low, high = lateral.get_ylim()
    assert low < -3.0 and high > 3.0  # the gates the person walks through are in view


def test_the_highway_rules_corridor_and_a_far_gate_out_of_view(crossing):
    figure = fusion_figure(crossing, "crossing", FusionGates.of(SensorSettings()))  # highway
    lateral, longitudinal = figure.axes
    assert _gate_values(lateral) == {
        "preprocessing gate y in (-4, 4) m": [-4.0, 4.0],
        "unmatched radar kept: highway rule corridor y in (-1.6, 1.6) m": [-1.6, 1.6],
    }
    low, high = SensorSettings().long_gate_m
    assert list(_gate_values(longitudinal)) == [f"preprocessing gate x in ({low:g}, {high:g}) m"]
    assert longitudinal.get_ylim()[1] < 0.5 * high  # the data, not the far gate, set the view


def test_a_collision_is_marked_on_both_panels(crossing):
    crossing["collision"] = crossing["t_s"] >= 5.0
    crossing["collision_with"] = np.where(crossing["collision"], "person", "")
    for axes in fusion_figure(crossing).axes:
        assert "collision with person" in [t.get_text() for t in axes.texts]


def test_without_settings_no_gate_is_guessed(crossing):
    for axes in fusion_figure(crossing).axes:
        assert len(axes.get_lines()) == len(SOURCE_STYLE)
