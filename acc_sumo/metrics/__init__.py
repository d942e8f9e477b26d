"""Summary numbers of one run, computed from its trace table alone.

Every metric is a pure function of the trace (README "Outputs"); each docstring gives its exact
definition and unit. One module per family: :mod:`.safety`, :mod:`.table3` (the paper's Table 3
rows, :data:`PAPER_TABLE3_KEYS`), :mod:`.comfort`, :mod:`.energy`, :mod:`.soft_limits` (the MPC's
soft constraints, Eq. 18-22) and :mod:`.perception`; :mod:`.run` composes them into
``metrics.json`` and :mod:`.catalogue` gives every comparable number a label, a unit and the
direction that is better (:data:`METRIC_INFO`).
"""

from __future__ import annotations

from acc_sumo.metrics.catalogue import METRIC_INFO, Better, MetricInfo
from acc_sumo.metrics.comfort import comfort_metrics, cruise_speed_error_rms_mps
from acc_sumo.metrics.energy import ENERGY_KEYS, battery_power_w, energy_metrics
from acc_sumo.metrics.perception import (
    SENSING_SOURCES,
    false_target_steps,
    missed_target_steps,
    perception_metrics,
    phantom_brake_events,
    sensing_metrics,
)
from acc_sumo.metrics.run import SUMMARY_KEYS, RunContext, run_metrics
from acc_sumo.metrics.safety import min_gap_m, min_time_headway_s, min_ttc_s, time_to_collision_s
from acc_sumo.metrics.soft_limits import limit_exceedance, mpc_bounds, mpc_metrics
from acc_sumo.metrics.table3 import (
    PAPER_TABLE3_KEYS,
    driving_period,
    driving_time_s,
    max_distance_error_m,
    measured_jerk_metrics,
    table3_metrics,
)

__all__ = [
    "ENERGY_KEYS",
    "METRIC_INFO",
    "PAPER_TABLE3_KEYS",
    "SENSING_SOURCES",
    "SUMMARY_KEYS",
    "Better",
    "MetricInfo",
    "RunContext",
    "battery_power_w",
    "comfort_metrics",
    "cruise_speed_error_rms_mps",
    "driving_period",
    "driving_time_s",
    "energy_metrics",
    "false_target_steps",
    "limit_exceedance",
    "max_distance_error_m",
    "measured_jerk_metrics",
    "min_gap_m",
    "min_time_headway_s",
    "min_ttc_s",
    "missed_target_steps",
    "mpc_bounds",
    "mpc_metrics",
    "perception_metrics",
    "phantom_brake_events",
    "run_metrics",
    "sensing_metrics",
    "table3_metrics",
    "time_to_collision_s",
]
