"""Summary numbers of one run, computed from its trace table alone."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from acc_sumo.controller.mpc import MpcParams


def _finite_or_none(value: float) -> float | None:
    """JSON has no infinity or NaN: such values become ``null``."""
    return float(value) if math.isfinite(value) else None


def time_to_collision_s(trace: pd.DataFrame) -> np.ndarray:
    """TTC = gap / closing speed where the ego closes in on its target, else +inf."""
    closing = (trace["v_ego_mps"] - trace["v_lead_mps"]).to_numpy(dtype=float)
    gap = trace["gap_m"].to_numpy(dtype=float)
    ttc = np.full(len(trace), np.inf)
    valid = np.isfinite(gap) & (closing > 0)
    ttc[valid] = np.maximum(gap[valid], 0.0) / closing[valid]
    return ttc


_MPC = MpcParams()
MPC_BOUNDS = {
    "dd": _MPC.dd_bounds_m,
    "dv": _MPC.dv_bounds_mps,
    "du": _MPC.du_bounds_mps2,
    "u": _MPC.u_bounds_mps2,
    "v": _MPC.v_bounds_mps,
}
"""The bounds of Eq. (18)-(21), used to report how far any controller's run left them."""
SOFT_LIMIT_FAMILIES = ("dd", "dv", "du", "u", "v")
"""The MPC's five soft-constraint families, Eq. (18)-(23), in slack order."""
SLACK_ACTIVE = 1e-6
"""A slack above this counts as the soft limit being exceeded in the prediction."""


def mpc_metrics(trace: pd.DataFrame) -> dict:
    """Solve times and soft-limit activity of an MPC run (empty for other controllers).

    ``soft_<family>_active_fraction`` is the share of follow-mode steps whose optimal plan
    needed that family's slack (the predicted trajectory leaves the bound); ``soft_<family>
    _max_slack`` the largest slack, in the family's unit (``r = -/+1``).
    """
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
    for family in SOFT_LIMIT_FAMILIES:
        slack = solved[f"slack_{family}"].to_numpy(dtype=float)
        active = slack > SLACK_ACTIVE
        result[f"soft_{family}_active_fraction"] = float(active.mean()) if len(slack) else None
        result[f"soft_{family}_max_slack"] = float(slack.max()) if len(slack) else None
    return result


def limit_exceedance(trace: pd.DataFrame, bounds: dict[str, tuple[float, float]]) -> dict:
    """How often and by how much the applied follow-mode trajectory left each MPC bound.

    Computed for every controller from the trace: ``dd_m``, ``dv_mps``, the applied move
    ``du`` (change of ``a_des_mps2`` per step), ``u = a_des_mps2`` and ``v_ego_mps``.
    """
    follow = trace[trace["mode"] == "follow"]
    a_des = trace["a_des_mps2"].to_numpy(dtype=float)
    du = np.diff(a_des, prepend=a_des[0])[(trace["mode"] == "follow").to_numpy()]
    signals = {
        "dd": follow["dd_m"].to_numpy(dtype=float),
        "dv": follow["dv_mps"].to_numpy(dtype=float),
        "du": du,
        "u": follow["a_des_mps2"].to_numpy(dtype=float),
        "v": follow["v_ego_mps"].to_numpy(dtype=float),
    }
    result = {}
    for family, values in signals.items():
        low, high = bounds[family]
        excess = np.maximum(np.maximum(low - values, values - high), 0.0)
        outside = excess > 1e-9
        result[f"exceed_{family}_fraction"] = float(outside.mean()) if len(values) else None
        result[f"exceed_{family}_max"] = float(excess.max()) if len(values) else None
    return result


SENSING_SOURCES = ("radar_raw", "camera_raw", "radar", "camera", "fused")
"""Estimates of the reference object logged per step by the fused perception: each sensor's
raw frame, its preprocessed tracks, and the fusion output."""


def sensing_metrics(trace: pd.DataFrame) -> dict:
    """Sensing error on the reference object (``ref_*`` columns), per sensor and fused.

    ``<s>_long_rmse_m`` / ``<s>_lat_rmse_m``: RMS error of the estimate against the truth over
    the steps where both exist; ``<s>_lost_fraction``: share of the steps with the reference
    object inside the preprocessing gates (``ref_in_view``), from the source's first estimate
    of it on, with no estimate (lost frames, missed detections, tracks dropped). Counting from
    the first estimate leaves out the 5-cycle validation delay, which is not a lost frame.
    Empty for ``ideal``.
    """
    if "fused_x_m" not in trace.columns:
        return {}
    has_reference = trace["ref_x_m"].notna().to_numpy() & trace["ref_in_view"].to_numpy(bool)
    result: dict = {"sensing_reference_steps": int(has_reference.sum())}
    for source in SENSING_SOURCES:
        x = trace[f"{source}_x_m"].to_numpy(dtype=float)
        y = trace[f"{source}_y_m"].to_numpy(dtype=float)
        seen = has_reference & np.isfinite(x)
        dx = x[seen] - trace["ref_x_m"].to_numpy(dtype=float)[seen]
        dy = y[seen] - trace["ref_y_m"].to_numpy(dtype=float)[seen]
        result[f"{source}_long_rmse_m"] = float(np.sqrt(np.mean(dx**2))) if seen.any() else None
        result[f"{source}_lat_rmse_m"] = float(np.sqrt(np.mean(dy**2))) if seen.any() else None
        acquired = np.cumsum(seen) > 0
        window = has_reference & acquired
        lost = window & ~np.isfinite(x)
        result[f"{source}_lost_fraction"] = (
            float(lost.sum() / window.sum()) if window.any() else None
        )
    return result


def run_metrics(trace: pd.DataFrame, step_s: float) -> dict:
    """Safety and comfort numbers of one run (``metrics.json``).

    ``max_decel_mps2`` is the most negative acceleration (a negative number, as the paper
    prints it); ``min_gap_m`` and ``min_ttc_s`` are ``null`` when there never was a target
    (respectively, never a closing one).
    """
    gap = trace["gap_m"].to_numpy(dtype=float)
    has_gap = np.isfinite(gap)
    collided = trace["collision"].to_numpy(dtype=bool)
    modes = trace["mode"].to_numpy()
    return {
        "collision": bool(collided.any()),
        "collision_t_s": float(trace["t_s"][collided].iloc[0]) if collided.any() else None,
        "min_gap_m": float(gap[has_gap].min()) if has_gap.any() else None,
        "min_ttc_s": _finite_or_none(float(time_to_collision_s(trace).min())),
        "max_accel_mps2": float(trace["a_ego_mps2"].max()),
        "max_decel_mps2": float(trace["a_ego_mps2"].min()),
        "max_abs_jerk_mps3": float(trace["jerk_mps3"].abs().max()),
        "max_speed_mps": float(trace["v_ego_mps"].max()),
        "final_speed_mps": float(trace["v_ego_mps"].iloc[-1]),
        "mode_switches": int((modes[1:] != modes[:-1]).sum()),
        "steps": len(trace),
        "sim_time_s": float(trace["t_s"].iloc[-1]),
        "step_s": step_s,
        **mpc_metrics(trace),
        **limit_exceedance(trace, MPC_BOUNDS),
    }
