"""Batch figures, checked through their matplotlib objects (drawn from a results table)."""

from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd
import pytest

from acc_sumo.figures.batch import (
    COLLISION_STYLE,
    DISTRIBUTION_METRICS,
    distributions_figure,
    metric_label,
    parameter_figure,
    plot_against_parameter,
    plot_distributions,
)
from acc_sumo.figures.labels import grid_parameters, parameter_label, unit_of
from acc_sumo.figures.style import CONTROLLER_STYLE

SPEED = "param.vehicles[0].speed_mps"
GAP = "param.vehicles[0].gap_m"
RED = mcolors.to_rgba(COLLISION_STYLE["color"])


def without_grid(results: pd.DataFrame) -> pd.DataFrame:
    """The same runs as a sweep without a ``[grid]`` (every run at grid point 0)."""
    return results.drop(columns=[SPEED]).assign(**{"param.grid_index": 0})


def with_collisions(results: pd.DataFrame) -> pd.DataFrame:
    """Six LQR runs collide (their min gap at 0 m, as a batch of the braking sweep had)."""
    hit = (results["controller"] == "lqr") & (results["status"] == "ok")
    hit &= results.index.isin(results[hit].index[:6])
    return results.assign(collision=hit, min_gap_m=results["min_gap_m"].where(~hit, 0.0))


def test_metric_labels_carry_the_unit():
    assert metric_label("min_gap_m") == "min inter distance [m]"
    assert metric_label("no_such_metric") == "no_such_metric"


def test_parameter_labels_are_words_with_a_unit():
    assert parameter_label(SPEED) == "vehicle 0: speed [m/s]"
    assert (
        parameter_label("param.vehicles[0].lane_changes[0].duration_s")
        == "vehicle 0, lane change 0: duration [s]"
    )
    assert parameter_label("param.sensors.radar.detection_probability") == (
        "sensors, radar: detection probability [-]"
    )
    assert unit_of("max_decel_mps2") == "m/s^2" and unit_of("gap_m") == "m"


def test_grid_parameters_are_those_set_per_grid_point(batch_results):
    assert grid_parameters(batch_results) == [SPEED]  # the random gap varies within a point


def test_distributions_without_a_grid_one_box_per_controller(batch_results):
    figure = distributions_figure(without_grid(batch_results))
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


def test_distributions_title_says_finished_not_ok(batch_results):
    title = distributions_figure(batch_results).get_suptitle()
    assert title == "Batch: distributions over 23 finished runs of 24 (0 collided)"


def test_distributions_one_box_per_grid_value(batch_results):
    gap = distributions_figure(batch_results).axes[0]
    ticks = [text.get_text() for text in gap.get_xticklabels()]
    others = ["11\nn=2", "13\nn=2", "15\nn=2", "17\nn=2"]  # constant MPC, then dynamic
    assert ticks == ["11\nn=1", *others[1:], *others, *others]  # the LQR's failed run at 11
    assert len(gap.get_xticks()) == 12  # 3 controllers x 4 speeds
    assert gap.get_xlabel() == "vehicle 0: speed [m/s]"
    assert [len(d.get_offsets()) for d in gap.collections] == [1] + [2] * 11


def test_collisions_are_marked_and_counted(batch_results):
    figure = distributions_figure(with_collisions(without_grid(batch_results)))
    gap = figure.axes[0]
    crosses = [c for c in gap.collections if tuple(c.get_facecolor()[0]) == RED]
    assert [len(c.get_offsets()) for c in crosses] == [6]
    np.testing.assert_array_equal(crosses[0].get_offsets()[:, 1], np.zeros(6))
    assert len(gap.collections[0].get_offsets()) == 1  # the LQR's other finished run, a dot
    (legend,) = figure.legends
    texts = [text.get_text() for text in legend.get_texts()]
    assert texts[-1] == ("collided: 6 of 23 finished runs (LQR 6, constant MPC 0, dynamic MPC 0)")
    assert figure.get_suptitle().endswith("(6 collided)")


def test_distributions_without_a_metric_say_so(batch_results):
    figure = distributions_figure(batch_results.drop(columns=["max_abs_jerk_mps3"]))
    assert [text.get_text() for text in figure.axes[3].texts] == ["no max_abs_jerk_mps3 values"]


def test_grid_parameter_medians_are_joined_in_the_order_of_the_values(batch_results):
    figure = parameter_figure(batch_results.iloc[::-1], SPEED, "min_gap_m")  # rows reversed
    (axes,) = figure.axes
    assert axes.get_xlabel() == "vehicle 0: speed [m/s]\n(sweep key vehicles[0].speed_mps)"
    assert axes.get_ylabel() == "min inter distance [m]"
    legend = [text.get_text() for text in axes.get_legend().get_texts()]
    assert legend == ["LQR", "constant MPC", "dynamic MPC"]
    assert [len(c.get_offsets()) for c in axes.collections] == [7, 8, 8]
    medians = axes.get_lines()  # a grid of 4 speeds: each controller's medians joined
    assert len(medians) == 3
    for line in medians:
        assert list(line.get_xdata()) == [11.0, 13.0, 15.0, 17.0]
    ok = batch_results[batch_results["status"] == "ok"]
    dynamic = ok[ok["controller"] == "dynamic"].groupby(SPEED)["min_gap_m"].median()
    np.testing.assert_allclose(medians[2].get_ydata(), dynamic.to_numpy())


def test_a_random_parameter_is_not_joined(batch_results):
    """Two draws of the gap: a line through them would show a dependence that is not there."""
    (axes,) = parameter_figure(batch_results, GAP, "min_gap_m").axes
    assert axes.get_lines() == []
    assert axes.get_xlabel().startswith("vehicle 0: gap [m]")


def test_parameter_scatter_marks_collisions(batch_results):
    (axes,) = parameter_figure(with_collisions(batch_results), SPEED, "min_gap_m").axes
    legend = [text.get_text() for text in axes.get_legend().get_texts()]
    assert "LQR: collided (6)" in legend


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
        "no finished run with both vehicles[0].speed_mps and min_gap_m"
    ]


@pytest.mark.parametrize("grid", [True, False], ids=["grid", "no-grid"])
def test_plots_write_pngs(batch_results, tmp_path, grid):
    results = batch_results if grid else without_grid(batch_results)
    for path in (
        plot_distributions(results, tmp_path / "a" / "distributions.png"),
        plot_against_parameter(batch_results, SPEED, "min_gap_m", tmp_path / "b" / "gap.png"),
    ):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
