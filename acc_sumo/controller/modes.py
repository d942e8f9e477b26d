"""Cruise / follow mode switch of Fig. 1, with a hysteresis the paper leaves open."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from acc_sumo.checks import require_non_negative

Mode = Literal["cruise", "follow"]


@dataclass(frozen=True)
class ModeSwitchParams:
    """Timing of the CC/FC switch.

    Enter follow at the first step a target is reported (the paper switches at the cut-in
    instant, Fig. 7), leave it only after the path has been free for ``release_s``, so a lost
    radar frame or a brief ID change does not drop the target (docs/decisions.md, "Mode switch:
    follow at once, cruise after 1 s without a target").
    """

    release_s: float = 1.0
    """Time without a target before returning to cruise control."""

    def __post_init__(self) -> None:
        require_non_negative(self, "release_s")


class ModeSwitch:
    """Stateful CC/FC decision."""

    def __init__(self, params: ModeSwitchParams | None = None) -> None:
        self.params = params or ModeSwitchParams()
        self.reset()

    def reset(self) -> None:
        """Start in cruise control with no target history."""
        self.mode: Mode = "cruise"
        self._last_seen_s: float | None = None

    def update(self, t_s: float, target_present: bool) -> Mode:
        """Return the mode for time ``t_s`` given whether a target is in path now."""
        if target_present:
            self._last_seen_s = t_s
            self.mode = "follow"
        elif self.mode == "follow" and (
            self._last_seen_s is None or t_s - self._last_seen_s >= self.params.release_s
        ):
            self.mode = "cruise"
        return self.mode

    def release(self) -> None:
        """Back to cruise at once: the target that held follow mode is judged not real."""
        self.mode = "cruise"
        self._last_seen_s = None
