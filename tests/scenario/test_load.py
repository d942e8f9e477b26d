"""Scenario files: a valid file becomes the expected objects; each mistake is one clear error."""

from __future__ import annotations

import pickle
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from acc_sumo.scenario import (
    PRESETS,
    EgoSpec,
    LaneChange,
    RoadSpec,
    Scenario,
    ScenarioError,
    VehicleSpec,
    load_scenario,
    parse_scenario,
)

FULL = """\
title = "Cut-in at 7 s (paper Fig. 7)"
duration_s = 20
step_s = 0.1
seed = 7
preset = "experiment"

[road]
lanes = 3
length_m = 1500
lane_width_m = 3.75

[ego]
speed_mps = 15
set_speed_mps = 25.0
lane = 1
length_m = 3.0
width_m = 1.5

[[vehicles]]
id = "cutin"
lane = 2
gap_m = 30
speed_mps = 15.0
speed_profile = [[0, 15.0], [10.0, 10], [20.0, 12.0]]
length_m = 4.0
width_m = 1.7

[[vehicles.lane_changes]]
at_s = 7
to_lane = 1
duration_s = 1.5

[[vehicles.lane_changes]]
at_s = 12.0
to_lane = 0
duration_s = 2

[[vehicles]]
id = "follower"
lane = 1
gap_m = -20.0
speed_mps = 14.0
"""

# A minimal valid file, in parts, so each error case changes one thing.
TOP = 'title = "t"\nduration_s = 10.0\n'
EGO = "[ego]\nspeed_mps = 10.0\nset_speed_mps = 20.0\n"
VEH = '[[vehicles]]\nid = "lead"\nlane = 1\ngap_m = 20.0\nspeed_mps = 10.0\n'
MINIMAL = TOP + EGO


