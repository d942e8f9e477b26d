"""The one module that talks to SUMO (through ``libsumo``). It speaks our types.

Reference points (STYLE point 9):

- Positions are SUMO's: ``vehicle.getPosition`` is the centre of the **front bumper**; on our
  straight road (``acc_sumo.traffic.road``) x is the distance along the road, +y is to the left.
- ``gap_m`` of a vehicle is ``(x_front - length) - x_front_ego``: ego front bumper to that
  vehicle's rear bumper, read from SUMO positions every step, never from our own bookkeeping.
- ``lateral_m`` is the vehicle centre's y minus the ego centre's y (positive: to the left).
- A vehicle that has left the network is simply absent from :class:`TrafficTruth`; "no leader"
  is not SUMO's business here: the sensors choose the in-path target from the truth.

The ego is a SUMO vehicle without a will of its own (speed mode 0, lane-change mode 0): each
step it is put with ``moveToXY`` where the plant says, which SUMO applies during the next
``simulationStep`` in place of its own motion, so collisions and every other vehicle's car
following see the plant's ego. Traffic vehicles follow their speed profiles with
``setSpeed`` (SUMO's safe-speed check stays on, so a follower will not drive through the ego)
and perform their lane changes in SUMO's sublane model: a lane change is a sublane move of
exactly the distance between the lane centres at ``lane_width / duration_s`` lateral speed.

A bring-your-own set-up (``[sumo]``, :mod:`acc_sumo.traffic.byo`) runs the user's network and
traffic instead; the ego joins on its route at ``depart_s`` and SUMO moves it along the route at
the plant's speed; its truth is in the ego's road frame (gaps along the lanes).
"""

from __future__ import annotations

import itertools
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import libsumo
import traci

from acc_sumo.scenario import Scenario, VehicleSpec
from acc_sumo.scenario import spec as scenario_spec
from acc_sumo.signals import Target, TrafficTruth, VehicleTruth
from acc_sumo.traffic import byo
from acc_sumo.traffic.road import EDGE_ID, LANE_SPEED_LIMIT_MPS, build_network, wheel_binary

EGO_ID = scenario_spec.EGO_ID
"""SUMO id of the host vehicle (defined with the scenario rules, which reserve it)."""
EGO_DECEL_MPS2 = 9.0
"""The ego type's braking capability as SUMO's followers judge it (their safe gaps assume the
leader may brake this hard): about what the plant's friction brake gives. It does not limit the
ego, which our plant moves."""
LATERAL_RESOLUTION_M = 0.4
"""Sublane width of SUMO's sublane model: lane changes move vehicles laterally over time."""
TRAFFIC_ACCEL_MPS2 = 4.0
"""Traffic vehicles' acceleration capability: above any profile we ship, so profiles are met."""
TRAFFIC_DECEL_MPS2 = 6.0
"""Traffic vehicles' normal deceleration capability, raised per vehicle to what its speed
profile asks (:func:`vehicle_decel_mps2`), so a scenario gets the braking it scripts."""
TRAFFIC_EMERGENCY_DECEL_MPS2 = 9.0
"""Traffic vehicles' emergency deceleration (SUMO ``emergencyDecel``), at least their decel."""
TRAFFIC_MAX_DECEL_MPS2 = scenario_spec.MAX_PROFILE_DECEL_MPS2
"""The physical limit of a scripted deceleration: about 1 g, what tyres give on dry asphalt.
A speed profile asking for more is refused when the scenario is loaded."""


def profile_max_decel_mps2(vehicle: VehicleSpec) -> float:
    """The hardest deceleration a vehicle's speed profile asks for (>= 0)."""
    points = vehicle.speed_profile
    steepest = 0.0
    for (t0, v0), (t1, v1) in itertools.pairwise(points):
        if t1 > t0 and v1 < v0:
            steepest = max(steepest, (v0 - v1) / (t1 - t0))
    return steepest


