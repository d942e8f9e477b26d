"""Validation is complete at load: what would fail once SUMO runs, or hang, is one clear error.

Each case below would otherwise fail mid-run (a traceback from SUMO or the plant), hang, or
silently do something else than the file says.
"""

from __future__ import annotations

import codecs
import re
import tomllib
from pathlib import Path

import pytest

from acc_sumo.scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from acc_sumo.scenario.limits import (
    EGO_ID,
    MAX_CONTROL_STEPS,
    MAX_PROFILE_DECEL_MPS2,
    MAX_SPEED_MPS,
    PEDESTRIAN_ROADSIDE_M,
)
from acc_sumo.signals import Timing

TOP = 'title = "t"\nduration_s = 10.0\n'
EGO = "[ego]\nspeed_mps = 10.0\nset_speed_mps = 20.0\n"
VEH = '[[vehicles]]\nid = "lead"\nlane = 0\ngap_m = 20.0\nspeed_mps = 10.0\n'
PED = '[[pedestrians]]\nid = "person"\ngap_m = 20.0\nlateral_m = -4.0\nspeed_mps = 1.2\n'
MINIMAL = TOP + EGO


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scenario.toml"
    path.write_text(text, encoding="utf-8")
    return path


def load_scenario_text(text: str) -> Scenario:
    return parse_scenario(tomllib.loads(text))


def refused(tmp_path: Path, text: str) -> ScenarioError:
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    error = info.value
    assert error.path == path
    assert "\n" not in str(error)
    return error


# --------------------------------------------------------------------------------------------
# The control step and the plant sub-step


@pytest.mark.parametrize("step_s", [0.0123, 0.007, 0.0501])
def test_step_not_a_whole_number_of_plant_substeps(tmp_path: Path, step_s: float) -> None:
    error = refused(tmp_path, TOP + f"step_s = {step_s}\n" + EGO)
    substep = Timing().plant_substep_s
    assert error.key == "step_s"
    assert f"whole multiple of the plant sub-step {substep:g} s" in error.message
    assert f"got {step_s:g} s" in error.message


@pytest.mark.parametrize("step_s", [0.005, 0.02, 0.1, 0.25])
def test_whole_multiples_of_the_substep_load(tmp_path: Path, step_s: float) -> None:
    assert load_scenario(write(tmp_path, TOP + f"step_s = {step_s}\n" + EGO)).step_s == step_s


# --------------------------------------------------------------------------------------------
# Ids SUMO refuses or that two road users share

BAD_IDS = ["lead car", "a<b", "a>b", "a&b", 'a\\"b', "a'b", "a;b", "a,b", "a|b", "tab\\there"]


@pytest.mark.parametrize("vid", BAD_IDS)
def test_vehicle_id_sumo_refuses(tmp_path: Path, vid: str) -> None:
    error = refused(tmp_path, MINIMAL + VEH.replace('"lead"', f'"{vid}"'))
    assert error.key == "vehicles[0].id"
    assert "is not an id SUMO accepts" in error.message


@pytest.mark.parametrize("pid", ["a person", "p<1>", "p&q"])
def test_pedestrian_id_sumo_refuses(tmp_path: Path, pid: str) -> None:
    error = refused(tmp_path, MINIMAL + PED.replace('"person"', f'"{pid}"'))
    assert error.key == "pedestrians[0].id"
    assert "is not an id SUMO accepts" in error.message


def test_pedestrian_id_empty(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + PED.replace('"person"', '"  "'))
    assert (error.key, error.message) == ("pedestrians[0].id", "must not be empty")


def test_vehicle_and_pedestrian_share_an_id(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + VEH + PED.replace('"person"', '"lead"'))
    assert error.key == "pedestrians[0].id"
    assert "duplicate pedestrian id 'lead' (already used by vehicles[0])" in error.message


def test_two_pedestrians_share_an_id(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + PED + PED.replace("gap_m = 20.0", "gap_m = 30.0"))
    assert error.key == "pedestrians[1].id"
    assert "already used by pedestrians[0]" in error.message


def test_pedestrian_takes_the_ego_id(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + PED.replace('"person"', f'"{EGO_ID}"'))
    assert error.key == "pedestrians[0].id"
    assert "reserved for the ego vehicle" in error.message


