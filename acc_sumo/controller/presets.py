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
        for label, values in (
            ("constant_weights", self.constant_weights),
            ("fuzzy_gains", self.fuzzy_gains),
        ):
            if len(values) != 3 or min(values) < 0:
                raise ValueError(f"{label} must be three non-negative numbers, got {values}")


CALIBRATED_RELAXATION: float = 0.25
"""``r`` of the paper presets: ``(r_min, r_max) = (-r, +r)`` for all five soft-constraint
families (Eq. 22; open in the paper), the one place this value lives.

Provenance: ``acc-sumo calibrate`` on 2026-12-15 on the code of issue 14 (lower-loop
anti-windup, IMU with measured jerk, fitted membership shapes, the fuzzy lookup table), default
grid ``1, 0.7, 0.5, 0.4, 0.35, 0.3, 0.27, 0.25, 0.22, 0.2, 0.18, 0.16, 0.14, 0.12, 0.1, 0.07``,
Table 3 seeds 1-10 (results/paper/calibration/). Rule: the lowest score (mean |ln(ours/paper)|
over the 16 printed constant/dynamic MPC numbers, Table 3 jerk from the measured acceleration)
among the values that keep every Fig. 7/8 claim and the Table 3 max-jerk claim in >= 7 of 10
seeds. Result: r = 0.25, score 0.356 (issue 14 asked for <= 0.30: not met), Table 3 max-jerk
ordering in 8 of 10 seeds (literal r = 1: score 0.383, 0 of 10). The lowest score overall,
0.291 at r = 0.4, keeps the Fig. 7/8 claims but the max-jerk claim in 0 of 10 seeds.
The grouped fit of the ``*-fit`` presets (:data:`FIT_INPUT_RELAXATION`) scores 0.288 but is
not the default: it makes this MPC collide with stationary cars (see there).
Known cost: with any r <= 0.4 the constant-weight MPC stops 1.83 m (criterion 2 m) behind the
stationary car of ``maneuvers/ncap_ad_stationary_130kmh`` (3.82 m at r = 1): acquiring the car
145 m ahead it first accelerates toward it (dd = +70 m outweighs dv = -36 m/s with equal
weights), and the stiffer move limit then builds the braking up too late; capping at the set
speed (``--limit-to-set-speed``) removes the acceleration but not the late braking (1.84 m);
the AEB (``--aeb``) stops it 3.18 m behind. The dynamic MPC passes (3.39 m). Relaxing only
dd's upper bound more (``r_max`` of dd 1.5-8, the "falling behind" side of Eq. 18) gives
2.01-2.04 m at a score of 0.354: a pass by centimetres, so not adopted. The car is confirmed
0.75 s after it enters the radar's 174 m range (at 146 m; the camera sees 80 m).
Slack cost ``1/2 gamma eps^2`` (Eq. 24): this r = 0.25 is issue 14's r = 0.354 (times sqrt 2)."""
LITERAL_RELAXATION: float = 1.0
"""The literal reading of Eq. (22): ``r = -/+1``, each bound relaxed by ``eps`` in its own unit
(the ``*-literal`` presets, and the output families of ``*-fit``)."""


FIT_INPUT_RELAXATION: float = 0.25
"""``r`` of the input families ``du, u`` in the ``*-fit`` presets, whose output families
``dd, dv, v`` keep the literal r = 1 (the MPC Toolbox grouping, :mod:`acc_sumo.controller.mpc`).

Provenance: ``acc-sumo calibrate --output-r 1`` on 2026-12-15, same code, grid, seeds and rule
as :data:`CALIBRATED_RELAXATION` (results/paper/calibration/grouped/). Result: r = 0.25, score
0.288 (issue 14 asks <= 0.30), every Fig. 7/8 claim, the Table 3 max-jerk ordering in 8 of 10
seeds. Why it is not the paper presets' default: ``acc-sumo check`` falls from 54 to 49 of 63
cases. The constant-weight MPC collides with the stationary car of
``ncap_ad_stationary_130kmh`` (-0.40 m; with ``--aeb`` still -0.05 m) and
``ncap_ad_stationary_80kmh``, and stops 0.16 m behind in
``openpilot_approach_stopped_25mps_120m``; the dynamic MPC misses ``ncap_ccrb_6mps2_12m``
(1.93 m). Soft distance and speed bounds with stiff move bounds build the braking up late.
Softer outputs at 0.5 or 0.7 still collide; no grouping tried kept the check and reached 0.30
(dd, dv, v and du, u scanned in three groups, issue 14's closing note)."""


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
