"""Command authority: what the ACC may ask of the vehicle, and the takeover request (TOR).

Profiles:

- ``paper``: the demand passes unchanged (the paper's limits live inside its controllers,
  Eq. 20 as soft constraints); the steps beyond Eq. 20's ``[-5, +5] m/s^2`` are counted.
- ``production``: ISO 15622:2018-style limits, speed-dependent, interpolated linearly between
  5 and 20 m/s: acceleration at most 4 m/s^2 below 5 m/s and 2 m/s^2 above 20 m/s; deceleration
  at most 5 m/s^2 below 5 m/s and 3.5 m/s^2 above 20 m/s (ISO bounds the 2 s average; bounding
  every step keeps it inside without ever easing a braking still needed); jerk at most
  5 m/s^3 below 5 m/s and 2.5 m/s^3 above 20 m/s averaged over 1 s, as ISO states it: the
  command stays within ``jerk * 1 s`` of every command of the last second, so braking for a
  cut-in starts at once instead of ramping from zero (docs/decisions.md, "Authority: jerk as a
  1 s average").

A takeover request is raised when the demand lies below the authority's deceleration limit
for longer than :attr:`AuthorityParams.tor_after_s`: the driver (or an AEB) must act; it is
released once the demand is back inside the limit (docs/decisions.md, "Authority profiles and
the takeover request").
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from acc_sumo.checks import require
from acc_sumo.signals import Timing

AUTHORITY_PROFILES = ("paper", "production")
"""Names of ``--authority`` and ``[safety] authority``."""


@dataclass(frozen=True)
class AuthorityParams:
    """Limits between upper and lower controller."""

    profile: str = "paper"
    """``paper`` (pass through, count) or ``production`` (ISO 15622-style limits)."""
    paper_bounds_mps2: tuple[float, float] = (-5.0, 5.0)
    """Eq. 20's ``[a_min, a_max]``, against which the ``paper`` profile counts the demand."""
    low_speed_mps: float = 5.0
    """ISO 15622 low-speed end of the interpolation (m/s)."""
    high_speed_mps: float = 20.0
    """ISO 15622 high-speed end of the interpolation (m/s)."""
    accel_max_mps2: tuple[float, float] = (4.0, 2.0)
    """Largest acceleration at low and at high speed (m/s^2)."""
    decel_max_mps2: tuple[float, float] = (5.0, 3.5)
    """Largest deceleration (positive) at low and at high speed (m/s^2)."""
    jerk_max_mps3: tuple[float, float] = (5.0, 2.5)
    """Largest rate of change of the command at low and at high speed (m/s^3), averaged over
    :attr:`jerk_window_s`."""
    jerk_window_s: float = 1.0
    """ISO 15622's averaging time of the jerk: within any window this long the command changes
    by at most ``jerk * jerk_window_s`` (s)."""
    tor_after_s: float = 0.5
    """Demand below the deceleration limit for this long raises a takeover request: long
    enough that one noisy step does not, short against a driver's ~1 s reaction time."""

    def __post_init__(self) -> None:
        require(self.profile in AUTHORITY_PROFILES, self, "profile", f"one of {AUTHORITY_PROFILES}")
        require(self.low_speed_mps < self.high_speed_mps, self, "low_speed_mps", "< high_speed")
        require(self.tor_after_s >= 0.0, self, "tor_after_s", ">= 0")
        require(self.jerk_window_s > 0.0, self, "jerk_window_s", "> 0")

    def _at(self, pair: tuple[float, float], v_mps: float) -> float:
        lo, hi = self.low_speed_mps, self.high_speed_mps
        share = min(max((v_mps - lo) / (hi - lo), 0.0), 1.0)
        return pair[0] + share * (pair[1] - pair[0])

    def bounds_mps2(self, v_mps: float) -> tuple[float, float]:
        """``[a_min, a_max]`` of the command at speed ``v_mps``."""
        if self.profile == "paper":
            return self.paper_bounds_mps2
        return -self._at(self.decel_max_mps2, v_mps), self._at(self.accel_max_mps2, v_mps)

    def jerk_mps3(self, v_mps: float) -> float:
        """Largest rate of change of the command at ``v_mps`` (inf for ``paper``)."""
        return math.inf if self.profile == "paper" else self._at(self.jerk_max_mps3, v_mps)

    def window_change_mps2(self, v_mps: float) -> float:
        """Largest change of the command within one jerk window at ``v_mps``."""
        return self.jerk_mps3(v_mps) * self.jerk_window_s


class Authority:
    """The authority layer of one run: ``command(demand, v)`` -> what is passed on."""

    def __init__(self, params: AuthorityParams, timing: Timing) -> None:
        self.params = params
        self.timing = timing
        self.reset()

    def reset(self) -> None:
        steps = max(1, round(self.params.jerk_window_s / self.timing.step_s))
        self._window: deque[float] = deque(maxlen=steps)  # the commands up to one window ago
        self._below_since_s: float | None = None
        self.tor = False
        self.limited = False
        self.beyond = False
        self.tor_events = 0
        self.steps_beyond = 0

    def command(self, t_s: float, demand_mps2: float, v_mps: float) -> float:
        """The command passed to the lower controller for the upper controller's demand."""
        a_min, a_max = self.params.bounds_mps2(v_mps)
        self.beyond = not a_min <= demand_mps2 <= a_max
        self.steps_beyond += int(self.beyond)
        self._update_tor(t_s, demand_mps2 < a_min)
        if self.params.profile == "paper":
            self.limited = False
            return demand_mps2
        command = min(max(demand_mps2, a_min), a_max)
        if self._window:  # within the window's change of every command of the last window
            change = self.params.window_change_mps2(v_mps)
            command = min(max(command, max(self._window) - change), min(self._window) + change)
        self.limited = command != demand_mps2
        self._window.append(command)
        return command

    def _update_tor(self, t_s: float, below: bool) -> None:
        if not below:
            self._below_since_s, self.tor = None, False
            return
        if self._below_since_s is None:
            self._below_since_s = t_s
        if not self.tor and t_s - self._below_since_s >= self.params.tor_after_s - 1e-9:
            self.tor = True
            self.tor_events += 1

    def log(self) -> dict[str, float | int]:
        return {"authority_limited": int(self.limited), "tor": int(self.tor)}

    def counts(self) -> dict[str, int]:
        return {"steps_beyond_authority": self.steps_beyond, "tor_events": self.tor_events}
