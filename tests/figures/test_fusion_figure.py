"""The fusion figure (paper Fig. 10-11), checked through its matplotlib objects."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from acc_sumo.figures.fusion import STYLE, fusion_figure, plot_fusion


@pytest.fixture
def crossing() -> pd.DataFrame:
    """A person crossing 20 m ahead, seen by each source with its own offset."""
    t = np.arange(0.0, 6.0, 0.05)
    columns = {"t_s": t}
    for offset, source in enumerate(STYLE):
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
        lines = axes.get_lines()
        assert [line.get_label() for line in lines] == [s["label"] for s in STYLE.values()]
        for line, source in zip(lines, STYLE, strict=True):
            np.testing.assert_array_equal(line.get_ydata(), crossing[f"{source}_{axis}_m"])
    legend = [text.get_text() for text in lateral.get_legend().get_texts()]
    assert legend == ["truth", "radar (preprocessed)", "camera (preprocessed)", "fused"]
    assert figure.get_suptitle() == "crossing"


def test_plot_fusion_writes_the_png(crossing, tmp_path):
    path = plot_fusion(crossing, tmp_path / "nested" / "fusion.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
