"""Safe spacing, Eq. (1)-(2) of the paper."""

from __future__ import annotations

from dataclasses import dataclass

from acc_sumo.checks import require_non_negative, require_positive


@dataclass(frozen=True)
class SpacingParams:
    """Parameters of the relative-speed-aware spacing policy, Eq. (2)."""

    time_gap_s: float = 1.0
    """``tau1``: constant time headway (paper: 1 s)."""
    relative_speed_gain_s: float = 1.0
    """``tau2``: weight of the closing speed ``v_h - v_f`` (paper: 1 s)."""
    min_spacing_m: float = 4.0
    """``l``: minimum (standstill) spacing. Open in the paper; 4 m, bounded by its Table 3,
    where the host stops behind a standing target and ``d_safe = l`` (docs/decisions.md,
    "Minimum spacing l = 4 m")."""

    def __post_init__(self) -> None:
        require_non_negative(self, "time_gap_s", "relative_speed_gain_s")
        require_positive(self, "min_spacing_m")


def safe_spacing_m(params: SpacingParams, v_ego_mps: float, v_lead_mps: float) -> float:
    """``d_safe = tau1 v_h + tau2 (v_h - v_f) + l``, clamped to ``>= l`` (Eq. 2)."""
    d_safe = (
        params.time_gap_s * v_ego_mps
        + params.relative_speed_gain_s * (v_ego_mps - v_lead_mps)
        + params.min_spacing_m
    )
    return max(d_safe, params.min_spacing_m)
