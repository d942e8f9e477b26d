"""Bring your own SUMO scenario (``[sumo]``): the user's network and traffic, the ego on a
route, gaps along the road (real SUMO through libsumo, no mocks)."""

from __future__ import annotations

import math
import subprocess

import libsumo
import pytest
from shipped_runs import SCENARIOS

from acc_sumo.scenario import load_scenario, parse_scenario
from acc_sumo.sensors.ideal import InPathParams, in_path_vehicle
from acc_sumo.simulation import SimulationSettings, run_scenario
from acc_sumo.traffic.road import netconvert_binary
from acc_sumo.traffic.sumo import SumoTraffic

CURVE_RADIUS_M = 120.0
EGO_WIDTH_M = 1.4
NO_UTURNS = ("--no-turnarounds", "true", "--no-warnings", "true")


def _arc(x0: float, y0: float, radius: float, n: int = 30) -> str:
    """A left-hand quarter circle from (x0, y0) heading +x."""
    points = []
    for k in range(n + 1):
        phi = 0.5 * math.pi * k / n
        points.append((x0 + radius * math.sin(phi), y0 + radius * (1 - math.cos(phi))))
    return " ".join(f"{x:.3f},{y:.3f}" for x, y in points)


@pytest.fixture(scope="module")
def curve(tmp_path_factory):
    """A two-lane road: 150 m straight, a quarter circle of radius 120 m (a junction at each
    end), 200 m straight; a leader and a follower of the ego in the ego's lane."""
    folder = tmp_path_factory.mktemp("curve")
    r = CURVE_RADIUS_M
    (folder / "c.nod.xml").write_text(
        '<nodes><node id="A" x="0" y="0"/><node id="B" x="150" y="0"/>'
        f'<node id="C" x="{150 + r}" y="{r}"/><node id="D" x="{150 + r}" y="{r + 200}"/></nodes>'
    )
    (folder / "c.edg.xml").write_text(
        '<edges><edge id="e1" from="A" to="B" numLanes="2" speed="30"/>'
        f'<edge id="e2" from="B" to="C" numLanes="2" speed="30" shape="{_arc(150, 0, r)}"/>'
        '<edge id="e3" from="C" to="D" numLanes="2" speed="30"/></edges>'
    )
    subprocess.run(
        [netconvert_binary(), "-n", "c.nod.xml", "-e", "c.edg.xml", "-o", "c.net.xml", *NO_UTURNS],
        cwd=folder,
        check=True,
        capture_output=True,
    )
    (folder / "c.rou.xml").write_text(
        "<routes>"
        '<vType id="slow" length="4.5" width="1.8" sigma="0" maxSpeed="12" decel="6"/>'
        '<vType id="car" length="4.5" width="1.8" sigma="0" decel="6" lcSpeedGain="0" '
        'lcKeepRight="0" lcCooperative="0" lcStrategic="-1"/>'
        '<route id="r" edges="e1 e2 e3"/>'
        '<vehicle id="lead" type="slow" route="r" depart="0" departLane="0" departPos="90" '
        'departSpeed="12"/>'
        '<vehicle id="behind" type="car" route="r" depart="0" departLane="0" departPos="5" '
        'departSpeed="15"/>'
        "</routes>"
    )
    return folder


def _scenario(curve, duration_s: float = 40.0, speed_mps: float = 15.0, routes=("c.rou.xml",)):
    data = {
        "title": "curve",
        "duration_s": duration_s,
        "sumo": {"net": "c.net.xml", "routes": list(routes)},
        "ego": {
            "route": ["e1", "e2", "e3"],
            "depart_s": 0.0,
            "depart_pos_m": 35.0,
            "speed_mps": speed_mps,
            "set_speed_mps": 20.0,
        },
    }
    return parse_scenario(data, curve / "curve.toml")


@pytest.mark.parametrize("ego_model", [None, "Krauss"], ids=["our plant", "SUMO peer"])
def test_the_gap_along_a_curve_is_sumos_leader_distance(curve, ego_model):
    """On the curve the truth's in-path gap is SUMO's ``getLeader`` distance plus the ego's
    ``minGap`` (SUMO measures the follower's gap beyond its minGap), within 0.1 m, and the
    leader stays the in-path target although it leaves the ego's straight-ahead corridor."""
    scenario = _scenario(curve)
    compared, off_axis = 0, 0
    with SumoTraffic(scenario, ego_model=ego_model) as traffic:
        truth = traffic.start()
        for _ in range(600):
            truth = traffic.step(None, None if ego_model else 11.0)
            if truth.route_left_m < 10.0:
                break
            leader = libsumo.vehicle.getLeader("ego", 150.0)
            if not leader or leader[0] != "lead":
                continue
            lane = libsumo.vehicle.getLaneID("ego")
            expected = leader[1] + libsumo.vehicle.getMinGap("ego")
            target = in_path_vehicle(truth, InPathParams(ego_width_m=EGO_WIDTH_M))
            assert target is not None and target.id == "lead"
            assert abs(target.gap_m - expected) < 0.1, (lane, target.gap_m, expected)
            compared += lane.startswith(("e2", ":"))
            off_axis += abs(_straight_ahead_lateral_m("lead")) > 0.5 * (EGO_WIDTH_M + 1.8)
    assert compared > 100  # the comparison was made on the curve and its junctions
    assert off_axis > 20  # where a straight-line corridor would have lost the leader