def write(tmp_path: Path, text: str, name: str = "scenario.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_full_file_round_trips(tmp_path: Path) -> None:
    path = write(tmp_path, FULL)
    expected = Scenario(
        title="Cut-in at 7 s (paper Fig. 7)",
        duration_s=20.0,
        step_s=0.1,
        seed=7,
        preset="experiment",
        road=RoadSpec(lanes=3, length_m=1500.0, lane_width_m=3.75),
        ego=EgoSpec(speed_mps=15.0, set_speed_mps=25.0, lane=1, length_m=3.0, width_m=1.5),
        vehicles=(
            VehicleSpec(
                id="cutin",
                lane=2,
                gap_m=30.0,
                speed_mps=15.0,
                speed_profile=((0.0, 15.0), (10.0, 10.0), (20.0, 12.0)),
                lane_changes=(
                    LaneChange(at_s=7.0, to_lane=1, duration_s=1.5),
                    LaneChange(at_s=12.0, to_lane=0, duration_s=2.0),
                ),
                length_m=4.0,
                width_m=1.7,
            ),
            VehicleSpec(
                id="follower",
                lane=1,
                gap_m=-20.0,
                speed_mps=14.0,
                speed_profile=((0.0, 14.0),),
            ),
        ),
        source=path,
    )
    scenario = load_scenario(path)
    assert scenario == expected
    # Integers written in the file become floats where a float is meant.
    assert type(scenario.duration_s) is float
    assert type(scenario.vehicles[0].speed_profile[0][0]) is float
    assert type(scenario.road.lanes) is int
    # The follower is 20 m behind: the ego starts 25 m in, so the follower's rear is at 5 m.
    assert scenario.ego_start_m == pytest.approx(25.0)
    assert scenario.vehicle_start_front_m(scenario.vehicles[0]) == pytest.approx(59.0)
    assert scenario.vehicle_start_front_m(scenario.vehicles[1]) == pytest.approx(9.5)


def test_minimal_file_gets_defaults(tmp_path: Path) -> None:
    scenario = load_scenario(str(write(tmp_path, MINIMAL)))
    assert scenario.step_s == 0.05
    assert scenario.seed == 1
    assert scenario.preset == "simulation" == PRESETS[0]
    assert scenario.road == RoadSpec(lanes=2, length_m=3000.0, lane_width_m=3.5)
    assert scenario.ego == EgoSpec(10.0, 20.0, lane=0, length_m=2.5, width_m=1.4)
    assert scenario.vehicles == ()
    # Nobody behind: the ego's rear bumper starts 5 m after the road start.
    assert scenario.ego_start_m == pytest.approx(7.5)


def test_vehicle_defaults() -> None:
    scenario = parse_scenario(_toml(MINIMAL + VEH))
    (lead,) = scenario.vehicles
    assert lead.speed_profile == ((0.0, 10.0),)
    assert lead.lane_changes == ()
    assert (lead.length_m, lead.width_m) == (4.5, 1.8)
    assert scenario.source is None


@pytest.mark.parametrize("t_s", [-1.0, 0.0, 2.5, 10.0, 14.0, 20.0, 25.0, 1e6])
def test_speed_at_interpolates_and_holds(t_s: float) -> None:
    profile = ((0.0, 15.0), (10.0, 10.0), (20.0, 12.0))
    v = VehicleSpec("a", 0, 10.0, 15.0, speed_profile=profile)
    expected = np.interp(t_s, [p[0] for p in profile], [p[1] for p in profile])
    assert v.speed_at(t_s) == pytest.approx(expected)


def test_speed_at_known_values() -> None:
    v = VehicleSpec("a", 0, 10.0, 15.0, speed_profile=((2.0, 10.0), (4.0, 20.0)))
    assert v.speed_at(0.0) == 10.0  # hold the first value before the first breakpoint
    assert v.speed_at(3.0) == pytest.approx(15.0)
    assert v.speed_at(99.0) == 20.0  # hold the last value
    constant = VehicleSpec("b", 0, 10.0, 7.0, speed_profile=((0.0, 7.0),))
    assert constant.speed_at(5.0) == 7.0


def test_dataclasses_are_frozen() -> None:
    scenario = parse_scenario(_toml(MINIMAL))
    with pytest.raises(AttributeError):
        scenario.title = "x"  # type: ignore[misc]


def test_error_text_and_pickle() -> None:
    e = ScenarioError(Path("a.toml"), "vehicles[1].lane", "lane 2 does not exist")
    assert str(e) == "a.toml: vehicles[1].lane: lane 2 does not exist"
    assert str(ScenarioError(Path("a.toml"), "", "scenario file not found")) == (
        "a.toml: scenario file not found"
    )
    again = pickle.loads(pickle.dumps(e))
    assert (again.path, again.key, again.message) == (e.path, e.key, e.message)


# --------------------------------------------------------------------------------------------
# File-level problems


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.toml"
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert (info.value.path, info.value.key) == (path, "")
    assert info.value.message == "scenario file not found"
    assert str(info.value) == f"{path}: scenario file not found"


def test_directory_is_unreadable(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(tmp_path)
    assert info.value.key == ""
    assert info.value.message.startswith("cannot read scenario file: ")


def test_permission_denied(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = write(tmp_path, MINIMAL)

    def denied(self: Path) -> bytes:
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_bytes", denied)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.key == ""
    assert info.value.message == "cannot read scenario file: Permission denied"


def test_malformed_toml_names_line(tmp_path: Path) -> None:
    path = write(tmp_path, 'title = "t"\nduration_s = = 3\n')
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.key == ""
    assert info.value.message.startswith("not valid TOML: ")
    assert "line 2" in info.value.message


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes('title = "Überholen"\n'.encode("latin-1"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.key == ""
    assert "not valid TOML" in info.value.message
    assert "UTF-8" in info.value.message


# --------------------------------------------------------------------------------------------
# Content problems: (file text, key, message fragment)

LC = "lane_changes = [{ at_s = 7.0, to_lane = 0, duration_s = 1.5 }]\n"

BAD = {
    # unknown keys, with and without a suggestion, at every level
    "unknown-top-key-hint": (
        MINIMAL.replace("duration_s", "duration"),
        "duration",
        "did you mean 'duration_s'?",
    ),
    "unknown-top-key-no-hint": ("colour = 1\n" + MINIMAL, "colour", "unknown key 'colour'"),
    "unknown-road-key": (MINIMAL + "[road]\nlane = 2\n", "road.lane", "did you mean 'lanes'?"),
    "unknown-ego-key": (TOP + EGO + "lenght_m = 3.0\n", "ego.lenght_m", "did you mean 'length_m'?"),
    "unknown-vehicle-key": (
        MINIMAL + VEH + "gap = 3.0\n",
        "vehicles[0].gap",
        "unknown key 'gap'; did you mean 'gap_m'?",
    ),
    "unknown-lane-change-key": (
        MINIMAL + VEH + "lane_changes = [{ at = 7.0, to_lane = 0, duration_s = 1.5 }]\n",
        "vehicles[0].lane_changes[0].at",
        "did you mean 'at_s'?",
    ),
    "top-key-below-table": (MINIMAL + "seed = 3\n", "ego.seed", "belongs at the top of the file"),
    # missing required keys
    "missing-title": ("duration_s = 10.0\n" + EGO, "title", "missing required key 'title'"),
    "missing-duration": ('title = "t"\n' + EGO, "duration_s", "missing required key 'duration_s'"),
    "missing-ego": (TOP, "ego", "missing required table [ego]"),
    "missing-ego-speed": (
        TOP + "[ego]\nset_speed_mps = 20.0\n",
        "ego.speed_mps",
        "missing required key",
    ),
    "missing-ego-set-speed": (
        TOP + "[ego]\nspeed_mps = 2.0\n",
        "ego.set_speed_mps",
        "missing required key",
    ),
    "missing-vehicle-id": (
        MINIMAL + VEH.replace('id = "lead"\n', ""),
        "vehicles[0].id",
        "missing required key 'id'",
    ),
    "missing-vehicle-gap": (
        MINIMAL + VEH.replace("gap_m = 20.0\n", ""),
        "vehicles[0].gap_m",
        "missing required key",
    ),
    "missing-lane-change-duration": (
        MINIMAL + VEH + "lane_changes = [{ at_s = 7.0, to_lane = 0 }]\n",
        "vehicles[0].lane_changes[0].duration_s",
        "missing required key 'duration_s'",
    ),
    # wrong types
    "number-is-string": (
        TOP + "[ego]\nspeed_mps = 'abc'\nset_speed_mps = 20.0\n",
        "ego.speed_mps",
        "expected a number, got string 'abc'",
    ),
    "number-is-boolean": (
        TOP + "[ego]\nspeed_mps = true\nset_speed_mps = 20.0\n",
        "ego.speed_mps",
        "expected a number, got boolean true",
    ),
    "number-is-nan": ('title = "t"\nduration_s = nan\n' + EGO, "duration_s", "finite number"),
    "int-is-float": (
        MINIMAL + "[road]\nlanes = 2.0\n",
        "road.lanes",
        "expected a whole number (integer), got number 2.0",
    ),
    "int-is-boolean": (
        MINIMAL + VEH.replace("lane = 1", "lane = false"),
        "vehicles[0].lane",
        "got boolean false",
    ),
    "title-not-string": (
        "title = 3\nduration_s = 10.0\n" + EGO,
        "title",
        "expected a string, got integer 3",
    ),
    "title-empty": ('title = "  "\nduration_s = 10.0\n' + EGO, "title", "must not be empty"),
    "seed-is-float": (TOP + "seed = 1.5\n" + EGO, "seed", "got number 1.5"),
    "seed-negative": (TOP + "seed = -1\n" + EGO, "seed", "must be between 0 and"),
    "ego-array-of-tables": (
        TOP + EGO.replace("[ego]", "[[ego]]"),
        "ego",
        "write [ego], not [[ego]]",
    ),
    "road-not-table": (TOP + "road = 2\n" + EGO, "road", "expected a table, got integer 2"),
    "vehicles-single-table": (
        MINIMAL + VEH.replace("[[vehicles]]", "[vehicles]"),
        "vehicles",
        "write [[vehicles]], not [vehicles]",
    ),
    "vehicle-id-empty": (
        MINIMAL + VEH.replace('"lead"', '""'),
        "vehicles[0].id",
        "must not be empty",
    ),
    "lane-changes-not-array": (
        MINIMAL + VEH + "lane_changes = { at_s = 7.0, to_lane = 0, duration_s = 1.5 }\n",
        "vehicles[0].lane_changes",
        "expected an array, got a table",
    ),
    "lane-change-not-table": (
        MINIMAL + VEH + "lane_changes = [7.0]\n",
        "vehicles[0].lane_changes[0]",
        "expected a table",
    ),
    # ranges
    "duration-zero": (
        'title = "t"\nduration_s = 0\n' + EGO,
        "duration_s",
        "must be greater than 0, got 0",
    ),
    "duration-negative": (
        'title = "t"\nduration_s = -5.0\n' + EGO,
        "duration_s",
        "must be greater than 0",
    ),
    "step-zero": (TOP + "step_s = 0.0\n" + EGO, "step_s", "must be greater than 0"),
    "step-beyond-duration": (
        TOP + "step_s = 20.0\n" + EGO,
        "step_s",
        "must not exceed duration_s (10 s)",
    ),
    "default-step-beyond-duration": (
        'title = "t"\nduration_s = 0.01\n' + EGO,
        "duration_s",
        "must be at least step_s",
    ),
    "road-no-lanes": (MINIMAL + "[road]\nlanes = 0\n", "road.lanes", "at least 1 lane"),
    "road-length-zero": (
        MINIMAL + "[road]\nlength_m = 0\n",
        "road.length_m",
        "must be greater than 0",
    ),
    "ego-speed-negative": (
        TOP + "[ego]\nspeed_mps = -1.0\nset_speed_mps = 20.0\n",
        "ego.speed_mps",
        "must not be negative, got -1",
    ),
    "ego-set-speed-zero": (
        TOP + "[ego]\nspeed_mps = 1.0\nset_speed_mps = 0\n",
        "ego.set_speed_mps",
        "must be greater than 0",
    ),
    "ego-length-zero": (MINIMAL + "length_m = 0.0\n", "ego.length_m", "must be greater than 0"),
    "vehicle-speed-negative": (
        MINIMAL + VEH.replace("speed_mps = 10.0", "speed_mps = -3"),
        "vehicles[0].speed_mps",
        "must not be negative",
    ),
    "vehicle-width-negative": (
        MINIMAL + VEH + "width_m = -1.8\n",
        "vehicles[0].width_m",
        "must be greater than 0",
    ),
    # presets
    "preset-typo": (TOP + 'preset = "experiement"\n' + EGO, "preset", "did you mean 'experiment'?"),
    "preset-unknown": (
        TOP + 'preset = "track"\n' + EGO,
        "preset",
        "choose one of: simulation, experiment",
    ),
    # lanes the road lacks
    "ego-lane-missing": (
        MINIMAL + "lane = 2\n",
        "ego.lane",
        "lane 2 does not exist: the road has 2 lanes (0..1)",
    ),
    "ego-lane-negative": (MINIMAL + "lane = -1\n", "ego.lane", "lane -1 does not exist"),
    "ego-lane-one-lane-road": (
        TOP + "[road]\nlanes = 1\n" + EGO + "lane = 1\n",
        "ego.lane",
        "the road has 1 lane (0)",
    ),
    "vehicle-lane-missing": (
        MINIMAL + VEH.replace("lane = 1", "lane = 2"),
        "vehicles[0].lane",
        "lane 2 does not exist",
    ),
    "vehicle-lane-road-written-later": (
        TOP + EGO + VEH.replace("lane = 1", "lane = 3") + "[road]\nlanes = 3\n",
        "vehicles[0].lane",
        "lane 3 does not exist: the road has 3 lanes (0..2)",
    ),
    "to-lane-missing": (
        MINIMAL + VEH + LC.replace("to_lane = 0", "to_lane = 5"),
        "vehicles[0].lane_changes[0].to_lane",
        "lane 5 does not exist",
    ),
    # vehicles
    "duplicate-id": (
        MINIMAL + VEH + VEH.replace("gap_m = 20.0", "gap_m = 60.0"),
        "vehicles[1].id",
        "duplicate vehicle id 'lead' (already used by vehicles[0])",
    ),
    "id-ego": (MINIMAL + VEH.replace('"lead"', '"ego"'), "vehicles[0].id", "'ego' is reserved"),
    # speed profiles
    "profile-empty": (
        MINIMAL + VEH + "speed_profile = []\n",
        "vehicles[0].speed_profile",
        "at least one",
    ),
    "profile-not-array": (
        MINIMAL + VEH + "speed_profile = 10.0\n",
        "vehicles[0].speed_profile",
        "expected an array",
    ),
    "profile-point-not-pair": (
        MINIMAL + VEH + "speed_profile = [[0.0, 10.0], [5.0, 12.0, 3.0]]\n",
        "vehicles[0].speed_profile[1]",
        "expected a [time_s, speed_mps] pair, got an array of 3 items",
    ),
    "profile-point-number": (
        MINIMAL + VEH + "speed_profile = [10.0]\n",
        "vehicles[0].speed_profile[0]",
        "pair, got number 10.0",
    ),
    "profile-time-string": (
        MINIMAL + VEH + 'speed_profile = [["0", 10.0]]\n',
        "vehicles[0].speed_profile[0]",
        "time must be a number, got string '0'",
    ),
    "profile-speed-boolean": (
        MINIMAL + VEH + "speed_profile = [[0, true]]\n",
        "vehicles[0].speed_profile[0]",
        "speed must be a number",
    ),
    "profile-time-negative": (
        MINIMAL + VEH + "speed_profile = [[-1.0, 10.0]]\n",
        "vehicles[0].speed_profile[0]",
        "time must not be negative",
    ),
    "profile-time-repeated": (
        MINIMAL + VEH + "speed_profile = [[0.0, 10.0], [5.0, 12.0], [5.0, 8.0]]\n",
        "vehicles[0].speed_profile[2]",
        "times must strictly increase: 5 s is not after the previous point's 5 s",
    ),
    "profile-time-decreasing": (
        MINIMAL + VEH + "speed_profile = [[0.0, 10.0], [5.0, 12.0], [3.0, 8.0]]\n",
        "vehicles[0].speed_profile[2]",
        "strictly increase",
    ),
    "profile-speed-negative": (
        MINIMAL + VEH + "speed_profile = [[0.0, 10.0], [5.0, -2]]\n",
        "vehicles[0].speed_profile[1]",
        "speed must not be negative",
    ),
    # lane changes
    "lane-change-time-negative": (
        MINIMAL + VEH + LC.replace("at_s = 7.0", "at_s = -1"),
        "vehicles[0].lane_changes[0].at_s",
        "must not be negative",
    ),
    "lane-change-duration-zero": (
        MINIMAL + VEH + LC.replace("duration_s = 1.5", "duration_s = 0"),
        "vehicles[0].lane_changes[0].duration_s",
        "must be greater than 0",
    ),
    "lane-changes-not-increasing": (
        MINIMAL + VEH + "lane_changes = [{ at_s = 7.0, to_lane = 0, duration_s = 1.5 },"
        " { at_s = 7.0, to_lane = 1, duration_s = 1.5 }]\n",
        "vehicles[0].lane_changes[1].at_s",
        "lane changes must be in time order",
    ),
    "lane-change-to-own-lane": (
        MINIMAL + VEH + LC.replace("to_lane = 0", "to_lane = 1"),
        "vehicles[0].lane_changes[0].to_lane",
        "already in lane 1 at 7 s",
    ),
    "second-lane-change-to-same-lane": (
        MINIMAL + VEH + "lane_changes = [{ at_s = 7.0, to_lane = 0, duration_s = 1.5 },"
        " { at_s = 9.0, to_lane = 0, duration_s = 1.5 }]\n",
        "vehicles[0].lane_changes[1].to_lane",
        "already in lane 0 at 9 s",
    ),
    # start positions
    "overlaps-ego": (
        MINIMAL + VEH.replace("lane = 1", "lane = 0").replace("gap_m = 20.0", "gap_m = -1.0"),
        "vehicles[0].gap_m",
        "overlaps the ego vehicle in lane 0 at t = 0",
    ),
    "overlaps-vehicle": (
        MINIMAL + VEH + VEH.replace('"lead"', '"other"').replace("gap_m = 20.0", "gap_m = 23.0"),
        "vehicles[1].gap_m",
        "overlaps vehicles[0] ('lead') in lane 1",
    ),
    "beyond-road-end": (
        MINIMAL + "[road]\nlength_m = 30.0\n" + VEH,
        "vehicles[0].gap_m",
        "starts beyond the road end",
    ),
    "ego-beyond-road-end": (
        TOP + "[road]\nlength_m = 8.0\n" + EGO,
        "road.length_m",
        "the road is too short",
    ),
    "unknown-profile": (
        MINIMAL + '[safety]\nprofile = "paper-ish"\n',
        "safety.profile",
        "unknown profile 'paper-ish'; did you mean 'paper'?",
    ),
    "profile-not-a-string": (
        MINIMAL + "[safety]\nprofile = 1\n",
        "safety.profile",
        "expected",
    ),
    # first problem in file order wins
    "first-of-two-problems": (
        "title = 3\nduration_s = -1.0\n" + EGO,
        "title",
        "expected a string",
    ),
    "first-problem-inside-tables": (
        TOP + "[ego]\nspeed_mps = 'x'\nset_speed_mps = 20.0\n[road]\nlanes = 0\n",
        "ego.speed_mps",
        "expected a number",
    ),
}


@pytest.mark.parametrize(("text", "key", "fragment"), BAD.values(), ids=BAD.keys())
def test_bad_scenario(tmp_path: Path, text: str, key: str, fragment: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    error = info.value
    assert type(error) is ScenarioError
    assert error.path == path
    assert error.key == key, str(error)
    assert fragment in error.message, str(error)
    assert str(error) == f"{path}: {key}: {error.message}"


def test_touching_bodies_do_not_overlap() -> None:
    # Ego front at 7.5 m; a vehicle with gap 0 starts with its rear exactly there.
    text = MINIMAL + VEH.replace("lane = 1", "lane = 0").replace("gap_m = 20.0", "gap_m = 0.0")
    scenario = parse_scenario(_toml(text))
    assert scenario.vehicle_start_front_m(scenario.vehicles[0]) == pytest.approx(12.0)


def test_parse_scenario_rejects_non_table() -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario([1, 2])  # type: ignore[arg-type]
    assert info.value.key == ""
    assert info.value.path is None


def _toml(text: str) -> dict[str, Any]:
    return tomllib.loads(text)
