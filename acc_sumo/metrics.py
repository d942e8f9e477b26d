"""Summary numbers of one run, computed from its trace table alone.

Every metric is a pure function of the trace (README "Outputs"); each docstring gives its exact
definition and unit. :data:`PAPER_TABLE3_KEYS` names the paper's Table 3 rows, and
:data:`METRIC_INFO` gives every comparable number a label, a unit and the direction that is better,
for comparison tables.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pandas as pd

from acc_sumo.controller.mpc import MpcParams
from acc_sumo.vehicle.params import VehicleParams

SUMMARY_KEYS: tuple[str, ...] = (
    "collision",
    "min_gap_m",
    "min_ttc_s",
    "max_accel_mps2",
    "max_decel_mps2",
    "max_abs_jerk_mps3",
    "max_abs_jerk_meas_mps3",
    "max_speed_mps",
    "final_speed_mps",
)
"""The headline metrics of a run: printed by ``acc-sumo run``, the rows of a comparison."""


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


def mpc_bounds(mpc: MpcParams) -> dict[str, tuple[float, float]]:
    """The bounds of Eq. (18)-(21) of ``mpc``, by soft-limit family: how far any controller's
    run left them is reported against the run's own MPC parameters."""
    return {
        "dd": mpc.dd_bounds_m,
        "dv": mpc.dv_bounds_mps,
        "du": mpc.du_bounds_mps2,
        "u": mpc.u_bounds_mps2,
        "v": mpc.v_bounds_mps,
    }


@dataclass(frozen=True)
class RunContext:
    """What the metrics need to know of the run beyond its trace (built by the simulation from
    the scenario and the settings)."""

    step_s: float
    """Control period, the trace's row spacing."""
    set_speed_mps: float | None = None
    """The driver's set speed (``[ego] set_speed_mps``), for the cruise speed error."""
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    """The run's host vehicle, for the battery energy."""
    mpc: MpcParams = field(default_factory=MpcParams)
    """The run's MPC parameters (its preset's), for the soft-limit bounds."""


SOFT_LIMIT_FAMILIES = ("dd", "dv", "du", "u", "v")
"""The MPC's five soft-constraint families, Eq. (18)-(23), in slack order."""
SLACK_ACTIVE = 1e-6
"""A slack above this counts as the soft limit being exceeded in the prediction."""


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
    for family in SOFT_LIMIT_FAMILIES:
        slack = solved[f"slack_{family}"].to_numpy(dtype=float)
        active = slack > SLACK_ACTIVE
        result[f"soft_{family}_active_fraction"] = float(active.mean()) if len(slack) else None
        widening = slack * mpc.relaxation_scale(family)
        result[f"soft_{family}_max_relaxation"] = float(widening.max()) if len(slack) else None
    return result


def limit_exceedance(trace: pd.DataFrame, bounds: dict[str, tuple[float, float]]) -> dict:
    """How often and by how much the applied follow-mode trajectory left each MPC bound.

    Computed for every controller from the trace: ``dd_m``, ``dv_mps``, the applied move
    ``du`` (change of ``a_des_mps2`` per step), ``u = a_des_mps2`` and ``v_ego_mps``, over the
    follow-mode steps where the signal is finite (``None`` without any).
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
        values = values[np.isfinite(values)]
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
    """Distinct episodes of braking demanded for nothing (issue 10).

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


MOVING_SPEED_MPS = 0.05
"""The host counts as moving above this speed (m/s); it delimits the Table 3 driving period."""
HEADWAY_MIN_SPEED_MPS = 0.5
"""Time headway gap / v_ego is taken only above this ego speed (m/s); at standstill it diverges."""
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


def _mean_or_none(values: np.ndarray) -> float | None:
    """Mean of a possibly empty sample; ``None`` when empty."""
    return float(np.mean(values)) if len(values) else None


def _rms_or_none(values: np.ndarray) -> float | None:
    """Root mean square of a possibly empty sample; ``None`` when empty."""
    return float(np.sqrt(np.mean(np.square(values)))) if len(values) else None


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


def min_gap_m(trace: pd.DataFrame) -> float | None:
    """Minimum true inter-vehicle distance ``gap_m`` (m) over the run; ``None`` if there never
    was a target."""
    gap = trace["gap_m"].to_numpy(dtype=float)
    gap = gap[np.isfinite(gap)]
    return float(gap.min()) if len(gap) else None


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


