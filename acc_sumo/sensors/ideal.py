"""The ``ideal`` sensor: the controller sees SUMO's ground truth of the in-path target.

It stays available next to the radar/camera fusion as the reference against which sensor
effects are measured (``--sensors ideal``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from acc_sumo.checks import require_non_negative, require_positive
from acc_sumo.signals import HostState, Target, TrafficTruth, VehicleTruth

PRODUCTION_CUT_IN_HORIZON_S = 2.0  # s
"""Cut-in anticipation horizon of the production profile: a neighbour whose body will overlap the
corridor within 2 s at its measured lateral speed is the target; a car drifting 0.5 m toward the
line at 0.5 m/s would need 2.8 s (docs/decisions.md, "Cut-in anticipation: a 2 s lateral
horizon")."""


@dataclass(frozen=True)
class InPathParams:
    """Which vehicle is "the target" (the paper's "target in path", Fig. 1)."""

    ego_width_m: float
    """Width of the ego body, the path corridor."""
    max_range_m: float = 174.0
    """Longest gap at which a target is reported (Delphi ESR long-range mode: 174 m)."""
    cut_in_horizon_s: float = 0.0
    """Cut-in anticipation horizon: a vehicle whose body will overlap the corridor within this
    time at its lateral speed is in path; 0 is the paper's rule (the body overlaps now)."""

    def __post_init__(self) -> None:
        require_positive(self, "ego_width_m", "max_range_m")
        require_non_negative(self, "cut_in_horizon_s")


def enters_corridor(
    lateral_m: float, lateral_speed_mps: float, half_width_m: float, horizon_s: float
) -> bool:
    """Whether a body at ``lateral_m`` overlaps the corridor ``|y| < half_width_m`` now or, moving
    toward it at ``lateral_speed_mps`` (positive left), within ``horizon_s``.

    The one cut-in anticipation rule of the ideal and the fused perception: the distance left to
    the corridor's edge is covered at the measured lateral speed within the horizon
    (docs/decisions.md, "Cut-in anticipation: a 2 s lateral horizon"). ``horizon_s = 0`` is the
    paper's rule.
    """
    outside_m = abs(lateral_m) - half_width_m
    if outside_m < 0.0:
        return True
    toward_mps = -math.copysign(1.0, lateral_m) * lateral_speed_mps
    return horizon_s > 0.0 and toward_mps > 0.0 and outside_m < toward_mps * horizon_s


def in_path_vehicle(
    truth: TrafficTruth,
    params: InPathParams,
    lateral_speeds_mps: Mapping[str, float] | None = None,
) -> VehicleTruth | None:
    """Nearest road user (vehicle or person) ahead whose body overlaps the ego's corridor.

    Chosen definition of "in path": the front bumper is ahead of the ego's front bumper
    (``gap_m > -length``; a negative gap is an overlap, i.e. a collision), within range, and
    the lateral extents overlap
    (``|lateral| < (w_ego + w_target) / 2``): exactly the vehicles the ego could hit. A cut-in
    becomes the target when its body starts to cross into the ego's corridor
    (docs/decisions.md, "In path: the body overlaps the ego's corridor"), or, given the users'
    ``lateral_speeds_mps`` (by id) and ``params.cut_in_horizon_s > 0``, when it will within that
    horizon (:func:`enters_corridor`).
    """
    speeds = lateral_speeds_mps or {}
    best: VehicleTruth | None = None
    for vehicle in (*truth.vehicles, *truth.pedestrians):
        half_width_m = 0.5 * (params.ego_width_m + vehicle.width_m)
        overlap = enters_corridor(
            vehicle.lateral_m, speeds.get(vehicle.id, 0.0), half_width_m, params.cut_in_horizon_s
        )
        ahead = vehicle.gap_m + vehicle.length_m > 0.0 and vehicle.gap_m <= params.max_range_m
        if overlap and ahead and (best is None or vehicle.gap_m < best.gap_m):
            best = vehicle
    return best


class IdealSensor:
    """Perfect perception of the in-path target: no noise, no delay, no dropouts; with a cut-in
    horizon, the true lateral speeds (the change of each user's lateral offset over the last
    step) anticipate a cut-in as the fused perception does."""

    name = "ideal"

    def __init__(self, params: InPathParams) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        """Forget the last observation (kept only for logging)."""
        self._last: VehicleTruth | None = None
        self._v_ego_mps = 0.0
        self._lateral: tuple[float, dict[str, float]] | None = None  # time, lateral by id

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
        vehicle = in_path_vehicle(truth, self.params, self._lateral_speeds(truth))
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

    def _lateral_speeds(self, truth: TrafficTruth) -> dict[str, float]:
        """Each road user's true lateral speed (m/s, positive left) over the last step; 0 for
        one seen for the first time."""
        lateral = {user.id: user.lateral_m for user in (*truth.vehicles, *truth.pedestrians)}
        previous, self._lateral = self._lateral, (truth.t_s, lateral)
        if previous is None or truth.t_s <= previous[0]:
            return {}
        dt_s = truth.t_s - previous[0]
        return {i: (y - previous[1][i]) / dt_s for i, y in lateral.items() if i in previous[1]}
