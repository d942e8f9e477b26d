"""The complete upper controller of Fig. 1: mode switch, safe spacing, CC law and a follow law."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from acc_sumo.controller.base import FollowLaw, FollowState
from acc_sumo.controller.cruise import CruiseParams, cruise_acceleration_mps2, cruise_target_mps2
from acc_sumo.controller.failsafe import FailSafe, FailSafeParams
from acc_sumo.controller.modes import ModeSwitch, ModeSwitchParams
from acc_sumo.controller.spacing import SpacingParams, safe_spacing_m
from acc_sumo.kinematics import predict_until_stop
from acc_sumo.signals import Observation, Target, Timing


@dataclass(frozen=True)
class AccParams:
    """Settings of the upper level that do not depend on the follow law."""

    cruise: CruiseParams = field(default_factory=CruiseParams)
    """CC-mode law."""
    modes: ModeSwitchParams = field(default_factory=ModeSwitchParams)
    """CC/FC switch timing."""
    standstill_hold: bool = True
    """Once the host has come to a stop behind a standing target, hold (``a_des <= 0``) until
    the target pulls away (``v_lead > standstill_release_mps``). Not in the paper; stop-and-go
    ACCs have it (ISO 22179), so that noise on the gap does not make the host creep forward
    (docs/decisions.md, "Standstill hold")."""
    standstill_speed_mps: float = 0.05
    """The host counts as standing below this speed."""
    standstill_release_mps: float = 0.5
    """The target counts as pulling away above this speed."""
    transfer_jerk_mps3: float = 25.0
    """Bumpless transfer (not in the paper, m/s^3): across a CC/FC mode switch ``a_des`` moves
    from the last command toward the new mode's law by at most this rate, until the two meet;
    then the law acts unchanged. About the fastest a hydraulic brake builds up to 1 g: the
    command stays continuous, yet a cut-in gets its braking within a few steps
    (docs/decisions.md, "Bumpless transfer at 25 m/s^3")."""
    failsafe: FailSafeParams = field(default_factory=FailSafeParams)
    """Responses to invalid, stale and lost inputs (:mod:`acc_sumo.controller.failsafe`)."""
    limit_to_set_speed: bool = False
    """``False`` reproduces the paper (FC may exceed the set speed, Fig. 8 reaches 35-38 m/s);
    ``True`` is production behaviour: in FC ``a_des = min(a_follow, a_cruise)``, ``a_cruise``
    the speed law's demand now (docs/decisions.md, "Set-speed cap from the speed law's
    demand")."""


