"""The closed loop of Fig. 1, one control step at a time.

Signal flow of one step (STYLE point 2): SUMO traffic truth -> sensors -> upper controller
(mode, spacing, follow law) -> lower controller -> plant -> SUMO (the ego is placed where the
plant says). The control period is the scenario's ``step_s`` (= SUMO's step); the plant
integrates with its own fixed sub-step (:attr:`SimulationSettings.plant_substep_s`).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import ClassVar

import pandas as pd

from acc_sumo.controller import (
    PRESETS,
    AccController,
    FollowLawOptions,
    Observation,
    make_controller,
)
from acc_sumo.controller.presets import Weights
from acc_sumo.metrics import run_metrics, sensing_metrics
from acc_sumo.scenario import Scenario
from acc_sumo.sensors.ideal import IdealSensor, InPathParams, in_path_vehicle
from acc_sumo.sensors.perception import FusedPerception
from acc_sumo.signals import TrafficTruth
from acc_sumo.traffic.sumo import SumoTraffic
from acc_sumo.vehicle.lower_controller import LowerController
from acc_sumo.vehicle.params import ActuatorParams, LowerControllerParams, VehicleParams
from acc_sumo.vehicle.plant import ActuatorCommand, ElectricVehiclePlant, PlantState

SENSORS = ("fusion", "ideal")
"""Sensor options of ``acc-sumo run --sensors``: radar + camera fusion (default) or the truth."""
END_OF_ROAD_MARGIN_M = 5.0
"""A run ends when the ego's front bumper comes this close to the end of the road."""


@dataclass(frozen=True)
class SimulationSettings:
    """How to run a scenario, apart from the scenario itself."""

    controller: str = "lqr"
    """Follow law (``acc-sumo run --controller``)."""
    sensors: str = "fusion"
    """Perception (``acc-sumo run --sensors``): ``fusion`` is radar + camera through the paper's
    preprocessing and decision-level fusion; ``ideal`` hands the controller SUMO's truth."""
    solver: str | None = None
    """QP back-end of the MPC controllers (``None``: the default back-end)."""
    constant_weights: Weights | None = None
    """``(Q_d, Q_v, Q_a)`` of the constant MPC instead of the preset's (``--weights``)."""
    plant_substep_s: float = 0.005
    """Plant integration step; the control period must be a multiple of it."""
    limit_to_set_speed: bool = False
    """Production behaviour: never exceed the set speed in follow mode (paper: False)."""
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    """Host vehicle, Table 2."""
    actuators: ActuatorParams = field(default_factory=ActuatorParams)
    """Motor and brake lags and limits."""
    lower: LowerControllerParams = field(default_factory=LowerControllerParams)
    """Lower controller gains, SPEC section 7."""
    network_cache_dir: Path | None = None
    """Where built road networks are cached (default: ``~/.cache/acc-sumo/networks``)."""
    timeout_s: float | None = None
    """Wall-clock limit of one run; beyond it the run stops with :class:`RunTimeout`."""

    def __post_init__(self) -> None:
        if self.sensors not in SENSORS:
            raise ValueError(f"unknown sensors {self.sensors!r}; choose one of {SENSORS}")


class RunTimeout(RuntimeError):
    """A run exceeded its wall-clock limit (``SimulationSettings.timeout_s``)."""


@dataclass
class RunResult:
    """The outputs of one run: the tidy trace and its metrics."""

    trace: pd.DataFrame
    """One row per control step (columns: README "Outputs")."""
    metrics: dict
    """Summary numbers (``metrics.json``)."""

    TRACE_FILE: ClassVar[str] = "trace.parquet"
    METRICS_FILE: ClassVar[str] = "metrics.json"

    def write(self, out_dir: Path, extra_metrics: dict | None = None) -> dict[str, Path]:
        """Write ``trace.parquet`` and ``metrics.json`` into ``out_dir`` (the one writer of a
        run's outputs); ``extra_metrics`` are put first in ``metrics.json``."""
        out_dir.mkdir(parents=True, exist_ok=True)
        paths = {"trace": out_dir / self.TRACE_FILE, "metrics": out_dir / self.METRICS_FILE}
        self.trace.to_parquet(paths["trace"], index=False)
        metrics = {**(extra_metrics or {}), **self.metrics}
        paths["metrics"].write_text(json.dumps(metrics, indent=2) + "\n")
        return paths


def make_upper_controller(scenario: Scenario, settings: SimulationSettings) -> AccController:
    """The upper controller for a scenario's preset and the chosen follow law."""
    preset = PRESETS[scenario.preset]
    acc = replace(preset.acc, limit_to_set_speed=settings.limit_to_set_speed)
    options = FollowLawOptions(
        step_s=scenario.step_s,
        solver=settings.solver,
        constant_weights=settings.constant_weights,
    )
    return make_controller(settings.controller, preset, options, acc)


