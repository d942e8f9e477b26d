"""The lower-loop step-response figure: overshoot without and with the anti-windup's transit
condition, written PNG."""

from __future__ import annotations

import numpy as np
import pytest

from acc_sumo.figures.lower_loop import (
    AFTER,
    BEFORE,
    CASES,
    lower_step_figure,
    lower_step_responses,
    overshoot,
    plot_lower_step_response,
)


def test_overshoot_of_a_known_signal() -> None:
    t = np.arange(1, 11) * 0.1
    a_des = np.full(10, 2.0)
    a = np.array([0.5, 1.5, 2.4, 2.2, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0])
    assert overshoot(t, a_des, a, 0.0) == pytest.approx(0.2)
    assert overshoot(t, a_des, np.minimum(a, 2.0), 0.0) == 0.0
    # A downward step from +1 to -2 at 0.45 s that dips to -2.3: 0.3 of 3.
    a_des = np.where(t < 0.45, 1.0, -2.0)
    a = np.where(t < 0.45, 1.0, -2.0) + np.where(np.isclose(t, 0.7), -0.3, 0.0)
    assert overshoot(t, a_des, a, 0.45) == pytest.approx(0.1)


def test_before_overshoots_and_after_does_not() -> None:
    drive = CASES[0]
    before = overshoot(*lower_step_responses(drive, BEFORE), drive.step_at_s)
    after = overshoot(*lower_step_responses(drive, AFTER), drive.step_at_s)
    assert before > 0.2 and after < 0.01


def test_figure_has_a_panel_per_case_and_writes_a_png(tmp_path) -> None:
    figure = lower_step_figure()
    visible = [ax for ax in figure.axes if ax.get_visible()]
    assert len(visible) == len(CASES)
    assert all(len(ax.get_lines()) >= 3 for ax in visible)
    path = plot_lower_step_response(tmp_path / "paper" / "lower_step_response.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
