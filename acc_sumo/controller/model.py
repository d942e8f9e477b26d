"""The upper controller's prediction model, Eq. (9)-(10)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from acc_sumo.checks import require_positive
from acc_sumo.controller.spacing import SpacingParams


@dataclass(frozen=True)
class FollowingModelParams:
    """Parameters of ``x' = A_a x + B_a u + G_a w`` with ``x = [dd, dv, a_h]``.

    The one home of ``tau1, tau2, l`` (in :attr:`spacing`) and ``K_L, T_L``: the safe spacing of
    the ACC, the LQR gain and the MPC prediction all read them from here (a preset's ``model``).
    """

    lower_gain: float = 0.98
    """``K_L``: steady-state gain of the lower level, ``a_h/a_des`` (Eq. 9)."""
    lower_time_constant_s: float = 0.53
    """``T_L``: time constant of the lower level (Eq. 9)."""
    spacing: SpacingParams = field(default_factory=SpacingParams)
    """The spacing policy of Eq. (2): ``tau1`` enters ``A_a``, ``tau2`` enters ``A_a`` and
    ``G_a``; ``l`` is the ACC's ``d_safe`` floor."""

    def __post_init__(self) -> None:
        require_positive(self, "lower_gain", "lower_time_constant_s")  # K_L, T_L


def continuous_model(p: FollowingModelParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(A_a, B_a, G_a)`` of Eq. (10).

    ``d(dd)/dt = dv - (tau1 + tau2) a_h + tau2 a_f``, ``d(dv)/dt = a_f - a_h``,
    ``d(a_h)/dt = (K_L u - a_h) / T_L``.
    """
    tau1, tau2 = p.spacing.time_gap_s, p.spacing.relative_speed_gain_s
    tau = tau1 + tau2
    a = np.array(
        [
            [0.0, 1.0, -tau],
            [0.0, 0.0, -1.0],
            [0.0, 0.0, -1.0 / p.lower_time_constant_s],
        ]
    )
    b = np.array([[0.0], [0.0], [p.lower_gain / p.lower_time_constant_s]])
    g = np.array([[tau2], [1.0], [0.0]])
    return a, b, g
