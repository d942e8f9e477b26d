"""Eq. (5), the constant-acceleration prediction, written once."""

from __future__ import annotations

import numpy as np
import pytest

from acc_sumo.kinematics import predict_constant_acceleration, predict_until_stop


def test_constant_acceleration_matches_the_closed_form():
    x, v = predict_constant_acceleration(10.0, 5.0, -2.0, 0.5)
    assert x == pytest.approx(10.0 + 2.5 - 0.25)
    assert v == pytest.approx(4.0)


def test_works_elementwise_on_arrays():
    x, v = predict_constant_acceleration(np.zeros(3), np.ones(3), 1.0, np.array([0.0, 1.0, 2.0]))
    np.testing.assert_allclose(x, [0.0, 1.5, 4.0])
    np.testing.assert_allclose(v, [1.0, 2.0, 3.0])


def test_until_stop_equals_eq5_while_moving_and_never_reverses():
    assert predict_until_stop(0.0, 10.0, -2.0, 0.1) == pytest.approx(
        predict_constant_acceleration(0.0, 10.0, -2.0, 0.1)
    )
    x, v = predict_until_stop(0.0, 0.1, -5.0, 0.1)
    assert v == 0.0
    assert 0.0 <= x <= 0.1 * 0.1
