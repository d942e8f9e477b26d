import numpy as np
import pytest
import scipy.linalg

from acc_sumo.controller.base import FollowState
from acc_sumo.controller.lqr import LqrFollowLaw, LqrParams, lqr_gain
from acc_sumo.controller.model import FollowingModelParams, continuous_model

PAPER_GAIN = np.array([-0.1826, -0.4586, 0.3816])  # Eq. (12), printed in the paper


def test_gain_equals_the_papers_to_four_decimals():
    gain = lqr_gain(LqrParams(), FollowingModelParams())
    np.testing.assert_array_equal(np.round(gain, 4), PAPER_GAIN)


def test_gain_solves_the_riccati_equation_and_stabilises():
    params, model = LqrParams(), FollowingModelParams()
    a, b, _ = continuous_model(model)
    q, r = np.eye(3), np.array([[30.0]])
    p = scipy.linalg.solve_continuous_are(a, b, q, r)
    residual = a.T @ p + p @ a - p @ b @ np.linalg.solve(r, b.T @ p) + q
    assert np.abs(residual).max() < 1e-9
    closed_loop = a - b @ lqr_gain(params, model)[None, :]
    assert np.linalg.eigvals(closed_loop).real.max() < 0


def test_model_matches_spec_matrices():
    a, b, g = continuous_model(FollowingModelParams())
    np.testing.assert_allclose(a, [[0, 1, -2], [0, 0, -1], [0, 0, -1 / 0.53]])
    np.testing.assert_allclose(b.ravel(), [0, 0, 0.98 / 0.53])
    np.testing.assert_allclose(g.ravel(), [1, 1, 0])


@pytest.mark.parametrize("dd, dv, a", [(5.0, 0.0, 0.0), (-10.0, -3.0, 1.0), (0.0, 2.0, -0.5)])
def test_law_is_minus_k_x(dd, dv, a):
    law = LqrFollowLaw()
    state = FollowState(dd_m=dd, dv_mps=dv, a_ego_mps2=a, a_lead_mps2=0.0, v_ego_mps=20.0)
    expected = 0.18257 * dd + 0.45862 * dv - 0.38159 * a
    assert law.step(state, 0.0) == pytest.approx(expected, abs=1e-4)
