"""The faults of a run and when each is active."""

from __future__ import annotations

from dataclasses import dataclass

FAULT_KINDS: tuple[str, ...] = (
    "radar_blackout",
    "camera_blackout",
    "sensors_blackout",
    "radar_frozen",
    "camera_frozen",
    "radar_bias",
    "latency_spike",
    "qp_failure",
    "host_state_nan",
    "target_vanishes",
    "ghost_target",
)
"""Every kind of ``[[faults]] kind``."""
MAGNITUDE_KINDS: dict[str, str] = {
    "radar_bias": "range bias added to every radar detection (m)",
    "latency_spike": "extra delivery latency of both sensors (s)",
    "ghost_target": "distance ahead of the ego front bumper of the ghost object (m; default 40)",
}
"""The kinds that take a ``magnitude``, and what it is."""
GHOST_DEFAULT_DISTANCE_M = 40.0
"""Where a ghost object appears without a magnitude: well inside the radar's range and near
enough that the ACC would brake for it."""


@dataclass(frozen=True)
class Fault:
    """One injected fault: ``kind`` from ``start_s`` for ``duration_s``."""

    kind: str
    start_s: float
    duration_s: float
    magnitude: float | None = None

    def active(self, t_s: float) -> bool:
        """Whether the fault acts at ``t_s`` (start included, end excluded)."""
        return self.start_s - 1e-9 <= t_s < self.start_s + self.duration_s - 1e-9


class FaultSchedule:
    """Which faults act when."""

    def __init__(self, faults: tuple[Fault, ...] = ()) -> None:
        self.faults = faults
        self.started: set[int] = set()

    def reset(self) -> None:
        self.started = set()

    def active(self, kind: str, t_s: float) -> Fault | None:
        """The first fault of ``kind`` active at ``t_s`` (and note that it has acted)."""
        for index, fault in enumerate(self.faults):
            if fault.kind == kind and fault.active(t_s):
                self.started.add(index)
                return fault
        return None

    def any_active(self, kinds: tuple[str, ...], t_s: float) -> bool:
        return any(self.active(kind, t_s) is not None for kind in kinds)

    def counts(self) -> dict[str, int]:
        """``faults_injected``: faults that acted during the run."""
        return {"faults_injected": len(self.started)}
