import pytest

from acc_sumo.controller.spacing import SpacingParams, safe_spacing_m


def test_steady_following_is_time_gap_plus_l():
    params = SpacingParams()
    assert safe_spacing_m(params, 20.0, 20.0) == pytest.approx(1.0 * 20.0 + params.min_spacing_m)


def test_closing_speed_adds_tau2_times_dv():
    params = SpacingParams(time_gap_s=1.0, relative_speed_gain_s=1.0, min_spacing_m=3.0)
    assert safe_spacing_m(params, 25.0, 15.0) == pytest.approx(25.0 + 10.0 + 3.0)


def test_clamped_to_minimum_spacing_when_lead_pulls_away():
    params = SpacingParams(min_spacing_m=3.0)
    assert safe_spacing_m(params, 2.0, 10.0) == 3.0


def test_invalid_parameters_raise():
    with pytest.raises(ValueError):
        SpacingParams(min_spacing_m=0.0)
