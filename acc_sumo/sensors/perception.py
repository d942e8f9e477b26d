"""The perception layer of Fig. 1: radar + camera -> preprocessing -> fusion -> ACC target.

Each sensor samples the SUMO truth on its own clock (its period) and delivers every frame after
its latency; a lost frame is delivered as "nothing" at the time it was due, so the
preprocessing chain sees one call per sensor cycle (its Eq. (5) bridging works per cycle).
At each control step the fusion combines the newest output of both chains and selects the
target (paper Sec. 3). ``SensorSettings.fusion_rule`` picks the fusion rule once, at
construction (:data:`FUSION_RULE_FACTORIES`): the paper's Sec. 3 exactly
(:mod:`acc_sumo.sensors.fusion_paper`) or the default highway rule
(:mod:`acc_sumo.sensors.highway`); the sensor models are the same.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from acc_sumo.sensors.camera import CameraModel
from acc_sumo.sensors.clutter import roadside_clutter
from acc_sumo.sensors.fusion import DecisionFusion, FusionParams, FusionRule
from acc_sumo.sensors.fusion_paper import PaperRule
from acc_sumo.sensors.highway import HighwayRule
from acc_sumo.sensors.ideal import InPathParams
from acc_sumo.sensors.preprocess import PreprocessParams, TrackPreprocessor
from acc_sumo.sensors.radar import RadarModel
from acc_sumo.sensors.settings import SensorSettings, camera_for_weather, radar_for_weather
from acc_sumo.sensors.types import Detection, SceneObject, SensorFrame, Track
from acc_sumo.signals import HostState, Target, TrafficTruth, VehicleTruth

MATCH_RADIUS_M = 3.0
"""A sensor's estimate counts as "of the reference object" within this distance (logging only)."""
FUSION_RULE_FACTORIES: dict[str, Callable[[SensorSettings, FusionParams], FusionRule]] = {
    "highway": HighwayRule.for_sensors,
    "paper": PaperRule.for_sensors,
}
"""The fusion rules by ``SensorSettings.fusion_rule`` name (its ``FUSION_RULES``)."""


def make_fusion_rule(settings: SensorSettings, params: FusionParams | None = None) -> FusionRule:
    """The fusion rule ``settings.fusion_rule`` names, with ``params`` (default:
    ``FusionParams()``)."""
    factory = FUSION_RULE_FACTORIES[settings.fusion_rule]
    return factory(settings, params if params is not None else FusionParams())


def scene_objects(truth: TrafficTruth, v_ego_mps: float) -> list[SceneObject]:
    """SUMO's road users as seen from the ego front bumper (relative speeds)."""
    objects = [
        SceneObject(
            id=v.id,
            kind="vehicle",
            x_m=v.gap_m,
            y_m=v.lateral_m,
            vx_mps=v.v_mps - v_ego_mps,
            ax_mps2=v.a_mps2,
            width_m=v.width_m,
        )
        for v in truth.vehicles
    ]
    objects += [
        SceneObject(
            id=p.id,
            kind="pedestrian",
            x_m=p.gap_m,
            y_m=p.lateral_m,
            vx_mps=p.v_mps - v_ego_mps,
            width_m=p.width_m,
        )
        for p in truth.pedestrians
    ]
    return objects


@dataclass
class _SensorChain:
    """One sensor, its delivery queue and its preprocessing chain."""

    model: RadarModel | CameraModel
    preprocessor: TrackPreprocessor
    period_s: float
    latency_s: float
    next_cycle: int = 0
    queue: list[tuple[float, int, SensorFrame | None]] = field(default_factory=list)
    tracks: tuple[Track, ...] = ()
    raw: list[tuple[float, float]] = field(default_factory=list)
    cycles: int = 0
    frozen_frames: int = 0
    _previous: tuple = ()

    def sample(self, t_s: float, objects: list[SceneObject]) -> None:
        """Take every measurement whose cycle time has come (at most one per control step)."""
        while self.next_cycle * self.period_s <= t_s + 1e-9:
            t_cycle = self.next_cycle * self.period_s
            frame = self.model.measure(t_cycle, objects)
            heapq.heappush(self.queue, (t_cycle + self.latency_s, self.next_cycle, frame))
            self.next_cycle += 1

    def deliver(self, t_s: float) -> tuple[Track, ...] | None:
        """Run the preprocessing on every cycle due by ``t_s``; the newest tracks or None."""
        updated = False
        while self.queue and self.queue[0][0] <= t_s + 1e-9:
            _due, cycle, frame = heapq.heappop(self.queue)
            seen = self._non_empty(frame)
            frame = self._unless_frozen(frame, seen)
            self.tracks = self.preprocessor.update(cycle * self.period_s, frame)
            self.raw = self._raw_points(frame, seen)
            self.cycles += 1
            updated = True
        return self.tracks if updated else None

    def _non_empty(self, frame: SensorFrame | None) -> list[Detection]:
        """The frame's detections but the radar's empty slots (none if it was lost)."""
        if frame is None:
            return []
        empty = self.preprocessor.params.empty_speed_mps
        return [d for d in frame.detections if abs(d.vx_mps - empty) > 1e-6]

    def _unless_frozen(
        self, frame: SensorFrame | None, seen: list[Detection]
    ) -> SensorFrame | None:
        """A frame whose detections (``seen``: its non-empty ones) repeat the previous frame's
        to the bit is frozen data (real measurements always carry noise): it is counted and
        treated as a lost frame, so the chain bridges it and never takes it as fresh."""
        if frame is None:
            return None
        values = tuple((d.x_m, d.y_m, d.vx_mps) for d in seen)
        if values and values == self._previous:
            self.frozen_frames += 1
            return None
        self._previous = values
        return frame

    def _raw_points(
        self, frame: SensorFrame | None, seen: list[Detection]
    ) -> list[tuple[float, float]]:
        """The frame's non-empty detections (``seen``) in the vehicle frame (nothing if the
        frame was lost or frozen)."""
        if frame is None:
            return []
        params = self.preprocessor.params
        return [(d.x_m + params.mount_x_m, d.y_m + params.mount_y_m) for d in seen]