def vehicle_decel_mps2(vehicle: VehicleSpec) -> float:
    """SUMO ``decel`` of a traffic vehicle: the default, or what its profile asks if more.

    A small margin (1 %) keeps SUMO's per-step speed reduction from clipping the profile by a
    rounding error."""
    return max(TRAFFIC_DECEL_MPS2, 1.01 * profile_max_decel_mps2(vehicle))


LANE_CHANGE_LATERAL_ACCEL_MPS2 = 10.0
"""Lateral acceleration of a lane change: high, so the lateral speed is almost constant at
``lane_width / duration`` and a lane change lasts close to its ``duration_s``."""

LANE_CHANGE_OVERLAP_SAMPLES = 20
"""Instants at which a starting lane change is checked for overlapping bodies."""

_MAX_SPEED = repr(scenario_spec.MAX_SPEED_MPS)
"""Every vehicle type's ``maxSpeed``: the top speed a scenario may ask for."""

PEDESTRIAN_DEPTH_M = 0.3
"""Front-to-back depth of a person's body, their ``length_m``."""

_running = False


def simulation_running() -> bool:
    """Whether this process runs a SUMO simulation now (libsumo allows one per process; a
    process that runs one must not be forked)."""
    return _running


PEER_DEFAULTS: dict[str, float] = {"lcOvertakeRight": 1.0}
"""Where a SUMO peer departs from SUMO's defaults: it may pass a slower car on the right, as the
paper's ego (and ours) does in Fig. 7. With SUMO's default (0, the European rule) a peer in the
right lane hangs behind a slower car in the left lane and never meets the cut-in. ``[ego]
sumo_model`` overrides it."""


def _ego_type_xml(scenario: Scenario, ego_model: str | None) -> str:
    """The ego's vehicle type: without a will of its own (our plant moves it), or driven by
    SUMO's ``ego_model`` toward the set speed with the scenario's ``[ego] sumo_model``
    attributes (SUMO's defaults for the rest: minGap 2.5 m, accel 2.6, decel 4.5 m/s^2, ...)."""
    ego = scenario.ego
    head = f'  <vType id="ego_type" length="{ego.length_m!r}" width="{ego.width_m!r}" '
    if ego_model is None:
        return head + (
            f'minGap="0" accel="20" decel="{EGO_DECEL_MPS2!r}" '
            f'emergencyDecel="{EGO_DECEL_MPS2!r}" sigma="0" '
            f'maxSpeed="{_MAX_SPEED}" latAlignment="center" color="1,0,0"/>'
        )
    attributes = {"sigma": 0.0, **PEER_DEFAULTS, **ego.sumo_model}
    extra = " ".join(f'{name}="{value!r}"' for name, value in attributes.items())
    return head + (
        f'carFollowModel="{ego_model}" maxSpeed="{ego.set_speed_mps!r}" {extra} '
        'latAlignment="center" color="1,0,0"/>'
    )


def _routes_xml(scenario: Scenario, ego_model: str | None = None) -> str:
    """SUMO route file: vehicle types, the one route, the ego and the traffic at t = 0."""
    ego = scenario.ego
    lines = ["<routes>", _ego_type_xml(scenario, ego_model)]
    for vehicle in scenario.vehicles:
        decel = vehicle_decel_mps2(vehicle)
        emergency = max(TRAFFIC_EMERGENCY_DECEL_MPS2, decel)
        lines.append(
            f'  <vType id={quoteattr("type_" + vehicle.id)} length="{vehicle.length_m!r}" '
            f'width="{vehicle.width_m!r}" accel="{TRAFFIC_ACCEL_MPS2}" '
            f'decel="{decel!r}" emergencyDecel="{emergency!r}" '
            f'sigma="0" maxSpeed="{_MAX_SPEED}" latAlignment="center" '
            f'lcAccelLat="{LANE_CHANGE_LATERAL_ACCEL_MPS2}"/>'
        )
    lines.append(f'  <route id="main" edges="{EDGE_ID}"/>')
    lines.append(
        f'  <vehicle id="{EGO_ID}" type="ego_type" route="main" depart="0" '
        f'departLane="{ego.lane}" departPos="{scenario.ego_start_m!r}" '
        f'departSpeed="{ego.speed_mps!r}" insertionChecks="none"/>'
    )
    for vehicle in scenario.vehicles:
        lines.append(
            f"  <vehicle id={quoteattr(vehicle.id)} type={quoteattr('type_' + vehicle.id)} "
            f'route="main" depart="0" departLane="{vehicle.lane}" '
            f'departPos="{scenario.vehicle_start_front_m(vehicle)!r}" '
            f'departSpeed="{vehicle.speed_mps!r}" insertionChecks="none"/>'
        )
    lines += _flow_xml(scenario)
    lines.append("</routes>")
    return "\n".join(lines) + "\n"


