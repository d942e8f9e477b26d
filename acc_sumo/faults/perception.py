"""Sensor faults around a perception: what the sensors deliver, never what SUMO does.

With the radar + camera fusion the faults act on each sensor model's frames (a blackout loses
every frame, a frozen sensor repeats its last frame with new time stamps, a bias shifts every
radar range, a ghost is an extra stationary radar object in the ego's path, a latency spike
delays both sensors' delivery) and on the truth both sensors see (``target_vanishes`` removes
the true in-path road user from their view). With ``ideal`` sensing, which has no sensors of
its own, the same kinds act on the target it reports: any blackout reports none, a frozen
sensor repeats the last target, the bias shifts its gap, a spike delays it, a ghost nearer than
the true target replaces it.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Sequence

from acc_sumo.faults.schedule import GHOST_DEFAULT_DISTANCE_M, FaultSchedule
from acc_sumo.sensors.base import Perception
from acc_sumo.sensors.ideal import InPathParams, in_path_vehicle
from acc_sumo.sensors.types import SceneObject, SensorFrame
from acc_sumo.signals import HostState, Target, TrafficTruth, VehicleTruth

BLACKOUTS = {
    "radar": ("radar_blackout", "sensors_blackout"),
    "camera": ("camera_blackout", "sensors_blackout"),
}
ALL_BLACKOUTS = ("radar_blackout", "camera_blackout", "sensors_blackout")
FROZEN = {"radar": "radar_frozen", "camera": "camera_frozen"}
GHOST_ID = "ghost"
SILENT_AFTER_S = 0.5
"""A radar without a frame this long (10 cycles; random frame loss is 2 % per cycle) reports
itself faulty (docs/decisions.md, "Fail-safe thresholds")."""


class _FaultySensorModel:
    """A radar or camera model whose frames the schedule may lose, freeze, bias or haunt."""

    def __init__(self, model, sensor: str, schedule: FaultSchedule) -> None:
        self.model, self.sensor, self.schedule = model, sensor, schedule
        self.v_ego_mps = 0.0
        self._last: SensorFrame | None = None
        self.last_frame_s = 0.0
        self._ghost_at: tuple[float, float] | None = None

    def _ghost(self, t_s: float, distance_m: float) -> SceneObject:
        """A stationary phantom (a multipath or bridge reflection): it appears ``distance_m``
        ahead and comes closer at the ego's speed, as a real stationary object would."""
        if self._ghost_at is None:
            self._ghost_at = (t_s, distance_m)
        t_seen, x_seen = self._ghost_at
        x_m = x_seen - self.v_ego_mps * (t_s - t_seen)
        self._ghost_at = (t_s, x_m)
        return SceneObject(GHOST_ID, "vehicle", x_m, 0.0, -self.v_ego_mps)

    def measure(self, t_s: float, objects: Sequence[SceneObject]) -> SensorFrame | None:
        if self.schedule.any_active(BLACKOUTS[self.sensor], t_s):
            return None
        if self.schedule.active(FROZEN[self.sensor], t_s) is not None and self._last is not None:
            return dataclasses.replace(self._last, t_s=t_s)
        ghost = self.schedule.active("ghost_target", t_s) if self.sensor == "radar" else None
        if ghost is not None:
            objects = [*objects, self._ghost(t_s, ghost.magnitude or GHOST_DEFAULT_DISTANCE_M)]
        else:
            self._ghost_at = None
        frame = self.model.measure(t_s, objects)
        bias = self.schedule.active("radar_bias", t_s) if self.sensor == "radar" else None
        if frame is not None and bias is not None:
            shifted = tuple(
                dataclasses.replace(d, x_m=d.x_m + bias.magnitude) for d in frame.detections
            )
            frame = dataclasses.replace(frame, detections=shifted)
        if frame is not None:
            self._last, self.last_frame_s = frame, t_s
        return frame


