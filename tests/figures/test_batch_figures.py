"""Batch figures, checked through their matplotlib objects (drawn from a results table)."""

from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd

from acc_sumo.figures.batch import (
    DISTRIBUTION_METRICS,
    distributions_figure,
    metric_label,
    parameter_figure,
    plot_against_parameter,
    plot_distributions,
)
from acc_sumo.figures.style import CONTROLLER_STYLE

SPEED = "param.vehicles[0].speed_mps"


def test_metric_labels_carry_the_unit():
    assert metric_label("min_gap_m") == "min inter distance [m]"
    assert metric_label("no_such_metric") == "no_such_metric"


def test_distributions_one_box_per_controller_and_counts(batch_results):
    figure = distributions_figure(batch_results)
    assert len(figure.axes) == 4
    assert [axes.get_title(loc="left") for axes in figure.axes] == list(DISTRIBUTION_METRICS)
    assert [axes.get_ylabel() for axes in figure.axes] == [
        metric_label(m) for m in DISTRIBUTION_METRICS
    ]
    gap, ttc = figure.axes[0], figure.axes[1]
    ticks = [text.get_text() for text in gap.get_xticklabels()]
    # lqr lost its failed run; min_ttc_s is missing above 15 m/s (2 of 8 runs per controller).
    assert ticks == ["LQR\n(n = 7)", "constant MPC\n(n = 8)", "dynamic MPC\n(n = 8)"]
    ttc_ticks = [text.get_text() for text in ttc.get_xticklabels()]
    assert ttc_ticks == ["LQR\n(n = 5)", "constant MPC\n(n = 6)", "dynamic MPC\n(n = 6)"]
    dots = gap.collections
    assert [len(d.get_offsets()) for d in dots] == [7, 8, 8]
    expected = [mcolors.to_rgba(CONTROLLER_STYLE[c]["color"], 0.7) for c in CONTROLLER_STYLE]
    assert [tuple(d.get_facecolor()[0]) for d in dots] == expected
    assert figure.get_suptitle() == "Batch: distributions over 23 ok runs of 24"


def test_distributions_without_a_metric_say_so(batch_results):
    figure = distributions_figure(batch_results.drop(columns=["max_abs_jerk_mps3"]))
    assert [text.get_text() for text in figure.axes[3].texts] == ["no max_abs_jerk_mps3 values"]


def test_parameter_scatter_one_series_per_controller(batch_results):
    figure = parameter_figure(batch_results, SPEED, "min_gap_m")
    (axes,) = figure.axes
    assert axes.get_xlabel() == "vehicles[0].speed_mps"
    assert axes.get_ylabel() == "min inter distance [m]"
    legend = [text.get_text() for text in axes.get_legend().get_texts()]
    assert legend == ["LQR", "constant MPC", "dynamic MPC"]
    assert [len(c.get_offsets()) for c in axes.collections] == [7, 8, 8]
    medians = axes.get_lines()  # a grid of 4 speeds: each controller's medians joined
    assert len(medians) == 3
    ok = batch_results[batch_results["status"] == "ok"]
    dynamic = ok[ok["controller"] == "dynamic"].groupby(SPEED)["min_gap_m"].median()
    np.testing.assert_allclose(medians[2].get_ydata(), dynamic.to_numpy())


def test_parameter_scatter_draws_zero_when_values_cross_it(batch_results):
    shifted = batch_results.assign(min_gap_m=batch_results["min_gap_m"] - 7.0)
    (axes,) = parameter_figure(shifted, SPEED, "min_gap_m").axes
    assert len(axes.get_lines()) == 4  # medians + the zero line
    assert list(axes.get_lines()[3].get_ydata()) == [0.0, 0.0]


def test_parameter_scatter_without_values_says_so():
    empty = pd.DataFrame({"controller": ["lqr"], "status": ["failed"], SPEED: [1.0]})
    (axes,) = parameter_figure(empty, SPEED, "min_gap_m").axes
    assert axes.get_legend() is None
    assert [t.get_text() for t in axes.texts] == [
        "no ok run with both vehicles[0].speed_mps and min_gap_m"
    ]


def test_plots_write_pngs(batch_results, tmp_path):
    for path in (
        plot_distributions(batch_results, tmp_path / "a" / "distributions.png"),
        plot_against_parameter(batch_results, SPEED, "min_gap_m", tmp_path / "b" / "gap.png"),
    ):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