def run_scenario(
    scenario: Scenario, settings: SimulationSettings | None = None, progress=None
) -> RunResult:
    """Simulate ``scenario`` in closed loop; ``progress`` is called with each new time."""
    settings = settings or SimulationSettings()
    wall_start = time.perf_counter()
    step_s = scenario.step_s
    in_path = InPathParams(ego_width_m=scenario.ego.width_m)
    sensor: IdealSensor | FusedPerception = (
        IdealSensor(in_path)
        if settings.sensors == "ideal"
        else FusedPerception(scenario.sensors, scenario.seed, scenario.ego.width_m)
    )
    upper = make_upper_controller(scenario, settings)
    lower = LowerController(settings.vehicle, settings.lower, settings.actuators)
    plant = ElectricVehiclePlant(settings.vehicle, settings.actuators, settings.plant_substep_s)

    rows: list[dict] = []
    ended_by = "duration"
    with SumoTraffic(scenario, settings.network_cache_dir) as traffic:
        truth = traffic.start()
        ego = plant.reset(scenario.ego_start_m, scenario.ego.speed_mps)
        sensor.reset()
        upper.reset()
        lower.reset()
        a_previous = ego.a_mps2
        n_steps = round(scenario.duration_s / step_s)
        for k in range(n_steps + 1):
            observation = Observation(
                t_s=truth.t_s,
                v_ego_mps=ego.v_mps,
                a_ego_mps2=ego.a_mps2,
                set_speed_mps=scenario.ego.set_speed_mps,
                target=sensor.observe(truth, ego.x_m, ego.v_mps),
            )
            a_des = upper.step(observation)
            command = lower.step(a_des, ego.v_mps, ego.a_mps2, step_s)
            row = _trace_row(truth, ego, a_des, command, upper, in_path, a_previous, step_s)
            row.update(_sensing_row(truth, row["target_id"], sensor))
            rows.append(row)
            a_previous = ego.a_mps2
            if progress is not None:
                progress(truth.t_s)
            if row["collision"]:
                ended_by = "collision"
                break
            if ego.x_m >= scenario.road.length_m - END_OF_ROAD_MARGIN_M:
                ended_by = "end_of_road"
                break
            if k == n_steps:
                break
            if settings.timeout_s is not None and (
                time.perf_counter() - wall_start > settings.timeout_s
            ):
                raise RunTimeout(
                    f"run exceeded its {settings.timeout_s:g} s limit at t = {truth.t_s:g} s"
                )
            ego = plant.step(command, step_s)
            truth = traffic.step(ego.x_m, ego.v_mps)

    trace = pd.DataFrame(rows)
    metrics = run_metrics(trace, step_s)
    metrics.update(sensing_metrics(trace))
    metrics.update({f"dropped_{reason}": n for reason, n in sensor.counts().items()})
    metrics.update(
        {
            "solver_failures": getattr(upper.follow_law, "failures", 0),
            "ended_by": ended_by,
            "controller": settings.controller,
            "sensors": settings.sensors,
            "preset": scenario.preset,
            "scenario": scenario.title,
            "wall_time_s": time.perf_counter() - wall_start,
        }
    )
    return RunResult(trace=trace, metrics=metrics)


def _sensing_row(
    truth: TrafficTruth, target_id: str, sensor: IdealSensor | FusedPerception
) -> dict:
    """Truth of the sensing reference object and what the sensors reported for it.

    The reference is the first pedestrian when the scenario has one (the paper's fusion
    experiment), else the true in-path target.
    """
    users = {u.id: u for u in (*truth.vehicles, *truth.pedestrians)}
    reference = truth.pedestrians[0] if truth.pedestrians else users.get(target_id)
    return {
        "ref_id": reference.id if reference is not None else "",
        "ref_x_m": reference.gap_m if reference is not None else math.nan,
        "ref_y_m": reference.lateral_m if reference is not None else math.nan,
        **sensor.log(reference),
    }


def _trace_row(
    truth: TrafficTruth,
    ego: PlantState,
    a_des: float,
    command: ActuatorCommand,
    upper: AccController,
    in_path: InPathParams,
    a_previous: float,
    step_s: float,
) -> dict:
    """One tidy trace row at ``truth.t_s``: true world, what the controller used, commands."""
    target = in_path_vehicle(truth, in_path)
    gap = target.gap_m if target is not None else math.nan
    return {
        "t_s": truth.t_s,
        "x_ego_m": ego.x_m,
        "x_ego_sumo_m": truth.x_ego_m,
        "v_ego_mps": ego.v_mps,
        "a_ego_mps2": ego.a_mps2,
        "jerk_mps3": (ego.a_mps2 - a_previous) / step_s,
        "a_des_mps2": a_des,
        "target_id": target.id if target is not None else "",
        "gap_m": gap,
        "v_lead_mps": target.v_mps if target is not None else math.nan,
        "a_lead_mps2": target.a_mps2 if target is not None else math.nan,
        "lateral_lead_m": target.lateral_m if target is not None else math.nan,
        **upper.log(),
        "torque_nm": command.torque_nm,
        "torque_actual_nm": ego.torque_nm,
        "brake_pressure": command.brake_pressure_kpa,
        "actuator": command.actuator,
        "collision": bool(truth.collisions) or (target is not None and gap <= 0.0),
    }
