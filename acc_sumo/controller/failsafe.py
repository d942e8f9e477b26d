"""What a production ACC does when its inputs fail (not in the paper).

Each response is the ACC's own, from what it receives, never from knowing a fault was injected:

- **invalid input**: a host speed or acceleration that is NaN or infinite never reaches a
  control law: the step holds the last command and is counted; a target with a non-finite gap
  or speed is dropped (as a missing measurement) and counted.
- **stale measurement**: a target whose gap and speed stay bit-identical for
  :attr:`FailSafeParams.stale_after_s` (longer than any sensor's period, while real
  measurements always carry noise and motion) is frozen data: it is dropped, never used as
  fresh, and counted; the mode switch then bridges with its prediction as for a missing one.
- **lost target**: when follow mode ends with the last target still inside the ego's path
  (its lateral offset below :attr:`FailSafeParams.lateral_exit_m`; a target that drove out of
  the path is no loss), the host does not accelerate toward where it was: after the mode
  switch's own hold it slows gently (``lost_decel_mps2``) for ``lost_slow_s`` whatever it sees
  meanwhile (a target found again ends it), then holds its speed, and resumes cruise only once
  the path is confirmed clear: no target and the sensors healthy for ``clear_confirm_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from acc_sumo.signals import Observation, Target


@dataclass(frozen=True)
class FailSafeParams:
    """Thresholds of the fail-safe responses (docs/decisions.md, "Fail-safe thresholds")."""

    stale_after_s: float = 0.3
    """A target unchanged to the bit this long is stale (s): 4.5 camera and 6 radar periods."""
    lateral_exit_m: float = 1.0
    """A target last seen this far to the side (m) or more left the path; nearer, it was lost."""
    lost_decel_mps2: float = 0.5
    """Gentle deceleration after losing a target (m/s^2), well inside comfort (ISO 15622)."""
    lost_slow_s: float = 3.0
    """How long the host slows gently before holding its speed (s)."""
    clear_confirm_s: float = 1.0
    """No target and healthy sensors this long confirm a clear path (s)."""


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


class FailSafe:
    """The fail-safe state of one ACC."""

    def __init__(self, params: FailSafeParams | None = None) -> None:
        self.params = params or FailSafeParams()
        self.reset()

    def reset(self) -> None:
        self.counts = {"invalid_input_steps": 0, "stale_measurement_steps": 0, "lost_targets": 0}
        self._previous: tuple[float, float] | None = None
        self._unchanged_since_s: float | None = None
        self._last_target: Target | None = None
        self._lost_at_s: float | None = None
        self._clear_since_s: float | None = None
        self.response = ""

    def screen(self, observation: Observation) -> Observation | None:
        """The observation the laws may use; ``None`` when the host state is unusable."""
        self.response = ""
        if not _finite(observation.v_ego_mps, observation.a_ego_mps2):
            self.counts["invalid_input_steps"] += 1
            self.response = "invalid_input"
            return None
        target = observation.target
        if target is not None and not _finite(target.gap_m, target.v_lead_mps, target.a_lead_mps2):
            self.counts["invalid_input_steps"] += 1
            self.response = "invalid_input"
            target = None
        if target is not None and self._is_stale(observation.t_s, target):
            self.counts["stale_measurement_steps"] += 1
            self.response = "stale"
            target = None
        if target is not None:
            self._last_target = target
        if target is observation.target:  # kept: the observation itself (no copy per step)
            return observation
        return replace(observation, target=target)

    def _is_stale(self, t_s: float, target: Target) -> bool:
        values = (target.gap_m, target.v_lead_mps)
        if values != self._previous:
            self._previous, self._unchanged_since_s = values, t_s
            return False
        assert self._unchanged_since_s is not None
        return t_s - self._unchanged_since_s >= self.params.stale_after_s - 1e-9

    def cruise_cap(self, observation: Observation, left_follow: bool) -> float:
        """Upper bound on the cruise command after a lost target (``inf``: none)."""
        t, p = observation.t_s, self.params
        last = self._last_target
        if left_follow and last is not None and abs(last.lateral_m) < p.lateral_exit_m:
            self._lost_at_s, self._clear_since_s = t, None
            self.counts["lost_targets"] += 1
        if self._lost_at_s is None:
            return math.inf
        clear = observation.target is None and observation.sensors_ok
        if not clear:
            self._clear_since_s = None
        elif self._clear_since_s is None:
            self._clear_since_s = t
        self.response = self.response or "lost_target"
        if t - self._lost_at_s < p.lost_slow_s - 1e-9:
            return -p.lost_decel_mps2
        if clear and t - self._clear_since_s >= p.clear_confirm_s - 1e-9:
            self._lost_at_s = None
            self.response = ""
            return math.inf
        return 0.0

    def forget_target(self) -> None:
        """The last target was judged not real (a likely ghost): its end is no loss."""
        self._last_target = None

    def follow_resumed(self) -> None:
        """A target is being followed again: the lost-target response ends."""
        self._lost_at_s = None
