"""MPC of Eq. (13)-(24): prediction, cost assembly, constraints and the follow law."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from acc_sumo.controller.base import FollowState
from acc_sumo.controller.model import continuous_model
from acc_sumo.controller.mpc import (
    SLACK_FAMILIES,
    MpcFollowLaw,
    MpcParams,
    MpcProblem,
)
from acc_sumo.controller.qp import DaqpBackend, OsqpBackend, QpSolution

PARAMS = MpcParams()


@pytest.fixture(scope="module")
def problem() -> MpcProblem:
    return MpcProblem(PARAMS)


def simulate(problem: MpcProblem, xi, du, a_f, v_h):
    """Step-by-step increment-form model (15), du = 0 beyond N_c, v_h by forward Euler."""
    p, ts = problem.params, problem.timing.step_s
    a_a, b_a, g_a = continuous_model(problem.model)
    a_b = np.eye(3) + a_a * ts
    b_b, g_b = (b_a * ts).ravel(), (g_a * ts).ravel()
    states, speeds, x, v = [], [], np.array(xi, dtype=float), v_h
    for i in range(p.horizon_steps):
        move = du[i] if i < p.control_steps else 0.0
        u = x[3] + move
        v = v + ts * x[2]
        x = np.append(a_b @ x[:3] + b_b * u + g_b * a_f, u)
        states.append(x)
        speeds.append(v)
    return np.array(states), np.array(speeds)


def random_case(rng):
    xi = rng.uniform([-30, -10, -4, -5], [30, 10, 2, 5])
    return xi, rng.uniform(-1, 1, PARAMS.control_steps), rng.uniform(-3, 2), rng.uniform(0, 40)


def test_increment_form_matrices(problem):
    a_a, b_a, _ = continuous_model(problem.model)
    ts = problem.timing.step_s
    np.testing.assert_allclose(problem.a_c[:3, :3], np.eye(3) + a_a * ts)
    np.testing.assert_allclose(problem.b_c, np.append(b_a.ravel() * ts, 1.0))
    np.testing.assert_array_equal(problem.a_c[3], [0, 0, 0, 1])


def test_prediction_equals_step_by_step_simulation(problem):
    rng = np.random.default_rng(1)
    for _ in range(20):
        xi, du, a_f, v_h = random_case(rng)
        y, v = problem.predict(xi, du, a_f, v_h)
        y_sim, v_sim = simulate(problem, xi, du, a_f, v_h)
        np.testing.assert_allclose(y, y_sim, rtol=1e-12, atol=1e-10)
        np.testing.assert_allclose(v, v_sim, rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("weights", [(0.0, 0.0, 0.0), (5.0, 5.0, 5.0), (7.5, 0.1, 3.0)], ids=str)
def test_hessian_is_symmetric_positive_definite(problem, weights):
    p = problem.hessian(weights)
    np.testing.assert_array_equal(p, p.T)
    assert np.linalg.eigvalsh(p).min() > 0


def direct_cost(problem, x, xi, a_f, weights):
    """J of Eq. (17)+(23) from the simulated trajectory."""
    n_c = problem.n_du
    y, _ = simulate(problem, xi, x[:n_c], a_f, 0.0)
    q = np.array([weights[0], weights[1], weights[2], weights[2]])
    eps = x[n_c:]
    return (
        float(np.sum(y**2 * q))
        + PARAMS.jerk_weight * float(x[:n_c] @ x[:n_c])
        + 0.5 * PARAMS.slack_weight * float(eps @ eps)  # Eq. 24: H_eps = gamma
    )


def test_linear_in_weights_assembly_equals_a_direct_build(problem):
    rng = np.random.default_rng(2)
    n_c, n_p = problem.n_du, PARAMS.horizon_steps
    for _ in range(10):
        xi, _du, a_f, v_h = random_case(rng)
        weights = tuple(rng.uniform([0, 0, 0], [7.5, 5, 5]))
        data = problem.qp(xi, v_h, a_f, weights)
        q_tilde = np.diag(np.tile([weights[0], weights[1], weights[2], weights[2]], n_p))
        b_d = problem.b_d
        p_direct = np.zeros((problem.n_x, problem.n_x))
        p_direct[:n_c, :n_c] = 2 * (b_d.T @ q_tilde @ b_d + PARAMS.jerk_weight * np.eye(n_c))
        p_direct[n_c:, n_c:] = PARAMS.slack_weight * np.eye(problem.n_eps)
        q_direct = np.zeros(problem.n_x)
        q_direct[:n_c] = 2 * b_d.T @ q_tilde @ (problem.a_d @ xi + problem.g_d * a_f)
        np.testing.assert_allclose(data.P, p_direct, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(data.q, q_direct, rtol=1e-12, atol=1e-10)
        # and the QP objective is the cost (17) up to its constant
        x = rng.uniform(-1, 1, problem.n_x)
        j0 = direct_cost(problem, np.zeros(problem.n_x), xi, a_f, weights)
        j = direct_cost(problem, x, xi, a_f, weights)
        assert 0.5 * x @ data.P @ x + data.q @ x == pytest.approx(j - j0, rel=1e-9, abs=1e-8)


def test_constraint_rows_are_the_softened_families(problem):
    """l <= Ax <= u row by row equals lb + r_min eps <= g(x) <= ub + r_max eps (Eq. 22)."""
    rng = np.random.default_rng(3)
    n_c, (r_min, r_max) = problem.n_du, PARAMS.relaxation
    bounds = [
        PARAMS.dd_bounds_m,
        PARAMS.dv_bounds_mps,
        PARAMS.du_bounds_mps2,
        PARAMS.u_bounds_mps2,
        PARAMS.v_bounds_mps,
    ]
    for _ in range(5):
        xi, du, a_f, v_h = random_case(rng)
        eps = rng.uniform(0, 2, problem.n_eps)
        data = problem.qp(xi, v_h, a_f, (1.0, 1.0, 1.0))
        y, v = simulate(problem, xi, du, a_f, v_h)
        g = [y[:, 0], y[:, 1], du, xi[3] + np.cumsum(du), v]
        lower = np.concatenate(
            [gi - r_min * e - b[0] for gi, e, b in zip(g, eps, bounds, strict=True)]
        )
        upper = np.concatenate(
            [b[1] - (gi - r_max * e) for gi, e, b in zip(g, eps, bounds, strict=True)]
        )
        ax = data.A @ np.concatenate([du, eps])
        m = len(lower)
        np.testing.assert_allclose(ax[:m] - data.l[:m], lower, atol=1e-9)
        np.testing.assert_allclose(data.u[m : 2 * m] - ax[m : 2 * m], upper, atol=1e-9)
        assert np.all(np.isinf(data.u[:m])) and np.all(np.isinf(data.l[m : 2 * m]))
        np.testing.assert_array_equal(data.l[2 * m :], 0.0)
        assert data.A is problem.A  # fixed
    assert m == 3 * PARAMS.horizon_steps + 2 * n_c


def follow_state(dd, dv, a=0.0, a_f=0.0, v=20.0):
    return FollowState(dd_m=dd, dv_mps=dv, a_ego_mps2=a, a_lead_mps2=a_f, v_ego_mps=v)


def constant(weights):
    return lambda _state: weights


@pytest.mark.parametrize("backend", ["daqp", "osqp"])
def test_law_applies_only_the_first_move(backend):
    law = MpcFollowLaw(PARAMS, constant((5.0, 5.0, 5.0)), backend=backend)
    u_prev = 0.3
    for state in (follow_state(4.0, 1.0), follow_state(-3.0, -2.0, a=-0.5)):
        u_now = law.step(state, u_prev)
        assert law.last is not None and not law.last.fallback
        assert u_now - u_prev == pytest.approx(law.last.du0, abs=1e-15)
        xi = np.array([state.dd_m, state.dv_mps, state.a_ego_mps2, u_prev])
        data = law.problem.qp(xi, state.v_ego_mps, state.a_lead_mps2, (5.0, 5.0, 5.0))
        solver = DaqpBackend()
        solver.setup(*data)
        x = solver.solve().x
        assert law.last.du0 == pytest.approx(x[0], abs=1e-6)
        assert abs(x[1]) > 1e-3  # a later move exists and was not applied
        u_prev = u_now
    log = law.log()
    assert set(log) == {
        "Q_d",
        "Q_v",
        "Q_a",
        "solve_time_us",
        "solver_status",
        "solver_fallback",
    } | {f"slack_{f}" for f in SLACK_FAMILIES}
    assert log["Q_d"] == 5.0 and log["solver_fallback"] == 0 and log["solve_time_us"] > 0


@pytest.mark.parametrize(
    "params",
    [
        dataclasses.replace(
            PARAMS,
            dd_bounds_m=(-100.0, 100.0),
            dv_bounds_mps=(-50.0, 50.0),
            du_bounds_mps2=(-10.0, 10.0),
            u_bounds_mps2=(-50.0, 50.0),
            v_bounds_mps=(-100.0, 100.0),
        ),
        PARAMS,
    ],
    ids=["unconstrained", "paper-bounds"],
)
def test_law_brakes_for_a_closing_target(params):
    law = MpcFollowLaw(params, constant((5.0, 5.0, 5.0)))
    law.step(follow_state(-0.5, -0.2), 0.0)
    assert law.last is not None and law.last.du0 < 0
    if params is not PARAMS:
        assert all(abs(s) < 1e-9 for s in law.last.slacks.values()), law.last.slacks


class Broken:
    """Replacement ``solve`` methods for a failing back-end."""

    @staticmethod
    def raises(self):
        raise RuntimeError("solver exploded")

    @staticmethod
    def not_ok(self):
        return QpSolution(np.full(8, np.nan), "broken", False)


@pytest.mark.parametrize("failure", ["raises", "not_ok"])
def test_failing_backend_falls_back_to_the_other(monkeypatch, failure):
    monkeypatch.setattr(DaqpBackend, "solve", getattr(Broken, failure))
    law = MpcFollowLaw(PARAMS, constant((5.0, 5.0, 5.0)), backend="daqp")
    reference = MpcFollowLaw(PARAMS, constant((5.0, 5.0, 5.0)), backend="osqp")
    state = follow_state(-3.0, -1.0)
    for k in range(3):
        u_now = law.step(state, 0.1)
        assert law.failures == k + 1 and law.holds == 0
        assert law.last is not None and law.last.fallback
        assert law.log()["solver_fallback"] == 1
        assert "osqp" in law.log()["solver_status"]
        assert u_now == pytest.approx(reference.step(state, 0.1), abs=1e-6)


def test_both_backends_failing_holds_the_previous_input(monkeypatch):
    monkeypatch.setattr(DaqpBackend, "solve", Broken.raises)
    monkeypatch.setattr(OsqpBackend, "solve", Broken.not_ok)
    law = MpcFollowLaw(PARAMS, constant((5.0, 5.0, 5.0)))
    assert law.step(follow_state(-3.0, -1.0), -0.7) == -0.7
    assert law.failures == 1 and law.holds == 1
    log = law.log()
    assert log["solver_fallback"] == 1 and str(log["solver_status"]).startswith("hold")
    assert all(math.isnan(log[f"slack_{f}"]) for f in SLACK_FAMILIES)
    law.reset()
    assert law.failures == 0


def test_params_are_validated():
    with pytest.raises(ValueError):
        dataclasses.replace(PARAMS, relaxation=(0.5, 1.0))
    with pytest.raises(ValueError):
        dataclasses.replace(PARAMS, control_steps=30)
    with pytest.raises(KeyError):
        MpcFollowLaw(PARAMS, constant((1.0, 1.0, 1.0)), backend="cplex")


def test_relaxation_per_family_reaches_the_constraint_rows():
    pairs = ((-1.0, 1.0), (-2.0, 0.5), (-0.5, 0.5), (-0.1, 0.2), (0.0, 3.0))
    params = MpcParams(family_relaxation=pairs)
    problem = MpcProblem(params)
    n_c, m = problem.n_du, (len(problem.A) - problem.n_eps) // 2
    family = problem.constraint_family
    for row in range(2 * m):
        f = family[row]
        r_min, r_max = pairs[f]
        expected = -(r_min if row < m else r_max)
        slack_columns = problem.A[row, n_c:]
        assert slack_columns[f] == expected
        assert np.count_nonzero(slack_columns) == (expected != 0)
    assert [params.relaxation_scale(f) for f in SLACK_FAMILIES] == [1.0, 2.0, 0.5, 0.2, 3.0]
    assert MpcParams(relaxation=(-0.25, 0.25)).relaxation_of("du") == (-0.25, 0.25)


def test_a_relaxed_bound_is_violated_by_r_times_the_slack():
    """With r = 0.25 the plan's move exceeds the 0.06 limit by exactly 0.25 eps_du."""
    params = MpcParams(relaxation=(-0.25, 0.25))
    law = MpcFollowLaw(params, constant((5.0, 5.0, 5.0)))
    state = follow_state(-15.0, -6.0)
    law.step(state, 0.0)
    eps = law.last.slacks["du"]
    assert eps > 0  # a hard stop needs more than 0.06 per step
    assert abs(law.last.du0) == pytest.approx(0.06 + 0.25 * eps, rel=1e-6)


def test_family_relaxation_is_validated():
    with pytest.raises(ValueError, match="one pair per family"):
        MpcParams(family_relaxation=((-1.0, 1.0),))
    with pytest.raises(ValueError, match="relaxation of dv"):
        MpcParams(family_relaxation=((-1.0, 1.0), (0.5, 1.0), (-1, 1), (-1, 1), (-1, 1)))
