"""Upper-level controllers (paper Sec. 2 and 4, Fig. 1): spacing, modes, cruise law, LQR, MPC."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from acc_sumo.checks import require_one_of
from acc_sumo.controller.acc import AccController, AccParams
from acc_sumo.controller.base import FollowLaw, FollowState, UpperController
from acc_sumo.controller.fuzzy import FuzzyWeightScheduler
from acc_sumo.controller.fuzzy_table import FuzzyWeightTable
from acc_sumo.controller.lqr import LqrFollowLaw
from acc_sumo.controller.mpc import DEFAULT_BACKEND, MpcFollowLaw
from acc_sumo.controller.presets import PRESET_NAMES, PRESETS, ControllerPreset, Weights
from acc_sumo.controller.qp import BACKENDS
from acc_sumo.signals import Observation, Target, Timing

FUZZY_EVALUATIONS = ("table", "exact")
"""How the dynamic MPC's fuzzy weights are evaluated (``FollowLawOptions.fuzzy_evaluation``)."""


@dataclass(frozen=True)
class FollowLawOptions:
    """Choices a user can make on top of a preset (``acc-sumo run`` flags)."""

    timing: Timing = field(default_factory=Timing)
    """The run's control period (also the MPC's ``T_s``) and plant sub-step."""
    solver: str | None = None
    """QP back-end of the MPCs (``None``: the MPC's default)."""
    constant_weights: Weights | None = None
    """Override of the constant MPC's ``(Q_d, Q_v, Q_a)`` (``None``: the preset's)."""
    fuzzy_evaluation: str = "table"
    """Fuzzy weights of the dynamic MPC: ``table`` (interpolated, :mod:`.fuzzy_table`) or
    ``exact`` (the Mamdani inference of :mod:`.fuzzy` at every step)."""

    def __post_init__(self) -> None:
        require_one_of(self, "fuzzy_evaluation", FUZZY_EVALUATIONS)


def _lqr(preset: ControllerPreset, options: FollowLawOptions) -> FollowLaw:
    return LqrFollowLaw(preset.lqr, preset.model)


def _constant_mpc(preset: ControllerPreset, options: FollowLawOptions) -> FollowLaw:
    weights = options.constant_weights or preset.constant_weights
    return _mpc(preset, options, lambda state: weights, "constant")


def _dynamic_mpc(preset: ControllerPreset, options: FollowLawOptions) -> FollowLaw:
    exact = options.fuzzy_evaluation == "exact"
    scheduler = (FuzzyWeightScheduler if exact else FuzzyWeightTable)(preset.fuzzy)
    theta_d, theta_v, theta_a = preset.fuzzy_gains

    def fuzzy_weights(state: FollowState) -> Weights:
        w_d, w_v, w_a = scheduler.weights(state.dd_m, state.dv_mps)
        return theta_d * w_d, theta_v * w_v, theta_a * w_a  # Eq. (25)

    return _mpc(preset, options, fuzzy_weights, "dynamic")


def _mpc(preset, options, weights, name) -> FollowLaw:
    backend = options.solver or DEFAULT_BACKEND
    fallback = LqrFollowLaw(preset.lqr, preset.model)  # the explicit law when both QPs fail
    return MpcFollowLaw(preset.mpc, weights, backend, name, preset.model, options.timing, fallback)


FOLLOW_LAWS: dict[str, Callable[[ControllerPreset, FollowLawOptions], FollowLaw]] = {
    "lqr": _lqr,
    "constant": _constant_mpc,
    "dynamic": _dynamic_mpc,
}
"""Follow laws by CLI name: LQR (Eq. 12), constant-weight MPC, fuzzy-weight ("dynamic") MPC."""
SUMO_PEERS: dict[str, str] = {
    "sumo-acc": "ACC",
    "sumo-cacc": "CACC",
    "sumo-idm": "IDM",
    "sumo-eidm": "EIDM",
    "sumo-krauss": "Krauss",
}
"""SUMO's own car-following models as peers (``--controller sumo-acc``, ...): SUMO drives the
ego with that model (no plant, no sensors), the value being its ``carFollowModel`` name."""
CONTROLLERS: tuple[str, ...] = (*FOLLOW_LAWS, *SUMO_PEERS)
"""Every ``--controller``: the paper's follow laws, then SUMO's models."""
SOLVERS = tuple(BACKENDS)
"""QP back-ends of ``acc-sumo run --solver``."""


def make_controller(
    name: str,
    preset: ControllerPreset,
    options: FollowLawOptions | None = None,
    acc: AccParams | None = None,
) -> AccController:
    """The complete upper controller with follow law ``name`` (a key of FOLLOW_LAWS)."""
    if name not in FOLLOW_LAWS:
        raise KeyError(f"unknown controller {name!r}; choose one of {sorted(FOLLOW_LAWS)}")
    options = options or FollowLawOptions()
    law = FOLLOW_LAWS[name](preset, options)
    return AccController(law, options.timing, acc or preset.acc)


__all__ = [
    "CONTROLLERS",
    "FOLLOW_LAWS",
    "PRESETS",
    "PRESET_NAMES",
    "SOLVERS",
    "SUMO_PEERS",
    "AccController",
    "AccParams",
    "ControllerPreset",
    "FollowLaw",
    "FollowLawOptions",
    "FollowState",
    "Observation",
    "Target",
    "UpperController",
    "make_controller",
]
