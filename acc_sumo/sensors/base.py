"""The one perception contract, like the controller contract (:mod:`acc_sumo.controller`).

A perception turns SUMO's truth of one instant and the host's own motion into the in-path
target the upper controller follows (Fig. 1: sensors -> fusion -> target). ``ideal`` and
``fusion`` are two implementations; the loop never asks which one it has.
"""

from __future__ import annotations

from typing import Protocol

from acc_sumo.signals import HostState, Target, TrafficTruth, VehicleTruth


class Perception(Protocol):
    """Sensors and fusion, seen from the loop."""

    name: str
    """``acc-sumo run --sensors`` name."""

    def reset(self) -> None:
        """Forget every track and start the random streams afresh (seeded)."""

    def observe(self, truth: TrafficTruth, host: HostState) -> Target | None:
        """The in-path target of this control step, or ``None`` when the path is free."""

    def log(self, reference: VehicleTruth | None) -> dict[str, float | bool]:
        """What the perception reported for ``reference`` this step (trace columns)."""

    def counts(self) -> dict[str, int]:
        """Event counters of the run so far (dropped measurements by sensor and reason)."""

    def healthy(self, t_s: float) -> bool:
        """The sensors' own status at ``t_s``: whether a target there would be seen."""
