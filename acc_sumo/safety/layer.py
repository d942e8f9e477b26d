"""The safety layer of one run: the authority profile, then the optional AEB."""

from __future__ import annotations

from acc_sumo.safety.aeb import NOBODY, AebInput, AebParams, EmergencyBraking
from acc_sumo.safety.authority import Authority, AuthorityParams
from acc_sumo.signals import HostState, Timing, VehicleTruth


class SafetyLayer:
    """``command(t, host, demand, nearest)``: the upper controller's demand -> the command the
    lower controller gets (authority limits, then the AEB's braking when lower)."""

    def __init__(self, authority: AuthorityParams, aeb: AebParams | None, timing: Timing) -> None:
        self.authority = Authority(authority, timing)
        self.aeb = EmergencyBraking(aeb) if aeb is not None else None

    def reset(self) -> None:
        self.authority.reset()
        if self.aeb is not None:
            self.aeb.reset()

    def command(
        self, t_s: float, host: HostState, demand_mps2: float, nearest: VehicleTruth | None
    ) -> float:
        """``nearest``: the truth of the road user nearest ahead in the ego's corridor, the AEB's
        own sensing path (its gap, speed and acceleration, delayed by the AEB's latency)."""
        command = self.authority.command(t_s, demand_mps2, host.v_mps)
        if self.aeb is None:
            return command
        seen = NOBODY if nearest is None else AebInput(nearest.gap_m, nearest.v_mps, nearest.a_mps2)
        return self.aeb.command(t_s, command, seen, host.v_mps, host.a_mps2)

    def log(self) -> dict[str, int]:
        aeb = self.aeb.log() if self.aeb is not None else {"aeb_stage": 0}
        return {**self.authority.log(), **aeb}

    def counts(self) -> dict[str, int | float | None]:
        off = {"aeb_activations": None, "fcw_time_s": None}  # no AEB: not zero, not measured
        aeb = self.aeb.counts() if self.aeb is not None else off
        return {**self.authority.counts(), **aeb}
