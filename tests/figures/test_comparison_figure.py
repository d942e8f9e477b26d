"""The paper Fig. 7/8 layout, checked through its matplotlib objects."""

from __future__ import annotations

import re

import matplotlib.colors as mcolors
import pytest
from matplotlib.legend import Legend

from acc_sumo.figures.comparison import (
    PANELS,
    WEIGHT_STYLE,
    comparison_figure,
    plot_comparison,
)
from acc_sumo.figures.style import CONTROLLER_STYLE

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
    assert [ax.get_xlabel() for ax in panels] == ["", "", "", "time t [s]", "time t [s]"]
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
        (["lqr", "other"], {4: "no dynamic MPC run"}),
        ([], {0: "no successful run", 3: "no successful run", 4: "no dynamic MPC run"}),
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
