"""Cruise control (CC mode) law. The paper does not give one (SPEC sections 1 and 11).

Chosen: a proportional speed controller with an acceleration cap and a jerk limit,
``a_des = clip(k (v_set - v_h), a_min, a_max)`` then rate-limited. With ``a_max = 1.5 m/s^2`` it
reproduces Fig. 7(a): the host climbs from 15 m/s toward 25 m/s at a near-constant acceleration
until about 7 s. ``k = 0.5 1/s`` gives a speed loop damping ratio of about 1 over the lower level
``K_L / (T_L s + 1)`` (``zeta = 1 / (2 sqrt(k T_L)) = 0.97``), so the set speed is met without
overshoot. One law for every scenario.
"""

from __future__ import annotations

from dataclasses import dataclass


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
        values = (self.speed_gain_per_s, self.accel_max_mps2, self.decel_max_mps2)
        if min(values) <= 0 or self.jerk_max_mps3 <= 0:
            raise ValueError(f"cruise parameters must be positive: {self}")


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