def test_reserved_id_is_the_adapters_ego_id() -> None:
    from acc_sumo.traffic.sumo import EGO_ID as SUMO_EGO_ID

    assert EGO_ID == SUMO_EGO_ID


# --------------------------------------------------------------------------------------------
# People beside the road


def test_pedestrian_beyond_the_road_end(tmp_path: Path) -> None:
    text = TOP + "[road]\nlength_m = 100.0\n" + EGO + PED.replace("gap_m = 20.0", "gap_m = 95.0")
    error = refused(tmp_path, text)
    assert error.key == "pedestrians[0].gap_m"
    assert "beyond the road end" in error.message
    assert "102.5 m" in error.message  # ego front at 7.5 m + 95 m


def test_pedestrian_starts_far_from_the_road(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + PED.replace("lateral_m = -4.0", "lateral_m = -60.0"))
    assert error.key == "pedestrians[0].lateral_m"
    assert "starts too far out" in error.message
    # two 3.5 m lanes, the ego in lane 0: the road spans -1.75..5.25 m
    assert f"{-1.75 - PEDESTRIAN_ROADSIDE_M:g}..{5.25 + PEDESTRIAN_ROADSIDE_M:g} m" in error.message


def test_pedestrian_walks_far_from_the_road(tmp_path: Path) -> None:
    text = TOP.replace("duration_s = 10.0", "duration_s = 100.0") + EGO + PED
    error = refused(tmp_path, text)
    assert error.key == "pedestrians[0].speed_mps"
    assert "at the end of the run (100 s)" in error.message
    assert "116 m to the side" in error.message  # -4 + 1.2 * 100


def test_shipped_crossing_is_within_reach() -> None:
    scenario = load_scenario(Path(__file__).parents[2] / "scenarios/fusion/person_crossing.toml")
    assert scenario.pedestrians[0].lateral_at(scenario.duration_s) > 10.0  # it does walk far


def test_pedestrian_speed_beyond_a_sprint(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + PED.replace("speed_mps = 1.2", "speed_mps = -12.0"))
    assert error.key == "pedestrians[0].speed_mps"
    assert "must be at least -10 m/s, got -12 m/s" in error.message


# --------------------------------------------------------------------------------------------
# Speeds SUMO cannot drive

FAST = {
    "ego-speed": (EGO.replace("speed_mps = 10.0", "speed_mps = 71.0") + VEH, "ego.speed_mps"),
    "ego-set-speed": (EGO.replace("20.0", "80.0") + VEH, "ego.set_speed_mps"),
    "vehicle-speed": (
        EGO + VEH.replace("speed_mps = 10.0", "speed_mps = 75"),
        "vehicles[0].speed_mps",
    ),
    "profile-speed": (
        EGO + VEH + "speed_profile = [[0.0, 10.0], [5.0, 72.5]]\n",
        "vehicles[0].speed_profile[1]",
    ),
}


@pytest.mark.parametrize(("text", "key"), FAST.values(), ids=FAST.keys())
def test_speed_above_what_sumo_allows(tmp_path: Path, text: str, key: str) -> None:
    error = refused(tmp_path, TOP + text)
    assert error.key == key
    assert f"at most {MAX_SPEED_MPS:g} m/s (the top speed of SUMO's vehicle types)" in error.message


def test_top_speed_is_the_adapters() -> None:
    from acc_sumo.traffic.road import LANE_SPEED_LIMIT_MPS
    from acc_sumo.traffic.routes import routes_xml

    assert LANE_SPEED_LIMIT_MPS == MAX_SPEED_MPS
    scenario = load_scenario_text(MINIMAL + VEH)
    max_speeds = set(re.findall(r'maxSpeed="([^"]+)"', routes_xml(scenario)))
    assert {float(s) for s in max_speeds} == {MAX_SPEED_MPS}


def test_speed_at_the_limit_loads(tmp_path: Path) -> None:
    text = TOP + EGO.replace("20.0", "70.0") + VEH + "speed_profile = [[0, 10.0], [5, 70]]\n"
    assert load_scenario(write(tmp_path, text)).ego.set_speed_mps == MAX_SPEED_MPS