def test_a_person_beyond_the_curve_is_seen_at_the_distance_along_the_road(curve):
    """A person walking on the straight after the curve is in the truth at SUMO's road
    distance from the ego's front bumper (``simulation.getDistanceRoad``), within 0.1 m."""
    (curve / "walker.rou.xml").write_text(
        '<routes><person id="walker" depart="0" departPos="10">'
        '<walk edges="e3" arrivalPos="190"/></person></routes>'
    )
    scenario = _scenario(curve, routes=("c.rou.xml", "walker.rou.xml"))
    seen = 0
    with SumoTraffic(scenario) as traffic:
        traffic.start()
        for _ in range(480):
            truth = traffic.step(None, 14.0)
            if not truth.pedestrians:
                continue
            (walker,) = truth.pedestrians
            ego_edge = libsumo.vehicle.getRoadID("ego")
            ego_pos = libsumo.vehicle.getLanePosition("ego")
            walker_pos = libsumo.person.getLanePosition("walker")
            road = libsumo.simulation.getDistanceRoad(ego_edge, ego_pos, "e3", walker_pos, True)
            assert abs(walker.gap_m - road) < 0.1
            assert abs(walker.lateral_m) < 2.0  # on the ego's lane, at its right edge
            seen += 1
    assert seen > 300  # seen from before the curve (250 m straight-line range) to close by


def _straight_ahead_lateral_m(vehicle_id: str) -> float:
    """Lateral offset of a vehicle from the ego's heading axis (Cartesian, left positive)."""
    xe, ye = libsumo.vehicle.getPosition("ego")
    heading = math.radians(90.0 - libsumo.vehicle.getAngle("ego"))
    x, y = libsumo.vehicle.getPosition(vehicle_id)
    return -(x - xe) * math.sin(heading) + (y - ye) * math.cos(heading)


def test_a_sumo_follower_brakes_behind_the_braking_ego_on_a_byo_net(curve):
    """The ego cruises at 15 m/s, brakes at 5 m/s^2 to a stop at 4 s: SUMO's car behind it
    (on the user's route file) brakes too and stays behind it."""
    scenario = _scenario(curve)
    speeds, gaps = [], []
    with SumoTraffic(scenario) as traffic:
        truth = traffic.start()
        v = 15.0
        for k in range(300):
            t = (k + 1) * scenario.step_s
            v = 15.0 if t < 4.0 else max(0.0, v - 5.0 * scenario.step_s)
            truth = traffic.step(None, v)
            behind = {u.id: u for u in truth.vehicles}["behind"]
            speeds.append(behind.v_mps)
            gaps.append(-behind.gap_m - behind.length_m - scenario.ego.length_m)
            assert not truth.collisions
    assert min(speeds) < 1.0  # it stopped behind the stopped ego
    assert min(gaps) > 0.5  # ego rear bumper to its front bumper


@pytest.mark.parametrize(
    "controller",
    ["lqr", "constant", "dynamic", "sumo-acc", "sumo-cacc", "sumo-idm", "sumo-eidm", "sumo-krauss"],
)
def test_the_shipped_byo_example_runs_with_every_controller(controller, tmp_path):
    scenario = load_scenario(SCENARIOS / "byo/highway_ramp.toml")
    result = run_scenario(scenario, SimulationSettings(controller))
    paths = result.write(tmp_path)
    metrics = result.metrics
    assert metrics["ended_by"] == "end_of_route" and not metrics["collision"]
    assert paths["metrics"].exists() and paths["trace"].exists()
    trace = result.trace
    assert trace["t_s"].iloc[-1] > 45.0  # the ego drove the whole route (about 1.5 km)
    assert trace["x_ego_sumo_m"].iloc[-1] > 1500.0
    assert (trace["target_id"] != "").mean() > 0.3  # there was traffic to follow
    assert trace["gap_m"].min() > 5.0


def test_the_byo_example_is_seeded():
    scenario = load_scenario(SCENARIOS / "byo/highway_ramp.toml")
    first, second = (run_scenario(scenario, SimulationSettings("lqr")) for _ in range(2))
    assert first.trace["gap_m"].equals(second.trace["gap_m"])
    assert first.trace["target_id"].equals(second.trace["target_id"])
