"""Summary numbers of one run, computed from its trace table alone."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd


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
    }
