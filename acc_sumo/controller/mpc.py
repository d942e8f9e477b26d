"""Model predictive following law, Eq. (13)-(24) (SPEC section 5).

The prediction model of Eq. (10) is discretised by forward Euler, put in increment form (15) and
condensed over the horizon (16). The cost (17) weights the predicted states with
``Q = diag(Q_d, Q_v, Q_a, Q_a)`` and the moves with ``R_jerk``; the constraints (18)-(21) are
softened family by family (22)-(23), one slack per family; the QP (24) has the decision
``x = [dU (N_c); eps (5)]``.

Slack cost: Eq. (23) writes the slack term as ``eps' gamma eps`` while Eq. (24), the matrix the
paper hands its QP solver (``min 1/2 x'Hx + F'x``), prints the slack block ``H_eps = gamma``,
i.e. a cost of ``1/2 gamma eps^2`` (the state block of the same matrix, ``2 (B_d'QB_d + R)``,
does carry the factor 2 of Eq. 17, so the two equations disagree by 2 on the slacks only). We
follow Eq. (24): it is what the paper's solver was given, so it is what produced the paper's
numbers. A bound relaxed by ``|r| eps`` (Eq. 22) then costs ``gamma / (2 r^2)`` per squared
unit of violation. (The calibration table of issue 14 was measured with the other reading,
``gamma eps^2``, i.e. ``gamma / r^2``; its ``r`` equals ours times ``sqrt 2``: its r = 0.25 is
our r = 0.177.)

Relaxation coefficients (Eq. 22, open in the paper): ``MpcParams.relaxation`` serves all five
families unless ``MpcParams.family_relaxation`` gives a pair per family. The paper presets use
one ``r`` in each constraint's own unit, calibrated once (``acc-sumo calibrate``,
``acc_sumo.controller.presets.CALIBRATED_RELAXATION``). One grouping is principled and offered
(:func:`grouped_relaxation`, the ``*-fit`` presets): by what a family bounds, as MPC practice
does. The *output* families ``dd, dv, v`` bound predicted states of Eq. (10) (Eq. 18, 19, 21),
the *input* families ``du, u`` (:data:`INPUT_FAMILIES`) the manipulated variable ``a_des`` and
its move (Eq. 20). MATLAB's MPC Toolbox, whose ``MinECR``/``MaxECR`` ("equal concern for
relaxation") are the paper's ``r``, softens output bounds with ECR 1 by default and keeps input
bounds hard (ECR 0). Hard input bounds break Fig. 7 here (both MPCs 7.56 m, below the LQR), so
``*-fit`` keeps the outputs at the literal 1 and calibrates the inputs' ``r``: it fits the
paper's numbers best but is not collision-free (``presets.FIT_INPUT_RELAXATION``). Scaling one
dimensionless ``rho`` by each family's half-range (``r_f = rho (ub_f - lb_f) / 2``) was tried
and rejected: it makes the move limit some 80 times stiffer than the input limit, and
rho = 0.1, 0.05, 0.02 collide in Fig. 7 (rho = 0.2: min gap 2.0 / 2.4 m, score 0.63).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from acc_sumo.controller.base import FollowState
from acc_sumo.controller.model import FollowingModelParams, continuous_model
from acc_sumo.controller.qp import BACKENDS, QpBackend, QpSolution
from acc_sumo.signals import Timing

SLACK_FAMILIES: tuple[str, ...] = ("dd", "dv", "du", "u", "v")
"""The five softened constraint families of Eq. (18)-(21), in the order of ``eps``."""
INPUT_FAMILIES: tuple[str, ...] = ("du", "u")
"""The families bounding the input ``a_des`` and its move (Eq. 20); the others, ``dd, dv, v``,
bound predicted outputs (Eq. 18, 19, 21)."""


def grouped_relaxation(r_output: float, r_input: float) -> tuple[tuple[float, float], ...]:
    """``family_relaxation`` with ``-/+r_input`` for :data:`INPUT_FAMILIES` and ``-/+r_output``
    for the output families (module doc)."""
    return tuple(
        (-r_input, r_input) if family in INPUT_FAMILIES else (-r_output, r_output)
        for family in SLACK_FAMILIES
    )


DEFAULT_BACKEND = "daqp"
"""QP back-end by measurement (``acc-sumo bench``): as exact as OSQP at 1e-7, ~24x faster."""


@dataclass(frozen=True)
class MpcParams:
    """Parameters of the MPC, Eq. (13)-(24)."""

    horizon_steps: int = 20
    """``N_p``: prediction horizon in steps (Eq. 16)."""
    control_steps: int = 3
    """``N_c``: control horizon in steps; ``du = 0`` beyond it (Eq. 16)."""
    jerk_weight: float = 2.0
    """``R_jerk``: weight of each squared move ``du`` (Eq. 17)."""
    slack_weight: float = 20.0
    """``gamma``: weight of the slacks, the same for all five families (Eq. 23, 24); a slack
    costs ``1/2 gamma eps^2`` (the Hessian block ``H_eps = gamma`` of Eq. 24, module doc)."""
    relaxation: tuple[float, float] = (-1.0, 1.0)
    """``(r_min, r_max)``: relaxation coefficients of the soft bounds,
    ``lb + r_min eps <= g <= ub + r_max eps`` (Eq. 22), for every family without its own pair
    in ``family_relaxation``. Open in the paper; ``-/+1`` (this default, the literal reading)
    relaxes each bound by ``eps`` in the constraint's own unit; the paper presets use the
    calibrated value (``acc_sumo.controller.presets.CALIBRATED_RELAXATION``). Need
    ``r_min <= 0 <= r_max``."""
    family_relaxation: tuple[tuple[float, float], ...] | None = None
    """``(r_min, r_max)`` per family, in the order of :data:`SLACK_FAMILIES` (``dd, dv, du, u,
    v``; the paper's ``r^dd, r^dv, r^du, r^a, r^v``), or ``None``: ``relaxation`` for all."""
    dd_bounds_m: tuple[float, float] = (0.0, 5.0)
    """Bounds on the predicted distance error ``dd`` (Eq. 18)."""
    dv_bounds_mps: tuple[float, float] = (-3.0, 3.0)
    """Bounds on the predicted relative speed ``dv`` (Eq. 19)."""
    du_bounds_mps2: tuple[float, float] = (-0.06, 0.06)
    """Bounds on each move ``du`` per step (Eq. 20)."""
    u_bounds_mps2: tuple[float, float] = (-5.0, 5.0)
    """Bounds on the input ``u = a_des`` over the control horizon (Eq. 20, ``a_min``/``a_max``)."""
    v_bounds_mps: tuple[float, float] = (0.0, 40.0)
    """Bounds on the predicted host speed ``v_h`` (Eq. 21)."""

    def __post_init__(self) -> None:
        if not 1 <= self.control_steps <= self.horizon_steps:
            raise ValueError(f"need 1 <= N_c <= N_p: {self.control_steps}, {self.horizon_steps}")
        if not (self.jerk_weight > 0 and self.slack_weight > 0):
            raise ValueError("R_jerk and gamma must be positive (strictly convex QP)")
        if self.family_relaxation is not None and len(self.family_relaxation) != len(
            SLACK_FAMILIES
        ):
            raise ValueError(f"family_relaxation needs one pair per family {SLACK_FAMILIES}")
        for family in SLACK_FAMILIES:
            r_min, r_max = self.relaxation_of(family)
            if not r_min <= 0 <= r_max:
                raise ValueError(
                    f"relaxation of {family} needs r_min <= 0 <= r_max: {r_min, r_max}"
                )
        for name in (
            "dd_bounds_m",
            "dv_bounds_mps",
            "du_bounds_mps2",
            "u_bounds_mps2",
            "v_bounds_mps",
        ):
            lo, hi = getattr(self, name)
            if not lo <= hi:
                raise ValueError(f"{name} must be (low, high) with low <= high: {(lo, hi)}")

    def relaxation_of(self, family: str) -> tuple[float, float]:
        """``(r_min, r_max)`` of ``family`` (one of :data:`SLACK_FAMILIES`)."""
        if self.family_relaxation is None:
            return self.relaxation
        r_min, r_max = self.family_relaxation[SLACK_FAMILIES.index(family)]
        return float(r_min), float(r_max)

    def relaxation_scale(self, family: str) -> float:
        """``max(|r_min|, |r_max|)`` of ``family``: by how much one unit of its slack widens
        its bound, in the constraint's own unit (the plan's violation is this times ``eps``:
        with ``eps > 0`` some row binds at its relaxed bound, else ``eps`` could shrink)."""
        r_min, r_max = self.relaxation_of(family)
        return max(abs(r_min), abs(r_max))


class QpData(NamedTuple):
    """One QP of Eq. (24): minimise ``0.5 x'Px + q'x`` subject to ``l <= Ax <= u``."""

    P: np.ndarray
    """Dense symmetric Hessian (n, n); its sparsity pattern never changes."""
    q: np.ndarray
    """Gradient (n,)."""
    A: np.ndarray
    """Constraint matrix (m, n), the same array every step."""
    l: np.ndarray  # noqa: E741 (OSQP's name)
    """Lower bounds (m,), ``-inf`` where a row is one-sided."""
    u: np.ndarray
    """Upper bounds (m,), ``+inf`` where a row is one-sided."""


class MpcProblem:
    """The condensed, softened QP of Eq. (14)-(24), built once for given parameters.

    Attributes hold the model and prediction matrices for inspection and tests:
    ``a_c, b_c, g_c`` (Eq. 15), ``a_d, b_d, g_d`` (Eq. 16, also called Psi, Theta, Gamma:
    ``Y = a_d xi + b_d dU + g_d w`` with ``Y = [xi(k+1); ...; xi(k+N_p)]``), and the host-speed
    prediction ``v(k+i) = v_h(k) + speed_xi xi + speed_du dU + speed_w w`` (forward Euler on the
    predicted accelerations, ``v(k+i) = v(k+i-1) + T_s a_h(k+i-1)``).

    Rows of ``A``: first one lower-bound row per constraint (``g - r_min eps_f >= lb``), then one
    upper-bound row per constraint (``g - r_max eps_f <= ub``), then ``eps >= 0``. Constraints,
    family by family: ``dd(k+i)`` and ``dv(k+i)`` for ``i = 1..N_p``; ``du(k+j)`` and
    ``u(k+j) = u(k-1) + sum du`` for ``j = 0..N_c-1`` (``u`` is constant beyond ``N_c``);
    ``v_h(k+i)`` for ``i = 1..N_p``.
    """

    def __init__(
        self,
        params: MpcParams | None = None,
        model: FollowingModelParams | None = None,
        timing: Timing | None = None,
    ) -> None:
        self.params = p = params or MpcParams()
        self.model = model or FollowingModelParams()
        self.timing = timing or Timing()
        n_p, n_c, ts = p.horizon_steps, p.control_steps, self.timing.step_s
        self.n_du = n_c
        self.n_eps = len(SLACK_FAMILIES)
        self.n_x = n_c + self.n_eps

        # Eq. (14): forward Euler.
        a_a, b_a, g_a = continuous_model(self.model)
        a_b = np.eye(3) + a_a * ts
        b_b = (b_a * ts).ravel()
        g_b = (g_a * ts).ravel()
        # Eq. (15): increment form, xi = [dd, dv, a_h, u(k-1)], input du(k).
        self.a_c = np.zeros((4, 4))
        self.a_c[:3, :3] = a_b
        self.a_c[:3, 3] = b_b
        self.a_c[3, 3] = 1.0
        self.b_c = np.append(b_b, 1.0)
        self.g_c = np.append(g_b, 0.0)

        # Eq. (16): Y_i = A_c^i xi + sum_{j<min(i,N_c)} A_c^(i-1-j) B_c du_j
        #                          + sum_{j<i} A_c^j G_c w.
        powers = [np.eye(4)]
        for _ in range(n_p):
            powers.append(self.a_c @ powers[-1])
        self.a_d = np.vstack(powers[1:])
        self.b_d = np.zeros((4 * n_p, n_c))
        self.g_d = np.zeros(4 * n_p)
        for i in range(1, n_p + 1):
            rows = slice(4 * (i - 1), 4 * i)
            for j in range(min(i, n_c)):
                self.b_d[rows, j] = powers[i - 1 - j] @ self.b_c
            self.g_d[rows] = sum(powers[j] @ self.g_c for j in range(i))

        # Host speed: v(k+i) = v_h + T_s (a_h(k) + sum_{j=1}^{i-1} a_h(k+j)).
        a_rows_xi = self.a_d[2::4]  # a_h(k+j), j = 1..N_p, as rows over xi
        a_rows_du = self.b_d[2::4]
        a_rows_w = self.g_d[2::4]
        e_a = np.array([0.0, 0.0, 1.0, 0.0])
        before = np.tri(n_p, n_p, -1)  # strictly lower: sums j = 1..i-1
        self.speed_xi = ts * (e_a[None, :] + before @ a_rows_xi)
        self.speed_du = ts * (before @ a_rows_du)
        self.speed_w = ts * (before @ a_rows_w)

        self._build_cost()
        self._build_constraints()

    # -- Eq. (17): cost, linear in the weights -------------------------------------------------
    def _build_cost(self) -> None:
        p = self.params
        n_p, n_c = p.horizon_steps, p.control_steps
        # State selectors of Q = diag(Q_d, Q_v, Q_a, Q_a): which entries of xi each weight scales.
        selectors = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1]], dtype=float)
        free = np.hstack([self.a_d, self.g_d[:, None]])  # free response over z = [xi, w]
        self._p_const = np.zeros((self.n_x, self.n_x))
        self._p_const[:n_c, :n_c] = 2.0 * p.jerk_weight * np.eye(n_c)
        self._p_const[n_c:, n_c:] = p.slack_weight * np.eye(self.n_eps)  # Eq. 24: H_eps = gamma
        p_pieces = np.zeros((3, self.n_x, self.n_x))
        q_pieces = np.zeros((3, self.n_x, 5))
        for k, sel in enumerate(selectors):
            e_k = np.tile(sel, n_p)  # diagonal of the stacked selector
            p_pieces[k, :n_c, :n_c] = 2.0 * self.b_d.T @ (e_k[:, None] * self.b_d)
            q_pieces[k, :n_c, :] = 2.0 * self.b_d.T @ (e_k[:, None] * free)
        self._p_pieces = p_pieces.reshape(3, -1)  # P = P0 + weights @ pieces
        self._q_pieces = q_pieces.reshape(3 * self.n_x, 5)  # q = weights @ (pieces z)

    # -- Eq. (18)-(23): softened constraints ----------------------------------------------------
    def _build_constraints(self) -> None:
        p = self.params
        n_p, n_c = p.horizon_steps, p.control_steps
        # Each family: g = G dU + C z + c, z = [xi (4), w, v_h].
        zeros = np.zeros((n_p, 1))
        e_u = np.zeros((n_c, 6))
        e_u[:, 3] = 1.0
        families = [
            (
                self.b_d[0::4],
                np.hstack([self.a_d[0::4], self.g_d[0::4, None], zeros]),
                p.dd_bounds_m,
            ),
            (
                self.b_d[1::4],
                np.hstack([self.a_d[1::4], self.g_d[1::4, None], zeros]),
                p.dv_bounds_mps,
            ),
            (np.eye(n_c), np.zeros((n_c, 6)), p.du_bounds_mps2),
            (np.tri(n_c), e_u, p.u_bounds_mps2),
            (
                self.speed_du,
                np.hstack([self.speed_xi, self.speed_w[:, None], zeros + 1.0]),
                p.v_bounds_mps,
            ),
        ]
        g = np.vstack([f[0] for f in families])
        c = np.vstack([f[1] for f in families])
        family = np.concatenate([np.full(len(f[0]), i) for i, f in enumerate(families)])
        lb = np.concatenate([np.full(len(f[0]), f[2][0]) for f in families])
        ub = np.concatenate([np.full(len(f[0]), f[2][1]) for f in families])
        one_hot = np.eye(self.n_eps)[family]
        r_min, r_max = np.array([p.relaxation_of(f) for f in SLACK_FAMILIES]).T  # (5,) each
        m = len(g)
        self.constraint_family = np.concatenate([family, family, np.arange(self.n_eps)])
        """Slack family (index into SLACK_FAMILIES) of each row of ``A``."""
        self.A = np.vstack(
            [
                np.hstack([g, -one_hot * r_min]),
                np.hstack([g, -one_hot * r_max]),
                np.hstack([np.zeros((self.n_eps, n_c)), np.eye(self.n_eps)]),
            ]
        )
        self.A.setflags(write=False)
        inf_m, inf_e = np.full(m, np.inf), np.full(self.n_eps, np.inf)
        self._l_const = np.concatenate([lb, -inf_m, np.zeros(self.n_eps)])
        self._u_const = np.concatenate([inf_m, ub, inf_e])
        zero_c = np.zeros((self.n_eps, 6))
        self._l_map = np.vstack([c, np.zeros_like(c), zero_c])
        self._u_map = np.vstack([np.zeros_like(c), c, zero_c])

    # -- per step ------------------------------------------------------------------------------
    def hessian(self, weights: tuple[float, float, float]) -> np.ndarray:
        """``P`` of Eq. (24) for ``(Q_d, Q_v, Q_a)``: ``P0 + sum_k Q_k P_k``."""
        w = np.asarray(weights, dtype=float)
        return self._p_const + (w @ self._p_pieces).reshape(self.n_x, self.n_x)

    def qp(
        self, xi: np.ndarray, v_h: float, a_f: float, weights: tuple[float, float, float]
    ) -> QpData:
        """The QP for state ``xi = [dd, dv, a_h, u(k-1)]``, host speed, lead acceleration."""
        w = np.asarray(weights, dtype=float)
        z = np.array([xi[0], xi[1], xi[2], xi[3], a_f])
        q = w @ (self._q_pieces @ z).reshape(3, self.n_x)
        z6 = np.append(z, v_h)
        return QpData(
            P=self.hessian(w),
            q=q,
            A=self.A,
            l=self._l_const - self._l_map @ z6,
            u=self._u_const - self._u_map @ z6,
        )

    def predict(
        self, xi: np.ndarray, du: np.ndarray, a_f: float, v_h: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Predicted ``xi(k+1..k+N_p)`` (shape (N_p, 4)) and ``v_h(k+1..k+N_p)`` (N_p,)."""
        y = self.a_d @ xi + self.b_d @ du + self.g_d * a_f
        v = v_h + self.speed_xi @ xi + self.speed_du @ du + self.speed_w * a_f
        return y.reshape(-1, 4), v


@dataclass(frozen=True)
class MpcStepResult:
    """What one MPC step decided."""

    du0: float
    """First move ``du(k)`` [m/s^2], applied as ``u(k) = u(k-1) + du(k)``."""
    slacks: dict[str, float]
    """Optimal slack ``eps`` per family (``dd, dv, du, u, v``); NaN on hold. The bound it
    relaxes moves by ``MpcParams.relaxation_scale(family) * eps`` in the constraint's unit."""
    status: str
    """Solver status; ``a:..->b:..`` when back-end ``b`` replaced a failed ``a``; ``hold(..)``
    when both failed."""
    solve_time_s: float
    """Wall time of QP update + solve (both back-ends on a fallback)."""
    fallback: bool
    """``True`` when the primary back-end failed this step."""


_NAN_SLACKS = dict.fromkeys(SLACK_FAMILIES, math.nan)


class MpcFollowLaw:
    """FC-mode MPC honouring :class:`~acc_sumo.controller.base.FollowLaw`.

    Each step: ``(Q_d, Q_v, Q_a) = weights(state)`` (constant for the constant-weight MPC, the
    fuzzy scheduler for the dynamic MPC), assemble the QP, update the warm-started back-end, solve,
    apply the first move ``u(k) = u(k-1) + du(k)``.

    Fallback (a solver failure never stops the run): if the primary back-end raises or returns a
    non-optimal status, the other back-end (set up on demand from the current data) solves the same
    QP; if that also fails, the law holds ``u(k) = u(k-1)`` (``du = 0``). Each step with a failed
    primary increments ``failures`` (``holds`` counts the steps held); the log flags it with
    ``solver_fallback = 1``. A back-end that raised is set up afresh on the next step.

    Default back-end: DAQP. Both agree with an exact (Clarabel) solution to Clarabel's own accuracy
    (~4e-6 on the first move; OSQP and DAQP agree with each other to ~2e-11), but DAQP, an
    active-set method, is exact by construction and about 25x faster per step on random states
    (median ~32 us vs ~0.8 ms, p99 ~76 us vs ~16 ms; ``acc-sumo bench``). OSQP, the
    solver the paper names, is the fallback.
    """

    def __init__(
        self,
        params: MpcParams,
        weights: Callable[[FollowState], tuple[float, float, float]],
        backend: str = DEFAULT_BACKEND,
        name: str = "mpc",
        model: FollowingModelParams | None = None,
        timing: Timing | None = None,
    ) -> None:
        if backend not in BACKENDS:
            raise KeyError(f"unknown QP back-end {backend!r}; choose one of {sorted(BACKENDS)}")
        self.params = params
        self.weights = weights
        self.name = name
        self.problem = MpcProblem(params, model, timing)
        self.model = self.problem.model
        self.backend_names = (backend, next(b for b in BACKENDS if b != backend))
        self.failures = 0
        self.holds = 0
        self.reset()

    def reset(self) -> None:
        """Drop the solver workspaces (warm starts) and the counters."""
        self._backends: dict[str, QpBackend | None] = dict.fromkeys(self.backend_names)
        self.failures = 0
        self.holds = 0
        self.last: MpcStepResult | None = None
        self._forced_failure = False
        self._weights: tuple[float, float, float] = (math.nan, math.nan, math.nan)

    def _solve_with(self, name: str, data: QpData) -> QpSolution:
        """Update (or set up) back-end ``name`` and solve; exceptions become a failed solution."""
        if self._forced_failure:  # an injected qp_failure: every back-end fails this step
            return QpSolution(np.full(self.problem.n_x, np.nan), "injected_failure", False)
        try:
            backend = self._backends[name]
            if backend is None:
                backend = BACKENDS[name]()
                backend.setup(*data)
                self._backends[name] = backend
            else:
                backend.update(P=data.P, q=data.q, l=data.l, u=data.u)
            return backend.solve()
        except Exception as error:  # any solver error must not stop the run
            self._backends[name] = None  # set up afresh next time
            return QpSolution(np.full(self.problem.n_x, np.nan), f"error:{error!r}", False)

    def solve(self, state: FollowState, a_des_previous_mps2: float) -> MpcStepResult:
        """One MPC decision for ``state`` and ``u(k-1)`` (without side effects on the output)."""
        start = time.perf_counter()  # the logged time covers weights, QP assembly and solve
        self._weights = tuple(float(x) for x in self.weights(state))  # type: ignore[assignment]
        xi = np.array([state.dd_m, state.dv_mps, state.a_ego_mps2, a_des_previous_mps2])
        data = self.problem.qp(xi, state.v_ego_mps, state.a_lead_mps2, self._weights)
        primary, secondary = self.backend_names
        solution = self._solve_with(primary, data)
        status, fallback = solution.status, not solution.ok
        if fallback:
            self.failures += 1
            solution = self._solve_with(secondary, data)
            status = f"{primary}:{status}->{secondary}:{solution.status}"
        elapsed = time.perf_counter() - start
        n_c = self.problem.n_du
        if solution.ok:
            du0 = float(solution.x[0])
            slacks = dict(zip(SLACK_FAMILIES, map(float, solution.x[n_c:]), strict=True))
        else:
            self.holds += 1
            du0, slacks, status = 0.0, dict(_NAN_SLACKS), f"hold({status})"
        return MpcStepResult(du0, slacks, status, elapsed, fallback)

    def step(self, state: FollowState, a_des_previous_mps2: float) -> float:
        """``u(k) = u(k-1) + du(k)``: only the first move of the optimal sequence is applied."""
        self.last = self.solve(state, a_des_previous_mps2)
        return a_des_previous_mps2 + self.last.du0

    def log(self) -> dict[str, float | str]:
        """Weights, solver timing/status/fallback and the five slacks of the last step."""
        last = self.last
        q_d, q_v, q_a = self._weights
        slacks = last.slacks if last is not None else _NAN_SLACKS
        return {
            "Q_d": q_d,
            "Q_v": q_v,
            "Q_a": q_a,
            "solve_time_us": last.solve_time_s * 1e6 if last is not None else math.nan,
            "solver_status": last.status if last is not None else "",
            "solver_fallback": int(last.fallback) if last is not None else 0,
            **{f"slack_{family}": slacks[family] for family in SLACK_FAMILIES},
        }

    def inject_fault(self, kind: str, active: bool) -> None:
        """``qp_failure``: while active, every back-end's solve fails (the fallback is tested)."""
        if kind == "qp_failure":
            self._forced_failure = active

    def counts(self) -> dict[str, int]:
        """Steps whose primary back-end failed, and steps held at ``u(k-1)``."""
        return {"solver_failures": self.failures, "solver_holds": self.holds}