class AccController:
    """Upper controller honouring the ``UpperController`` contract of ``controller.base``."""

    def __init__(
        self,
        follow_law: FollowLaw,
        timing: Timing | None = None,
        params: AccParams | None = None,
    ):
        self.follow_law = follow_law
        self.timing = timing or Timing()
        self.params = params or AccParams()
        self.modes = ModeSwitch(self.params.modes)
        self.failsafe = FailSafe(self.params.failsafe)
        self.reset()

    @property
    def spacing(self) -> SpacingParams:
        """Eq. (2), read from the follow law's prediction model: one home for tau1, tau2, l."""
        return self.follow_law.model.spacing

    @property
    def name(self) -> str:
        """Name of the follow law (``lqr``, ``mpc``, ...)."""
        return self.follow_law.name

    def reset(self) -> None:
        """Back to cruise, zero previous command, no remembered target."""
        self.modes.reset()
        self.failsafe.reset()
        self.follow_law.reset()
        self.a_des_previous_mps2 = 0.0
        self._held_target: Target | None = None
        self._standstill = False
        self._moving = False  # a run that starts at rest starts as if the driver resumed
        self._log: dict[str, float | str] = {}
        self._mode = self.modes.mode
        self._transferring = False

    def step(self, observation: Observation) -> float:
        """One control step: screen the inputs, the mode, then the law of that mode."""
        screened = self.failsafe.screen(observation)
        if screened is None:  # host state unusable: hold the last command (fail-safe)
            self._log = {**self._log, "failsafe": self.failsafe.response}
            return self.a_des_previous_mps2
        observation = screened
        target = observation.target
        was_following = self.modes.mode == "follow"
        mode = self.modes.update(observation.t_s, target is not None)
        if target is None and mode == "follow":
            target = self._predict_held_target(observation)
        self._held_target = target

        a_cruise = cruise_acceleration_mps2(
            self.params.cruise,
            observation.v_ego_mps,
            observation.set_speed_mps,
            self.a_des_previous_mps2,
            self.timing.step_s,
        )
        if mode == "follow":
            self.failsafe.follow_resumed()
        else:
            left_follow = was_following
            a_cruise = min(a_cruise, self.failsafe.cruise_cap(observation, left_follow))
        if mode == "follow" and target is not None:
            d_safe = safe_spacing_m(self.spacing, observation.v_ego_mps, target.v_lead_mps)
            state = FollowState(
                dd_m=target.gap_m - d_safe,
                dv_mps=target.v_lead_mps - observation.v_ego_mps,
                a_ego_mps2=observation.a_ego_mps2,
                a_lead_mps2=target.a_lead_mps2,
                v_ego_mps=observation.v_ego_mps,
            )
            a_des = self.follow_law.step(state, self.a_des_previous_mps2)
            if self.params.limit_to_set_speed:
                a_des = min(a_des, self._speed_law_mps2(observation))
            if self._holding_at_standstill(observation.v_ego_mps, target.v_lead_mps):
                a_des = min(a_des, 0.0)
            self._log = {
                "mode": mode,
                "d_safe_m": d_safe,
                "dd_m": state.dd_m,
                "dv_mps": state.dv_mps,
                **self.follow_law.log(),
            }
        else:
            a_des = a_cruise
            self._log = {
                "mode": "cruise",
                "d_safe_m": math.nan,
                "dd_m": math.nan,
                "dv_mps": math.nan,
            }
        a_des = self._bumpless(mode, a_des)
        self._log["mode_transfer"] = int(self._transferring)
        self._log["failsafe"] = self.failsafe.response
        self.a_des_previous_mps2 = a_des
        return a_des

    def _bumpless(self, mode: str, a_law: float) -> float:
        """Rate-limit the command from the previous one after a mode switch until it meets the
        new mode's law (:attr:`AccParams.transfer_jerk_mps3`)."""
        if mode != self._mode:
            self._mode, self._transferring = mode, True
        if not self._transferring:
            return a_law
        max_step = self.params.transfer_jerk_mps3 * self.timing.step_s
        change = a_law - self.a_des_previous_mps2
        if abs(change) <= max_step:
            self._transferring = False
            return a_law
        return self.a_des_previous_mps2 + math.copysign(max_step, change)

    def _speed_law_mps2(self, observation: Observation) -> float:
        """The set-speed cap of ``limit_to_set_speed``: the speed law's demand now, not the CC
        output rate-limited from a_des, which would remember the braking it caps."""
        cruise = self.params.cruise
        return cruise_target_mps2(cruise, observation.v_ego_mps, observation.set_speed_mps)

    def _holding_at_standstill(self, v_ego_mps: float, v_lead_mps: float) -> bool:
        """Standstill hold: engaged when stopped behind a standing target, kept until it moves."""
        p = self.params
        if not p.standstill_hold:
            return False
        if v_ego_mps > p.standstill_release_mps:
            self._moving = True
        if v_lead_mps > p.standstill_release_mps:
            self._standstill = False
        elif v_ego_mps < p.standstill_speed_mps and self._moving:
            self._standstill, self._moving = True, False
        return self._standstill

    def _predict_held_target(self, observation: Observation) -> Target | None:
        """Coast the last target at constant acceleration while it is missing (mode hold)."""
        last = self._held_target
        if last is None:
            return None
        dt = self.timing.step_s
        gap, v_lead = predict_until_stop(last.gap_m, last.v_lead_mps, last.a_lead_mps2, dt)
        return replace(last, gap_m=gap - observation.v_ego_mps * dt, v_lead_mps=v_lead)

    def log(self) -> dict[str, float | str]:
        """Mode, spacing terms and the follow law's own signals of the last step."""
        return dict(self._log)

    def counts(self) -> dict[str, int]:
        """The follow law's counters (solver failures, holds) and the fail-safe's."""
        return {**self.follow_law.counts(), **self.failsafe.counts}

    def inject_fault(self, kind: str, active: bool) -> None:
        """A fault of the loop's schedule acting inside the controller (``qp_failure``)."""
        self.follow_law.inject_fault(kind, active)
