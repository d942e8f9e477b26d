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


def test_production_clips_and_rate_limits_the_command():
    authority = Authority(AuthorityParams(profile="production"), STEP)
    assert authority.command(0.0, 0.0, 25.0) == 0.0
    first = authority.command(0.05, -9.0, 25.0)
    assert first == pytest.approx(-2.5 * 0.05)  # 2.5 m/s^3 above 20 m/s
    for k in range(2, 60):
        last = authority.command(0.05 * k, -9.0, 25.0)
    assert last == pytest.approx(-3.5)
    assert authority.log()["authority_limited"] == 1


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
