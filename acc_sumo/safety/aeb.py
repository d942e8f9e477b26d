"""An optional autonomous emergency braking layer (AEB), independent of the ACC's target.

Not in the paper. Staged by time to collision (TTC = gap / closing speed) to the nearest road
user in the ego's corridor, with thresholds from published systems:

- forward collision warning (FCW) at TTC <= 2.6 s: NHTSA's FCW test asks for the warning at
  2.0-2.4 s at the latest, and production systems warn near 2.6 s; it does not brake;
- partial braking at -4 m/s^2 (about 0.4 g) at TTC <= 1.6 s, the first stage of staged AEB
  systems (e.g. Volvo City Safety, Mercedes PRE-SAFE Brake);
- full braking at -9 m/s^2 (about 0.9 g, what the brakes and tyres give) at TTC <= 0.9 s.

A stage, once entered, holds until the TTC has risen above its threshold by
:attr:`AebParams.release_margin_s`, or the ego stands still. The AEB's demand replaces the ACC's
command when it is lower (``min``). Its input is the truth of the nearest road user in the ego's
corridor (an idealised sensor path of its own), so faults injected into the ACC's sensors do not
reach it: it bounds what an AEB could do, it does not model a particular one
(docs/decisions.md, "Staged AEB by time to collision").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from acc_sumo.checks import require


class AebStage(IntEnum):
    """``aeb_stage`` in the trace."""

    OFF = 0
    FCW = 1
    PARTIAL = 2
    FULL = 3


@dataclass(frozen=True)
class AebParams:
    """TTC thresholds and braking levels of the staged AEB."""

    fcw_ttc_s: float = 2.6
    """Forward collision warning at or below this TTC (s)."""
    partial_ttc_s: float = 1.6
    """Partial braking at or below this TTC (s)."""
    full_ttc_s: float = 0.9
    """Full braking at or below this TTC (s)."""
    partial_decel_mps2: float = 4.0
    """Deceleration of the partial stage (m/s^2, positive)."""
    full_decel_mps2: float = 9.0
    """Deceleration of the full stage (m/s^2, positive)."""
    release_margin_s: float = 0.5
    """A stage is left once the TTC exceeds its threshold by this much (s)."""
    standstill_mps: float = 0.1
    """Below this speed a braking stage has done its job and is left (m/s)."""

    def __post_init__(self) -> None:
        ok = 0.0 < self.full_ttc_s < self.partial_ttc_s < self.fcw_ttc_s
        require(ok, self, "full_ttc_s", "0 < full < partial < fcw TTC")
        require(self.partial_decel_mps2 > 0.0, self, "partial_decel_mps2", "> 0")
        require(
            self.full_decel_mps2 >= self.partial_decel_mps2, self, "full_decel_mps2", ">= partial"
        )


class EmergencyBraking:
    """The AEB of one run."""

    def __init__(self, params: AebParams | None = None) -> None:
        self.params = params or AebParams()
        self.reset()

    def reset(self) -> None:
        self.stage = AebStage.OFF
        self.activations = 0
        self.fcw_time_s: float | None = None

    def _stage_for(self, ttc_s: float) -> AebStage:
        p = self.params
        for stage, threshold in (
            (AebStage.FULL, p.full_ttc_s),
            (AebStage.PARTIAL, p.partial_ttc_s),
            (AebStage.FCW, p.fcw_ttc_s),
        ):
            margin = p.release_margin_s if self.stage >= stage else 0.0
            if ttc_s <= threshold + margin:
                return stage
        return AebStage.OFF

    def command(
        self,
        t_s: float,
        acc_command_mps2: float,
        gap_m: float,
        closing_mps: float,
        v_ego_mps: float,
    ) -> float:
        """The command after the AEB: the ACC's, or the stage's braking when lower."""
        ttc = gap_m / closing_mps if closing_mps > 0.0 and math.isfinite(gap_m) else math.inf
        stage = self._stage_for(max(ttc, 0.0))
        if stage >= AebStage.PARTIAL and v_ego_mps < self.params.standstill_mps:
            stage = AebStage.FCW if ttc <= self.params.fcw_ttc_s else AebStage.OFF
        if stage >= AebStage.PARTIAL and self.stage < AebStage.PARTIAL:
            self.activations += 1
        if stage >= AebStage.FCW and self.fcw_time_s is None:
            self.fcw_time_s = t_s
        self.stage = stage
        if stage == AebStage.FULL:
            return min(acc_command_mps2, -self.params.full_decel_mps2)
        if stage == AebStage.PARTIAL:
            return min(acc_command_mps2, -self.params.partial_decel_mps2)
        return acc_command_mps2

    def log(self) -> dict[str, int]:
        return {"aeb_stage": int(self.stage)}

    def counts(self) -> dict[str, int | float | None]:
        return {"aeb_activations": self.activations, "fcw_time_s": self.fcw_time_s}
