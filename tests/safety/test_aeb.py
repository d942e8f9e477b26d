"""The staged AEB: FCW, partial and full braking by enhanced TTC and required deceleration."""

from __future__ import annotations

import math

import pytest

from acc_sumo.checks import ParameterError
from acc_sumo.safety import (
    AebInput,
    AebParams,
    AebStage,
    EmergencyBraking,
    enhanced_ttc_s,
    required_decel_mps2,
)

NO_LATENCY = AebParams(latency_s=0.0)


def _steady(gap_m: float, v_lead_mps: float, a_lead_mps2: float = 0.0) -> AebInput:
    return AebInput(gap_m, v_lead_mps, a_lead_mps2)


# --- enhanced TTC: the closed-form contact times -------------------------------------------


def test_enhanced_ttc_of_a_steady_lead_is_gap_over_closing_speed():
    assert enhanced_ttc_s(20.0, 20.0, 0.0, 10.0, 0.0) == pytest.approx(2.0)


def test_enhanced_ttc_of_a_lead_braking_at_constant_deceleration_before_it_stops():
    """Equal speeds, the lead brakes at b: gap(t) = d - b t^2 / 2, contact at sqrt(2 d / b)
    while the lead still moves (sqrt(2 * 12 / 6) = 2 s < 13.89 / 6 = 2.31 s)."""
    assert enhanced_ttc_s(12.0, 13.89, 0.0, 13.89, -6.0) == pytest.approx(2.0)


def test_enhanced_ttc_after_the_lead_has_stopped():
    """Lead at 10 m/s brakes at 5 m/s^2: stops after 2 s and 10 m. The ego at 10 m/s with 30 m:
    contact when 10 t = 30 + 10, t = 4 s (the lead stopped, not still decelerating)."""
    assert enhanced_ttc_s(30.0, 10.0, 0.0, 10.0, -5.0) == pytest.approx(4.0)
    # without the stop the quadratic would give sqrt(2 * 30 / 5) = 3.46 s
    assert enhanced_ttc_s(30.0, 10.0, 0.0, 10.0, -5.0) > math.sqrt(12.0) + 0.1


def test_enhanced_ttc_with_both_accelerations():
    """gap(t) = d + (v_l - v_e) t + (a_l - a_e) t^2 / 2 = 50 - 5 t - t^2: t = 5 s."""
    assert enhanced_ttc_s(50.0, 20.0, 1.0, 15.0, -1.0) == pytest.approx(5.0)


def test_enhanced_ttc_is_infinite_when_the_ego_stops_first():
    # ego stops in 10^2 / (2 * 5) = 10 m < 20 m to a stopped car
    assert math.isinf(enhanced_ttc_s(20.0, 10.0, -5.0, 0.0, 0.0))
    assert math.isinf(enhanced_ttc_s(20.0, 10.0, 0.0, 12.0, 0.0))
    assert enhanced_ttc_s(0.0, 10.0, 0.0, 12.0, 0.0) == 0.0


# --- required deceleration ----------------------------------------------------------------


def test_required_deceleration_to_a_stopped_car_is_v_squared_over_twice_the_room():
    assert required_decel_mps2(51.0, 20.0, 0.0, 0.0, margin_m=1.0) == pytest.approx(4.0)


def test_required_deceleration_to_a_slower_steady_lead():
    assert required_decel_mps2(25.0, 20.0, 10.0, 0.0) == pytest.approx(2.0)
    assert required_decel_mps2(25.0, 10.0, 20.0, 0.0) == 0.0


def test_required_deceleration_behind_a_lead_braking_to_a_stop():
    """Equal speeds 20 m/s, 24 m, the lead brakes at 5 m/s^2 (stops in 40 m): the ego must stop
    within 64 m, 400 / 128 = 3.125 m/s^2, and stops after the lead (6.4 s > 4 s)."""
    assert required_decel_mps2(24.0, 20.0, 20.0, -5.0) == pytest.approx(3.125)


def test_required_deceleration_while_the_lead_still_moves():
    """Ego 30 m/s, lead 20 m/s braking at 1 m/s^2 (stops after 20 s), 10 m: the speeds match
    long before the lead stops: a = 1 + 10^2 / (2 * 10) = 6 m/s^2."""
    assert required_decel_mps2(10.0, 30.0, 20.0, -1.0) == pytest.approx(6.0)


def test_required_deceleration_at_contact_or_standstill():
    assert math.isinf(required_decel_mps2(0.5, 10.0, 0.0, 0.0, margin_m=1.0))
    assert required_decel_mps2(0.5, 0.0, 0.0, 0.0, margin_m=1.0) == 0.0


