"""Comfort metrics: RMS acceleration and jerk, ISO 15622-style counts, cruise speed error."""

from __future__ import annotations

import numpy as np
import pandas as pd

ISO_ACCEL_LIMIT_MPS2 = 2.0
"""ISO 15622 comfort limit on ACC acceleration (m/s^2)."""
ISO_DECEL_LIMIT_MPS2 = 3.5
"""ISO 15622 limit on the ACC deceleration averaged over :data:`ISO_DECEL_WINDOW_S` (m/s^2)."""
ISO_DECEL_WINDOW_S = 2.0
"""Averaging window of the ISO 15622 deceleration limit (s)."""
ISO_JERK_LIMIT_MPS3 = 2.5
"""ISO 15622 comfort limit on jerk at speed (m/s^3)."""
ISO_JERK_MIN_SPEED_MPS = 5.0
"""The jerk check applies above this ego speed (m/s), "at speed".

ISO 15622 allows more jerk at low speed than at high speed; this simplified check applies the
high-speed 2.5 m/s^3 limit above 5 m/s and checks nothing below, rather than interpolate a
speed-dependent limit. The ISO thresholds here are comfort references, not a conformance test."""


def _rms_or_none(values: np.ndarray) -> float | None:
    """Root mean square of a possibly empty sample; ``None`` when empty."""
    return float(np.sqrt(np.mean(np.square(values)))) if len(values) else None


def cruise_speed_error_rms_mps(trace: pd.DataFrame, set_speed_mps: float | None) -> float | None:
    """RMS of ``v_ego_mps - set_speed_mps`` over the cruise-mode steps (m/s).

    The set speed is a scenario setting, not a trace column, so it is an argument; ``None``
    without it or without cruise steps.
    """
    if set_speed_mps is None:
        return None
    v = trace["v_ego_mps"].to_numpy(dtype=float)[(trace["mode"] == "cruise").to_numpy()]
    return _rms_or_none(v - set_speed_mps)


def comfort_metrics(trace: pd.DataFrame, step_s: float) -> dict:
    """RMS acceleration and jerk, and ISO 15622-style comfort checks reported as counts.

    - ``rms_accel_mps2``, ``rms_jerk_mps3``: RMS of ``a_ego_mps2`` (m/s^2) and ``jerk_mps3``
      (m/s^3) over all steps of the run (not only the driving period, so that runs of one
      scenario share the denominator).
    - ``iso_accel_over_2_count``: steps with ``a_ego_mps2 > ISO_ACCEL_LIMIT_MPS2`` (2 m/s^2).
    - ``iso_decel_over_3p5_2s_count``: steps whose trailing mean of ``a_ego_mps2`` over the last
      ``round(2 s / step_s)`` steps (this one included) is below -3.5 m/s^2; the first steps,
      before a full 2 s window exists, are not checked.
    - ``iso_jerk_over_2p5_count``: steps with ``|jerk_mps3| > ISO_JERK_LIMIT_MPS3`` (2.5 m/s^3)
      while ``v_ego_mps > ISO_JERK_MIN_SPEED_MPS`` (5 m/s, "at speed"). The jerk is the trace's
      per-step backward difference, not the standard's 1 s average, so the check is strict.

    The counts are reported, never treated as failures: the paper's controllers are not
    designed to ISO 15622 limits.
    """
    a = trace["a_ego_mps2"].to_numpy(dtype=float)
    jerk = trace["jerk_mps3"].to_numpy(dtype=float)
    v = trace["v_ego_mps"].to_numpy(dtype=float)
    window = max(1, round(ISO_DECEL_WINDOW_S / step_s))
    trailing_mean = pd.Series(a).rolling(window, min_periods=window).mean().to_numpy()
    at_speed = v > ISO_JERK_MIN_SPEED_MPS
    return {
        "rms_accel_mps2": _rms_or_none(a),
        "rms_jerk_mps3": _rms_or_none(jerk),
        "iso_accel_over_2_count": int((a > ISO_ACCEL_LIMIT_MPS2).sum()),
        "iso_decel_over_3p5_2s_count": int((trailing_mean < -ISO_DECEL_LIMIT_MPS2).sum()),
        "iso_jerk_over_2p5_count": int((at_speed & (np.abs(jerk) > ISO_JERK_LIMIT_MPS3)).sum()),
    }