def min_time_headway_s(trace: pd.DataFrame) -> float | None:
    """Minimum time headway ``max(gap_m, 0) / v_ego_mps`` (s) over the steps with a target and
    ``v_ego_mps > HEADWAY_MIN_SPEED_MPS`` (0.5 m/s); ``None`` without such steps."""
    gap = trace["gap_m"].to_numpy(dtype=float)
    v = trace["v_ego_mps"].to_numpy(dtype=float)
    valid = np.isfinite(gap) & (v > HEADWAY_MIN_SPEED_MPS)
    if not valid.any():
        return None
    return float((np.maximum(gap[valid], 0.0) / v[valid]).min())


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


def battery_power_w(trace: pd.DataFrame, vehicle: VehicleParams) -> np.ndarray:
    """Battery power per step (W): positive drawn, negative regenerated.

    Mechanical motor power ``P_m = T omega`` from ``torque_actual_nm`` (the torque the plant
    delivers) and the motor speed ``omega = v_ego i0 / r`` (Eq. 3: i0 final drive ratio, r
    wheel radius). The battery supplies ``P_m / eta`` when ``P_m > 0`` and takes back
    ``P_m eta`` when ``P_m < 0`` (eta drivetrain efficiency, Table 2). Motor and battery
    losses beyond eta are not modelled, so a torque at standstill costs nothing.
    """
    torque = trace["torque_actual_nm"].to_numpy(dtype=float)
    omega = trace["v_ego_mps"].to_numpy(dtype=float) * vehicle.final_drive_ratio
    omega = omega / vehicle.wheel_radius_m
    mechanical = torque * omega
    eta = vehicle.drivetrain_efficiency
    return np.where(mechanical > 0.0, mechanical / eta, mechanical * eta)


ENERGY_KEYS = ("energy_drawn_wh", "energy_regenerated_wh", "energy_net_wh", "energy_per_km_wh")
"""The keys :func:`energy_metrics` returns."""


def energy_metrics(trace: pd.DataFrame, vehicle: VehicleParams) -> dict:
    """Battery energy of the run, from :func:`battery_power_w` integrated over ``t_s``.

    - ``energy_drawn_wh``: trapezoidal integral of the positive part of the battery power (Wh).
    - ``energy_regenerated_wh``: the same of the negative part, as a positive number (Wh). It
      is 0 for our runs: the plant has no regenerative braking (braking is by brake pressure
      only, Eq. 4), so ``torque_actual_nm >= 0`` and, with ``v >= 0``, ``P_m >= 0``.
    - ``energy_net_wh``: drawn minus regenerated (Wh).
    - ``energy_per_km_wh``: net energy per driven kilometre, distance
      ``x_ego_m[-1] - x_ego_m[0]`` (Wh/km); ``None`` when the host did not move forward.

    All ``None`` for a trace without ``torque_actual_nm`` (written before it was logged).
    """
    if "torque_actual_nm" not in trace.columns or len(trace) == 0:
        return dict.fromkeys(ENERGY_KEYS)
    power = battery_power_w(trace, vehicle)
    t = trace["t_s"].to_numpy(dtype=float)
    joule_per_wh = 3600.0
    drawn = float(np.trapezoid(np.maximum(power, 0.0), t)) / joule_per_wh
    regenerated = float(np.trapezoid(np.maximum(-power, 0.0), t)) / joule_per_wh
    net = drawn - regenerated
    x = trace["x_ego_m"].to_numpy(dtype=float)
    distance_km = float(x[-1] - x[0]) / 1000.0
    return {
        "energy_drawn_wh": drawn,
        "energy_regenerated_wh": regenerated,
        "energy_net_wh": net,
        "energy_per_km_wh": net / distance_km if distance_km > 0.0 else None,
    }


def _first_collided_with(trace: pd.DataFrame, collided: np.ndarray) -> str | None:
    """Id of the road user the ego hit first (``None``: no collision)."""
    if not collided.any() or "collision_with" not in trace.columns:
        return None
    return str(trace["collision_with"][collided].iloc[0]) or None


def _count_events(trace: pd.DataFrame, column: str) -> int | None:
    """Number of events in a column of comma-separated ids per step (``None``: no column)."""
    if column not in trace.columns:
        return None
    return int(sum(len(ids.split(",")) for ids in trace[column] if ids))


