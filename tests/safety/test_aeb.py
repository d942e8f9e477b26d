"""The staged AEB: FCW, partial and full braking by time to collision."""

from __future__ import annotations

import math

import pytest

from acc_sumo.safety import AebParams, AebStage, EmergencyBraking


@pytest.mark.parametrize(
    "gap_m, closing_mps, stage, command",
    [
        (100.0, 10.0, AebStage.OFF, 0.5),
        (25.0, 10.0, AebStage.FCW, 0.5),
        (15.0, 10.0, AebStage.PARTIAL, -4.0),
        (8.0, 10.0, AebStage.FULL, -9.0),
        (8.0, -1.0, AebStage.OFF, 0.5),
    ],
)
def test_stage_by_time_to_collision(gap_m, closing_mps, stage, command):
    aeb = EmergencyBraking()
    assert aeb.command(1.0, 0.5, gap_m, closing_mps, 20.0) == pytest.approx(command)
    assert aeb.stage == stage


def test_the_aeb_never_raises_a_lower_acc_command():
    assert EmergencyBraking().command(0.0, -9.5, 15.0, 10.0, 20.0) == -9.5


def test_activations_count_episodes_and_fcw_time_is_the_first_warning():
    aeb = EmergencyBraking()
    ttcs = [3.0, 2.5, 1.5, 1.2, 3.0, 3.5, 1.4]
    for k, ttc in enumerate(ttcs):
        aeb.command(0.1 * k, 0.0, ttc * 10.0, 10.0, 20.0)
    assert aeb.counts()["aeb_activations"] == 2
    assert aeb.counts()["fcw_time_s"] == pytest.approx(0.1)


def test_a_stage_holds_until_the_ttc_is_clear_by_the_margin():
    aeb = EmergencyBraking(AebParams())
    aeb.command(0.0, 0.0, 15.0, 10.0, 20.0)  # 1.5 s: partial
    aeb.command(0.1, 0.0, 19.0, 10.0, 20.0)  # 1.9 s < 1.6 + 0.5: still partial
    assert aeb.stage == AebStage.PARTIAL
    aeb.command(0.2, 0.0, 22.0, 10.0, 20.0)  # 2.2 s: FCW only
    assert aeb.stage == AebStage.FCW


def test_no_target_means_no_stage():
    aeb = EmergencyBraking()
    assert aeb.command(0.0, 1.0, math.inf, 0.0, 20.0) == 1.0 and aeb.stage == AebStage.OFF
