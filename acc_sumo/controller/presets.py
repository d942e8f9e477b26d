"""Controller parameter presets named by a scenario's ``preset`` key.

The paper uses different tunings for its simulations and its vehicle experiment (Sec. 5, 6).
Everything that is not a per-preset value in the paper is shared by both presets, so no
scenario gets a controller tuned for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from acc_sumo.checks import require
from acc_sumo.controller.acc import AccParams
from acc_sumo.controller.fuzzy import FuzzyParams
from acc_sumo.controller.lqr import LqrParams
from acc_sumo.controller.model import FollowingModelParams
from acc_sumo.controller.mpc import MpcParams, grouped_relaxation

Weights = tuple[float, float, float]
"""``(Q_d, Q_v, Q_a)`` of the MPC cost, Eq. (17)."""


@dataclass(frozen=True)
class ControllerPreset:
    """All upper-level parameters of one preset."""

    name: str
    """``simulation`` (paper Sec. 5) or ``experiment`` (paper Sec. 6), ``-literal`` with the
    literal relaxation coefficients ``r = -/+1``, ``-fit`` with the grouped fit."""
    constant_weights: Weights
    """``(Q_d, Q_v, Q_a)`` of the constant-weight MPC: 5/5/5 in simulation (Sec. 5.1),
    10/10/10 in the experiment (Table 3; Fig. 12 also shows 10/10/25)."""
    fuzzy_gains: Weights
    """``(theta_d, theta_v, theta_a)`` of Eq. (25): 5/5/5 in simulation, 10/10/20 in the
    experiment."""
    model: FollowingModelParams = field(default_factory=FollowingModelParams)
    """The one home of ``tau1, tau2, l`` (Eq. 2) and ``K_L, T_L`` (Eq. 9): the ACC's spacing,
    the LQR and the MPC all read it (identical in both presets)."""
    authority: str = "paper"
    """Authority profile between upper and lower controller (``acc_sumo.safety``): ``paper``
    passes the demand on unchanged, the paper's limits living inside its controllers (Eq. 20)."""
    acc: AccParams = field(default_factory=AccParams)
    """Cruise law, mode switch and standstill hold (identical in both presets)."""
    lqr: LqrParams = field(default_factory=LqrParams)
    """LQR weights, Eq. (11) (identical in both presets: the paper gives one LQR)."""
    mpc: MpcParams = field(default_factory=MpcParams)
    """MPC horizon, constraints and slack weights, Eq. (13)-(24) (identical in both; the
    relaxation coefficients: :data:`CALIBRATED_RELAXATION`, ``-/+1`` in ``*-literal``,
    grouped in ``*-fit``)."""
    fuzzy: FuzzyParams = field(default_factory=FuzzyParams)
    """Membership functions and rules, Table 1 (identical in both)."""

    def __post_init__(self) -> None:
        for name in ("constant_weights", "fuzzy_gains"):
            values = getattr(self, name)
            ok = len(values) == 3 and min(values) >= 0
            require(ok, self, name, "three non-negative numbers")


CALIBRATED_RELAXATION: float = 0.25
"""``r`` of the paper presets: ``(r_min, r_max) = (-r, +r)`` for all five soft-constraint
families (Eq. 22; open in the paper), the one place this value lives. Calibrated by
``acc-sumo calibrate`` as the best fit to the paper's numbers that keeps its Fig. 7/8 and
Table 3 max-jerk claims (see docs/decisions.md, "Calibrated relaxation coefficient r = 0.25")."""
LITERAL_RELAXATION: float = 1.0
"""The literal reading of Eq. (22): ``r = -/+1``, each bound relaxed by ``eps`` in its own unit
(the ``*-literal`` presets, and the output families of ``*-fit``)."""


FIT_INPUT_RELAXATION: float = 0.25
"""``r`` of the input families ``du, u`` in the ``*-fit`` presets, whose output families
``dd, dv, v`` keep the literal r = 1 (:func:`~acc_sumo.controller.mpc.grouped_relaxation`).
Closest to the paper's numbers but not collision-free, so not the default (see
docs/decisions.md, "Input-family fit of r (*-fit presets), not the default")."""


def paper_mpc(r_input: float = CALIBRATED_RELAXATION, r_output: float | None = None) -> MpcParams:
    """The paper's MPC (Eq. 13-24) with relaxation ``-/+r_input`` for every family, or, given
    ``r_output``, for the input families ``du, u`` only and ``-/+r_output`` for ``dd, dv, v``."""
    if r_output is None:
        return MpcParams(relaxation=(-r_input, r_input))
    return MpcParams(family_relaxation=grouped_relaxation(r_output, r_input))


def _paper_presets(suffix: str, mpc: MpcParams) -> dict[str, ControllerPreset]:
    """The simulation and experiment presets (paper Sec. 5, 6) with the MPC limits ``mpc``."""
    return {
        f"simulation{suffix}": ControllerPreset(
            name=f"simulation{suffix}",
            constant_weights=(5.0, 5.0, 5.0),
            fuzzy_gains=(5.0, 5.0, 5.0),
            mpc=mpc,
        ),
        f"experiment{suffix}": ControllerPreset(
            name=f"experiment{suffix}",
            constant_weights=(10.0, 10.0, 10.0),
            fuzzy_gains=(10.0, 10.0, 20.0),
            mpc=mpc,
        ),
    }


PRESETS: dict[str, ControllerPreset] = {
    **_paper_presets("", paper_mpc(CALIBRATED_RELAXATION)),
    **_paper_presets("-literal", paper_mpc(LITERAL_RELAXATION)),
    **_paper_presets("-fit", paper_mpc(FIT_INPUT_RELAXATION, LITERAL_RELAXATION)),
}
"""``simulation`` and ``experiment`` use :data:`CALIBRATED_RELAXATION`; ``simulation-literal``
and ``experiment-literal`` are the same with the literal ``r = -/+1``; ``simulation-fit`` and
``experiment-fit`` relax only the input families by :data:`FIT_INPUT_RELAXATION` (the outputs
by 1): closest to the paper's numbers, not collision-free (see there)."""
LITERAL_OF: dict[str, str] = {
    "simulation": "simulation-literal",
    "experiment": "experiment-literal",
}
"""Each calibrated paper preset's literal twin."""
FIT_OF: dict[str, str] = {
    "simulation": "simulation-fit",
    "experiment": "experiment-fit",
}
"""Each calibrated paper preset's grouped-fit twin (:data:`FIT_INPUT_RELAXATION`)."""
PRESET_NAMES: tuple[str, ...] = tuple(PRESETS)
"""The names a scenario's ``preset`` key accepts (defined once, here)."""
