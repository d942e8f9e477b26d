"""Cruise control (CC mode) law. The paper does not give one (Sec. 2 only names the CC mode).

A proportional speed controller with an acceleration cap and a jerk limit,
``a_des = clip(k (v_set - v_h), a_min, a_max)`` then rate-limited, one law for every scenario:
the cap matches Fig. 7(a)'s climb, the gain meets the set speed without overshoot
(docs/decisions.md, "Cruise-control law").
"""

from __future__ import annotations

from dataclasses import dataclass

from acc_sumo.checks import require_positive


@dataclass(frozen=True)
class CruiseParams:
    """Parameters of the CC-mode speed law."""

    speed_gain_per_s: float = 0.5
    """``k``: desired acceleration per m/s of speed error."""
    accel_max_mps2: float = 1.5
    """Acceleration cap in CC mode (Fig. 7(a) slope, ISO 15622 comfort range)."""
    decel_max_mps2: float = 2.0
    """Deceleration cap (positive number) in CC mode, e.g. above a lowered set speed."""
    jerk_max_mps3: float = 2.5
    """Rate limit on ``a_des`` in CC mode (ISO 15622 comfort jerk)."""

    def __post_init__(self) -> None:
        names = ("speed_gain_per_s", "accel_max_mps2", "decel_max_mps2", "jerk_max_mps3")
        require_positive(self, *names)


def cruise_target_mps2(params: CruiseParams, v_ego_mps: float, set_speed_mps: float) -> float:
    """The saturated proportional speed law, before the jerk limit: what CC asks for now."""
    a_target = params.speed_gain_per_s * (set_speed_mps - v_ego_mps)
    return min(max(a_target, -params.decel_max_mps2), params.accel_max_mps2)


def cruise_acceleration_mps2(
    params: CruiseParams,
    v_ego_mps: float,
    set_speed_mps: float,
    a_des_previous_mps2: float,
    step_s: float,
) -> float:
    """Desired CC acceleration: saturated proportional law, then jerk-limited."""
    a_target = cruise_target_mps2(params, v_ego_mps, set_speed_mps)
    max_change = params.jerk_max_mps3 * step_s
    change = min(max(a_target - a_des_previous_mps2, -max_change), max_change)
    return a_des_previous_mps2 + change
