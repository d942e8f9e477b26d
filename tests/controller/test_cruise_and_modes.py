import math

import pytest

from acc_sumo.controller.acc import AccController, AccParams
from acc_sumo.controller.cruise import CruiseParams, cruise_acceleration_mps2
from acc_sumo.controller.lqr import LqrFollowLaw
from acc_sumo.controller.modes import ModeSwitch, ModeSwitchParams
from acc_sumo.signals import Observation, Target, Timing


def test_cruise_law_is_capped_and_jerk_limited():
    params = CruiseParams()
    first = cruise_acceleration_mps2(params, 15.0, 25.0, 0.0, 0.05)
    assert first == pytest.approx(params.jerk_max_mps3 * 0.05)
    a = 0.0
    for _ in range(100):
        a = cruise_acceleration_mps2(params, 15.0, 25.0, a, 0.05)
    assert a == pytest.approx(params.accel_max_mps2)
    for _ in range(100):
        a = cruise_acceleration_mps2(params, 24.0, 25.0, a, 0.05)
    assert a == pytest.approx(params.speed_gain_per_s * 1.0)
    for _ in range(100):
        a = cruise_acceleration_mps2(params, 40.0, 25.0, a, 0.05)
    assert a == pytest.approx(-params.decel_max_mps2)


def test_mode_switch_enters_at_once_and_releases_after_hold():
    switch = ModeSwitch(ModeSwitchParams(release_s=1.0))
    assert switch.update(0.0, False) == "cruise"
    assert switch.update(0.05, True) == "follow"
    assert switch.update(0.5, False) == "follow"
    assert switch.update(1.0, False) == "follow"
    assert switch.update(1.05, False) == "cruise"


def _obs(t, target, v=20.0):
    return Observation(t_s=t, v_ego_mps=v, a_ego_mps2=0.0, set_speed_mps=25.0, target=target)


def test_acc_uses_lqr_in_follow_and_logs_spacing_terms():
    no_transfer = AccParams(transfer_jerk_mps3=math.inf)  # the law itself, not the transfer
    acc = AccController(LqrFollowLaw(), Timing(0.05), no_transfer)
    acc.step(_obs(0.0, None))
    assert acc.log()["mode"] == "cruise"
    target = Target(gap_m=30.0, v_lead_mps=15.0)
    a_des = acc.step(_obs(0.05, target))
    log = acc.log()
    assert log["mode"] == "follow"
    min_gap = acc.spacing.min_spacing_m
    assert log["d_safe_m"] == pytest.approx(20.0 + 5.0 + min_gap)
    assert log["dd_m"] == pytest.approx(30.0 - (25.0 + min_gap))
    assert log["dv_mps"] == pytest.approx(-5.0)
    k = acc.follow_law.gain
    assert a_des == pytest.approx(-(k[0] * (5.0 - min_gap) + k[1] * -5.0))


def test_production_option_never_accelerates_beyond_the_cruise_law():
    far_fast_lead = Target(gap_m=150.0, v_lead_mps=40.0)
    no_transfer = AccParams(transfer_jerk_mps3=math.inf)  # the first step's law, unramped
    paper = AccController(LqrFollowLaw(), Timing(0.05), no_transfer)
    capped = AccParams(limit_to_set_speed=True, transfer_jerk_mps3=math.inf)
    production = AccController(LqrFollowLaw(), Timing(0.05), capped)
    a_paper = paper.step(_obs(0.0, far_fast_lead, v=25.0))
    a_production = production.step(_obs(0.0, far_fast_lead, v=25.0))
    assert a_paper > 5.0
    assert a_production <= 0.0 + 1e-12


def test_missing_target_is_coasted_during_hold():
    acc = AccController(LqrFollowLaw(), Timing(0.05))
    acc.step(_obs(0.0, Target(gap_m=30.0, v_lead_mps=20.0)))
    acc.step(_obs(0.05, None))
    assert acc.log()["mode"] == "follow"
    assert acc.log()["d_safe_m"] == pytest.approx(20.0 + acc.spacing.min_spacing_m)


def test_standstill_hold_after_stopping_behind_a_standing_target():
    acc = AccController(LqrFollowLaw(), Timing(0.05))
    standing = Target(gap_m=4.5, v_lead_mps=0.0)  # dd > 0: the LQR alone would creep forward
    assert acc.step(_obs(0.0, standing, v=0.0)) > 0.0  # starting from rest: driver resumed
    acc.step(_obs(0.05, standing, v=2.0))
    assert acc.step(_obs(0.10, standing, v=0.0)) <= 0.0  # came to a stop: hold
    assert acc.step(_obs(0.15, standing, v=0.0)) <= 0.0
    moving = Target(gap_m=4.5, v_lead_mps=1.0)
    assert acc.step(_obs(0.20, moving, v=0.0)) > 0.0  # the target pulls away: release


def test_a_mode_switch_is_bumpless_then_the_law_acts_unchanged():
    acc = AccController(LqrFollowLaw(), Timing(0.05))
    law = AccController(LqrFollowLaw(), Timing(0.05), AccParams(transfer_jerk_mps3=math.inf))
    target = Target(gap_m=12.0, v_lead_mps=10.0)  # a close cut-in: the LQR wants to brake hard
    previous = acc.step(_obs(0.0, None))
    law.step(_obs(0.0, None))
    commands, laws = [], []
    for k in range(1, 40):
        commands.append(acc.step(_obs(0.05 * k, target)))
        laws.append(law.step(_obs(0.05 * k, target)))
    steps = [abs(b - a) for a, b in zip([previous, *commands], commands, strict=False)]
    assert max(steps[:5]) <= 25.0 * 0.05 + 1e-9
    assert laws[0] < previous - 2.0  # without the transfer the command jumps
    assert commands[-1] == pytest.approx(laws[-1], abs=0.05)  # then the law, unchanged


def test_the_set_speed_cap_does_not_hold_a_past_braking_demand():
    """The production cap is the speed law's demand now, not the CC output ramped (2.5 m/s^3)
    from the last a_des: ramped, it held the ego braking to a stop after a cut-in braked it
    hard (maneuver ncap_ad_cut_in)."""
    capped = AccParams(limit_to_set_speed=True, transfer_jerk_mps3=math.inf)
    acc = AccController(LqrFollowLaw(), Timing(0.05), capped)
    close = Target(gap_m=12.0, v_lead_mps=15.0)  # beyond the near field: no target jump
    assert acc.step(_obs(0.0, close, v=25.0)) < -5.0
    far_faster = Target(gap_m=120.0, v_lead_mps=30.0)
    a_next = acc.step(_obs(0.05, far_faster, v=20.0))
    assert a_next == pytest.approx(min(1.5, 0.5 * (25.0 - 20.0)))  # the speed law, at once
