"""The authority layer: the paper profile passes the demand on; production applies ISO 15622."""

from __future__ import annotations

import pytest

from acc_sumo.safety import Authority, AuthorityParams
from acc_sumo.signals import Timing

STEP = Timing(0.05)


def test_paper_profile_passes_every_demand_and_counts_beyond_eq20():
    authority = Authority(AuthorityParams(profile="paper"), STEP)
    demands = [1.0, -4.9, -12.9, 16.0, 0.0]
    assert [authority.command(0.05 * k, a, 20.0) for k, a in enumerate(demands)] == demands
    assert authority.counts()["steps_beyond_authority"] == 2


@pytest.mark.parametrize(
    "v_mps, a_min, a_max",
    [(0.0, -5.0, 4.0), (5.0, -5.0, 4.0), (12.5, -4.25, 3.0), (20.0, -3.5, 2.0), (35.0, -3.5, 2.0)],
)
def test_production_bounds_follow_iso_15622_with_speed(v_mps, a_min, a_max):
    assert AuthorityParams(profile="production").bounds_mps2(v_mps) == pytest.approx((a_min, a_max))


def test_production_bounds_the_jerk_as_a_one_second_average():
    """ISO 15622 bounds the jerk averaged over 1 s: braking starts at once, by at most
    2.5 m/s^2 above 20 m/s, and no 1 s window changes the command by more."""
    authority = Authority(AuthorityParams(profile="production"), STEP)
    assert authority.command(0.0, 0.0, 25.0) == 0.0
    commands = [authority.command(0.05 * k, -9.0, 25.0) for k in range(1, 120)]
    assert commands[0] == pytest.approx(-2.5)
    window = 20  # 1 s at 0.05 s
    history = [0.0, *commands]
    changes = [abs(a - b) for i, a in enumerate(history) for b in history[max(0, i - window) : i]]
    assert max(changes) <= 2.5 + 1e-9
    assert authority.log()["authority_limited"] == 1


def test_production_bounds_the_deceleration_at_every_step():
    """Every command inside 3.5 m/s^2 above 20 m/s keeps ISO 15622's 2 s average inside."""
    authority = Authority(AuthorityParams(profile="production"), STEP)
    demands = [0.0] * 20 + [-9.0] * 100
    commands = [authority.command(0.05 * k, a, 25.0) for k, a in enumerate(demands)]
    assert min(commands) == pytest.approx(-3.5)
    assert commands[-1] == pytest.approx(-3.5)


def test_a_takeover_request_follows_a_demand_beyond_authority_for_half_a_second():
    authority = Authority(AuthorityParams(profile="production"), STEP)
    for k in range(9):  # 0.40 s below the limit: no TOR yet
        authority.command(0.05 * k, -6.0, 25.0)
    assert not authority.tor
    authority.command(0.45, -6.0, 25.0)
    authority.command(0.50, -6.0, 25.0)
    assert authority.tor and authority.counts()["tor_events"] == 1
    authority.command(0.55, -1.0, 25.0)
    assert not authority.tor
    assert authority.counts()["tor_events"] == 1


def test_unknown_profile_is_refused():
    with pytest.raises(ValueError, match="profile"):
        AuthorityParams(profile="sport")