def run_metrics(trace: pd.DataFrame, run: RunContext) -> dict:
    """Safety, comfort, Table 3 and energy numbers of one run (``metrics.json``).

    ``max_decel_mps2`` is the most negative acceleration (a negative number, as the paper
    prints it); ``min_gap_m`` and ``min_ttc_s`` are ``null`` when there never was a target
    (respectively, never a closing one); ``max_abs_jerk_mps3`` is over the whole run. The
    Table 3 keys are defined in :func:`table3_metrics`, the comfort keys in
    :func:`comfort_metrics`, the energy keys (with the run's vehicle) in
    :func:`energy_metrics`, the soft-limit keys against the run's MPC bounds, the phantom
    braking, false and missed target keys in :func:`perception_metrics`.
    """
    step_s = run.step_s
    collided = trace["collision"].to_numpy(dtype=bool)
    modes = trace["mode"].to_numpy()
    return {
        "collision": bool(collided.any()),
        "collision_t_s": float(trace["t_s"][collided].iloc[0]) if collided.any() else None,
        "collision_with": _first_collided_with(trace, collided),
        "lane_changes_into_occupied": _count_events(trace, "lane_change_into_occupied"),
        "min_gap_m": min_gap_m(trace),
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
        **table3_metrics(trace),
        **measured_jerk_metrics(trace),
        "min_time_headway_s": min_time_headway_s(trace),
        "cruise_speed_error_rms_mps": cruise_speed_error_rms_mps(trace, run.set_speed_mps),
        **comfort_metrics(trace, step_s),
        **energy_metrics(trace, run.vehicle),
        **mpc_metrics(trace, run.mpc),
        **limit_exceedance(trace, mpc_bounds(run.mpc)),
        **perception_metrics(trace),
    }


Better = Literal["lower", "higher"]


@dataclass(frozen=True)
class MetricInfo:
    """How a comparison table shows one metric."""

    label: str
    """Row label, in words (e.g. "min inter distance")."""
    unit: str
    """Unit of the value ("m", "m/s^2", ...); empty for dimensionless fractions, counts, flags."""
    better: Better | None
    """Which value is better across controllers: "lower", "higher", or ``None`` when neither is
    (a trade-off, or a number that only describes the run). Booleans compare as 0/1."""

    def __post_init__(self) -> None:
        if self.better not in ("lower", "higher", None):
            raise ValueError(
                f"MetricInfo.better must be 'lower', 'higher' or None, got {self.better!r}"
            )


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

_FAMILY_UNITS = {"dd": "m", "dv": "m/s", "du": "m/s^2", "u": "m/s^2", "v": "m/s"}
"""Unit of each soft-limit family's bound and slack (``du``: change of u per control step)."""
_SOURCE_LABELS = {
    "radar_raw": "radar raw",
    "camera_raw": "camera raw",
    "radar": "radar track",
    "camera": "camera track",
    "fused": "fused",
}

