"""Fuzzy scheduler figures (paper Fig. 3 and 4), checked through their matplotlib objects."""

from __future__ import annotations

import pytest
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from acc_sumo.controller.fuzzy import INPUTS, OUTPUTS, FuzzyParams, set_shapes
from acc_sumo.figures.fuzzy import (
    AXIS_LABELS,
    TITLES,
    membership_figure,
    plot_membership_functions,
    plot_output_surfaces,
    surfaces_figure,
)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_membership_panels_one_line_per_set():
    figure = membership_figure()
    variables = INPUTS + OUTPUTS
    assert len(figure.axes) == len(variables) == 5
    params = FuzzyParams()
    for axes, variable in zip(figure.axes, variables, strict=True):
        assert axes.get_title() == TITLES[variable]
        assert axes.get_xlabel() == AXIS_LABELS[variable]
        assert axes.get_ylabel() == "membership [-]"
        assert axes.get_xlim() == params.universe(variable)
        names = [label for label, _, _ in set_shapes(variable, params)]
        assert len(axes.get_lines()) == len(names)
        assert [text.get_text() for text in axes.texts] == names
        for line in axes.get_lines():
            assert line.get_ydata().min() >= 0.0 and line.get_ydata().max() <= 1.0


def test_surfaces_one_3d_panel_per_output():
    figure = surfaces_figure(grid=11)
    assert [axes.get_title() for axes in figure.axes] == list(OUTPUTS)
    for axes, variable in zip(figure.axes, OUTPUTS, strict=True):
        assert axes.name == "3d"
        assert axes.get_xlabel() == AXIS_LABELS["dd"]
        assert axes.get_ylabel() == AXIS_LABELS["dv"]
        assert axes.get_zlabel() == AXIS_LABELS[variable]
        assert axes.get_zlim() == pytest.approx(FuzzyParams().universe(variable))
        surfaces = [c for c in axes.collections if isinstance(c, Poly3DCollection)]
        assert len(surfaces) == 1


def test_surface_grid_must_have_two_points():
    with pytest.raises(ValueError, match="grid"):
        surfaces_figure(grid=1)


@pytest.mark.parametrize(
    ("plot", "kwargs"),
    [(plot_membership_functions, {}), (plot_output_surfaces, {"grid": 11})],
    ids=["membership", "surfaces"],
)
def test_writes_a_png(tmp_path, plot, kwargs):
    target = tmp_path / "nested" / "figure.png"
    path = plot(target, **kwargs)
    assert path == target
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    width = int.from_bytes(data[16:20], "big")
    height = int.from_bytes(data[20:24], "big")
    assert width >= 800 and height >= 400, (width, height)


def test_the_three_surfaces_share_one_orientation():
    figure = surfaces_figure(grid=5)
    views = {(axes.elev, axes.azim, axes.roll) for axes in figure.axes}
    assert len(views) == 1, views
    for axes in figure.axes:  # dd increases to the right, dv away from the viewer, alike
        assert axes.get_xlim()[0] < axes.get_xlim()[1] and axes.get_ylim()[0] < axes.get_ylim()[1]
