"""Data passed between the blocks of Fig. 1, and the run's clock.

Every block package (``traffic/``, ``sensors/``, ``controller/``, ``vehicle/``) speaks these types
and nothing of another block: traffic truth -> sensors -> :class:`Target` -> upper controller
(:class:`Observation`) -> ``a_des`` -> lower controller -> plant. :class:`Timing` is the one
source of the control period and the plant sub-step, handed to each block at construction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from acc_sumo.checks import require


@dataclass(frozen=True)
class Timing:
    """The run's two rates: the decision (control) rate and the plant's integration rate."""

    step_s: float = 0.05
    """Control period = SUMO step = the MPC's ``T_s`` (Eq. 14; open in the paper, 0.05 s matches
    the ESR's 20 Hz)."""
    plant_substep_s: float = 0.005
    """Plant integration step; ``step_s`` must be a whole multiple of it."""

    def __post_init__(self) -> None:
        for name in ("step_s", "plant_substep_s"):
            value = getattr(self, name)
            positive = math.isfinite(value) and value > 0.0
            require(positive, self, name, "a positive number of seconds")
        require(
            is_whole_multiple(self.step_s, self.plant_substep_s),
            self,
            "step_s",
            f"a whole multiple of the plant sub-step {self.plant_substep_s:g} s",
        )

    @property
    def substeps(self) -> int:
        """Plant sub-steps per control step."""
        return round(self.step_s / self.plant_substep_s)


def is_whole_multiple(value: float, unit: float, tolerance: float = 1e-9) -> bool:
    """``value`` is ``n * unit`` for a whole ``n >= 1`` (to ``tolerance`` relative)."""
    n = round(value / unit)
    return n >= 1 and abs(n * unit - value) <= tolerance * max(1.0, abs(value))


@dataclass(frozen=True)
class HostState:
    """What the host knows of its own motion at one control step (IMU and odometry)."""

    x_m: float
    """Front-bumper position along the road."""
    v_mps: float
    """``v_h``: host speed."""
    a_mps2: float
    """``a_h``: host acceleration."""


@dataclass(frozen=True)
class Target:
    """The in-path target as the perception layer reports it (the fused target, Sec. 3)."""

    gap_m: float
    """``d``: ego front bumper to target rear bumper."""
    v_lead_mps: float
    """``v_f``: target (front vehicle) speed."""
    a_lead_mps2: float = 0.0
    """``a_f``: target acceleration (held constant over an MPC horizon)."""
    lateral_m: float = 0.0
    """Target centre's lateral offset from the ego centre, positive to the left."""
    track_id: str = ""
    """Identifier of the target (SUMO vehicle id with the ideal sensor, a track id later)."""


@dataclass(frozen=True)
class Observation:
    """Everything an upper controller may use at one control step."""

    t_s: float
    """Simulation time."""
    v_ego_mps: float
    """``v_h``: host speed (IMU)."""
    a_ego_mps2: float
    """``a_h``: host acceleration (IMU)."""
    set_speed_mps: float
    """Driver's cruise set speed."""
    target: Target | None
    """The in-path target, or ``None`` when the path ahead is free."""
    sensors_ok: bool = True
    """The perception reports its sensors healthy (it could see a target if one were there)."""


@dataclass(frozen=True)
class VehicleTruth:
    """Ground truth of one traffic vehicle relative to the ego, read from SUMO."""

    id: str
    """SUMO vehicle id (the scenario's ``id``)."""
    lane: int
    """Lane index SUMO assigns (0 = rightmost)."""
    gap_m: float
    """Ego front bumper to this vehicle's rear bumper (negative: behind)."""
    lateral_m: float
    """This vehicle's centre minus the ego's centre, positive to the left."""
    v_mps: float
    """Speed."""
    a_mps2: float
    """Acceleration over the last step."""
    length_m: float
    """Body length."""
    width_m: float
    """Body width."""


@dataclass(frozen=True)
class TrafficTruth:
    """What SUMO says about the world at one instant."""

    t_s: float
    """Scenario time (0 at the first instant, when every vehicle is in place)."""
    x_ego_m: float
    """SUMO's ego front-bumper position along the road."""
    vehicles: tuple[VehicleTruth, ...]
    """Every traffic vehicle still on the road."""
    pedestrians: tuple[VehicleTruth, ...]
    """Every person (``lane`` -1, ``v_mps`` their longitudinal speed, 0 when crossing)."""
    collisions: tuple[str, ...]
    """Ids of vehicles SUMO reports in a collision with the ego during the last step."""
    v_ego_mps: float = math.nan
    """SUMO's ego speed (the plant's when our plant drives it)."""
    a_ego_mps2: float = math.nan
    """SUMO's ego acceleration over the last step."""
    lane_changes_into_occupied: tuple[str, ...] = ()
    """Ids of vehicles that started a scripted lane change during the last step into space
    another body (the ego included) takes up during the manoeuvre, at the speeds of its start."""
    route_left_m: float = math.inf
    """Distance from the ego's front bumper to the end of its route in a bring-your-own SUMO
    set-up (``[sumo]``); ``inf`` on the generated highway, whose end is the road's."""
