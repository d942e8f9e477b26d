"""Perception metrics: sensing error on the reference object, and phantom braking, false and
missed targets judged against the truth."""

from __future__ import annotations

import numpy as np
import pandas as pd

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


PHANTOM_DECEL_MPS2 = 2.0
"""A demand ``a_des_mps2`` below minus this (m/s^2) is a braking demand the metrics examine."""
PHANTOM_CLOSING_MPS = 0.5
"""The true target is "not closing" when ``v_ego_mps - v_lead_mps`` is at most this (m/s): the
speed ripple of steady following, not an approach."""
PHANTOM_HEADWAY_S = 0.8
"""The true target is "beyond" when its gap exceeds this time headway times ``v_ego_mps`` plus
:data:`PHANTOM_MIN_GAP_M`. 0.8 s is the shortest steady time gap ISO 15622 lets an ACC keep:
closer than that, braking to open the gap is justified; beyond it, a car that is not closing
gives no reason to demand more than 2 m/s^2."""
PHANTOM_MIN_GAP_M = 5.0
"""Distance part of the "beyond" test (m), so that holding the brake at standstill behind a
stopped car (a few metres, the spacing ``l``) is not a phantom."""
EPISODE_MERGE_S = 1.0
"""Braking steps separated by less than this (s) belong to one episode."""
TARGET_TOLERANCE_M = 2.0
"""A reported target is the true in-path road user when its gap is within this plus
:data:`TARGET_TOLERANCE_FRACTION` of the true gap (m)."""
TARGET_TOLERANCE_FRACTION = 0.1
"""Range-proportional part of that tolerance (-): 4.8 m at 28 m, 17 m at 150 m, several times
the fused range error, far less than the distance to the next car or a roadside pole."""
MISSED_TARGET_RANGE_M = 174.0
"""The radar's long range (ESR: 174 m): a true in-path road user within it should be reported
(also the ideal sensor's range, ``InPathParams.max_range_m``)."""


def _episodes(mask: np.ndarray, t: np.ndarray, merge_s: float) -> int:
    """Number of runs of ``True`` in ``mask``, runs less than ``merge_s`` apart merged."""
    times = t[mask]
    if len(times) == 0:
        return 0
    return 1 + int((np.diff(times) >= merge_s).sum())


def _target_agrees(trace: pd.DataFrame) -> np.ndarray:
    """Steps whose reported gap ``gap_meas_m`` is within the tolerance of the true ``gap_m``."""
    gap = trace["gap_m"].to_numpy(dtype=float)
    measured = trace["gap_meas_m"].to_numpy(dtype=float)
    tolerance = TARGET_TOLERANCE_M + TARGET_TOLERANCE_FRACTION * np.abs(gap)
    with np.errstate(invalid="ignore"):
        return np.abs(measured - gap) <= tolerance


def phantom_brake_events(trace: pd.DataFrame) -> int:
    """Distinct episodes of braking demanded for nothing.

    A step qualifies when the controller demands ``a_des_mps2 < -PHANTOM_DECEL_MPS2``
    (-2 m/s^2) and either there is no true in-path road user (``gap_m`` NaN) or the true one is
    not closing (``v_ego_mps - v_lead_mps <= PHANTOM_CLOSING_MPS``, 0.5 m/s) and is beyond
    ``PHANTOM_HEADWAY_S * v_ego_mps + PHANTOM_MIN_GAP_M`` (0.8 s and 5 m). Qualifying steps
    less than ``EPISODE_MERGE_S`` (1 s) apart form one episode; the count of episodes is
    returned. Truth columns only: it judges what the controller did, whatever the sensors.
    """
    a_des = trace["a_des_mps2"].to_numpy(dtype=float)
    gap = trace["gap_m"].to_numpy(dtype=float)
    v_ego = trace["v_ego_mps"].to_numpy(dtype=float)
    closing = v_ego - trace["v_lead_mps"].to_numpy(dtype=float)
    with np.errstate(invalid="ignore"):
        far_and_steady = (closing <= PHANTOM_CLOSING_MPS) & (
            gap > PHANTOM_HEADWAY_S * v_ego + PHANTOM_MIN_GAP_M
        )
    braking = a_des < -PHANTOM_DECEL_MPS2
    mask = braking & (np.isnan(gap) | far_and_steady)
    return _episodes(mask, trace["t_s"].to_numpy(dtype=float), EPISODE_MERGE_S)


def false_target_steps(trace: pd.DataFrame) -> int | None:
    """Steps where perception handed the controller a target (``gap_meas_m`` finite) that is
    not the true in-path road user: there is none (``gap_m`` NaN), or the reported gap differs
    from the true one by more than ``TARGET_TOLERANCE_M + TARGET_TOLERANCE_FRACTION * gap_m``
    (2 m + 10 %). ``None`` for a trace without ``gap_meas_m``."""
    if "gap_meas_m" not in trace.columns:
        return None
    reported = np.isfinite(trace["gap_meas_m"].to_numpy(dtype=float))
    return int((reported & ~_target_agrees(trace)).sum())


def missed_target_steps(trace: pd.DataFrame) -> int | None:
    """Steps with a true in-path road user ahead within ``MISSED_TARGET_RANGE_M`` (174 m,
    ``0 < gap_m <= 174``) that perception did not report: no target, or one at a clearly
    different distance (the tolerance of :func:`false_target_steps`; such a step counts in
    both). The steps a new target takes to be confirmed count too. ``None`` for a trace
    without ``gap_meas_m``."""
    if "gap_meas_m" not in trace.columns:
        return None
    gap = trace["gap_m"].to_numpy(dtype=float)
    with np.errstate(invalid="ignore"):
        present = (gap > 0.0) & (gap <= MISSED_TARGET_RANGE_M)
    return int((present & ~_target_agrees(trace)).sum())


def perception_metrics(trace: pd.DataFrame) -> dict:
    """Phantom braking, false and missed targets (:func:`phantom_brake_events`,
    :func:`false_target_steps`, :func:`missed_target_steps`), for any perception."""
    return {
        "phantom_brake_events": phantom_brake_events(trace),
        "false_target_steps": false_target_steps(trace),
        "missed_target_steps": missed_target_steps(trace),
    }
