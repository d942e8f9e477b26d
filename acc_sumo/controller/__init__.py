"""Upper-level controllers (SPEC sections 2-6): spacing, modes, cruise law, LQR, MPC."""

from __future__ import annotations

from collections.abc import Callable

from acc_sumo.controller.acc import AccController, AccParams
from acc_sumo.controller.base import FollowLaw, FollowState, Observation, Target, UpperController
from acc_sumo.controller.lqr import LqrFollowLaw
from acc_sumo.controller.presets import PRESETS, ControllerPreset

FOLLOW_LAWS: dict[str, Callable[[ControllerPreset, float], FollowLaw]] = {
    "lqr": lambda preset, step_s: LqrFollowLaw(preset.lqr),
}
"""Follow laws by CLI name; each factory takes the preset and the control period."""


def make_controller(
    name: str, preset: ControllerPreset, step_s: float, acc: AccParams | None = None
) -> AccController:
    """The complete upper controller with follow law ``name`` (a key of FOLLOW_LAWS)."""
    if name not in FOLLOW_LAWS:
        raise KeyError(f"unknown controller {name!r}; choose one of {sorted(FOLLOW_LAWS)}")
    return AccController(FOLLOW_LAWS[name](preset, step_s), step_s, acc or preset.acc)


__all__ = [
    "FOLLOW_LAWS",
    "PRESETS",
    "AccController",
    "AccParams",
    "ControllerPreset",
    "FollowLaw",
    "FollowState",
    "Observation",
    "Target",
    "UpperController",
    "make_controller",
]
