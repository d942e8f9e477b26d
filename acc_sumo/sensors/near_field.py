"""The near field: a target closing into the sensors' minimum range is kept, not replaced.

Below a few decimetres the radar's and the camera's range readings reach 0 m or less (their noise
is 0.25 m and 0.2 m), the preprocessing's open 0 m gate drops them and their tracks end; the
nearest object left in the corridor is then the car ahead of the one at the bumper. A car cannot
vanish there: it leaves the near field by pulling away (and is seen again beyond it) or sideways
(and is seen leaving). So :class:`NearFieldKeeper`, after the fusion rule's own choice, keeps the
last measured near target, carried at its last absolute speed with its gap floored at 0, while
it is in the corridor and its prediction is in the near field; a farther candidate never takes
over before (docs/decisions.md, "Near field: keep the target at the bumper").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from acc_sumo.checks import require_positive
from acc_sumo.sensors.types import FusedObject

__all__ = ["NearFieldKeeper", "NearFieldParams"]


@dataclass(frozen=True)
class NearFieldParams:
    """Where the near field ends and how long a target is kept in it."""

    near_field_m: float = 2.0
    """A target measured nearer than this is in the near field (m): 4 sigma of the radar's
    0.25 m range noise plus the 1 m gap tolerance of the target guard; the readings of a car
    there may reach the 0 m gate."""
    farther_m: float = 1.0
    """A candidate farther than the kept prediction by more than this is another object (m):
    the target guard's own gap tolerance at short range (``HighwayParams.gap_jump_m``)."""
    max_hold_s: float = 3.0
    """Longest time a near target is kept without a measurement (s): a backstop; the hold ends
    before when the prediction leaves the near field or the corridor, or the car is seen again.
    3 s brakes a 30 m/s closing speed away at the plant's 10 m/s^2."""

    def __post_init__(self) -> None:
        require_positive(self, "near_field_m", "farther_m", "max_hold_s")


@dataclass(frozen=True)
class _Measured:
    """The last measured target: the object, its time and its absolute speed."""

    obj: FusedObject
    t_s: float
    v_mps: float


class NearFieldKeeper:
    """Between the fusion rule's choice and the controller (module docstring)."""

    def __init__(self, params: NearFieldParams, corridor_half_width_m: float) -> None:
        self.params = params
        self.corridor_half_width_m = corridor_half_width_m
        self.reset()

    def reset(self) -> None:
        """Forget the target and the count."""
        self._measured: _Measured | None = None
        self.kept = 0

    def check(
        self,
        objects: Sequence[FusedObject],
        candidate: FusedObject | None,
        held: bool,
        t_s: float,
        v_ego_mps: float,
    ) -> tuple[FusedObject | None, bool]:
        """The object to hand over at fusion time ``t_s`` (its gap floored at 0) and whether it
        is a prediction: the rule's ``candidate``, or the kept near target."""
        kept = self._prediction(objects, t_s, v_ego_mps)
        if kept is not None and (
            candidate is None or candidate.x_m > kept.x_m + self.params.farther_m
        ):
            self.kept += 1
            return kept, True
        if candidate is None:
            self._measured = None
        elif not held:
            self._measured = _Measured(candidate, t_s, v_ego_mps + candidate.vx_mps)
        if candidate is not None and candidate.x_m < 0.0:
            candidate = replace(candidate, x_m=0.0)
        return candidate, held

    def _prediction(
        self, objects: Sequence[FusedObject], t_s: float, v_ego_mps: float
    ) -> FusedObject | None:
        """The last measured target carried to ``t_s`` at its own speed (gap floored at 0),
        if it was measured in the near field and is still there and in the corridor."""
        measured, p = self._measured, self.params
        if measured is None or measured.obj.x_m >= p.near_field_m:
            return None
        dt_s = t_s - measured.t_s
        if dt_s > p.max_hold_s:
            return None
        x_m = max(0.0, measured.obj.x_m + (measured.v_mps - v_ego_mps) * dt_s)
        y_m = measured.obj.y_m + measured.obj.vy_mps * dt_s
        seen = next((o for o in objects if o.key == measured.obj.key), None)
        if seen is not None:  # still tracked (ahead of or behind the 0 m gate): where it is
            y_m = seen.y_m
        if x_m >= p.near_field_m or abs(y_m) >= self.corridor_half_width_m:
            return None
        return replace(measured.obj, x_m=x_m, y_m=y_m, vx_mps=measured.v_mps - v_ego_mps, t_s=t_s)
