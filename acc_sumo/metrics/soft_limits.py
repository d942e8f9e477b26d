"""MPC metrics: solve times and soft-limit activity of the plan, and how far every
controller's applied trajectory left the MPC's bounds (Eq. 18-22)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from acc_sumo.controller.mpc import MpcParams
from acc_sumo.controller.soft_constraints import SOFT_CONSTRAINTS, family_names

SLACK_ACTIVE = 1e-6
"""A slack above this counts as the soft limit being exceeded in the prediction."""


def mpc_bounds(mpc: MpcParams) -> dict[str, tuple[float, float]]:
    """The bounds of Eq. (18)-(21) of ``mpc``, by soft-limit family: how far any controller's
    run left them is reported against the run's own MPC parameters."""
    return {constraint.name: constraint.bounds(mpc) for constraint in SOFT_CONSTRAINTS}


def mpc_metrics(trace: pd.DataFrame, mpc: MpcParams | None = None) -> dict:
    """Solve times and soft-limit activity of an MPC run (empty for other controllers).

    ``soft_<family>_active_fraction`` is the share of follow-mode steps whose optimal plan
    needed that family's slack (the predicted trajectory leaves the bound);
    ``soft_<family>_max_relaxation`` the largest widening of that bound in the plan, in the
    constraint's own unit: the slack ``eps`` times ``max(|r_min|, |r_max|)`` of the run's MPC
    (Eq. 22, ``MpcParams.relaxation_scale``), i.e. by how much the plan violates the bound.
    """
    mpc = mpc or MpcParams()
    if "solve_time_us" not in trace.columns:
        return {}
    solved = trace[trace["solve_time_us"].notna()]
    times = solved["solve_time_us"].to_numpy(dtype=float)
    result: dict = {
        "mpc_steps": len(solved),
        "solve_time_median_us": float(np.median(times)) if len(times) else None,
        "solve_time_p99_us": float(np.percentile(times, 99)) if len(times) else None,
        "solver_fallbacks": int(solved["solver_fallback"].sum()),
    }
    for family in family_names():
        slack = solved[f"slack_{family}"].to_numpy(dtype=float)
        active = slack > SLACK_ACTIVE
        result[f"soft_{family}_active_fraction"] = float(active.mean()) if len(slack) else None
        widening = slack * mpc.relaxation_scale(family)
        result[f"soft_{family}_max_relaxation"] = float(widening.max()) if len(slack) else None
    return result


def _applied_signals(trace: pd.DataFrame) -> dict[str, np.ndarray]:
    """Each family's signal over the follow-mode steps of the applied trajectory."""
    follow = trace[trace["mode"] == "follow"]
    a_des = trace["a_des_mps2"].to_numpy(dtype=float)
    du = np.diff(a_des, prepend=a_des[0])[(trace["mode"] == "follow").to_numpy()]
    return {
        "dd": follow["dd_m"].to_numpy(dtype=float),
        "dv": follow["dv_mps"].to_numpy(dtype=float),
        "du": du,
        "u": follow["a_des_mps2"].to_numpy(dtype=float),
        "v": follow["v_ego_mps"].to_numpy(dtype=float),
    }


def limit_exceedance(trace: pd.DataFrame, bounds: dict[str, tuple[float, float]]) -> dict:
    """How often and by how much the applied follow-mode trajectory left each MPC bound.

    Computed for every controller from the trace: ``dd_m``, ``dv_mps``, the applied move
    ``du`` (change of ``a_des_mps2`` per step), ``u = a_des_mps2`` and ``v_ego_mps``, over the
    follow-mode steps where the signal is finite (``None`` without any).
    """
    signals = _applied_signals(trace)
    result = {}
    for family in family_names():
        values = signals[family]
        values = values[np.isfinite(values)]
        low, high = bounds[family]
        excess = np.maximum(np.maximum(low - values, values - high), 0.0)
        outside = excess > 1e-9
        result[f"exceed_{family}_fraction"] = float(outside.mean()) if len(values) else None
        result[f"exceed_{family}_max"] = float(excess.max()) if len(values) else None
    return result
