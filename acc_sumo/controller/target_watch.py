"""Two judgements on the target's history the laws cannot make from one step (not in the paper).

- **likely ghost**: a target that was stationary from its first sight, was never seen to move
  (``v_lead`` never above the standstill hold's release speed, and its lateral offset never
  more than the path's half-width from where it was first seen: a person crossing the road
  moves sideways) and vanishes while still in the path, at most ``ghost_max_seen_s`` after its
  first sight, and stays away ``ghost_absent_s`` while the host drives faster than
  ``ghost_min_speed_mps``, is most likely a radar phantom (a multipath or bridge reflection):
  a real stopped car does not disappear in front of the host. The ACC then drops it at once:
  no mode hold coasting it, no lost-target slow-down, and the braking is released at the
  capability's recovery rate (docs/decisions.md, "Likely ghosts: a stationary target that vanishes
  unseen to move").
- **target jump**: when the followed target's gap jumps up by more than ``jump_gap_m`` while
  the previous target was near (``near_gap_m``) and in the path, the near car has most likely
  been lost, not left: for ``jump_hold_s`` the command may not rise above
  ``max(previous command, 0)`` (docs/decisions.md, "No acceleration on a near-to-far target
  jump").
"""

from __future__ import annotations

from dataclasses import dataclass

from acc_sumo.checks import require_positive
from acc_sumo.signals import Target


@dataclass(frozen=True)
class TargetWatchParams:
    """Thresholds of the likely-ghost and the target-jump judgements."""

    near_gap_m: float = 10.0
    """A previous target nearer than this (m) is near: inside it the sensors' near field and
    a standing queue's gaps lie, a cut-out is seen leaving sideways."""
    jump_gap_m: float = 5.0
    """A rise of the gap by more than this (m) between two targets is a jump: more than any
    step of a real gap (a 50 m/s closing speed moves it 2.5 m per step)."""
    jump_hold_s: float = 1.0
    """How long after a jump the command may not rise (s): twice the near-field swap's
    0.5 s, the mode switch's own hold."""
    ghost_max_seen_s: float = 2.0
    """A target seen longer than this (s) is no ghost when it drops out: a phantom lives as
    long as the reflection's geometry, a real stopped car stays; a dropout of a lead the host
    waits behind must keep the mode hold."""

    ghost_absent_s: float = 0.15
    """A ghost-like target must stay away this long (s, three radar cycles) before it is taken
    for a ghost: a real car's dropout of a cycle or two returns within it."""

    ghost_min_speed_mps: float = 10.0
    """Only a host faster than this (m/s) takes a target for a ghost: phantom braking from
    bridges and signs is a fault at speed, while in stop-and-go traffic a stationary object in
    the path that drops out is most likely the car the host waits behind."""

    def __post_init__(self) -> None:
        names = ("near_gap_m", "jump_gap_m", "jump_hold_s", "ghost_max_seen_s", "ghost_absent_s")
        require_positive(self, "ghost_min_speed_mps")
        require_positive(self, *names)