class FusedPerception:
    """Radar and camera models, their preprocessing chains and the decision-level fusion."""

    name = "fusion"

    def __init__(
        self,
        settings: SensorSettings,
        seed: int,
        ego_width_m: float,
        in_path: InPathParams | None = None,
    ) -> None:
        self.settings = settings
        self.seed = seed
        self.ego_width_m = ego_width_m
        horizon_s = in_path.cut_in_horizon_s if in_path is not None else 0.0
        params = FusionParams(cut_in_horizon_s=horizon_s)
        self.fusion = DecisionFusion(make_fusion_rule(settings, params))
        self.reset()

    def reset(self) -> None:
        """New random streams (seeded), empty chains and a fusion that forgot everything."""
        rng = np.random.default_rng(self.seed)
        radar, camera = radar_for_weather(self.settings), camera_for_weather(self.settings)
        self.radar = self._chain("radar", RadarModel, radar, rng, drop_empty=True)
        self.camera = self._chain("camera", CameraModel, camera, rng, drop_empty=False)
        self.fusion.reset()
        self.target: Target | None = None
        self.v_ego_mps = 0.0

    def _chain(self, name, model_class, sensor, rng, drop_empty: bool) -> _SensorChain:
        """A sensor model with its own random stream, and its preprocessing chain."""
        params = PreprocessParams(
            period_s=sensor.period_s,
            mount_x_m=sensor.mount_x_m,
            mount_y_m=sensor.mount_y_m,
            drop_empty=drop_empty,
            long_gate_m=self.settings.long_gate_m,
            lat_gate_m=self.settings.lat_gate_m,
            **self.fusion.rule.preprocess_fields(name, sensor),
        )
        model = model_class(sensor, np.random.default_rng(rng.integers(2**63)))
        return _SensorChain(
            model, TrackPreprocessor(name, params), sensor.period_s, sensor.latency_s
        )

    def observe(self, truth: TrafficTruth, host: HostState) -> Target | None:
        """Sense, preprocess and fuse; the ACC target of this control step."""
        self.v_ego_mps = v_ego_mps = host.v_mps
        objects = scene_objects(truth, v_ego_mps)
        objects += roadside_clutter(host.x_m, v_ego_mps, self.settings.radar)
        for chain in (self.radar, self.camera):
            chain.sample(truth.t_s, objects)
        radar_tracks = self.radar.deliver(truth.t_s)
        camera_tracks = self.camera.deliver(truth.t_s)
        self.target = self.fusion.update(truth.t_s, radar_tracks, camera_tracks, v_ego_mps)
        return self.target

    def healthy(self, t_s: float) -> bool:
        """No sensor status is modelled by the chains themselves: healthy (an injected fault's
        wrapper, ``acc_sumo.faults``, reports a silent radar)."""
        return True

    def counts(self) -> dict[str, int]:
        """Dropped bad measurements per sensor and reason, frozen frames per sensor, the
        fusion rule's own counters (:meth:`FusionRule.counts`) and the fusion cycles whose
        target the near-field keeper predicted, for the metrics."""
        result = {}
        for chain in (self.radar, self.camera):
            for reason, count in chain.preprocessor.counts.items():
                result[f"{chain.preprocessor.sensor}_{reason}"] = int(count)
        for chain in (self.radar, self.camera):
            result[f"{chain.preprocessor.sensor}_frozen_frames"] = chain.frozen_frames
        result.update(self.fusion.rule.counts())
        result["near_field_kept"] = self.fusion.near_field.kept
        return result

    def log(self, reference: VehicleTruth | None) -> dict[str, float | bool]:
        """What each sensor and the fusion reported for the reference object (NaN: nothing)."""
        row: dict[str, float] = {}
        target = self.target
        row["gap_meas_m"] = target.gap_m if target is not None else math.nan
        row["v_rel_meas_mps"] = (
            target.v_lead_mps - self.v_ego_mps if target is not None else math.nan
        )
        estimates = {
            "radar_raw": self.radar.raw,
            "camera_raw": self.camera.raw,
            "radar": [(t.x_m, t.y_m) for t in self.radar.tracks],
            "camera": [(t.x_m, t.y_m) for t in self.camera.tracks],
            "fused": [(o.x_m, o.y_m) for o in self.fusion.objects],
        }
        row["ref_in_view"] = reference is not None and (
            self.settings.long_gate_m[0] < reference.gap_m < self.settings.long_gate_m[1]
            and self.settings.lat_gate_m[0] < reference.lateral_m < self.settings.lat_gate_m[1]
        )
        for name, points in estimates.items():
            x, y = _nearest(points, reference)
            row[f"{name}_x_m"], row[f"{name}_y_m"] = x, y
        return row


def _nearest(points: list[tuple[float, float]], reference: VehicleTruth | None) -> tuple:
    """The estimate nearest the reference object, if within MATCH_RADIUS_M."""
    if reference is None or not points:
        return math.nan, math.nan
    x_ref, y_ref = reference.gap_m, reference.lateral_m
    distances = [math.hypot(x - x_ref, y - y_ref) for x, y in points]
    i = min(range(len(points)), key=distances.__getitem__)  # the first nearest, as argmin
    if distances[i] > MATCH_RADIUS_M:
        return math.nan, math.nan
    return float(points[i][0]), float(points[i][1])
