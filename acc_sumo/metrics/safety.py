"""Safety metrics: gap, time to collision and time headway to the true in-path road user."""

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


def min_ttc_s(trace: pd.DataFrame) -> float | None:
    """Minimum of :func:`time_to_collision_s` (s); ``None`` when the ego never closed in."""
    return _finite_or_none(float(time_to_collision_s(trace).min()))


HEADWAY_MIN_SPEED_MPS = 0.5
"""Time headway gap / v_ego is taken only above this ego speed (m/s); at standstill it diverges."""


def min_gap_m(trace: pd.DataFrame) -> float | None:
    """Minimum true inter-vehicle distance ``gap_m`` (m) over the run; ``None`` if there never
    was a target."""
    gap = trace["gap_m"].to_numpy(dtype=float)
    gap = gap[np.isfinite(gap)]
    return float(gap.min()) if len(gap) else None


def min_time_headway_s(trace: pd.DataFrame) -> float | None:
    """Minimum time headway ``max(gap_m, 0) / v_ego_mps`` (s) over the steps with a target and
    ``v_ego_mps > HEADWAY_MIN_SPEED_MPS`` (0.5 m/s); ``None`` without such steps."""
    gap = trace["gap_m"].to_numpy(dtype=float)
    v = trace["v_ego_mps"].to_numpy(dtype=float)
    valid = np.isfinite(gap) & (v > HEADWAY_MIN_SPEED_MPS)
    if not valid.any():
        return None
    return float((np.maximum(gap[valid], 0.0) / v[valid]).min())
