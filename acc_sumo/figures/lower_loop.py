"""Step responses of the closed lower loop (lower controller + EV plant), without and with the
transit condition of the PID anti-windup (see docs/decisions.md, "Anti-windup: conditional
integration with a transit condition").

:func:`lower_step_responses` simulates the loop (``LowerController`` + ``ElectricVehiclePlant`` at
the 20 Hz control period, no SUMO) for the cases of :data:`CASES`; :func:`lower_step_figure`
draws them beside the first-order model K_L / (T_L s + 1) that the MPC assumes (Eq. 9-10), and
:func:`plot_lower_step_response` writes the figure as a PNG (e.g.
``results/paper/lower_step_response.png``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from acc_sumo.controller.model import FollowingModelParams
from acc_sumo.figures.style import save_png
from acc_sumo.signals import Timing
from acc_sumo.vehicle.lower_controller import LowerController
from acc_sumo.vehicle.params import ActuatorParams, LowerControllerParams
from acc_sumo.vehicle.plant import ElectricVehiclePlant

__all__ = [
    "AFTER",
    "BEFORE",
    "CASES",
    "LoopConfig",
    "StepCase",
    "lower_step_figure",
    "lower_step_responses",
    "overshoot",
    "plot_lower_step_response",
]

CONTROL_PERIOD_S = Timing().step_s
"""Control period of the lower controller (the 20 Hz of :class:`~acc_sumo.signals.Timing`)."""
MODEL = FollowingModelParams()
"""Holds K_L, T_L of the lower-loop model the MPC assumes (Eq. 9-10), drawn for comparison."""


@dataclass(frozen=True)
class LoopConfig:
    """One lower controller + plant configuration."""

    label: str
    """Legend label."""
    lower: LowerControllerParams
    """PID, switch and anti-windup of the lower controller."""
    actuators: ActuatorParams
    """Dead time, lags and limits of the plant (and the controller's copy of them)."""
    color: str
    """Line colour."""


BEFORE = LoopConfig(
    label="before: integrator frozen at the limits only, tau_m = 0.8 s",
    lower=LowerControllerParams(anti_windup="limits"),
    actuators=ActuatorParams(motor_time_constant_s=0.8),
    color="tab:red",
)
"""The lower loop without the transit condition and with the earlier motor lag tau_m = 0.8 s
(drive steps overshoot by about 24 %)."""
AFTER = LoopConfig(
    label="after: + no integration while the feed-forward is in transit",
    lower=LowerControllerParams(),
    actuators=ActuatorParams(),
    color="tab:blue",
)
"""Today's defaults: conditional integration with the transit condition, tau_m refitted."""


@dataclass(frozen=True)
class StepCase:
    """One a_des profile from a steady cruise."""

    title: str
    """Panel title."""
    a_des_mps2: Callable[[float], float]
    """a_des(t) [m/s^2], t in s from the start of the run."""
    v0_mps: float
    """Initial cruise speed (steady state)."""
    duration_s: float
    """Length of the run."""
    step_at_s: float
    """Time of the step whose overshoot is reported (0 for a step from the cruise)."""


CASES: tuple[StepCase, ...] = (
    StepCase("drive step 0 -> +1 m/s^2 at 15 m/s", lambda _t: 1.0, 15.0, 5.0, 0.0),
    StepCase("brake step 0 -> -2 m/s^2 at 15 m/s", lambda _t: -2.0, 15.0, 5.0, 0.0),
    StepCase(
        "drive +1 -> brake -2 m/s^2 at 5 s", lambda t: 1.0 if t < 5.0 else -2.0, 15.0, 10.0, 5.0
    ),
    StepCase(
        "brake -2 -> drive +1 m/s^2 at 3 s", lambda t: -2.0 if t < 3.0 else 1.0, 20.0, 8.0, 3.0
    ),
)
"""Drive and brake steps from a 15 m/s cruise, and both drive/brake switches."""


def lower_step_responses(
    case: StepCase, config: LoopConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t_s, a_des_mps2, a_mps2)`` of ``case`` run with ``config``: the acceleration of the
    plant after each control period, and the a_des it was given."""
    timing = Timing(CONTROL_PERIOD_S)
    plant = ElectricVehiclePlant(actuators=config.actuators, timing=timing)
    ctrl = LowerController(params=config.lower, actuators=config.actuators, timing=timing)
    state = plant.reset(0.0, case.v0_mps)
    n = round(case.duration_s / CONTROL_PERIOD_S)
    t = np.arange(n) * CONTROL_PERIOD_S
    a_des = np.array([case.a_des_mps2(float(tk)) for tk in t])
    a = np.empty(n)
    for k in range(n):
        state = plant.step(ctrl.step(float(a_des[k]), state.v_mps, state.a_mps2))
        a[k] = state.a_mps2
    return t + CONTROL_PERIOD_S, a_des, a


def overshoot(
    t_s: np.ndarray, a_des_mps2: np.ndarray, a_mps2: np.ndarray, step_at_s: float
) -> float:
    """Overshoot of the step at ``step_at_s`` as a fraction of its size: how far a goes beyond
    the final a_des, in the step's direction, divided by |final - initial a_des| (0 if it never
    goes beyond)."""
    after = t_s > step_at_s
    before = a_des_mps2[~after][-1] if (~after).any() else 0.0
    final = a_des_mps2[-1]
    direction = np.sign(final - before)
    beyond = np.max(direction * (a_mps2[after] - final))
    return float(max(0.0, beyond) / abs(final - before))


def lower_step_figure(
    cases: tuple[StepCase, ...] = CASES,
    configs: tuple[LoopConfig, ...] = (BEFORE, AFTER),
) -> Figure:
    """One panel per case: a_des, each configuration's a_h (overshoot in the legend) and, for
    steps from the cruise, the first-order model K_L / (T_L s + 1) of Eq. (9)."""
    figure = Figure(figsize=(11.0, 7.0), layout="constrained")
    axes = figure.subplots(2, (len(cases) + 1) // 2, squeeze=False).ravel()
    for ax, case in zip(axes, cases, strict=False):
        t = a_des = None
        for config in configs:
            t, a_des, a = lower_step_responses(case, config)
            share = 100.0 * overshoot(t, a_des, a, case.step_at_s)
            ax.plot(t, a, color=config.color, label=f"{config.label} ({share:.1f} % overshoot)")
        ax.step(t, a_des, where="post", color="black", linestyle="--", label="a_des")
        if case.step_at_s == 0.0:
            model = MODEL.lower_gain * a_des * (1.0 - np.exp(-t / MODEL.lower_time_constant_s))
            ax.plot(t, model, color="0.5", linestyle=":", label="K_L / (T_L s + 1), Eq. (9)")
        ax.set_title(case.title)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("a_h [m/s^2]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    for ax in axes[len(cases) :]:
        ax.set_visible(False)
    figure.suptitle("Closed lower loop (lower controller + EV plant, 20 Hz): step responses")
    return figure


def plot_lower_step_response(path: str | Path) -> Path:
    """:func:`lower_step_figure` written as a PNG to ``path`` (parent folders created)."""
    return save_png(lower_step_figure(), path)
