"""The one controller contract every upper-level controller honours.

An upper controller (Fig. 1) turns what the host knows at one control step (an
:class:`Observation`) into a desired acceleration ``a_des``. LQR, constant-weight MPC and the
fuzzy "dynamic" MPC all fit it, and so does the complete ACC (mode switch + cruise law + follow
law).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from acc_sumo.controller.model import FollowingModelParams
from acc_sumo.signals import Observation


@dataclass(frozen=True)
class FollowState:
    """State of the paper's following model, Eq. (9)-(10): ``x = [dd, dv, a_h]``, ``w = a_f``."""

    dd_m: float
    """``dd = d - d_safe``: distance error."""
    dv_mps: float
    """``dv = v_f - v_h``: relative speed."""
    a_ego_mps2: float
    """``a_h``: host acceleration."""
    a_lead_mps2: float
    """``a_f``: front vehicle acceleration (disturbance input)."""
    v_ego_mps: float
    """``v_h``: host speed (used by the MPC's speed constraint, Eq. 21)."""


class UpperController(Protocol):
    """A complete upper controller: observation in, desired acceleration out."""

    def reset(self) -> None:
        """Forget all internal state (called once before a run)."""

    def step(self, observation: Observation) -> float:
        """Return ``a_des`` [m/s^2] for this control step."""

    def log(self) -> dict[str, float | str]:
        """Signals of the last step to record in the trace (e.g. mode, weights)."""

    def counts(self) -> dict[str, int]:
        """Event counters of the run so far (e.g. ``solver_failures``), for the metrics."""

    def inject_fault(self, kind: str, active: bool) -> None:
        """Whether an injected fault of ``kind`` acting inside the controller is on this step."""


class FollowLaw(Protocol):
    """A following (FC mode) law acting on the state of Eq. (9)-(10)."""

    name: str
    model: FollowingModelParams
    """The prediction model (Eq. 10) the law was designed for; it holds the spacing policy."""

    def reset(self) -> None:
        """Forget all internal state."""

    def step(self, state: FollowState, a_des_previous_mps2: float) -> float:
        """Return ``a_des`` [m/s^2]; ``a_des_previous_mps2`` is ``u(k-1)`` (Eq. 15)."""

    def log(self) -> dict[str, float | str]:
        """Signals of the last step to record (e.g. the MPC weights)."""

    def counts(self) -> dict[str, int]:
        """Event counters of the run so far (e.g. solver failures, fallbacks)."""

    def inject_fault(self, kind: str, active: bool) -> None:
        """Whether an injected fault of ``kind`` (e.g. ``qp_failure``) acts this step."""