class FaultyPerception:
    """A perception with the schedule's sensor faults applied (honours the Perception contract)."""

    def __init__(self, inner: Perception, schedule: FaultSchedule, ego_width_m: float) -> None:
        self.inner, self.schedule = inner, schedule
        self.name = inner.name
        self.in_path = InPathParams(ego_width_m=ego_width_m)
        self.reset()

    def reset(self) -> None:
        self.inner.reset()
        self.schedule.reset()
        self._chains = [getattr(self.inner, s, None) for s in ("radar", "camera")]
        self._latency = {}
        for sensor, chain in zip(("radar", "camera"), self._chains, strict=True):
            if chain is not None:
                chain.model = _FaultySensorModel(chain.model, sensor, self.schedule)
                self._latency[sensor] = chain.latency_s
        self._history: deque[tuple[float, Target | None]] = deque()
        self._last: Target | None = None
        self._reported: Target | None = None
        self._v_ego_mps = 0.0

    @property
    def has_sensors(self) -> bool:
        """Whether the inner perception has radar and camera chains (the fusion)."""
        return all(chain is not None for chain in self._chains)

    def observe(self, truth: TrafficTruth, host: HostState) -> Target | None:
        if self.schedule.active("target_vanishes", truth.t_s) is not None:
            truth = self._without_the_target(truth)
        if self.has_sensors:
            return self._observe_fused(truth, host)
        self._reported = self._observe_target_level(truth, host)
        self._v_ego_mps = host.v_mps
        return self._reported

    def _without_the_target(self, truth: TrafficTruth) -> TrafficTruth:
        target = in_path_vehicle(truth, self.in_path)
        if target is None:
            return truth
        keep = tuple(v for v in truth.vehicles if v.id != target.id)
        people = tuple(p for p in truth.pedestrians if p.id != target.id)
        return dataclasses.replace(truth, vehicles=keep, pedestrians=people)

    def _observe_fused(self, truth: TrafficTruth, host: HostState) -> Target | None:
        spike = self.schedule.active("latency_spike", truth.t_s)
        for sensor, chain in zip(("radar", "camera"), self._chains, strict=True):
            chain.latency_s = self._latency[sensor] + (spike.magnitude if spike else 0.0)
            chain.model.v_ego_mps = host.v_mps
        return self.inner.observe(truth, host)

    def _observe_target_level(self, truth: TrafficTruth, host: HostState) -> Target | None:
        t = truth.t_s
        target = self.inner.observe(truth, host)
        ghost = self.schedule.active("ghost_target", t)
        if ghost is not None:
            distance = ghost.magnitude or GHOST_DEFAULT_DISTANCE_M
            if target is None or target.gap_m > distance:
                target = Target(gap_m=distance, v_lead_mps=0.0, track_id=GHOST_ID)
        bias = self.schedule.active("radar_bias", t)
        if target is not None and bias is not None:
            target = dataclasses.replace(target, gap_m=target.gap_m + bias.magnitude)
        self._history.append((t, target))
        spike = self.schedule.active("latency_spike", t)
        delay = spike.magnitude if spike else 0.0
        while len(self._history) > 1 and self._history[1][0] <= t - delay + 1e-9:
            self._history.popleft()
        target = self._history[0][1] if delay > 0 else target
        if self.schedule.any_active(ALL_BLACKOUTS, t):
            return None
        if self.schedule.any_active(("radar_frozen", "camera_frozen"), t):
            return self._last
        self._last = target
        return target

    def log(self, reference: VehicleTruth | None) -> dict[str, float | bool]:
        """The inner perception's log; with ``ideal`` sensing the measured columns are what the
        controller was handed after the faults."""
        row = self.inner.log(reference)
        if not self.has_sensors:
            reported = self._reported
            row["gap_meas_m"] = reported.gap_m if reported is not None else math.nan
            row["v_rel_meas_mps"] = (
                reported.v_lead_mps - self._v_ego_mps if reported is not None else math.nan
            )
        return row

    def counts(self) -> dict[str, int]:
        return self.inner.counts()

    def healthy(self, t_s: float) -> bool:
        """The sensors' own status: the inner perception's, and, with the fusion, a radar that
        delivered no frame for :data:`SILENT_AFTER_S` reports itself faulty (as the ESR's status
        word does); with ``ideal`` sensing a blackout is such a status."""
        if not self.inner.healthy(t_s):
            return False
        if self.has_sensors:
            return t_s - self._chains[0].model.last_frame_s <= SILENT_AFTER_S
        return not self.schedule.any_active(ALL_BLACKOUTS, t_s)