def _flow_xml(scenario: Scenario) -> list[str]:
    """Vehicle types and one ``<flow>`` per (flow, lane): SUMO inserts them at the road start
    and drives them. The desired speed is ``speed_mps`` times a factor drawn per vehicle with
    ``speed_dev`` (``speedFactor`` is relative to the lane's 70 m/s limit); without
    ``lane_change`` every lane-change motive is switched off."""
    lines: list[str] = []
    for flow in scenario.flows:
        keep_lane = (
            ""
            if flow.lane_change
            else (' lcStrategic="-1" lcCooperative="0" lcSpeedGain="0" lcKeepRight="0"')
        )
        factor = flow.speed_mps / LANE_SPEED_LIMIT_MPS
        lines.append(
            f'  <vType id="flow_type_{flow.id}" length="{flow.length_m!r}" '
            f'width="{flow.width_m!r}" carFollowModel="{flow.car_follow_model}" '
            f'speedFactor="{factor!r}" speedDev="{flow.speed_dev!r}" '
            f'latAlignment="center"{keep_lane}/>'
        )
    for flow in scenario.flows:
        end = flow.end_s if flow.end_s is not None else scenario.duration_s
        for lane in flow.lanes:
            lines.append(
                f'  <flow id="{flow.id}_lane{lane}" type="flow_type_{flow.id}" route="main" '
                f'begin="{flow.begin_s!r}" end="{end!r}" vehsPerHour="{flow.vehicles_per_hour!r}" '
                f'departLane="{lane}" departPos="base" departSpeed="desired"/>'
            )
    return lines


SUMO_OUTPUTS: dict[str, str] = {
    "fcd": "--fcd-output",
    "tripinfo": "--tripinfo-output",
    "collisions": "--collision-output",
}
"""SUMO's own outputs a run can write (``--sumo-output fcd,tripinfo,collisions``): every
vehicle's position and speed per step, each trip's summary, each collision."""


@dataclass(frozen=True)
class SumoOutputs:
    """Which of SUMO's own outputs to write, and where (``<folder>/sumo_<kind>.xml``)."""

    folder: Path | None = None
    kinds: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        unknown = sorted(set(self.kinds) - set(SUMO_OUTPUTS))
        if unknown:
            raise ValueError(f"unknown SUMO outputs {unknown}; choose from {sorted(SUMO_OUTPUTS)}")
        if self.kinds and self.folder is None:
            raise ValueError("SUMO outputs need a folder")

    def options(self) -> dict[str, str]:
        """SUMO command-line options writing the outputs."""
        if self.folder is None:
            return {}
        return {SUMO_OUTPUTS[k]: str(self.folder / f"sumo_{k}.xml") for k in self.kinds}


