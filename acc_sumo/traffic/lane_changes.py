"""The scripted lane changes of the generated highway, carried out in SUMO's sublane model.

A lane change is a sublane move of exactly the distance between the lane centres at
``lane_width / duration_s`` lateral speed. It is carried out as written (a cut-in is as
aggressive as its file says); one that starts into space another body takes up during the
manoeuvre is reported as an event in the trace and the metrics.
"""

from __future__ import annotations

from typing import Any

from acc_sumo.scenario import Scenario, VehicleSpec
from acc_sumo.scenario.limits import EGO_ID

LANE_CHANGE_OVERLAP_SAMPLES = 20
"""Instants at which a starting lane change is checked for overlapping bodies."""
_EPS_S = 1e-9
"""Tolerance of a start time against the step's bounds."""


class ScriptedLaneChanges:
    """The lane changes still to come of every scripted vehicle, driven through ``api``."""

    def __init__(self, api: Any, scenario: Scenario, lane_centre_y: dict[int, float]) -> None:
        self.api, self.scenario = api, scenario
        self.lane_centre_y = lane_centre_y
        """Lane index -> y of its centre line."""
        self._pending: dict[str, list] = {}

    def take_over(self) -> None:
        """Every scripted lane change to come; the vehicles change lanes only when their script
        says (SUMO's own motives off)."""
        for vehicle in self.scenario.vehicles:
            self.api.vehicle.setLaneChangeMode(vehicle.id, 0)
            self._pending[vehicle.id] = list(vehicle.lane_changes)

    def start_due(self, vehicle: VehicleSpec, t_now: float, t_next: float) -> list[str]:
        """Issue ``vehicle``'s lane changes whose start time falls in ``[t_now, t_next)``; its
        id once for each that starts into occupied space."""
        pending = self._pending[vehicle.id]
        occupied = []
        while pending and pending[0].at_s < t_next - _EPS_S:
            change = pending.pop(0)
            if change.at_s < t_now - _EPS_S:
                continue
            if self._target_lane_occupied(vehicle, change.to_lane, change.duration_s):
                occupied.append(vehicle.id)
            y_now = self.api.vehicle.getPosition(vehicle.id)[1]
            lateral_distance = self.lane_centre_y[change.to_lane] - y_now
            self.api.vehicle.setMaxSpeedLat(vehicle.id, abs(lateral_distance) / change.duration_s)
            self.api.vehicle.changeSublane(vehicle.id, lateral_distance)
        return occupied

    def _body(self, vehicle_id: str, length_m: float) -> tuple[float, float, float]:
        """Rear and front bumper along the road, and speed, of a vehicle now."""
        x_front = self.api.vehicle.getPosition(vehicle_id)[0]
        return x_front - length_m, x_front, self.api.vehicle.getSpeed(vehicle_id)

    def _target_lane_occupied(self, mover: VehicleSpec, lane: int, duration_s: float) -> bool:
        """Would ``mover``'s body overlap another body in ``lane`` (the ego included) at any time
        of a lane change lasting ``duration_s``, all holding the speeds they have now?"""
        present = set(self.api.vehicle.getIDList())
        rear, front, speed = self._body(mover.id, mover.length_m)
        others = [
            self._body(spec.id, spec.length_m)
            for spec in self.scenario.vehicles
            if spec.id != mover.id
            and spec.id in present
            and self.api.vehicle.getLaneIndex(spec.id) == lane
        ]
        if self.scenario.ego.lane == lane:
            others.append(self._body(EGO_ID, self.scenario.ego.length_m))
        for k in range(LANE_CHANGE_OVERLAP_SAMPLES + 1):
            tau = duration_s * k / LANE_CHANGE_OVERLAP_SAMPLES
            for o_rear, o_front, o_speed in others:
                shift = (speed - o_speed) * tau
                if rear + shift < o_front and o_rear < front + shift:
                    return True
        return False
