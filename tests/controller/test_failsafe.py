"""Fail-safe responses of the ACC to invalid, stale and lost inputs (pure, no SUMO)."""

from __future__ import annotations

import math

import pytest

from acc_sumo.controller import PRESETS, make_controller
from acc_sumo.controller.failsafe import FailSafe
from acc_sumo.signals import Observation, Target


def _obs(t, target=None, v=20.0, a=0.0, ok=True):
    return Observation(t, v, a, 30.0, target, ok)


def test_a_non_finite_host_state_is_refused_and_counted():
    failsafe = FailSafe()
    assert failsafe.screen(_obs(0.0, v=math.nan)) is None
    assert failsafe.counts["invalid_input_steps"] == 1 and failsafe.response == "invalid_input"


def test_a_non_finite_target_is_dropped():
    screened = FailSafe().screen(_obs(0.0, Target(gap_m=math.inf, v_lead_mps=20.0)))
    assert screened is not None and screened.target is None


def test_a_bit_identical_target_becomes_stale_after_its_time():
    failsafe = FailSafe()
    target = Target(gap_m=24.0, v_lead_mps=20.0)
    seen = [failsafe.screen(_obs(0.05 * k, target)).target for k in range(10)]
    assert all(s is not None for s in seen[:6]) and all(s is None for s in seen[6:])
    assert failsafe.counts["stale_measurement_steps"] == 4


def test_a_target_lost_in_the_path_caps_cruise_then_needs_a_confirmed_clear_path():
    failsafe = FailSafe()
    failsafe.screen(_obs(0.0, Target(gap_m=24.0, v_lead_mps=20.0, lateral_m=0.1)))
    caps = [
        failsafe.cruise_cap(_obs(1.0 + 0.1 * k, ok=k >= 40), left_follow=k == 0) for k in range(60)
    ]
    assert caps[0] == -0.5 and caps[29] == -0.5  # slow gently for 3 s
    assert caps[30:49] == [0.0] * 19  # then hold: sensors unhealthy, then clear for < 1 s
    assert math.isinf(caps[50])  # healthy and clear for 1 s: cruise again


def test_a_target_that_drove_out_of_the_path_is_no_loss():
    failsafe = FailSafe()
    failsafe.screen(_obs(0.0, Target(gap_m=24.0, v_lead_mps=20.0, lateral_m=1.6)))
    assert math.isinf(failsafe.cruise_cap(_obs(1.0), left_follow=True))
    assert failsafe.counts["lost_targets"] == 0


@pytest.mark.parametrize("controller", ["lqr", "dynamic"])
def test_the_acc_holds_its_last_command_when_the_host_state_is_nan(controller):
    acc = make_controller(controller, PRESETS["simulation"])
    lead = Target(gap_m=30.0, v_lead_mps=15.0)
    first = acc.step(_obs(0.0, lead))
    assert acc.step(_obs(0.05, lead, v=math.nan, a=math.nan)) == first
    assert acc.counts()["invalid_input_steps"] == 1