class TargetWatch:
    """The history one ACC keeps of its targets."""

    def __init__(
        self, params: TargetWatchParams, in_path_lateral_m: float, moving_speed_mps: float
    ) -> None:
        self.params = params
        self.in_path_lateral_m = in_path_lateral_m
        """A target nearer the ego's centre line than this (m) is in the path (the fail-safe's
        ``lateral_exit_m``, one home)."""
        self.moving_speed_mps = moving_speed_mps
        """A target faster than this (m/s, forward) at any step has been seen to move (the
        standstill hold's ``standstill_release_mps``, one home). Only forward motion counts: a
        stationary object's fused speed reads up to -1.5 m/s while the host brakes hard (the
        track lags the host's deceleration)."""
        self.reset()

    def reset(self) -> None:
        self.counts = {"likely_ghosts": 0, "target_jump_steps": 0}
        self._last: Target | None = None
        self._last_seen: tuple[float, Target] | None = None
        self._never_moved = False
        self._first_lateral_m = 0.0
        self._first_seen_s = 0.0
        self._vanished_at_s: float | None = None
        self._episode_id: str | None = None  # a target dropped and found again is the same one
        self._jump_until_s: float | None = None
        self._jump_cap_mps2 = 0.0
        self.ghost_vanished = False

    def _in_path(self, target: Target) -> bool:
        return abs(target.lateral_m) < self.in_path_lateral_m

    def update(
        self, t_s: float, target: Target | None, a_previous_mps2: float, v_ego_mps: float
    ) -> None:
        """Take this step's target; ``a_previous_mps2`` is the command of the last step."""
        last = self._last
        new_episode = (
            target is not None
            and target.track_id != self._episode_id
            and not self._same_object(t_s, target)
        )
        if target is not None:
            self._episode_id = target.track_id
        if new_episode:
            self._first_lateral_m = target.lateral_m
            self._first_seen_s = t_s
        moving = target is not None and self._moved(target)
        if new_episode:
            self._never_moved = not moving
        elif moving:
            self._never_moved = False
        if (
            target is None
            and last is not None
            and self._never_moved
            and self._ghost_like(t_s, last)
        ):
            # a ghost only at speed, and only if it stays away (a dropout returns)
            at_speed = v_ego_mps > self.params.ghost_min_speed_mps
            self._vanished_at_s = t_s if at_speed else None
        if target is not None:
            self._vanished_at_s = None
        self.ghost_vanished = (
            self._vanished_at_s is not None
            and t_s - self._vanished_at_s >= self.params.ghost_absent_s - 1e-9
        )
        if self.ghost_vanished:
            self.counts["likely_ghosts"] += 1
            self._last_seen, self._vanished_at_s = None, None
        if target is not None:
            self._check_jump(t_s, target, a_previous_mps2)
            self._last_seen = (t_s, target)
        self._last = target

    def _same_object(self, t_s: float, target: Target) -> bool:
        """A new track id where the last target was seen, within ``ghost_max_seen_s`` (the
        sensors renumber their tracks, and drop them for a few cycles), is the same object."""
        if self._last_seen is None or t_s - self._last_seen[0] > self.params.ghost_max_seen_s:
            return False
        last = self._last_seen[1]
        near = abs(target.gap_m - last.gap_m) <= self.params.jump_gap_m
        return near and abs(target.lateral_m - last.lateral_m) <= self.in_path_lateral_m

    def _ghost_like(self, t_s: float, last: Target) -> bool:
        """Vanished in the path soon after its first sight."""
        young = t_s - self._first_seen_s <= self.params.ghost_max_seen_s + 1e-9
        return self._in_path(last) and young

    def _moved(self, target: Target) -> bool:
        """Seen to move: forward faster than ``moving_speed_mps``, or sideways by more than the
        path's half-width since the episode's first sight."""
        sideways = abs(target.lateral_m - self._first_lateral_m) > self.in_path_lateral_m
        return target.v_lead_mps > self.moving_speed_mps or sideways

    def _check_jump(self, t_s: float, target: Target, a_previous_mps2: float) -> None:
        p = self.params
        if self._last_seen is None:
            return
        seen_s, near = self._last_seen
        recent = t_s - seen_s <= p.jump_hold_s + 1e-9
        jumped = target.gap_m - near.gap_m > p.jump_gap_m
        if recent and jumped and near.gap_m < p.near_gap_m and self._in_path(near):
            self._jump_until_s = t_s + p.jump_hold_s
            self._jump_cap_mps2 = max(a_previous_mps2, 0.0)

    def command_cap_mps2(self, t_s: float) -> float | None:
        """The ceiling on the command after a target jump, or ``None``."""
        if self._jump_until_s is None or t_s >= self._jump_until_s - 1e-9:
            self._jump_until_s = None
            return None
        self.counts["target_jump_steps"] += 1
        return self._jump_cap_mps2