METRIC_INFO: dict[str, MetricInfo] = {
    # Table 3. Driving time, speed and the average accelerations are a trade-off between
    # progress and comfort (the paper's best controller is neither the fastest nor the slowest),
    # so no direction is marked; jerk is lower-better, the gap and the (negative) distance
    # error higher-better, i.e. the closer to 0.
    "driving_time_s": MetricInfo("driving time", "s", None),
    "average_accel_mps2": MetricInfo("average acceleration", "m/s^2", None),
    "average_decel_mps2": MetricInfo("average deceleration", "m/s^2", None),
    "max_abs_jerk_mps3": MetricInfo("max jerk", "m/s^3", "lower"),
    "average_abs_jerk_mps3": MetricInfo("average jerk", "m/s^3", "lower"),
    "max_abs_jerk_meas_mps3": MetricInfo("max jerk (measured by the IMU)", "m/s^3", "lower"),
    "average_abs_jerk_meas_mps3": MetricInfo(
        "average jerk (measured by the IMU)", "m/s^3", "lower"
    ),
    "average_speed_mps": MetricInfo("average speed", "m/s", None),
    "min_gap_m": MetricInfo("min inter distance", "m", "higher"),
    "max_distance_error_m": MetricInfo("max distance error (dd < 0)", "m", "higher"),
    # Safety.
    "collision": MetricInfo("collision", "", "lower"),
    "min_ttc_s": MetricInfo("min time to collision", "s", "higher"),
    "min_time_headway_s": MetricInfo("min time headway", "s", "higher"),
    # Motion that describes the run: peak acceleration and braking answer the scenario (the
    # paper's best cut-in controller brakes hardest), so no direction.
    "max_accel_mps2": MetricInfo("max acceleration", "m/s^2", None),
    "max_decel_mps2": MetricInfo("max deceleration", "m/s^2", None),
    "max_speed_mps": MetricInfo("max speed", "m/s", None),
    "final_speed_mps": MetricInfo("final speed", "m/s", None),
    "mode_switches": MetricInfo("mode switches", "", None),
    "lane_changes_into_occupied": MetricInfo(
        "scripted lane changes into occupied space (a bench event, not the controller's)", "", None
    ),
    "cruise_speed_error_rms_mps": MetricInfo("cruise speed error (RMS)", "m/s", "lower"),
    # Comfort.
    "rms_accel_mps2": MetricInfo("RMS acceleration", "m/s^2", "lower"),
    "rms_jerk_mps3": MetricInfo("RMS jerk", "m/s^3", "lower"),
    "iso_accel_over_2_count": MetricInfo("steps with a > 2 m/s^2 (ISO 15622)", "", "lower"),
    "iso_decel_over_3p5_2s_count": MetricInfo(
        "steps with 2 s mean a < -3.5 m/s^2 (ISO 15622)", "", "lower"
    ),
    "iso_jerk_over_2p5_count": MetricInfo(
        "steps with |jerk| > 2.5 m/s^3 above 5 m/s (ISO 15622)", "", "lower"
    ),
    # Energy. More regeneration is not better by itself (it comes with more braking): the net
    # and per-km energies carry the comparison.
    "energy_drawn_wh": MetricInfo("battery energy drawn", "Wh", "lower"),
    "energy_regenerated_wh": MetricInfo("battery energy regenerated", "Wh", None),
    "energy_net_wh": MetricInfo("net battery energy", "Wh", "lower"),
    "energy_per_km_wh": MetricInfo("net battery energy per km", "Wh/km", "lower"),
    # Perception seen from the controller (truth against what it was handed).
    "phantom_brake_events": MetricInfo("phantom braking episodes", "", "lower"),
    "false_target_steps": MetricInfo("steps with a false target", "", "lower"),
    "missed_target_steps": MetricInfo("steps with the in-path target missed", "", "lower"),
    # MPC solver (solver_failures and solver_holds come from the controller's counts).
    "solve_time_median_us": MetricInfo("MPC solve time, median", "us", "lower"),
    "solve_time_p99_us": MetricInfo("MPC solve time, 99th percentile", "us", "lower"),
    "solver_fallbacks": MetricInfo("MPC solver fallbacks", "", "lower"),
    "solver_failures": MetricInfo("MPC solver failures", "", "lower"),
    "solver_holds": MetricInfo("MPC steps held at u(k-1) (both back-ends failed)", "", "lower"),
    # Safety layer, fail-safes and faults (counted by the loop's blocks, not by run_metrics).
    "steps_beyond_authority": MetricInfo("steps with the demand beyond authority", "", "lower"),
    "tor_events": MetricInfo("takeover requests", "", "lower"),
    "aeb_activations": MetricInfo("AEB braking activations", "", "lower"),
    "fcw_time_s": MetricInfo("first forward collision warning", "s", None),
    "invalid_input_steps": MetricInfo("steps with a NaN/inf input (held)", "", "lower"),
    "stale_measurement_steps": MetricInfo("steps with a stale target (dropped)", "", "lower"),
    "lost_targets": MetricInfo("targets lost in the path (fail-safe)", "", "lower"),
    "faults_injected": MetricInfo("faults injected", "", None),
    # Soft limits: the MPC plan's slack, and every controller's applied trajectory.
    **{
        key: info
        for family, unit in _FAMILY_UNITS.items()
        for key, info in (
            (
                f"soft_{family}_active_fraction",
                MetricInfo(f"share of steps with {family} slack", "", "lower"),
            ),
            (
                f"soft_{family}_max_relaxation",
                MetricInfo(f"max {family} bound relaxation in the plan (|r| eps)", unit, "lower"),
            ),
            (
                f"exceed_{family}_fraction",
                MetricInfo(f"share of follow steps outside the {family} bound", "", "lower"),
            ),
            (
                f"exceed_{family}_max",
                MetricInfo(f"max excess over the {family} bound", unit, "lower"),
            ),
        )
    },
    # Sensing, on the reference object.
    **{
        key: info
        for source, name in _SOURCE_LABELS.items()
        for key, info in (
            (f"{source}_long_rmse_m", MetricInfo(f"{name} longitudinal RMSE", "m", "lower")),
            (f"{source}_lat_rmse_m", MetricInfo(f"{name} lateral RMSE", "m", "lower")),
            (f"{source}_lost_fraction", MetricInfo(f"{name} lost fraction", "", "lower")),
        )
    },
}
"""Label, unit and better direction of every number a comparison table shows, by metric key.

Covers what :func:`run_metrics` and :func:`sensing_metrics` return, except bookkeeping numbers
(``steps``, ``sim_time_s``, ``step_s``, ``mpc_steps``, ``sensing_reference_steps``,
``collision_t_s``, ``collision_with``), plus the controller's ``solver_failures`` and
``solver_holds``.
"""
