"""The ``ideal`` sensor: the controller sees SUMO's ground truth of the in-path target.

It stays available next to the radar/camera fusion as the reference against which sensor
effects are measured (``--sensors ideal``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from acc_sumo.signals import HostState, Target, TrafficTruth, VehicleTruth


@dataclass(frozen=True)
class InPathParams:
    """Which vehicle is "the target" (the paper's "target in path", Fig. 1)."""

    ego_width_m: float
    """Width of the ego body, the path corridor."""
    max_range_m: float = 174.0
    """Longest gap at which a target is reported (Delphi ESR long-range mode: 174 m)."""


def in_path_vehicle(truth: TrafficTruth, params: InPathParams) -> VehicleTruth | None:
    """Nearest road user (vehicle or person) ahead whose body overlaps the ego's corridor.

    Chosen definition of "in path": the front bumper is ahead of the ego's front bumper
    (``gap_m > -length``; a negative gap is an overlap, i.e. a collision), within range, and
    the lateral extents overlap
    (``|lateral| < (w_ego + w_target) / 2``): exactly the vehicles the ego could hit. A cut-in
    becomes the target when its body starts to cross into the ego's corridor
    (docs/decisions.md, "In path: the body overlaps the ego's corridor").
    """
    best: VehicleTruth | None = None
    for vehicle in (*truth.vehicles, *truth.pedestrians):
        overlap = abs(vehicle.lateral_m) < 0.5 * (params.ego_width_m + vehicle.width_m)
        ahead = vehicle.gap_m + vehicle.length_m > 0.0 and vehicle.gap_m <= params.max_range_m
        if overlap and ahead and (best is None or vehicle.gap_m < best.gap_m):
            best = vehicle
    return best


class IdealSensor:
    """Perfect perception of the in-path target: no noise, no delay, no dropouts."""

    name = "ideal"

    def __init__(self, params: InPathParams) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        """Forget the last observation (kept only for logging)."""
        self._last: VehicleTruth | None = None
        self._v_ego_mps = 0.0

    def counts(self) -> dict[str, int]:
        """The ideal sensor never drops a measurement."""
        return {}

    def healthy(self, t_s: float) -> bool:
        """The truth is always available."""
        return True

    def log(self, reference: VehicleTruth | None) -> dict[str, float]:
        """What the controller was given (the truth itself)."""
        last = self._last
        return {
            "gap_meas_m": last.gap_m if last is not None else math.nan,
            "v_rel_meas_mps": last.v_mps - self._v_ego_mps if last is not None else math.nan,
        }

    def observe(self, truth: TrafficTruth, host: HostState) -> Target | None:
        """The true in-path target, or ``None`` when the path is free."""
        vehicle = in_path_vehicle(truth, self.params)
        self._last = vehicle
        self._v_ego_mps = host.v_mps
        if vehicle is None:
            return None
        return Target(
            gap_m=vehicle.gap_m,
            v_lead_mps=vehicle.v_mps,
            a_lead_mps2=vehicle.a_mps2,
            lateral_m=vehicle.lateral_m,
            track_id=vehicle.id,
        )
