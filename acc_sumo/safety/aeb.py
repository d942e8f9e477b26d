"""An optional autonomous emergency braking layer (AEB), independent of the ACC's target.

Not in the paper. Two threat measures to the nearest road user in the ego's corridor, both
accounting for the lead's deceleration (and its stopping), as current systems and Euro NCAP's
assessment do:

- the enhanced time to collision (ETTC, Euro NCAP AEB Car-to-Car protocol): the first contact
  time if ego and lead keep their accelerations, each stopping at zero speed
  (:func:`enhanced_ttc_s`);
- the required deceleration ``a_req``: the constant ego deceleration that ends the closing
  motion :attr:`AebParams.stop_margin_m` short of contact, given the lead's braking to a stop
  (:func:`required_decel_mps2`).

A stage is entered when either measure crosses its threshold: forward collision warning (FCW) at
ETTC <= 2.6 s or a_req >= 3.0 m/s^2 (no braking); partial braking at -4 m/s^2 at ETTC <= 1.6 s or
a_req >= 3.5 m/s^2 (beyond the ACC's ISO 15622 authority at speed); full braking at -9 m/s^2 at
ETTC <= 0.9 s or a_req >= 4.0 m/s^2 (the partial stage no longer suffices). Neither measure
credits the ego's own braking (it may stop at any moment, and crediting the AEB's braking would
end the stage it causes); a lead's acceleration is not credited either. A stage holds until both
measures are clear of its thresholds by the release margins, or the ego stands still.

Its sensing path is its own: the truth of the nearest road user in the corridor (gap, speed,
acceleration) through a delay line of :attr:`AebParams.latency_s` (a radar-to-brake path), so
faults injected into the ACC's sensors do not reach it (docs/decisions.md, "AEB staged by enhanced
TTC and required deceleration").
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from enum import IntEnum

from acc_sumo.checks import require, require_non_negative, require_positive


class AebStage(IntEnum):
    """``aeb_stage`` in the trace."""

    OFF = 0
    FCW = 1
    PARTIAL = 2
    FULL = 3


@dataclass(frozen=True)
class AebParams:
    """Thresholds, braking levels and sensing path of the staged AEB."""

    fcw_ttc_s: float = 2.6
    """Forward collision warning at or below this enhanced TTC (s)."""
    partial_ttc_s: float = 1.6
    """Partial braking at or below this enhanced TTC (s)."""
    full_ttc_s: float = 0.9
    """Full braking at or below this enhanced TTC (s)."""
    fcw_req_mps2: float = 3.0
    """Forward collision warning at or above this required deceleration (m/s^2, positive)."""
    partial_req_mps2: float = 3.5
    """Partial braking at or above this required deceleration (m/s^2): beyond the ACC's
    ISO 15622 deceleration authority at speed."""
    full_req_mps2: float = 4.0
    """Full braking at or above this required deceleration (m/s^2): the partial stage's level,
    where partial braking no longer suffices."""
    partial_decel_mps2: float = 4.0
    """Deceleration of the partial stage (m/s^2, positive)."""
    full_decel_mps2: float = 9.0
    """Deceleration of the full stage (m/s^2, positive)."""
    release_margin_s: float = 0.5
    """A stage is left once the enhanced TTC exceeds its threshold by this much (s) ..."""
    release_margin_mps2: float = 1.0
    """... and the required deceleration lies this far below its threshold (m/s^2)."""
    stop_margin_m: float = 1.0
    """The required deceleration stops the closing motion this far short of contact (m)."""
    latency_s: float = 0.1
    """Delay of the AEB's object data (gap, lead speed and acceleration): a radar-to-brake
    path (s)."""
    standstill_mps: float = 0.1
    """Below this speed a braking stage has done its job and is left (m/s)."""

    def __post_init__(self) -> None:
        ok = 0.0 < self.full_ttc_s < self.partial_ttc_s < self.fcw_ttc_s
        require(ok, self, "full_ttc_s", "0 < full < partial < fcw TTC")
        ok = 0.0 < self.fcw_req_mps2 <= self.partial_req_mps2 <= self.full_req_mps2
        require(ok, self, "fcw_req_mps2", "0 < fcw <= partial <= full required deceleration")
        require(self.partial_decel_mps2 > 0.0, self, "partial_decel_mps2", "> 0")
        require(
            self.full_decel_mps2 >= self.partial_decel_mps2, self, "full_decel_mps2", ">= partial"
        )
        require_positive(self, "standstill_mps")
        require_non_negative(
            self, "release_margin_s", "release_margin_mps2", "stop_margin_m", "latency_s"
        )

    def thresholds(self) -> tuple[tuple[AebStage, float, float], ...]:
        """``(stage, ETTC threshold, a_req threshold)``, the most severe first."""
        return (
            (AebStage.FULL, self.full_ttc_s, self.full_req_mps2),
            (AebStage.PARTIAL, self.partial_ttc_s, self.partial_req_mps2),
            (AebStage.FCW, self.fcw_ttc_s, self.fcw_req_mps2),
        )


def _first_root(c0: float, c1: float, c2: float, span_s: float) -> float | None:
    """Smallest ``tau`` in ``[0, span_s]`` with ``c0 + c1 tau + c2 tau^2 = 0`` (``c0 > 0``)."""
    if abs(c2) < 1e-12:
        roots = [-c0 / c1] if c1 < 0.0 else []
    else:
        disc = c1 * c1 - 4.0 * c2 * c0
        if disc < 0.0:
            return None
        sq = math.sqrt(disc)
        roots = [(-c1 - sq) / (2.0 * c2), (-c1 + sq) / (2.0 * c2)]
    hits = [r for r in roots if 0.0 <= r <= span_s]
    return min(hits) if hits else None


def enhanced_ttc_s(
    gap_m: float, v_ego_mps: float, a_ego_mps2: float, v_lead_mps: float, a_lead_mps2: float
) -> float:
    """First contact time if ego and lead keep their accelerations, each stopping at zero speed
    (inf: no contact). Piecewise: between the stop times both motions are quadratics."""
    if gap_m <= 0.0:
        return 0.0
    stops = [math.inf]
    for v, a in ((v_ego_mps, a_ego_mps2), (v_lead_mps, a_lead_mps2)):
        if a < 0.0 and v > 0.0:
            stops.append(v / -a)
    t0, gap = 0.0, gap_m
    v_e, v_l = max(v_ego_mps, 0.0), max(v_lead_mps, 0.0)
    a_e = 0.0 if v_e <= 0.0 and a_ego_mps2 < 0.0 else a_ego_mps2  # stopped stays stopped
    a_l = 0.0 if v_l <= 0.0 and a_lead_mps2 < 0.0 else a_lead_mps2
    for t1 in sorted(set(stops)):
        span = t1 - t0
        root = _first_root(gap, v_l - v_e, 0.5 * (a_l - a_e), span)
        if root is not None:
            return t0 + root
        if math.isinf(t1):
            return math.inf
        gap += (v_l - v_e) * span + 0.5 * (a_l - a_e) * span * span
        v_e, v_l = max(v_e + a_e * span, 0.0), max(v_l + a_l * span, 0.0)
        a_e = 0.0 if v_e <= 1e-9 and a_e < 0.0 else a_e
        a_l = 0.0 if v_l <= 1e-9 and a_l < 0.0 else a_l
        t0 = t1
    return math.inf


def required_decel_mps2(
    gap_m: float, v_ego_mps: float, v_lead_mps: float, a_lead_mps2: float, margin_m: float = 0.0
) -> float:
    """The constant ego deceleration (positive) that ends the closing motion ``margin_m`` short
    of contact, the lead braking at ``-a_lead_mps2`` to a stop (its acceleration not credited)."""
    v, v_l = max(v_ego_mps, 0.0), max(v_lead_mps, 0.0)
    b_lead = max(-a_lead_mps2, 0.0)
    room = gap_m - margin_m
    if v <= 0.0:
        return 0.0
    if room <= 0.0:
        return math.inf
    if b_lead > 0.0:
        # The ego stops behind where the lead stops, if the ego is the later to stop.
        a_stop = v * v / (2.0 * (room + v_l * v_l / (2.0 * b_lead)))
        if v / a_stop >= v_l / b_lead:
            return a_stop
    if v <= v_l:
        return 0.0
    # Both still moving when the speeds match: close the speed difference within the room.
    return b_lead + (v - v_l) ** 2 / (2.0 * room)


@dataclass(frozen=True)
class AebInput:
    """What the AEB's own sensing path reports of the nearest road user in the corridor."""

    gap_m: float
    """Ego front bumper to its rear bumper (inf: nobody in the corridor)."""
    v_lead_mps: float
    """Its speed."""
    a_lead_mps2: float
    """Its acceleration."""


