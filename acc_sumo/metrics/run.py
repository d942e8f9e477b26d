"""All metrics of one run, composed from the families (``metrics.json``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from acc_sumo.controller.mpc import MpcParams
from acc_sumo.metrics.comfort import comfort_metrics, cruise_speed_error_rms_mps
from acc_sumo.metrics.energy import energy_metrics
from acc_sumo.metrics.perception import perception_metrics
from acc_sumo.metrics.safety import min_gap_m, min_time_headway_s, min_ttc_s
from acc_sumo.metrics.soft_limits import limit_exceedance, mpc_bounds, mpc_metrics
from acc_sumo.metrics.table3 import measured_jerk_metrics, table3_metrics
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
        "min_ttc_s": min_ttc_s(trace),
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