@dataclass(frozen=True)
class GuiOptions:
    """sumo-gui instead of headless SUMO (``acc-sumo run --gui``): the ego highlighted and
    tracked, the simulation paced to real time (``delay`` = one control period), and optional
    screenshots at given times, so a run can be watched or recorded without a person (on a
    headless machine under Xvfb)."""

    screenshots: tuple[tuple[float, Path], ...] = ()
    """``(time s, PNG path)`` pairs, in time order."""
    realtime: bool = True
    """Pace the GUI to real time; False runs as fast as it draws."""
    zoom: float = 800.0
    """sumo-gui zoom of the view that follows the ego (percent)."""

    def options(self, step_s: float) -> dict[str, str]:
        delay_ms = round(step_s * 1000) if self.realtime else 0
        return {
            "--start": "true",
            "--quit-on-end": "true",
            "--delay": str(delay_ms),
            "--window-size": "1280,600",
        }


def sumo_gui_binary() -> str:
    """``sumo-gui`` of the eclipse-sumo wheel, else ``sumo-gui`` on PATH."""
    candidate = wheel_binary("sumo-gui")
    return str(candidate) if candidate is not None and candidate.exists() else "sumo-gui"


class SumoTraffic:
    """A running SUMO simulation of one scenario (libsumo allows one per process)."""

    def __init__(
        self,
        scenario: Scenario,
        network_cache_dir: Path | None = None,
        ego_model: str | None = None,
        outputs: SumoOutputs | None = None,
        gui: GuiOptions | None = None,
    ) -> None:
        self.scenario = scenario
        self.gui = gui
        """sumo-gui through TraCI (same API as libsumo), or None: headless libsumo."""
        self._api = traci if gui is not None else libsumo
        self._screenshots = list(gui.screenshots) if gui is not None else []
        self.outputs = outputs or SumoOutputs()
        self.warnings: tuple[str, ...] = ()
        """SUMO's warnings and errors of the run (its error log), read when it closes."""
        self.ego_model = ego_model
        """SUMO car-following model that drives the ego (a SUMO peer), or None: our plant."""
        self.network_cache_dir = network_cache_dir
        self._specs = {vehicle.id: vehicle for vehicle in scenario.vehicles}
        self._step_index = 0
        self._t0_sumo_s = 0.0
        self._lane_centre_y: dict[int, float] = {}
        self._pending_lane_changes: dict[str, list] = {}
        self._occupied_starts: list[str] = []
        self._flow_bodies: dict[str, tuple[float, float]] = {}
        self._tmp: tempfile.TemporaryDirectory[str] | None = None
        self._log = Path("sumo.log")
        self._frame: byo.RoadFrame | None = None
        """The road frame of a bring-your-own set-up (``[sumo]``), None on the highway."""
        self._odometer0_m = 0.0
        self._shown_target: str | None = None

    # --- life cycle -------------------------------------------------------------------------
    def start(self) -> TrafficTruth:
        """Build the road, start SUMO headless, put every vehicle in place; truth at t = 0."""
        global _running
        if _running:
            raise RuntimeError("libsumo runs one simulation per process; close the other first")
        if self.scenario.sumo is not None:
            return self._start_byo()
        network = build_network(self.scenario.road, self.network_cache_dir)
        self._tmp = tempfile.TemporaryDirectory(prefix="acc-sumo-")
        routes = Path(self._tmp.name) / "scenario.rou.xml"
        routes.write_text(_routes_xml(self.scenario, self.ego_model))
        self._log = Path(self._tmp.name) / "sumo.log"
        self._api.start(self._sumo_command(network, routes))
        _running = True
        for person in self.scenario.pedestrians:
            self._api.person.add(
                person.id, EDGE_ID, self.scenario.ego_start_m + person.gap_m, depart=0.0
            )
            self._api.person.appendWaitingStage(person.id, self.scenario.duration_s + 10.0)
        for lane in range(self.scenario.road.lanes):
            self._lane_centre_y[lane] = self._api.lane.getShape(f"{EDGE_ID}_{lane}")[0][1]
        self._place_pedestrians(0.0)  # applied by the insertion step
        self._api.simulationStep()  # inserts everybody at their depart positions
        self._t0_sumo_s = self._api.simulation.getTime()
        missing = {EGO_ID, *(v.id for v in self.scenario.vehicles)} - set(
            self._api.vehicle.getIDList()
        )
        if missing:
            self.close()
            raise RuntimeError(f"SUMO did not insert {sorted(missing)}")
        self._take_the_ego()
        for vehicle in self.scenario.vehicles:
            self._api.vehicle.setLaneChangeMode(vehicle.id, 0)
            self._pending_lane_changes[vehicle.id] = list(vehicle.lane_changes)
        self._step_index = 0
        self._watch_the_ego()
        return self._truth(collisions=())

    def _take_the_ego(self) -> None:
        """The ego without a will of its own (our plant moves it; a SUMO peer keeps its car
        following) and without lane changes."""
        if self.ego_model is None:
            self._api.vehicle.setSpeedMode(EGO_ID, 0)
        self._api.vehicle.setLaneChangeMode(EGO_ID, 0)

    def _watch_the_ego(self) -> None:
        """In sumo-gui: the ego highlighted in red, the view following it."""
        if self.gui is not None:
            self._api.vehicle.highlight(EGO_ID, (255, 0, 0, 255))
            self._api.gui.trackVehicle("View #0", EGO_ID)
            self._api.gui.setZoom("View #0", self.gui.zoom)

    def _start_byo(self) -> TrafficTruth:
        """Start the user's set-up, run it until the ego is in place (``depart_s``, or later if
        SUMO has to wait for a free spot); truth at t = 0."""
        global _running
        scenario = self.scenario
        self._tmp = tempfile.TemporaryDirectory(prefix="acc-sumo-")
        ego_routes = Path(self._tmp.name) / "ego.rou.xml"
        ego_type = _ego_type_xml(scenario, self.ego_model)
        ego_routes.write_text(byo.ego_routes_xml(scenario, ego_type))
        self._log = Path(self._tmp.name) / "sumo.log"
        files = byo.command_files(byo.setup_files(scenario), ego_routes)
        ours = {key: value for key, value in self._run_options().items() if key not in files}
        binary = sumo_gui_binary() if self.gui is not None else "sumo"
        flat = [item for pair in files.items() for item in pair]
        self._api.start([binary, *flat, *byo.merge_options(ours, scenario.sumo.options)])
        _running = True
        if scenario.ego.depart_s > 0.0:
            self._api.simulationStep(scenario.ego.depart_s)
        latest_s = scenario.ego.depart_s + byo.MAX_JOIN_WAIT_S
        while EGO_ID not in self._api.vehicle.getIDList():
            if self._api.simulation.getTime() > latest_s:
                self.close()
                raise RuntimeError(f"SUMO could not insert the ego by t = {latest_s:g} s")
            self._api.simulationStep()
        self._t0_sumo_s = self._api.simulation.getTime()
        self._odometer0_m = self._api.vehicle.getDistance(EGO_ID)
        self._take_the_ego()
        self._frame = byo.RoadFrame(self._api)
        self._step_index = 0
        self._watch_the_ego()
        return self._truth(collisions=())

    def _sumo_command(self, network: Path, routes: Path) -> list[str]:
        """SUMO's command line: headless, sublane model, ballistic update, no teleporting,
        collisions only on physical contact."""
        options = {
            "--net-file": str(network),
            "--route-files": str(routes),
            "--lateral-resolution": repr(LATERAL_RESOLUTION_M),
            **self._run_options(),
        }
        binary = sumo_gui_binary() if self.gui is not None else "sumo"
        return [binary, *(item for pair in options.items() for item in pair)]

    def _run_options(self) -> dict[str, str]:
        """The options of every run (the generated highway's and a bring-your-own set-up's):
        the control period as SUMO's step, ballistic update, no teleporting, collisions only
        on physical contact, seeded, warnings to the log, SUMO's outputs, the GUI's."""
        options = {
            "--step-length": repr(self.scenario.step_s),
            "--step-method.ballistic": "true",
            "--time-to-teleport": "-1",
            "--collision.action": "warn",
            "--collision.check-junctions": "true",
            "--collision.mingap-factor": "0",
            "--seed": str(self.scenario.seed),
            "--no-step-log": "true",
            "--no-warnings": "true",
            "--xml-validation": "never",
            "--error-log": str(self._log),  # warnings to the log only (--no-warnings: console)
            **self.outputs.options(),
        }
        if self.gui is not None:
            options.update(self.gui.options(self.scenario.step_s))
        return options

    def close(self) -> None:
        """Stop SUMO and remove temporary files (safe to call twice)."""
        global _running
        if _running:
            self._api.close()
            _running = False
        if self._tmp is not None:
            if self._log.exists():
                lines = self._log.read_text(errors="replace").splitlines()
                self.warnings = tuple(line for line in lines if line.strip())
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self) -> SumoTraffic:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- stepping ---------------------------------------------------------------------------
    def step(self, x_ego_m: float | None = None, v_ego_mps: float | None = None) -> TrafficTruth:
        """Advance one step: traffic acts, the ego is placed at the plant's new state (or, for
        a SUMO peer, called without a state, SUMO drives it)."""
        step_s = self.scenario.step_s
        t_now = self._step_index * step_s
        t_next = t_now + step_s
        if self._frame is not None:
            return self._step_byo(v_ego_mps, t_next)
        present = set(self._api.vehicle.getIDList())
        self._occupied_starts: list[str] = []
        for vehicle in self.scenario.vehicles:
            if vehicle.id not in present:
                continue
            self._api.vehicle.setSpeed(vehicle.id, vehicle.speed_at(t_next))
            self._start_due_lane_changes(vehicle, t_now, t_next)
        if x_ego_m is not None and v_ego_mps is not None:
            lane = self.scenario.ego.lane
            y_lane = self._lane_centre_y[lane]
            self._api.vehicle.moveToXY(EGO_ID, EDGE_ID, lane, x_ego_m, y_lane, 90.0, keepRoute=1)
            self._api.vehicle.setSpeed(EGO_ID, v_ego_mps)
        self._place_pedestrians(t_next)
        self._take_due_screenshots(t_next)
        self._api.simulationStep()
        self._step_index += 1
        return self._truth(self._ego_collisions(), tuple(self._occupied_starts))

    def _step_byo(self, v_ego_mps: float | None, t_next: float) -> TrafficTruth:
        """One step of a bring-your-own set-up: SUMO moves the ego along its route at the
        plant's speed (``setSpeed`` with speed mode 0; with the ballistic update SUMO advances
        it by the mean of the old and new speed, the plant's distance to O(jerk step^3)), or,
        for a SUMO peer, by its own model."""
        if v_ego_mps is not None:
            self._api.vehicle.setSpeed(EGO_ID, v_ego_mps)
        self._take_due_screenshots(t_next)
        self._api.simulationStep()
        self._step_index += 1
        return self._truth(self._ego_collisions())

    def _ego_collisions(self) -> tuple[str, ...]:
        """Ids of the road users SUMO reports in a collision with the ego in the last step."""
        return tuple(
            c.victim if c.collider == EGO_ID else c.collider
            for c in self._api.simulation.getCollisions()
            if EGO_ID in (c.collider, c.victim)
        )

    def show_target(self, truth: TrafficTruth, target: Target | None) -> None:
        """In sumo-gui, highlight the road user the fused ``target`` is (the truth's user
        nearest its gap and lateral offset, within :data:`TARGET_MATCH_RADIUS_M`) in
        :data:`TARGET_COLOUR`, when it changes; the previous one loses its highlight."""
        if self.gui is None:
            return
        shown = _matching_user(truth, target)
        if shown == self._shown_target:
            return
        if self._shown_target is not None:  # sumo-gui names a highlight "<id>_hl<n>"
            for polygon in self._api.polygon.getIDList():
                if polygon.startswith(f"{self._shown_target}_hl"):
                    self._api.polygon.remove(polygon)
        if shown is not None:
            self._api.vehicle.highlight(shown, TARGET_COLOUR)
        self._shown_target = shown

    def _take_due_screenshots(self, t_s: float) -> None:
        """Ask sumo-gui for the screenshots due by ``t_s`` (written when it next draws)."""
        while self._screenshots and self._screenshots[0][0] <= t_s + 1e-9:
            _due, path = self._screenshots.pop(0)
            self._api.gui.setZoom("View #0", self.gui.zoom)
            self._api.gui.trackVehicle("View #0", EGO_ID)
            self._api.gui.screenshot("View #0", str(path), width=1280, height=480)

    def _place_pedestrians(self, t_s: float) -> None:
        """Move each person to their scripted lateral position (free placement)."""
        y_lane = self._lane_centre_y[self.scenario.ego.lane]
        for person in self.scenario.pedestrians:
            x = self.scenario.ego_start_m + person.gap_m
            self._api.person.moveToXY(
                person.id, EDGE_ID, x, y_lane + person.lateral_at(t_s), angle=0.0, keepRoute=2
            )

    def _start_due_lane_changes(self, vehicle: VehicleSpec, t_now: float, t_next: float) -> None:
        """Issue the lane changes whose start time falls in ``[t_now, t_next)``."""
        pending = self._pending_lane_changes[vehicle.id]
        eps = 1e-9
        while pending and pending[0].at_s < t_next - eps:
            change = pending.pop(0)
            if change.at_s < t_now - eps:
                continue
            if self._target_lane_occupied(vehicle, change.to_lane, change.duration_s):
                self._occupied_starts.append(vehicle.id)
            y_now = self._api.vehicle.getPosition(vehicle.id)[1]
            lateral_distance = self._lane_centre_y[change.to_lane] - y_now
            self._api.vehicle.setMaxSpeedLat(vehicle.id, abs(lateral_distance) / change.duration_s)
            self._api.vehicle.changeSublane(vehicle.id, lateral_distance)

    def _target_lane_occupied(self, mover: VehicleSpec, lane: int, duration_s: float) -> bool:
        """Would ``mover``'s body overlap another body in ``lane`` (the ego included) at any time
        of a lane change lasting ``duration_s``, all holding the speeds they have now?

        The scripted lane change is still carried out as written (a cut-in is as aggressive as
        its file says); the overlap is reported as an event in the trace and the metrics.
        """

        def body(vehicle_id: str, length_m: float) -> tuple[float, float, float]:
            x_front = self._api.vehicle.getPosition(vehicle_id)[0]
            return x_front - length_m, x_front, self._api.vehicle.getSpeed(vehicle_id)

        present = set(self._api.vehicle.getIDList())
        rear, front, speed = body(mover.id, mover.length_m)
        others = [
            body(spec.id, spec.length_m)
            for spec in self.scenario.vehicles
            if spec.id != mover.id
            and spec.id in present
            and self._api.vehicle.getLaneIndex(spec.id) == lane
        ]
        if self.scenario.ego.lane == lane:
            others.append(body(EGO_ID, self.scenario.ego.length_m))
        for k in range(LANE_CHANGE_OVERLAP_SAMPLES + 1):
            tau = duration_s * k / LANE_CHANGE_OVERLAP_SAMPLES
            for o_rear, o_front, o_speed in others:
                shift = (speed - o_speed) * tau
                if rear + shift < o_front and o_rear < front + shift:
                    return True
        return False

    # --- reading ----------------------------------------------------------------------------
    def _body(self, vehicle_id: str) -> tuple[float, float]:
        """Length and width of a vehicle: its scenario spec's, or (a flow's vehicle) SUMO's,
        asked once."""
        spec = self._specs.get(vehicle_id)
        if spec is not None:
            return spec.length_m, spec.width_m
        body = self._flow_bodies.get(vehicle_id)
        if body is None:
            body = self._api.vehicle.getLength(vehicle_id), self._api.vehicle.getWidth(vehicle_id)
            self._flow_bodies[vehicle_id] = body
        return body

    def _truth(
        self, collisions: tuple[str, ...], occupied_starts: tuple[str, ...] = ()
    ) -> TrafficTruth:
        if self._frame is not None:
            return self._truth_byo(collisions)
        x_ego, y_ego = self._api.vehicle.getPosition(EGO_ID)
        vehicles = []
        for vehicle_id in self._api.vehicle.getIDList():
            if vehicle_id == EGO_ID:
                continue
            length_m, width_m = self._body(vehicle_id)
            x, y = self._api.vehicle.getPosition(vehicle_id)
            vehicles.append(
                VehicleTruth(
                    id=vehicle_id,
                    lane=self._api.vehicle.getLaneIndex(vehicle_id),
                    gap_m=(x - length_m) - x_ego,
                    lateral_m=y - y_ego,
                    v_mps=self._api.vehicle.getSpeed(vehicle_id),
                    a_mps2=self._api.vehicle.getAcceleration(vehicle_id),
                    length_m=length_m,
                    width_m=width_m,
                )
            )
        pedestrians = []
        for person in self.scenario.pedestrians:
            x, y = self._api.person.getPosition(person.id)
            pedestrians.append(
                VehicleTruth(
                    id=person.id,
                    lane=-1,
                    gap_m=x - x_ego,
                    lateral_m=y - y_ego,
                    v_mps=0.0,
                    a_mps2=0.0,
                    length_m=PEDESTRIAN_DEPTH_M,
                    width_m=person.width_m,
                )
            )
        return TrafficTruth(
            t_s=round(self._api.simulation.getTime() - self._t0_sumo_s, 9),
            x_ego_m=x_ego,
            vehicles=tuple(vehicles),
            pedestrians=tuple(pedestrians),
            collisions=collisions,
            v_ego_mps=self._api.vehicle.getSpeed(EGO_ID),
            a_ego_mps2=self._api.vehicle.getAcceleration(EGO_ID),
            lane_changes_into_occupied=occupied_starts,
        )

    def _truth_byo(self, collisions: tuple[str, ...]) -> TrafficTruth:
        """The truth of a bring-your-own set-up in the ego's road frame (:mod:`.byo`); the
        ego's x is its start position plus SUMO's odometer since it joined."""
        vehicles, persons = self._frame.users()
        odometer_m = self._api.vehicle.getDistance(EGO_ID) - self._odometer0_m
        return TrafficTruth(
            t_s=round(self._api.simulation.getTime() - self._t0_sumo_s, 9),
            x_ego_m=self.scenario.ego_start_m + odometer_m,
            vehicles=vehicles,
            pedestrians=persons,
            collisions=collisions,
            v_ego_mps=self._api.vehicle.getSpeed(EGO_ID),
            a_ego_mps2=self._api.vehicle.getAcceleration(EGO_ID),
            route_left_m=self._frame.route_left_m(),
        )


TARGET_COLOUR = (0, 200, 255, 255)
"""sumo-gui highlight of the fused target (cyan; the ego's is red)."""
TARGET_MATCH_RADIUS_M = 3.0
"""A fused target is "that road user" within this distance of its true gap and lateral offset."""


def _matching_user(truth: TrafficTruth, target: Target | None) -> str | None:
    """Id of the road user nearest the ``target``'s gap and lateral offset, if close enough."""
    if target is None:
        return None
    best, best_m = None, TARGET_MATCH_RADIUS_M
    for user in truth.vehicles:
        distance = math.hypot(user.gap_m - target.gap_m, user.lateral_m - target.lateral_m)
        if distance <= best_m:
            best, best_m = user.id, distance
    return best
