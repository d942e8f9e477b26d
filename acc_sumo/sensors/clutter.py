"""Roadside clutter: the poles, posts and trees the radar reports and the fusion must reject.

The paper's Eq. (8) keeps an unmatched radar target only inside a narrow box ahead; anything
else is "debris located on either side of the vehicle, such as roadside trees". The highway
rule keeps radar-only tracks at any range but confirms one that never moved only when its
filtered lateral position stays inside the lane (:mod:`acc_sumo.sensors.highway`). This module
supplies such objects: a line of stationary poles beside the right road edge, one every
``RadarSettings.clutter_spacing_m`` of road, at fixed absolute road positions so that the same
pole keeps its identity (``clutter-<k>``) while the ego drives past it.
"""

from __future__ import annotations

import math

from acc_sumo.sensors.settings import RadarSettings
from acc_sumo.sensors.types import SceneObject

__all__ = ["POLE_WIDTH_M", "roadside_clutter"]

POLE_WIDTH_M = 0.3  # m, a lamp post or a tree trunk
"""Width given to each pole's SceneObject."""


def roadside_clutter(
    x_ego_m: float,
    v_ego_mps: float,
    settings: RadarSettings,
    horizon_m: float | None = None,
) -> tuple[SceneObject, ...]:
    """The poles ahead of the ego, relative to it, nearest first.

    Parameters
    ----------
    x_ego_m
        Absolute road position of the ego front bumper (m along the road).
    v_ego_mps
        Ego speed (m/s): a stationary pole closes at ``vx = -v_ego``.
    settings
        ``clutter_spacing_m`` (0: no clutter) and ``clutter_lateral_m`` are used.
    horizon_m
        Farthest pole returned, measured from the ego front bumper (m); defaults to the radar's
        ``range_m``.

    Returns
    -------
    tuple of SceneObject
        Poles at absolute positions ``k * spacing`` (integer ``k``) strictly ahead of the bumper
        and no farther than ``horizon_m``; ``kind="clutter"``, ``id="clutter-<k>"``,
        ``y = clutter_lateral_m`` (relative to the ego centre: the ego is assumed centred in
        its lane).
    """
    spacing = settings.clutter_spacing_m
    if spacing <= 0.0:
        return ()
    horizon = settings.range_m if horizon_m is None else horizon_m
    k_first = math.floor(x_ego_m / spacing) + 1
    k_last = math.floor((x_ego_m + horizon) / spacing)
    return tuple(
        SceneObject(
            id=f"clutter-{k}",
            kind="clutter",
            x_m=k * spacing - x_ego_m,
            y_m=settings.clutter_lateral_m,
            vx_mps=-v_ego_mps,
            width_m=POLE_WIDTH_M,
        )
        for k in range(k_first, k_last + 1)
    )