# --- staging ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "seen, stage, command",
    [
        (_steady(100.0, 10.0), AebStage.OFF, 0.5),
        (_steady(25.0, 10.0), AebStage.FCW, 0.5),  # ETTC 2.5 s, a_req 2.08 m/s^2
        (_steady(15.0, 10.0), AebStage.PARTIAL, -4.0),  # ETTC 1.5 s
        (_steady(8.0, 10.0), AebStage.FULL, -9.0),  # ETTC 0.8 s
        (_steady(8.0, 21.0), AebStage.OFF, 0.5),  # opening
        (_steady(40.0, 20.0, -5.0), AebStage.OFF, 0.5),  # ETTC 4 s, a_req 2.53 m/s^2
        (_steady(22.0, 20.0, -6.0), AebStage.PARTIAL, -4.0),  # ETTC 2.71 s, a_req 3.67 m/s^2
        (_steady(15.0, 20.0, -6.0), AebStage.FULL, -9.0),  # ETTC 2.24 s, a_req 4.23 m/s^2
    ],
)
def test_stage_by_enhanced_ttc_and_required_deceleration(seen, stage, command):
    aeb = EmergencyBraking(NO_LATENCY)
    assert aeb.command(1.0, 0.5, seen, 20.0) == pytest.approx(command)
    assert aeb.stage == stage


def test_a_braking_lead_stages_where_plain_ttc_would_not():
    """Equal speeds: plain TTC is infinite, the braking lead is a threat all the same."""
    aeb = EmergencyBraking(NO_LATENCY)
    aeb.command(0.0, 0.0, _steady(12.0, 13.89, -6.0), 13.89)
    assert aeb.stage >= AebStage.PARTIAL


def test_the_lead_accelerating_away_is_not_credited():
    aeb = EmergencyBraking(NO_LATENCY)
    aeb.command(0.0, 0.5, _steady(15.0, 10.0, 3.0), 20.0)
    assert aeb.stage == AebStage.PARTIAL  # as if it kept its speed: ETTC 1.5 s


def test_the_egos_braking_is_not_credited_but_its_acceleration_is():
    braking, accelerating = EmergencyBraking(NO_LATENCY), EmergencyBraking(NO_LATENCY)
    braking.command(0.0, 0.0, _steady(18.0, 10.0), 20.0, a_ego_mps2=-3.0)
    accelerating.command(0.0, 0.0, _steady(18.0, 10.0), 20.0, a_ego_mps2=3.0)
    assert braking.stage == AebStage.FCW  # ETTC 1.8 s
    assert accelerating.stage == AebStage.PARTIAL  # 18 = 10 t + 1.5 t^2: ETTC 1.27 s


def test_the_aeb_never_raises_a_lower_acc_command():
    assert EmergencyBraking(NO_LATENCY).command(0.0, -9.5, _steady(15.0, 10.0), 20.0) == -9.5


def test_activations_count_episodes_and_fcw_time_is_the_first_warning():
    aeb = EmergencyBraking(NO_LATENCY)
    ttcs = [4.0, 2.5, 1.5, 1.2, 4.0, 4.5, 1.4]
    for k, ttc in enumerate(ttcs):
        aeb.command(0.1 * k, 0.0, _steady(ttc * 5.0, 15.0), 20.0)
    assert aeb.counts()["aeb_activations"] == 2
    assert aeb.counts()["fcw_time_s"] == pytest.approx(0.1)


def test_a_stage_holds_until_both_measures_are_clear_by_the_margins():
    aeb = EmergencyBraking(NO_LATENCY)
    aeb.command(0.0, 0.0, _steady(15.0, 10.0), 20.0)  # 1.5 s: partial
    aeb.command(0.1, 0.0, _steady(19.0, 10.0), 20.0)  # 1.9 s < 1.6 + 0.5: still partial
    assert aeb.stage == AebStage.PARTIAL
    aeb.command(0.2, 0.0, _steady(22.0, 10.0), 20.0)  # 2.2 s, a_req 2.4 < 3.5 - 1: FCW only
    assert aeb.stage == AebStage.FCW


def test_the_sensing_path_delays_the_object_by_its_latency():
    aeb = EmergencyBraking(AebParams(latency_s=0.1))
    far, near = _steady(100.0, 10.0), _steady(8.0, 10.0)
    aeb.command(0.0, 0.0, far, 20.0)
    assert aeb.command(0.05, 0.0, near, 20.0) == 0.0 and aeb.stage == AebStage.OFF
    aeb.command(0.10, 0.0, near, 20.0)  # the 0.0 s sample is 0.1 s old now: still far
    assert aeb.stage == AebStage.OFF
    assert aeb.command(0.15, 0.0, near, 20.0) == -9.0  # the 0.05 s sample: near


def test_no_target_or_an_unknown_speed_means_no_stage():
    aeb = EmergencyBraking(NO_LATENCY)
    assert aeb.command(0.0, 1.0, AebInput(math.inf, 0.0, 0.0), 20.0) == 1.0
    assert aeb.stage == AebStage.OFF
    assert aeb.command(0.1, 1.0, _steady(8.0, 10.0), math.nan) == 1.0


def test_thresholds_must_be_ordered():
    with pytest.raises(ParameterError):
        AebParams(partial_req_mps2=5.0)
    with pytest.raises(ParameterError):
        AebParams(latency_s=-0.1)
