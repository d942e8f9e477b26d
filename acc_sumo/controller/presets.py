"""Controller parameter presets named by a scenario's ``preset`` key.

The paper uses different tunings for its simulations and its vehicle experiment (Sec. 5, 6).
Everything that is not a per-preset value in the paper is shared by both presets, so no
scenario gets a controller tuned for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from acc_sumo.controller.acc import AccParams
from acc_sumo.controller.fuzzy import FuzzyParams
from acc_sumo.controller.lqr import LqrParams
from acc_sumo.controller.model import FollowingModelParams
from acc_sumo.controller.mpc import MpcParams

Weights = tuple[float, float, float]
"""``(Q_d, Q_v, Q_a)`` of the MPC cost, Eq. (17)."""


@dataclass(frozen=True)
class ControllerPreset:
    """All upper-level parameters of one preset."""

    name: str
    """``simulation`` (paper Sec. 5) or ``experiment`` (paper Sec. 6)."""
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
    """MPC horizon, constraints and slack weights, Eq. (13)-(24) (identical in both)."""
    fuzzy: FuzzyParams = field(default_factory=FuzzyParams)
    """Membership functions and rules, Table 1 (identical in both)."""

    def __post_init__(self) -> None:
        for label, values in (
            ("constant_weights", self.constant_weights),
            ("fuzzy_gains", self.fuzzy_gains),
        ):
            if len(values) != 3 or min(values) < 0:
                raise ValueError(f"{label} must be three non-negative numbers, got {values}")


PRESETS: dict[str, ControllerPreset] = {
    "simulation": ControllerPreset(
        name="simulation", constant_weights=(5.0, 5.0, 5.0), fuzzy_gains=(5.0, 5.0, 5.0)
    ),
    "experiment": ControllerPreset(
        name="experiment", constant_weights=(10.0, 10.0, 10.0), fuzzy_gains=(10.0, 10.0, 20.0)
    ),
}
PRESET_NAMES: tuple[str, ...] = tuple(PRESETS)
"""The names a scenario's ``preset`` key accepts (defined once, here)."""
