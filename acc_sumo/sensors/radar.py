"""The millimetre-wave radar of Fig. 2 (Delphi ESR-like), paper Sec. 3.

What the model reproduces, because the paper's preprocessing exists to undo it:

- a fixed list of ``slots`` track slots every cycle; a slot without an object carries
  "No Target": ``x = y = 0`` and a speed of 81.91 m/s (``EMPTY_SLOT_SPEED_MPS``);
- every object inside the coverage is reported, whatever it is (vehicles, pedestrians,
  roadside clutter), with ``object_class="unknown"``;
- accurate range and range rate, but an azimuth noise whose lateral effect grows with range,
  plus a slowly varying lateral wander per track (AR(1)) whose size scales with the object's
  width (``wander_reference_width_m``): the ESR's poor lateral;
- missed detections (per object per cycle), lost frames (``measure`` returns ``None``) and track
  id changes (the same object continues in another, free slot).

Chosen details (the paper is silent):

- A slot's position is its id: ``detections[i].track_id == i + 1`` (ESR's tracks 1..64); an
  object's id is the slot it occupies. A new track takes a slot drawn at random among the free
  ones, so a freed id is rarely reused at once.
- An object keeps its slot while it stays inside the coverage, also through missed detections
  and lost frames (the radar's tracker coasts; only the report is missing). It loses it when it
  leaves the coverage. If more objects are in coverage than there are slots, the nearest win.
- The reported ``x`` is the measured range projected on the sensor's x axis,
  ``r cos(azimuth)``, where ``r`` is measured to the object's rear face at its centre line
  (``SceneObject.x_m``, ``y_m``); the reported speed is the true longitudinal relative speed
  plus the range-rate noise (the ESR's own range-rate-to-``vx`` projection is not modelled).
- The lateral wander belongs to the internal track of a truth object: it survives id changes
  (the tracker re-labels, it does not forget) and is drawn afresh when a track is born.
- No occlusion: an object hidden behind another is still seen.
- The model does not enforce its period; it trusts the caller to call it every
  ``period_s``. The wander's AR(1) step uses the time elapsed since the track's last update.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from acc_sumo.sensors.noise import CorrelatedNoise
from acc_sumo.sensors.settings import RadarSettings
from acc_sumo.sensors.types import Detection, SceneObject, SensorFrame

__all__ = ["EMPTY_SLOT_SPEED_MPS", "RadarModel", "radar_covers"]

EMPTY_SLOT_SPEED_MPS = 81.91  # m/s, the ESR's "No Target" range rate
"""Speed carried by the radar's empty track slots (paper Section 3)."""


def radar_covers(settings: RadarSettings, x_m: float, y_m: float) -> bool:
    """Whether a point in the radar's own frame lies in its long- or mid-range cone."""
    if x_m <= 0.0:
        return False
    r = math.hypot(x_m, y_m)
    azimuth_deg = abs(math.degrees(math.atan2(y_m, x_m)))
    long_range = r <= settings.range_m and azimuth_deg <= 0.5 * settings.fov_deg
    mid_range = r <= settings.mid_range_m and azimuth_deg <= 0.5 * settings.mid_fov_deg
    return long_range or mid_range


@dataclass
class _Track:
    """The radar's internal track of one truth object (mutable state of the model)."""

    slot: int
    """Track id, 1..slots."""
    bias_m: float
    """Current lateral wander."""
    t_s: float
    """Time of the last update of the wander."""


