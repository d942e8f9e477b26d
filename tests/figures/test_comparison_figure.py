"""The paper Fig. 7/8 layout, checked through its matplotlib objects."""

from __future__ import annotations

import re

import matplotlib.colors as mcolors
import numpy as np
import pytest
from matplotlib.legend import Legend

from acc_sumo.figures.comparison import (
    PANELS,
    WEIGHT_STYLE,
    comparison_figure,
    plot_comparison,
)
from acc_sumo.figures.style import COLLISION_LINE, CONTROLLER_STYLE

UNIT = re.compile(r"\[[^\]]+\]")
"""A unit in square brackets, e.g. ``[m/s]``."""


def _legends(axes) -> list[Legend]:
    return [child for child in axes.get_children() if isinstance(child, Legend)]


def _entries(legend: Legend) -> list[str]:
    return [text.get_text() for text in legend.get_texts()]


def _colours(axes) -> list[str]:
    return [mcolors.to_hex(line.get_color()) for line in axes.get_lines()]


def test_five_panels_with_the_papers_titles_and_units(traces):
    figure = comparison_figure(traces, "a title")
    panels, key = figure.axes[:5], figure.axes[5]
    assert len(figure.axes) == 6
    assert [ax.get_title(loc="left") for ax in panels] == [p["title"] for p in PANELS.values()]
    assert [ax.get_ylabel() for ax in panels] == [p["ylabel"] for p in PANELS.values()]
    assert all(UNIT.search(ax.get_ylabel()) for ax in panels)
    assert [ax.get_xlabel() for ax in panels] == ["time t [s]"] * 5
    assert not key.axison  # the key cell holds legends only
    assert figure.get_suptitle() == "a title"


def test_one_line_per_controller_in_its_colour(traces):
    figure = comparison_figure(traces)
    speed, accel, gap, dd, _ = figure.axes[:5]
    colours = [mcolors.to_hex(CONTROLLER_STYLE[name]["color"]) for name in traces]
    assert _colours(accel) == colours
    assert _colours(speed)[:3] == colours and len(speed.get_lines()) == 4  # + the common lead
    assert speed.get_lines()[3].get_label() == "lead v_lead"
    assert _colours(gap) == [c for c in colours for _ in ("gap", "d_safe")]
    assert _colours(dd)[:3] == colours and len(dd.get_lines()) == 4  # + the zero line
    assert list(accel.get_lines()[2].get_ydata()) == list(traces["dynamic"]["a_ego_mps2"])


def test_key_and_weights_legends(traces):
    figure = comparison_figure(traces)
    weights, key = figure.axes[4], figure.axes[5]
    assert _entries(weights.get_legend()) == [s["label"] for s in WEIGHT_STYLE.values()]
    controllers, lines = _legends(key)
    assert controllers.get_title().get_text() == "controller"
    assert _entries(controllers) == ["LQR", "constant MPC", "dynamic MPC"]
    assert _entries(lines)[0].startswith("ego")


def test_a_lead_that_differs_per_run_is_drawn_per_run(traces, follow_trace):
    traces["lqr"] = follow_trace(21.0, lead_mps=18.0)
    speed = comparison_figure(traces).axes[0]
    assert len(speed.get_lines()) == 6  # v_ego and v_lead of each run
    assert "lead v_lead" not in [line.get_label() for line in speed.get_lines()]


@pytest.mark.parametrize(
    ("names", "notes"),
    [
        (["lqr", "other"], {4: "no MPC run"}),
        ([], {0: "no successful run", 3: "no successful run", 4: "no MPC run"}),
    ],
    ids=["no-dynamic", "no-run"],
)
def test_missing_runs_are_noted_in_their_panels(traces, names, notes):
    figure = comparison_figure({name: traces["lqr"] for name in names})
    for index, text in notes.items():
        assert [t.get_text() for t in figure.axes[index].texts] == [text]
    if names:
        key = figure.axes[5]
        assert _entries(_legends(key)[0]) == ["LQR", "other"]


def test_plot_comparison_writes_the_png(traces, tmp_path):
    path = plot_comparison(traces, tmp_path / "nested" / "comparison.png")
    assert path == tmp_path / "nested" / "comparison.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_every_panel_has_its_time_tick_labels(traces):
    figure = comparison_figure(traces)
    figure.canvas.draw()
    for ax in figure.axes[:5]:
        labels = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
        assert labels, ax.get_title(loc="left")


def test_lead_speed_and_safe_distance_have_their_own_line_styles(traces, follow_trace):
    for runs in (traces, {**traces, "lqr": follow_trace(21.0, lead_mps=18.0)}):
        figure = comparison_figure(runs)
        _, lines = _legends(figure.axes[5])
        pairs = zip(lines.get_texts(), lines.legend_handles, strict=True)
        styles = {text.get_text(): handle.get_linestyle() for text, handle in pairs}
        lead = styles["lead speed v_lead (a)"]
        safe = styles["safe distance d_safe (c), per run"]
        assert lead != safe
        assert lead != styles["ego: v_ego, a_ego, gap, dd"]
        speed, gap = figure.axes[0], figure.axes[2]
        assert {line.get_linestyle() for line in gap.get_lines()[1::2]} == {safe}
        assert lead in {line.get_linestyle() for line in speed.get_lines()}


def test_a_collision_is_marked_on_every_time_panel(traces):
    lqr = traces["lqr"]
    lqr["collision"] = lqr["t_s"] >= 12.0
    lqr["collision_with"] = np.where(lqr["collision"], "cutin", "")
    figure = comparison_figure(traces)
    lqr_colour = mcolors.to_hex(CONTROLLER_STYLE["lqr"]["color"])
    for index, ax in enumerate(figure.axes[:5]):
        verticals = [
            line
            for line in ax.get_lines()
            if line.get_linestyle() == COLLISION_LINE["linestyle"]
            and list(line.get_xdata()) == [12.0, 12.0]
        ]
        assert [mcolors.to_hex(line.get_color()) for line in verticals] == [lqr_colour], index
        if index < 4:
            assert "collision with cutin" in [t.get_text() for t in ax.texts], index


def test_constant_weight_runs_are_drawn_in_panel_e(follow_trace):
    """Fig. 12 compares two constant-weight MPCs: their weights are constant lines."""
    low, high = follow_trace(21.0), follow_trace(22.0)
    low["Q_d"], low["Q_v"], low["Q_a"] = 10.0, 10.0, 10.0
    high["Q_d"], high["Q_v"], high["Q_a"] = 10.0, 10.0, 25.0
    figure = comparison_figure({"constant [10,10,10]": low, "constant [10,10,25]": high})
    weights = figure.axes[4]
    assert weights.texts, "panel (e) is empty"
    assert len(weights.get_lines()) == 6  # three weights of each run
    assert {tuple(np.unique(line.get_ydata())) for line in weights.get_lines()} == {
        (10.0,),
        (25.0,),
    }
    texts = [t.get_text() for t in weights.texts]
    assert "25: Q_a (constant [10,10,25])" in texts
    assert "10: Q_d = Q_v = Q_a (constant [10,10,10]); Q_d = Q_v (constant [10,10,25])" in texts
    entries = _entries(weights.get_legend())
    assert entries[-2:] == ["constant [10,10,10]", "constant [10,10,25]"]
