"""What the vehicle can do, as the ACC is told it, and how fast a dropped demand is released.

The ACC does not read the plant: the limits arrive as parameters, derived once from Table 2 and
the actuators (docs/decisions.md, "Command capped at the vehicle's capability"):

- deceleration: the brake alone at full pressure, ``K_b P_max / m = 1.635 * 1500 / 250 =
  9.81 m/s^2`` (rolling resistance and drag only add to it);
- acceleration: the motor's peak torque at the wheel, ``T_max i0 / (r m) = 120 * 4.1 /
  (0.225 * 250) = 8.75 m/s^2``, and above the corner speed its peak power,
  ``P_max / (m v) = 320 W/kg / v`` (road loads only take from it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from acc_sumo.checks import require_positive


@dataclass(frozen=True)
class CapabilityParams:
    """The vehicle's limits as the ACC receives them, and the release rate of a dropped demand."""

    decel_max_mps2: float = 9.8
    """Largest deceleration the brake can give (positive, m/s^2): ``K_b P_max / m`` = 9.81."""
    accel_max_mps2: float = 8.7
    """Largest acceleration the motor's peak torque can give (m/s^2): ``T_max i0 / (r m)``
    = 8.75."""
    drive_power_per_mass_w_per_kg: float = 320.0
    """``P_max / m`` (W/kg = m^2/s^3): above the corner speed the acceleration is at most this
    over the host speed."""
    recovery_jerk_mps3: float = 10.0
    """Rate (m/s^3) at which a braking command whose demand is gone (no target any more) is
    released toward the cruise law's demand, capped at zero: -10 m/s^2 is gone in 1 s, where
    the cruise law's comfort jerk (2.5 m/s^3) would brake on for 4 s."""

    def __post_init__(self) -> None:
        names = ("decel_max_mps2", "accel_max_mps2", "drive_power_per_mass_w_per_kg")
        require_positive(self, *names, "recovery_jerk_mps3")


def capability_bounds_mps2(params: CapabilityParams, v_ego_mps: float) -> tuple[float, float]:
    """``[a_min, a_max]`` the vehicle can realise at ``v_ego_mps``."""
    v = max(v_ego_mps, 0.0)
    power_limited = params.drive_power_per_mass_w_per_kg / v if v > 0.0 else math.inf
    return -params.decel_max_mps2, min(params.accel_max_mps2, power_limited)


def released_mps2(
    params: CapabilityParams, a_previous_mps2: float, a_target_mps2: float, step_s: float
) -> float:
    """The floor a released braking command rises to this step: from ``a_previous_mps2`` by
    :attr:`CapabilityParams.recovery_jerk_mps3` toward ``min(a_target_mps2, 0)``
    (``-inf``: nothing to release)."""
    ceiling = min(a_target_mps2, 0.0)
    if a_previous_mps2 >= ceiling:
        return -math.inf
    return min(a_previous_mps2 + params.recovery_jerk_mps3 * step_s, ceiling)
