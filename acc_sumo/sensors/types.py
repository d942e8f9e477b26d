"""Data passed along the perception chain of Fig. 1 (paper Sec. 3).

Frames: +x forward, +y to the left. ``SceneObject`` is truth relative to the ego's front bumper;
``Detection`` is one object report in a sensor's own frame (its mounting point); ``Track`` is
the output of a sensor's preprocessing chain in the vehicle frame (ego front bumper);
``FusedObject`` the output of the fusion.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

ObjectKind = Literal["vehicle", "pedestrian", "clutter"]
SensorName = Literal["radar", "camera"]


@dataclass(frozen=True)
class SceneObject:
    """Ground truth of one object the sensors may see, relative to the ego (front bumper)."""

    id: str
    """Truth identity (SUMO id, or ``clutter-<n>`` for roadside objects)."""
    kind: ObjectKind
    """What it is: cameras report vehicles and pedestrians only; radar reports everything."""
    x_m: float
    """Longitudinal distance from the ego front bumper to the object's nearest face (its rear)."""
    y_m: float
    """Lateral offset of the object's centre from the ego centre, positive left."""
    vx_mps: float
    """Longitudinal speed relative to the ego (range rate; positive: moving away)."""
    vy_mps: float = 0.0
    """Lateral speed relative to the ego."""
    ax_mps2: float = 0.0
    """The object's own (absolute) longitudinal acceleration."""
    width_m: float = 1.8
    """Width of the object."""


@dataclass(frozen=True)
class Detection:
    """One object reported by a sensor, in the sensor's frame."""

    track_id: int
    """The sensor's own track id (it may change for the same object)."""
    x_m: float
    """Longitudinal position from the sensor."""
    y_m: float
    """Lateral position from the sensor, positive left."""
    vx_mps: float
    """Longitudinal relative speed; the radar's empty slots carry 81.91 m/s."""
    object_class: str = "unknown"
    """Camera class (``vehicle`` or ``pedestrian``); ``unknown`` for the radar."""


@dataclass(frozen=True)
class SensorFrame:
    """Everything one sensor sent in one cycle."""

    sensor: SensorName
    """Which sensor."""
    t_s: float
    """Measurement time: when the scene was sensed."""
    received_s: float
    """When the frame reached the controller (``t_s`` + latency)."""
    detections: tuple[Detection, ...]
    """The reports; a radar frame has a fixed number of slots, some of them empty."""


@dataclass(frozen=True)
class Track:
    """A validated, filtered object of one sensor, in the vehicle frame (ego front bumper)."""

    sensor: SensorName
    """Which sensor produced it."""
    track_id: int
    """Stable id of the preprocessed track (kept across sensor id changes it bridged)."""
    t_s: float
    """Time the estimate refers to."""
    x_m: float
    """Longitudinal position (mean of the last samples)."""
    y_m: float
    """Lateral position, positive left."""
    vx_mps: float
    """Longitudinal relative speed."""
    ax_mps2: float = 0.0
    """Estimated relative longitudinal acceleration (used by the Eq. 5 prediction)."""
    vy_mps: float = 0.0
    """Estimated lateral speed relative to the ego, positive left: the slope of ``y`` over the
    chain's window (0 for a chain that holds ``y``, the highway rule's radar)."""
    predicted: bool = False
    """True when this cycle's value is an Eq. (5) prediction bridging a missed frame."""


@dataclass(frozen=True)
class FusedObject:
    """One object after decision-level fusion, in the vehicle frame."""

    x_m: float
    """Longitudinal position (Eq. 7: 0.8 radar + 0.2 camera when matched)."""
    y_m: float
    """Lateral position (Eq. 7: 0.1 radar + 0.9 camera when matched)."""
    vx_mps: float
    """Longitudinal relative speed (radar's when a radar track is involved)."""
    source: Literal["fused", "radar", "camera"]
    """Matched pair, or a single sensor's track kept by Eq. (8)."""
    radar_id: int | None = None
    """Radar track id, if any."""
    camera_id: int | None = None
    """Camera track id, if any."""
    t_s: float = 0.0
    """Time the estimate refers to."""
    vy_mps: float = 0.0
    """Lateral relative speed, positive left (Eq. 7's lateral weights, like ``y``); cut-in
    anticipation reads it."""

    @property
    def key(self) -> str:
        """A stable identity for target tracking: the radar id if any, else the camera id."""
        return f"r{self.radar_id}" if self.radar_id is not None else f"c{self.camera_id}"
