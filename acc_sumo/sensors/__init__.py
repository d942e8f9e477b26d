"""Perception (paper Sec. 3): radar and camera models, preprocessing, fusion, and ``ideal``."""

from __future__ import annotations

from collections.abc import Callable

from acc_sumo.sensors.base import Perception
from acc_sumo.sensors.ideal import IdealSensor, InPathParams
from acc_sumo.sensors.perception import FusedPerception
from acc_sumo.sensors.settings import SensorSettings

PerceptionFactory = Callable[[SensorSettings, int, float], Perception]
"""``(sensor settings, seed, ego width in m) -> Perception``."""

PERCEPTIONS: dict[str, PerceptionFactory] = {
    "fusion": lambda settings, seed, ego_width_m: FusedPerception(settings, seed, ego_width_m),
    "ideal": lambda settings, seed, ego_width_m: IdealSensor(InPathParams(ego_width_m)),
}
"""Perceptions by ``--sensors`` name: radar + camera through preprocessing and decision-level
fusion (the default; ``[sensors] fusion_rule`` picks the highway rule or the paper's Eq. 8), or
SUMO's truth of the in-path target."""


def make_perception(
    name: str, settings: SensorSettings, seed: int, ego_width_m: float
) -> Perception:
    """The perception called ``name`` (a key of :data:`PERCEPTIONS`)."""
    if name not in PERCEPTIONS:
        raise KeyError(f"unknown sensors {name!r}; choose one of {sorted(PERCEPTIONS)}")
    return PERCEPTIONS[name](settings, seed, ego_width_m)


__all__ = ["PERCEPTIONS", "Perception", "make_perception"]
