"""Safe spacing, Eq. (1)-(2) of the paper (SPEC section 2)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SpacingParams:
    """Parameters of the relative-speed-aware spacing policy, Eq. (2)."""

    time_gap_s: float = 1.0
    """``tau1``: constant time headway (paper: 1 s)."""
    relative_speed_gain_s: float = 1.0
    """``tau2``: weight of the closing speed ``v_h - v_f`` (paper: 1 s)."""
    min_spacing_m: float = 4.0
    """``l``: minimum (standstill) spacing. Open in the paper; 4 m from its Table 3. There the
    host stops behind a standing target, where ``d_safe = l``, so ``l <= d_min - dd_min``:
    4.07, 4.18 and 4.12 m for LQR, constant and dynamic MPC. ``l = 4 m`` makes all three
    ``dd`` at rest (-1.12, -2.04, -0.77 m) just inside the printed maximum errors
    (-1.19, -2.21, -0.89 m), and is an ordinary ACC standstill gap. One value everywhere."""

    def __post_init__(self) -> None:
        if self.time_gap_s < 0 or self.relative_speed_gain_s < 0 or self.min_spacing_m <= 0:
            raise ValueError(f"spacing parameters must be non-negative (l > 0): {self}")


def safe_spacing_m(params: SpacingParams, v_ego_mps: float, v_lead_mps: float) -> float:
    """``d_safe = tau1 v_h + tau2 (v_h - v_f) + l``, clamped to ``>= l`` (Eq. 2, SPEC 2)."""
    d_safe = (
        params.time_gap_s * v_ego_mps
        + params.relative_speed_gain_s * (v_ego_mps - v_lead_mps)
        + params.min_spacing_m
    )
    return max(d_safe, params.min_spacing_m)
