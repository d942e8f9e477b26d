"""The mono camera of Fig. 2 (Mobileye ME560-like), paper Sec. 3.

What the model reproduces:

- only vehicles (their rear) and pedestrians are reported, with their class in
  ``object_class``; roadside clutter is never reported;
- accurate lateral position, a longitudinal error that grows with distance
  (``sigma = max(long_sigma_floor_m, long_sigma_fraction * x)``) and a poorer relative speed;
- missed detections (per object per cycle) and lost frames;
- "for the camera, if no target is detected, no signal is sent": ``measure`` returns ``None``
  both when the frame is lost and when nothing is seen. The receiver cannot tell the two apart,
  as with the real ME560 on CAN.

Chosen details (the paper is silent):

- Coverage: the object's rear centre (``SceneObject.x_m``, ``y_m``), in the camera's frame,
  is ahead, within ``range_m`` (straight-line distance from the camera) and within
  ``fov_deg``. The weather reaches the model through its settings (``camera_for_weather``).
- Ids: a vision obstacle id (0..63, as on Mobileye's CAN) is given to an object when it comes
  into view and kept while it stays in view (also through misses and lost frames); the camera
  does not change ids on its own. New ids count up, cyclically, skipping ids in use.
- No occlusion; at most ``CAMERA_ID_COUNT`` objects, the nearest; the period is the caller's
  business.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from acc_sumo.sensors.noise import CorrelatedNoise
from acc_sumo.sensors.settings import CameraSettings
from acc_sumo.sensors.types import Detection, SceneObject, SensorFrame

__all__ = ["CAMERA_ID_COUNT", "CAMERA_KINDS", "CameraModel", "camera_covers"]

CAMERA_KINDS = ("vehicle", "pedestrian")
"""Object kinds the camera classifies and reports."""
CAMERA_ID_COUNT = 64  # ids 0..63
"""Number of distinct obstacle ids the camera cycles through."""


def camera_covers(settings: CameraSettings, x_m: float, y_m: float) -> bool:
    """Whether a point in the camera's own frame lies inside its range and field of view."""
    if x_m <= 0.0:
        return False
    in_range = math.hypot(x_m, y_m) <= settings.range_m
    return in_range and abs(math.degrees(math.atan2(y_m, x_m))) <= 0.5 * settings.fov_deg


class CameraModel:
    """A camera that turns truth ``SceneObject`` lists into ME560-like ``SensorFrame`` s.

    Parameters
    ----------
    settings
        The camera's settings, already degraded for the weather (``camera_for_weather``).
    rng
        The random generator that draws every noise, miss and loss; seed it for reproducible
        runs.
    """

    name = "camera"

    def __init__(self, settings: CameraSettings, rng: np.random.Generator) -> None:
        self.settings = settings
        self.rng = rng
        self.reset()

    def reset(self) -> None:
        """Forget every id (a new run)."""
        self._ids: dict[str, int] = {}
        self._next_id = 0
        self._noise = CorrelatedNoise(3, self.settings.noise_time_constant_s, self.rng)

    def measure(self, t_s: float, objects: Sequence[SceneObject]) -> SensorFrame | None:
        """One camera cycle sensed at ``t_s``: the frame sent, or ``None``.

        ``None`` means the frame was lost or nothing was detected (indistinguishable to the
        receiver). ``objects`` are truth relative to the ego front bumper; the detections are in
        the camera's frame (``x - mount_x_m``, ``y - mount_y_m``).
        """
        s = self.settings
        rng = self.rng
        frame_lost = rng.random() < s.frame_loss_probability

        in_view = []
        for obj in objects:
            if obj.kind not in CAMERA_KINDS:
                continue
            x_s, y_s = obj.x_m - s.mount_x_m, obj.y_m - s.mount_y_m
            if camera_covers(s, x_s, y_s):
                in_view.append((x_s, obj.id, y_s, obj))
        in_view.sort(key=lambda item: (item[0], item[1]))
        in_view = in_view[:CAMERA_ID_COUNT]
        self._update_ids([item[1] for item in in_view])

        detections = []
        for x_s, obj_id, y_s, obj in in_view:
            if rng.random() >= s.detection_probability:
                continue
            e_x, e_y, e_v = self._noise.draw(obj.id, t_s)
            sigma_x = max(s.long_sigma_floor_m, s.long_sigma_fraction * x_s)
            detections.append(
                Detection(
                    track_id=self._ids[obj_id],
                    x_m=x_s + sigma_x * e_x,
                    y_m=y_s + s.lat_sigma_m * e_y,
                    vx_mps=obj.vx_mps + s.vx_sigma_mps * e_v,
                    object_class=obj.kind,
                )
            )

        if frame_lost or not detections:
            return None
        return SensorFrame(
            sensor="camera",
            t_s=t_s,
            received_s=t_s + s.latency_s,
            detections=tuple(detections),
        )

    def _update_ids(self, visible_ids: list[str]) -> None:
        """Release the ids of objects out of view; give the newcomers the next free ids."""
        visible = set(visible_ids)
        self._ids = {obj_id: i for obj_id, i in self._ids.items() if obj_id in visible}
        used = set(self._ids.values())
        for obj_id in visible_ids:
            if obj_id in self._ids:
                continue
            new_id = self._next_id
            while new_id in used:
                new_id = (new_id + 1) % CAMERA_ID_COUNT
            self._ids[obj_id] = new_id
            used.add(new_id)
            self._next_id = (new_id + 1) % CAMERA_ID_COUNT