# --------------------------------------------------------------------------------------------
# Sizes: duration, steps, road


def test_duration_beyond_a_day(tmp_path: Path) -> None:
    error = refused(tmp_path, TOP.replace("10.0", "100000.0") + EGO)
    assert error.key == "duration_s"
    assert "must be at most 86400 s (24 h), got 100000 s" in error.message


def test_too_many_control_steps(tmp_path: Path) -> None:
    error = refused(tmp_path, TOP.replace("10.0", "86400.0") + EGO)  # 1.7 million steps
    assert error.key == "duration_s"
    assert f"more than the {MAX_CONTROL_STEPS} a run may have" in error.message


def test_road_longer_than_100_km(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + "[road]\nlength_m = 1e9\n")
    assert error.key == "road.length_m"
    assert "must be at most 100000 m (100 km), got 1e+09 m" in error.message


@pytest.mark.parametrize(
    ("line", "key"), [("lanes = 1000", "road.lanes"), ("lane_width_m = 500.0", "road.lane_width_m")]
)
def test_road_too_wide(tmp_path: Path, line: str, key: str) -> None:
    error = refused(tmp_path, MINIMAL + f"[road]\n{line}\n")
    assert error.key == key
    assert "must be at most" in error.message


def test_lone_lead_leaves_the_road_before_the_end(tmp_path: Path) -> None:
    # Starts with its front at 7.5 + 20 + 4.5 = 32 m and covers 10 m/s x 100 s = 1000 m.
    text = TOP.replace("10.0", "100.0") + "[road]\nlength_m = 500.0\n" + EGO + VEH
    error = refused(tmp_path, text)
    assert error.key == "road.length_m"
    assert "vehicles[0] ('lead'), the only road user" in error.message
    assert "reaches the road end at 46.8 s" in error.message  # (500 - 32) / 10
    assert "at least 1033 m long" in error.message


def test_a_lead_that_stays_on_the_road_loads(tmp_path: Path) -> None:
    text = TOP.replace("10.0", "40.0") + "[road]\nlength_m = 500.0\n" + EGO + VEH
    assert load_scenario(write(tmp_path, text)).vehicles[0].distance_at(40.0) == 400.0


def test_distance_follows_the_profile() -> None:
    scenario = load_scenario_text(MINIMAL + VEH + "speed_profile = [[2.0, 10.0], [4.0, 20.0]]\n")
    lead = scenario.vehicles[0]
    assert lead.distance_at(2.0) == pytest.approx(20.0)
    assert lead.distance_at(4.0) == pytest.approx(50.0)
    assert lead.distance_at(10.0) == pytest.approx(170.0)


# --------------------------------------------------------------------------------------------
# Sensor settings that would hang or exhaust memory

SENSORS = {
    "radar-period": (
        "[sensors.radar]\nperiod_s = 1e-5\n",
        "sensors.radar.period_s",
        "at least 0.0005 s",
    ),
    "camera-period": (
        "[sensors.camera]\nperiod_s = 1e-6\n",
        "sensors.camera.period_s",
        "cycles per control step",
    ),
    "radar-slots": (
        "[sensors.radar]\nslots = 100000000\n",
        "sensors.radar.slots",
        "must be at most 256",
    ),
    "radar-latency": (
        "[sensors.radar]\nlatency_s = 3600.0\n",
        "sensors.radar.latency_s",
        "at most 1 s",
    ),
    "camera-latency": (
        "[sensors.camera]\nlatency_s = 5\n",
        "sensors.camera.latency_s",
        "at most 1 s",
    ),
    "clutter": (
        "[sensors.radar]\nclutter_spacing_m = 0.001\n",
        "sensors.radar.clutter_spacing_m",
        "poles",
    ),
    "clutter-far": (
        "[sensors.radar]\nrange_m = 1e7\n",
        "sensors.radar.clutter_spacing_m",
        "at least 10000 m",
    ),
}


@pytest.mark.parametrize(("text", "key", "fragment"), SENSORS.values(), ids=SENSORS.keys())
def test_sensor_settings_that_would_hang(
    tmp_path: Path, text: str, key: str, fragment: str
) -> None:
    error = refused(tmp_path, MINIMAL + text)
    assert error.key == key
    assert fragment in error.message


