"""QP back-ends of the MPC against an independent exact solution (Clarabel)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from acc_sumo.controller.mpc import SLACK_FAMILIES, MpcProblem, QpData
from acc_sumo.controller.qp import BACKENDS

clarabel = pytest.importorskip("clarabel")

N_STATES = 200
FIRST_MOVE_TOL = 1e-4  # m/s^2
SLACK_TOL = 1e-8


def clarabel_solution(data: QpData) -> np.ndarray:
    """Interior-point solution of ``min 0.5x'Px + q'x, l <= Ax <= u`` (two one-sided cones)."""
    P, q, A, l, u = data  # noqa: E741
    finite_u, finite_l = np.isfinite(u), np.isfinite(l)
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-10
    b = np.concatenate([u[finite_u], -l[finite_l]])
    solver = clarabel.DefaultSolver(
        sp.csc_matrix(np.triu(P)),
        q,
        sp.csc_matrix(np.vstack([A[finite_u], -A[finite_l]])),
        b,
        [clarabel.NonnegativeConeT(len(b))],
        settings,
    )
    solution = solver.solve()
    assert str(solution.status) == "Solved", solution.status
    return np.array(solution.x)


@pytest.fixture(scope="module")
def problem() -> MpcProblem:
    return MpcProblem()


@pytest.fixture(scope="module")
def random_qps(problem: MpcProblem) -> list[tuple[QpData, np.ndarray]]:
    rng = np.random.default_rng(20240111)
    cases = []
    for _ in range(N_STATES):
        xi = rng.uniform([-30, -10, -4, -5], [30, 10, 2, 5])
        v_h, a_f = rng.uniform(0, 40), rng.uniform(-3, 2)
        weights = tuple(rng.uniform([0, 0, 0], [7.5, 5, 5]))
        data = problem.qp(xi, v_h, a_f, weights)
        cases.append((data, clarabel_solution(data)))
    return cases


@pytest.mark.parametrize("name", sorted(BACKENDS))
def test_first_move_and_slacks_match_the_exact_solution(name, random_qps, problem):
    backend = BACKENDS[name]()
    backend.setup(*random_qps[0][0])
    errors, slack_min = [], np.inf
    for data, exact in random_qps:
        backend.update(P=data.P, q=data.q, l=data.l, u=data.u)
        solution = backend.solve()
        assert solution.ok, solution.status
        errors.append(abs(solution.x[0] - exact[0]))
        slack_min = min(slack_min, solution.x[problem.n_du :].min())
    worst = int(np.argmax(errors))
    assert max(errors) < FIRST_MOVE_TOL, f"{name}: first move off by {max(errors):.2e} (#{worst})"
    assert slack_min >= -SLACK_TOL, f"{name}: negative slack {slack_min:.2e}"


@pytest.mark.parametrize("name", sorted(BACKENDS))
@pytest.mark.parametrize("weights", [(0.1, 5.0, 5.0), (5.0, 5.0, 5.0), (2.5, 2.5, 5.0)], ids=str)
def test_state_deep_inside_the_constraints_needs_no_slack(name, weights, problem):
    """dd=2 m, dv=0, a=0, u=0, v=20 m/s, a_f=0 is far from the dd, dv, u and v bounds.

    The move limit (0.06 per step) is the exception: closing the 2 m error wants larger moves as
    soon as Q_d is not small, and with gamma=20, r=+-1 the du slack is cheap (Eq. 22-24), so
    ``eps_du = 0`` only holds when the optimal moves stay under the limit (Q_d = 0.1 here).
    """
    xi = np.array([2.0, 0.0, 0.0, 0.0])
    data = problem.qp(xi, v_h=20.0, a_f=0.0, weights=weights)
    backend = BACKENDS[name]()
    backend.setup(*data)
    solution = backend.solve()
    assert solution.ok, solution.status
    slacks = dict(zip(SLACK_FAMILIES, solution.x[problem.n_du :], strict=True))
    moves = solution.x[: problem.n_du]
    for family in ("dd", "dv", "u", "v"):
        assert abs(slacks[family]) < SLACK_TOL, slacks
    if weights[0] <= 0.1:
        assert np.abs(moves).max() <= 0.06 + 1e-9
        assert abs(slacks["du"]) < SLACK_TOL, slacks
    else:  # move limit exceeded by exactly the slack
        assert np.abs(moves).max() == pytest.approx(0.06 + slacks["du"], abs=1e-7)
    # Clarabel (interior point) leaves inactive slacks at ~1e-6: compare at the test tolerance.
    np.testing.assert_allclose(solution.x, clarabel_solution(data), atol=FIRST_MOVE_TOL)


@pytest.mark.parametrize("name", sorted(BACKENDS))
def test_update_without_setup_raises(name):
    with pytest.raises(RuntimeError):
        BACKENDS[name]().solve()
