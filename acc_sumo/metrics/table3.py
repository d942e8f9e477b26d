"""The paper's Table 3 metrics: driving period, accelerations, jerk, speed, gap and distance
error, plus the same jerk rows from the IMU's measured acceleration."""

from __future__ import annotations

import numpy as np
import pandas as pd

from acc_sumo.metrics.safety import min_gap_m

PAPER_TABLE3_KEYS = (
    "driving_time_s",
    "average_accel_mps2",
    "average_decel_mps2",
    "max_abs_jerk_mps3",
    "average_abs_jerk_mps3",
    "average_speed_mps",
    "min_gap_m",
    "max_distance_error_m",
)
"""The paper's Table 3 rows, in its order (definitions in :func:`table3_metrics`)."""

MOVING_SPEED_MPS = 0.05
"""The host counts as moving above this speed (m/s); it delimits the Table 3 driving period."""


def _mean_or_none(values: np.ndarray) -> float | None:
    """Mean of a possibly empty sample; ``None`` when empty."""
    return float(np.mean(values)) if len(values) else None


def driving_period(trace: pd.DataFrame) -> np.ndarray:
    """Boolean mask of the steps of the Table 3 driving period.

    The period starts at the first step with ``v_ego_mps > MOVING_SPEED_MPS`` (0.05 m/s) and ends
    at the first step of the final standstill, i.e. the step right after the last one above
    0.05 m/s, from which on the host stays at or below 0.05 m/s to the end of the run. If the host
    is still moving at the last step, the period ends there. Both ends are included; a stop and
    restart inside the period is part of it. All ``False`` if the host never moves.
    """
    v = trace["v_ego_mps"].to_numpy(dtype=float)
    moving = np.flatnonzero(v > MOVING_SPEED_MPS)
    mask = np.zeros(len(v), dtype=bool)
    if len(moving):
        mask[moving[0] : min(moving[-1] + 1, len(v) - 1) + 1] = True
    return mask


def driving_time_s(trace: pd.DataFrame) -> float | None:
    """Duration of the :func:`driving_period`, last minus first ``t_s`` (s); ``None`` if the
    host never moves."""
    t = trace["t_s"].to_numpy(dtype=float)[driving_period(trace)]
    return float(t[-1] - t[0]) if len(t) else None


def max_distance_error_m(trace: pd.DataFrame) -> float | None:
    """The paper's "max distance error (while dd < 0)": min of ``dd_m`` (m) over the follow-mode
    steps with ``dd_m < 0``, a negative number (too close by that much); ``None`` if dd never
    goes negative."""
    dd = trace["dd_m"].to_numpy(dtype=float)[(trace["mode"] == "follow").to_numpy()]
    negative = dd[dd < 0.0]
    return float(negative.min()) if len(negative) else None


def table3_metrics(trace: pd.DataFrame) -> dict:
    """The paper's Table 3 rows (:data:`PAPER_TABLE3_KEYS`); averages over the driving period.

    - ``driving_time_s``: :func:`driving_time_s` (s).
    - ``average_accel_mps2``: mean of ``a_ego_mps2`` over the driving-period steps with a > 0
      (m/s^2); ``None`` without such steps.
    - ``average_decel_mps2``: mean of ``a_ego_mps2`` over the driving-period steps with a < 0, a
      negative number as the paper prints it (m/s^2); ``None`` without such steps.
    - ``max_abs_jerk_mps3``: max of ``|jerk_mps3|`` over the whole run (m/s^3).
    - ``average_abs_jerk_mps3``: mean of ``|jerk_mps3|`` over the driving period (m/s^3).
    - ``average_speed_mps``: mean of ``v_ego_mps`` over the driving period (m/s); with the
      uniform control period, the driven distance over the driving time.
    - ``min_gap_m``: :func:`min_gap_m` (m).
    - ``max_distance_error_m``: :func:`max_distance_error_m` (m).
    """
    period = driving_period(trace)
    a = trace["a_ego_mps2"].to_numpy(dtype=float)[period]
    jerk = np.abs(trace["jerk_mps3"].to_numpy(dtype=float))
    v = trace["v_ego_mps"].to_numpy(dtype=float)[period]
    return {
        "driving_time_s": driving_time_s(trace),
        "average_accel_mps2": _mean_or_none(a[a > 0.0]),
        "average_decel_mps2": _mean_or_none(a[a < 0.0]),
        "max_abs_jerk_mps3": float(jerk.max()),
        "average_abs_jerk_mps3": _mean_or_none(jerk[period]),
        "average_speed_mps": _mean_or_none(v),
        "min_gap_m": min_gap_m(trace),
        "max_distance_error_m": max_distance_error_m(trace),
    }


def measured_jerk_metrics(trace: pd.DataFrame) -> dict:
    """The Table 3 jerk rows of the IMU's acceleration, beside the plant's true ones.

    - ``max_abs_jerk_meas_mps3``: max of ``|jerk_meas_mps3|`` over the whole run (m/s^3).
    - ``average_abs_jerk_meas_mps3``: mean of ``|jerk_meas_mps3|`` over the driving period
      (m/s^3).

    ``jerk_meas_mps3`` is the step difference of ``a_ego_meas_mps2``, what the controllers read
    (``acc_sumo.sensors.imu``), as the paper measured its Table 3 jerk on the vehicle; steps
    where the IMU read NaN are skipped. Both ``None`` without that column (SUMO peers) or
    without a finite value. With ideal sensing the IMU is ideal and they equal the true ones.
    """
    if "jerk_meas_mps3" not in trace.columns:
        return {"max_abs_jerk_meas_mps3": None, "average_abs_jerk_meas_mps3": None}
    jerk = np.abs(trace["jerk_meas_mps3"].to_numpy(dtype=float))
    finite = np.isfinite(jerk)
    period = driving_period(trace)
    return {
        "max_abs_jerk_meas_mps3": float(jerk[finite].max()) if finite.any() else None,
        "average_abs_jerk_meas_mps3": _mean_or_none(jerk[period & finite]),
    }
