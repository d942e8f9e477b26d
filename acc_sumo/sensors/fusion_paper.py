"""The paper's fusion rule (``SensorSettings.fusion_rule = "paper"``), Sec. 3 as printed.

After the preprocessing chains (with the paper's fixed limits, ``PreprocessParams`` defaults):

1. matching, Eq. (6): the Mahalanobis distance of every radar/camera pair with the constant
   ``S`` of :class:`~acc_sumo.sensors.fusion.FusionParams`, Global Nearest Neighbour over the
   pairs with ``D^2 <= G_0``;
2. fusion, Eq. (7): the weighted positions of each matched pair;
3. unmatched or out-of-gate, Eq. (8): a radar track is kept only inside the safety box
   ``0 < x_E < 20 m, -0.8 < y_E < 0.8 m``, anything else is roadside clutter; every camera
   track is output on its own.

The target is the nearest in-path object, handed to the controller as it is.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from acc_sumo.sensors.fusion import FusionParams, fuse_pair, gnn_assign, mahalanobis_sq, single
from acc_sumo.sensors.settings import CameraSettings, RadarSettings, SensorSettings
from acc_sumo.sensors.types import FusedObject, SensorName, Track

__all__ = ["PaperRule"]


class PaperRule:
    """Eq. (6)-(8) exactly (honours :class:`~acc_sumo.sensors.fusion.FusionRule`)."""

    name = "paper"
    region_label = "Eq. (8) box"

    def __init__(self, params: FusionParams | None = None) -> None:
        self.params = params if params is not None else FusionParams()

    @classmethod
    def for_sensors(cls, settings: SensorSettings, params: FusionParams) -> PaperRule:
        """The rule of a run with ``settings`` (the paper's rule reads none of them)."""
        return cls(params)

    def reset(self) -> None:
        """The paper's rule remembers nothing between cycles."""

    def preprocess_fields(
        self, sensor: SensorName, settings: RadarSettings | CameraSettings
    ) -> dict[str, float | bool]:
        """None: the chains keep the paper's fixed limits."""
        return {}

    def gate_costs(self, radar: Sequence[Track], camera: Sequence[Track]) -> np.ndarray:
        """``D^2`` of Eq. (6) of every radar/camera pair, ``(n, m)``, with the paper's ``S``."""
        return mahalanobis_sq(
            np.array([[t.x_m, t.y_m] for t in radar]).reshape(-1, 2),
            np.array([[t.x_m, t.y_m] for t in camera]).reshape(-1, 2),
            self.params.covariance,
        )

    def keep_unmatched_radar(self, track: Track) -> bool:
        """Eq. (8): keep an unmatched radar track only inside ``0 < x_E < 20 m, -0.8 < y_E <
        0.8 m``; outside that box it is taken for roadside clutter (trees, posts)."""
        (x_low, x_high), (y_low, y_high) = self.params.safety_long_m, self.params.safety_lat_m
        return x_low < track.x_m < x_high and y_low < track.y_m < y_high

    def fuse(
        self,
        radar: Sequence[Track],
        camera: Sequence[Track],
        t_s: float,
        v_ego_mps: float,
    ) -> tuple[FusedObject, ...]:
        """One decision-level fusion cycle, Eq. (6)-(8).

        Matched pairs (GNN over ``D^2 <= G_0``) are fused by Eq. (7). A radar track with no
        match, or whose best pair is out of the gate, is kept by Eq. (8) or dropped as clutter.
        Every unmatched camera track is output as a camera-only object (the paper: "only the
        target data from the camera will be outputted"). Order: fused pairs, then radar-only,
        then camera-only.
        """
        radar, camera = tuple(radar), tuple(camera)
        pairs = gnn_assign(self.gate_costs(radar, camera), self.params.gate_threshold)
        matched_radar = {i for i, _ in pairs}
        matched_camera = {j for _, j in pairs}
        fused = [fuse_pair(radar[i], camera[j], self.params) for i, j in pairs]
        radar_only = [
            single(t)
            for i, t in enumerate(radar)
            if i not in matched_radar and self.keep_unmatched_radar(t)
        ]
        camera_only = [single(t) for j, t in enumerate(camera) if j not in matched_camera]
        return (*fused, *radar_only, *camera_only)

    def select(
        self,
        objects: Sequence[FusedObject],
        candidate: FusedObject | None,
        t_s: float,
        v_ego_mps: float,
    ) -> tuple[FusedObject | None, bool]:
        """The nearest in-path object, never held."""
        return candidate, False

    def counts(self) -> dict[str, int]:
        """``target_implausible``: always 0 (the paper's rule has no plausibility guard)."""
        return {"target_implausible": 0}

    def unmatched_radar_region(self) -> tuple[tuple[float, float] | None, tuple[float, float]]:
        """Eq. (8)'s box."""
        return self.params.safety_long_m, self.params.safety_lat_m
