"""Benchmark of one MPC step per QP back-end (``acc-sumo bench``).

One step is what the closed loop pays every control period: the weights change, the QP of
Eq. (24) is assembled, the back-end is updated and solved (:meth:`MpcFollowLaw.step`). States are
drawn at random over realistic ranges, so consecutive QPs are unrelated and warm starts help
little: a pessimistic figure for a smooth closed loop. Each first move is compared with the exact
optimum from Clarabel (interior point, tight tolerances; a run-time dependency).
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
import scipy.sparse as sp

from acc_sumo.controller.base import FollowState
from acc_sumo.controller.mpc import MpcFollowLaw, MpcParams, QpData
from acc_sumo.controller.qp import BACKENDS

STATE_RANGES = {
    "dd_m": (-30.0, 30.0),
    "dv_mps": (-10.0, 10.0),
    "a_ego_mps2": (-4.0, 2.0),
    "u_prev_mps2": (-5.0, 5.0),
    "v_ego_mps": (0.0, 40.0),
    "a_lead_mps2": (-3.0, 2.0),
    "Q_d": (0.0, 7.5),
    "Q_v": (0.0, 5.0),
    "Q_a": (0.0, 5.0),
}
"""Sampling ranges: the fuzzy universes and output ranges (``acc_sumo.controller.fuzzy``) and
plausible states."""


def exact_first_move(data: QpData, tol: float = 1e-10) -> float:
    """First move of the QP solved by Clarabel (``l <= Ax <= u`` as two non-negative cones)."""
    import clarabel

    P, q, A, l, u = data  # noqa: E741
    finite_u, finite_l = np.isfinite(u), np.isfinite(l)
    a = sp.csc_matrix(np.vstack([A[finite_u], -A[finite_l]]))
    b = np.concatenate([u[finite_u], -l[finite_l]])
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = tol
    solver = clarabel.DefaultSolver(
        sp.csc_matrix(np.triu(P)), q, a, b, [clarabel.NonnegativeConeT(len(b))], settings
    )
    solution = solver.solve()
    if str(solution.status) not in ("Solved", "AlmostSolved"):
        return float("nan")
    return float(solution.x[0])


def random_states(n_states: int, seed: int) -> pd.DataFrame:
    """``n_states`` random states and weights, one row each, columns as :data:`STATE_RANGES`."""
    rng = np.random.default_rng(seed)
    return pd.DataFrame(
        {name: rng.uniform(lo, hi, n_states) for name, (lo, hi) in STATE_RANGES.items()}
    )


def benchmark_mpc(n_states: int = 2000, seed: int = 0) -> pd.DataFrame:
    """Time one MPC step per back-end on random states; one row per back-end per state.

    Columns: ``backend``, ``state`` (row of :func:`random_states`), ``step_us`` (wall time of
    :meth:`MpcFollowLaw.step`), ``solve_us`` (update + solve only), ``du0_mps2``,
    ``du0_exact_mps2`` (Clarabel), ``first_move_error_mps2``, ``status``, ``fallback``.
    """
    states = random_states(n_states, seed)
    params = MpcParams()
    current = {"weights": (0.0, 0.0, 0.0)}
    rows: list[dict[str, float | str | int]] = []
    exact: list[float] = []
    for backend in BACKENDS:
        law = MpcFollowLaw(params, lambda _state: current["weights"], backend=backend)
        for i, s in enumerate(states.itertuples(index=False)):
            state = FollowState(s.dd_m, s.dv_mps, s.a_ego_mps2, s.a_lead_mps2, s.v_ego_mps)
            current["weights"] = (s.Q_d, s.Q_v, s.Q_a)
            start = time.perf_counter()
            u_now = law.step(state, s.u_prev_mps2)
            elapsed = time.perf_counter() - start
            if len(exact) <= i:
                xi = np.array([s.dd_m, s.dv_mps, s.a_ego_mps2, s.u_prev_mps2])
                data = law.problem.qp(xi, s.v_ego_mps, s.a_lead_mps2, current["weights"])
                exact.append(exact_first_move(data))
            assert law.last is not None
            du0 = u_now - s.u_prev_mps2
            rows.append(
                {
                    "backend": backend,
                    "state": i,
                    "step_us": elapsed * 1e6,
                    "solve_us": law.last.solve_time_s * 1e6,
                    "du0_mps2": du0,
                    "du0_exact_mps2": exact[i],
                    "first_move_error_mps2": abs(du0 - exact[i]),
                    "status": law.last.status,
                    "fallback": int(law.last.fallback),
                }
            )
    return pd.DataFrame(rows)


def summarise(table: pd.DataFrame) -> pd.DataFrame:
    """Median and p99 step time, fallbacks and the largest first-move error per back-end."""
    grouped = table.groupby("backend", sort=False)
    return pd.DataFrame(
        {
            "median_us": grouped["step_us"].median(),
            "p99_us": grouped["step_us"].quantile(0.99),
            "max_us": grouped["step_us"].max(),
            "fallbacks": grouped["fallback"].sum(),
            "max_first_move_error": grouped["first_move_error_mps2"].max(),
        }
    )


def main(n_states: int = 2000, seed: int = 0) -> None:
    """Print the benchmark summary table."""
    table = benchmark_mpc(n_states, seed)
    summary = summarise(table)
    with pd.option_context("display.float_format", "{:.3g}".format):
        print(f"MPC step (weights + QP assembly + update + solve), {n_states} random states:")
        print(summary.to_string())
    if {"osqp", "daqp"} <= set(summary.index):
        ratio = summary.loc["osqp"] / summary.loc["daqp"]
        print(f"ratio osqp/daqp: median {ratio['median_us']:.1f}x, p99 {ratio['p99_us']:.1f}x")
        moves = table.pivot(index="state", columns="backend", values="du0_mps2")
        gap = (moves["osqp"] - moves["daqp"]).abs().max()
        print(f"max |du0 osqp - du0 daqp|: {gap:.2e} m/s^2 (Clarabel's own accuracy is ~1e-6)")
    failed = table.drop_duplicates("state")["du0_exact_mps2"].isna().sum()
    print(f"exact reference (Clarabel) failed on {failed} of {n_states} states")


if __name__ == "__main__":
    main()