class RadarModel:
    """A radar that turns truth ``SceneObject`` lists into ESR-like ``SensorFrame`` s.

    Parameters
    ----------
    settings
        The radar's settings (already degraded for the weather, see ``radar_for_weather``).
    rng
        The random generator that draws every noise, miss, loss and id change; seed it for
        reproducible runs.
    """

    name = "radar"

    def __init__(self, settings: RadarSettings, rng: np.random.Generator) -> None:
        self.settings = settings
        self.rng = rng
        self._empty = tuple(
            Detection(track_id=slot, x_m=0.0, y_m=0.0, vx_mps=EMPTY_SLOT_SPEED_MPS)
            for slot in range(1, settings.slots + 1)
        )
        self.reset()

    def reset(self) -> None:
        """Forget every track (a new run)."""
        self._tracks: dict[str, _Track] = {}
        self._noise = CorrelatedNoise(3, self.settings.noise_time_constant_s, self.rng)

    def measure(self, t_s: float, objects: Sequence[SceneObject]) -> SensorFrame | None:
        """One radar cycle sensed at ``t_s``: the frame sent, or ``None`` if it is lost.

        ``objects`` are truth relative to the ego front bumper (vehicle frame); the frame's
        detections are in the radar's frame (``x - mount_x_m``, ``y - mount_y_m``).
        """
        s = self.settings
        rng = self.rng
        frame_lost = rng.random() < s.frame_loss_probability

        in_view = []
        for obj in objects:
            x_s, y_s = obj.x_m - s.mount_x_m, obj.y_m - s.mount_y_m
            if radar_covers(s, x_s, y_s):
                in_view.append((math.hypot(x_s, y_s), obj.id, x_s, y_s, obj))
        in_view.sort(key=lambda item: (item[0], item[1]))
        in_view = in_view[: s.slots]

        self._update_tracks(t_s, [item[1] for item in in_view])

        sigma_az = math.radians(s.azimuth_sigma_deg)
        slots = list(self._empty)
        for r, obj_id, x_s, y_s, obj in in_view:
            if rng.random() >= s.detection_probability:
                continue
            track = self._tracks[obj_id]
            e_r, e_az, e_v = self._noise.draw(obj.id, t_s)
            r_meas = r + s.range_sigma_m * e_r
            az_meas = math.atan2(y_s, x_s) + sigma_az * e_az
            slots[track.slot - 1] = Detection(
                track_id=track.slot,
                x_m=r_meas * math.cos(az_meas),
                y_m=r_meas * math.sin(az_meas) + track.bias_m * self._wander_scale(obj),
                vx_mps=obj.vx_mps + s.range_rate_sigma_mps * e_v,
            )

        if frame_lost:
            return None
        return SensorFrame(
            sensor="radar", t_s=t_s, received_s=t_s + s.latency_s, detections=tuple(slots)
        )

    def _wander_scale(self, obj: SceneObject) -> float:
        """How much of the lateral wander an object shows: its width over
        ``wander_reference_width_m`` (at most 1), or 1 when that setting is 0."""
        reference = self.settings.wander_reference_width_m
        return 1.0 if reference <= 0.0 else min(1.0, obj.width_m / reference)

    def _update_tracks(self, t_s: float, visible_ids: list[str]) -> None:
        """Drop tracks that left the coverage, start new ones, change ids, step the wander."""
        s = self.settings
        rng = self.rng
        visible = set(visible_ids)
        for obj_id in [obj_id for obj_id in self._tracks if obj_id not in visible]:
            del self._tracks[obj_id]
        used = {track.slot for track in self._tracks.values()}

        def free_slot() -> int | None:
            free = [slot for slot in range(1, s.slots + 1) if slot not in used]
            return int(free[rng.integers(len(free))]) if free else None

        tau = s.lateral_bias_time_constant_s
        for obj_id in visible_ids:
            track = self._tracks.get(obj_id)
            if track is None:
                slot = free_slot()
                assert slot is not None  # at most `slots` objects are in view
                used.add(slot)
                bias = s.lateral_bias_sigma_m * float(rng.standard_normal())
                self._tracks[obj_id] = _Track(slot=slot, bias_m=bias, t_s=t_s)
                continue
            if rng.random() < s.id_change_probability:
                slot = free_slot()
                if slot is not None:
                    used.discard(track.slot)
                    used.add(slot)
                    track.slot = slot
            dt = t_s - track.t_s
            if dt > 0.0:
                phi = math.exp(-dt / tau)
                innovation = math.sqrt(1.0 - phi * phi) * float(rng.standard_normal())
                track.bias_m = phi * track.bias_m + s.lateral_bias_sigma_m * innovation
                track.t_s = t_s