def test_sensor_dataclass_rules_name_the_field(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + "[sensors.radar]\nfov_deg = 400.0\n")
    assert error.key == "sensors.radar.fov_deg"
    assert error.message == "must be in (0, 360), got 400.0"


def test_sensor_keys_and_weather_are_checked(tmp_path: Path) -> None:
    error = refused(tmp_path, MINIMAL + "[sensors.radar]\nperiod = 0.05\n")
    assert (error.key, error.message) == (
        "sensors.radar.period",
        "unknown key 'period'; did you mean 'period_s'?",
    )
    error = refused(tmp_path, MINIMAL + '[sensors]\nweather = "foggy"\n')
    assert error.key == "sensors.weather"
    assert "did you mean 'fog'?" in error.message


# --------------------------------------------------------------------------------------------
# A byte-order mark


def test_file_with_a_byte_order_mark_loads(tmp_path: Path) -> None:
    path = tmp_path / "bom.toml"
    path.write_bytes(codecs.BOM_UTF8 + (MINIMAL + VEH).encode("utf-8"))
    scenario = load_scenario(path)
    assert scenario.title == "t"
    assert scenario.vehicles[0].id == "lead"


# --------------------------------------------------------------------------------------------
# Braking beyond the grip of tyres


def test_profile_braking_harder_than_tyres_allow(tmp_path: Path) -> None:
    text = MINIMAL + VEH + "speed_profile = [[0.0, 10.0], [1.0, 10.0], [1.5, 0.0]]\n"
    error = refused(tmp_path, text)
    assert error.key == "vehicles[0].speed_profile[2]"
    assert "asks for 20 m/s^2 of braking (10 to 0 m/s from 1 s to 1.5 s)" in error.message
    assert f"at most {MAX_PROFILE_DECEL_MPS2:g} m/s^2" in error.message


def test_profile_braking_at_the_limit_loads(tmp_path: Path) -> None:
    text = MINIMAL + VEH + "speed_profile = [[0.0, 10.0], [1.0, 10.0], [2.0, 0.0]]\n"
    assert load_scenario(write(tmp_path, text)).vehicles[0].speed_at(2.0) == 0.0


def test_braking_at_the_limit_is_what_sumo_is_told() -> None:
    from acc_sumo.traffic.routes import vehicle_decel_mps2

    profile = f"speed_profile = [[0.0, 10.0], [1.0, {10.0 - MAX_PROFILE_DECEL_MPS2}]]\n"
    vehicle = load_scenario_text(MINIMAL + VEH + profile).vehicles[0]
    assert vehicle_decel_mps2(vehicle) >= MAX_PROFILE_DECEL_MPS2


def _two_cars(at_s: float, gap_b_m: float, speed_b_mps: float) -> dict:
    return {
        "title": "t",
        "duration_s": 10.0,
        "road": {"lanes": 2},
        "ego": {"speed_mps": 20.0, "set_speed_mps": 20.0},
        "vehicles": [
            {"id": "a", "lane": 0, "gap_m": 40.0, "speed_mps": 20.0},
            {
                "id": "b",
                "lane": 1,
                "gap_m": gap_b_m,
                "speed_mps": speed_b_mps,
                "lane_changes": [{"at_s": at_s, "to_lane": 0, "duration_s": 2.0}],
            },
        ],
    }


def test_a_lane_change_that_starts_overlapping_a_scripted_car_is_refused() -> None:
    with pytest.raises(ScenarioError, match=r"vehicles\[1\]\.lane_changes\[0\]\.at_s.*overlap"):
        parse_scenario(_two_cars(5.0, 30.0, 22.0))  # b draws level with a at 5 s


def test_a_lane_change_that_starts_overlapping_the_ego_is_refused() -> None:
    with pytest.raises(ScenarioError, match="beside the ego"):
        parse_scenario(_two_cars(0.0, -2.0, 20.0))


def test_a_lane_change_into_free_space_loads() -> None:
    assert parse_scenario(_two_cars(2.0, 30.0, 22.0)).vehicles[1].lane_changes[0].at_s == 2.0
