"""Controller parameter presets named by a scenario's ``preset`` key.

The paper uses different tunings for its simulations and its vehicle experiment (Sec. 5, 6).
Everything that is not a per-preset value in the paper is shared by both presets, so no
scenario gets a controller tuned for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from acc_sumo.controller.acc import AccParams
from acc_sumo.controller.lqr import LqrParams


@dataclass(frozen=True)
class ControllerPreset:
    """All upper-level parameters of one preset."""

    name: str
    """``simulation`` (paper Sec. 5) or ``experiment`` (paper Sec. 6)."""
    acc: AccParams = field(default_factory=AccParams)
    """Spacing, cruise law and mode switch (identical in both presets)."""
    lqr: LqrParams = field(default_factory=LqrParams)
    """LQR weights, Eq. (11) (identical in both presets: the paper gives one LQR)."""


PRESETS: dict[str, ControllerPreset] = {
    "simulation": ControllerPreset(name="simulation"),
    "experiment": ControllerPreset(name="experiment"),
}
