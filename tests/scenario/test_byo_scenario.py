"""The [sumo] table of a scenario file (bring your own SUMO set-up, see README): paths relative
to the scenario file, the ego's route checked against the network, one readable error."""

from __future__ import annotations

import shutil

import pytest
from shipped_runs import SCENARIOS

from acc_sumo.cli import main
from acc_sumo.scenario import ScenarioError, load_scenario
from acc_sumo.scenario.schema import scenario_schema

EXAMPLE = SCENARIOS / "byo"


@pytest.fixture()
def byo_dir(tmp_path):
    """A copy of the shipped example's SUMO files in a temporary folder."""
    for name in ("highway_ramp.net.xml", "highway_ramp.rou.xml", "highway_ramp.sumocfg"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    return tmp_path


def _write(folder, sumo: str, ego: str = 'route = ["m1", "m2", "m3", "m4"]', extra: str = ""):
    path = folder / "s.toml"
    path.write_text(
        f'title = "byo"\nduration_s = 10.0\n{extra}\n[sumo]\n{sumo}\n'
        f"[ego]\nspeed_mps = 20.0\nset_speed_mps = 25.0\n{ego}\n"
    )
    return path


def _error(path) -> ScenarioError:
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    return caught.value


def test_the_shipped_example_loads_with_its_files_next_to_it():
    scenario = load_scenario(EXAMPLE / "highway_ramp.toml")
    assert scenario.sumo.config == "highway_ramp.sumocfg"
    assert scenario.ego.route == ("m1", "m2", "m3", "m4")
    assert scenario.ego_start_m == scenario.ego.depart_pos_m


def test_net_and_routes_instead_of_a_config(byo_dir):
    path = _write(byo_dir, 'net = "highway_ramp.net.xml"\nroutes = ["highway_ramp.rou.xml"]')
    assert load_scenario(path).sumo.routes == ("highway_ramp.rou.xml",)


@pytest.mark.parametrize(
    ("sumo", "ego", "extra", "key", "words"),
    [
        ('config = "highway_ramp.sumocfg"\nnets = "x"', "", "", "sumo.nets", "unknown key"),
        ('config = "nowhere.sumocfg"', "", "", "sumo.config", "not found"),
        (
            'net = "highway_ramp.net.xml"\nroutes = ["no.rou.xml"]',
            "",
            "",
            "sumo.routes[0]",
            "not found",
        ),
        ('net = "a.net.xml"\nconfig = "b.sumocfg"', "", "", "sumo", "not both"),
        (
            'config = "highway_ramp.sumocfg"',
            'route = ["m1", "m9"]',
            "",
            "ego.route[1]",
            "'m9' is not in",
        ),
        (
            'config = "highway_ramp.sumocfg"',
            'route = ["m1", "m3"]',
            "",
            "ego.route[1]",
            "no connection",
        ),
        ('config = "highway_ramp.sumocfg"', "", "", "ego.route", "needs the ego's route"),
        (
            'config = "highway_ramp.sumocfg"',
            'route = ["m1"]\ndepart_lane = 2',
            "",
            "ego.depart_lane",
            "2 lane",
        ),
        (
            'config = "highway_ramp.sumocfg"',
            'route = ["m1"]',
            "[road]\nlanes = 3",
            "road",
            "cannot be used with [sumo]",
        ),
    ],
)
def test_a_bad_sumo_set_up_is_one_error_naming_file_and_key(byo_dir, sumo, ego, extra, key, words):
    error = _error(_write(byo_dir, sumo, ego, extra))
    assert error.key == key and words in error.message
    assert str(error).startswith(str(byo_dir / "s.toml"))


def test_the_generated_roads_lane_key_is_refused(byo_dir):
    error = _error(_write(byo_dir, 'config = "highway_ramp.sumocfg"', 'route = ["m1"]\nlane = 1'))
    assert error.key == "ego.lane" and "depart_lane" in error.message


def test_an_option_acc_sumo_sets_is_refused(byo_dir):
    error = _error(
        _write(byo_dir, 'config = "highway_ramp.sumocfg"\noptions = ["--step-length", "1"]')
    )
    assert error.key == "sumo.options[0]" and "write step_s" in error.message


def test_scripted_traffic_is_refused_with_a_byo_net(byo_dir):
    extra = '[[flows]]\nid = "f"\nlanes = [0]\nvehicles_per_hour = 100\nspeed_mps = 20.0'
    error = _error(_write(byo_dir, 'config = "highway_ramp.sumocfg"', extra=extra))
    assert error.key == "flows" and "traffic comes from the SUMO set-up" in error.message


def test_a_route_without_a_sumo_set_up_is_refused(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(
        'title = "x"\nduration_s = 5.0\n[ego]\nspeed_mps = 1.0\nset_speed_mps = 2.0\n'
        'route = ["a"]\n'
    )
    assert _error(path).key == "ego.route"


def test_the_cli_exits_with_2_and_one_line(byo_dir, capsys):
    path = _write(byo_dir, 'config = "highway_ramp.sumocfg"', 'route = ["m1", "mX"]')
    assert main(["run", str(path), "--out", str(byo_dir / "out")]) == 2
    err = capsys.readouterr().err
    assert "ego.route[1]" in err and "Traceback" not in err and str(path) in err


def test_the_schema_has_the_sumo_table_and_the_route():
    schema = scenario_schema()
    text = str(schema)
    assert "sumo" in schema["properties"]
    assert "depart_pos_m" in text and "options" in text and "route" in text