NOBODY = AebInput(math.inf, 0.0, 0.0)
"""The AEB's input when the corridor is empty."""


class _DelayLine:
    """Returns the sample taken ``latency_s`` ago (the oldest one until then)."""

    def __init__(self, latency_s: float) -> None:
        self.latency_s = latency_s
        self._samples: deque[tuple[float, AebInput]] = deque()

    def reset(self) -> None:
        self._samples.clear()

    def __call__(self, t_s: float, sample: AebInput) -> AebInput:
        self._samples.append((t_s, sample))
        while len(self._samples) > 1 and self._samples[1][0] <= t_s - self.latency_s + 1e-9:
            self._samples.popleft()
        return self._samples[0][1]


class EmergencyBraking:
    """The AEB of one run."""

    def __init__(self, params: AebParams | None = None) -> None:
        self.params = params or AebParams()
        self._delay = _DelayLine(self.params.latency_s)
        self.reset()

    def reset(self) -> None:
        self._delay.reset()
        self.stage = AebStage.OFF
        self.activations = 0
        self.fcw_time_s: float | None = None

    def _stage_for(self, ettc_s: float, a_req_mps2: float) -> AebStage:
        p = self.params
        for stage, ttc_threshold, req_threshold in p.thresholds():
            held = self.stage >= stage
            ttc_margin = p.release_margin_s if held else 0.0
            req_margin = p.release_margin_mps2 if held else 0.0
            if ettc_s <= ttc_threshold + ttc_margin or a_req_mps2 >= req_threshold - req_margin:
                return stage
        return AebStage.OFF

    def threat(self, seen: AebInput, v_ego_mps: float, a_ego_mps2: float) -> tuple[float, float]:
        """``(ETTC, a_req)`` of what the sensing path reports; the ego's braking and the lead's
        acceleration not credited; ``(inf, 0)`` if the corridor is empty or a speed is unknown."""
        if not (math.isfinite(seen.gap_m) and math.isfinite(v_ego_mps)):
            return math.inf, 0.0
        a_ego = max(a_ego_mps2, 0.0) if math.isfinite(a_ego_mps2) else 0.0
        a_lead = min(seen.a_lead_mps2, 0.0) if math.isfinite(seen.a_lead_mps2) else 0.0
        ettc = enhanced_ttc_s(seen.gap_m, v_ego_mps, a_ego, seen.v_lead_mps, a_lead)
        margin = self.params.stop_margin_m
        a_req = required_decel_mps2(seen.gap_m, v_ego_mps, seen.v_lead_mps, a_lead, margin)
        return ettc, a_req

    def command(
        self,
        t_s: float,
        acc_command_mps2: float,
        nearest: AebInput,
        v_ego_mps: float,
        a_ego_mps2: float = 0.0,
    ) -> float:
        """The command after the AEB: the ACC's, or the stage's braking when lower."""
        ettc, a_req = self.threat(self._delay(t_s, nearest), v_ego_mps, a_ego_mps2)
        stage = self._stage_for(ettc, a_req)
        if stage >= AebStage.PARTIAL and v_ego_mps < self.params.standstill_mps:
            stage = AebStage.FCW if ettc <= self.params.fcw_ttc_s else AebStage.OFF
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
