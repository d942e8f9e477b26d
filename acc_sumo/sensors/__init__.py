"""Perception (paper Sec. 3): radar and camera models, preprocessing, fusion, and ``ideal``."""

from __future__ import annotations

from collections.abc import Callable

from acc_sumo.sensors.base import Perception
from acc_sumo.sensors.ideal import IdealSensor, InPathParams
from acc_sumo.sensors.perception import FusedPerception
from acc_sumo.sensors.settings import SensorSettings

PerceptionFactory = Callable[[SensorSettings, int, InPathParams], Perception]
"""``(sensor settings, seed, in-path rule: ego width and cut-in horizon) -> Perception``."""

PERCEPTIONS: dict[str, PerceptionFactory] = {
    "fusion": lambda settings, seed, in_path: FusedPerception(
        settings, seed, in_path.ego_width_m, in_path
    ),
    "ideal": lambda settings, seed, in_path: IdealSensor(in_path),
}
"""Perceptions by ``--sensors`` name: radar + camera through preprocessing and decision-level
fusion (the default; ``[sensors] fusion_rule`` picks the highway rule or the paper's Eq. 8), or
SUMO's truth of the in-path target."""


def make_perception(
    name: str,
    settings: SensorSettings,
    seed: int,
    ego_width_m: float,
    in_path: InPathParams | None = None,
) -> Perception:
    """The perception called ``name`` (a key of :data:`PERCEPTIONS`), choosing its target by
    ``in_path`` (default: the paper's rule for an ego ``ego_width_m`` wide)."""
    if name not in PERCEPTIONS:
        raise KeyError(f"unknown sensors {name!r}; choose one of {sorted(PERCEPTIONS)}")
    rule = in_path if in_path is not None else InPathParams(ego_width_m)
    return PERCEPTIONS[name](settings, seed, rule)


__all__ = ["PERCEPTIONS", "Perception", "make_perception"]
