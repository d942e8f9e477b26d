"""A scenario's [sumo] set-up is data from a stranger: whatever SUMO would write, every port it
would open, every file outside the scenario's folder tree and every XML it cannot read is
refused at load with one line naming the file and the key (README, "Bring your own SUMO
scenario")."""

from __future__ import annotations

import shutil

import pytest
from shipped_runs import SCENARIOS

import acc_sumo.traffic.options  # noqa: F401  (the installed SUMO's option list for the checks)
from acc_sumo.scenario import ScenarioError, load_scenario, sumo_setup

EXAMPLE = SCENARIOS / "byo"
ROUTE = 'route = ["m1", "m2", "m3", "m4"]'


@pytest.fixture()
def byo_dir(tmp_path):
    folder = tmp_path / "scenario"
    folder.mkdir()
    for name in ("highway_ramp.net.xml", "highway_ramp.rou.xml", "highway_ramp.sumocfg"):
        shutil.copy(EXAMPLE / name, folder / name)
    return folder


def _write(folder, sumo: str, extra: str = "", duration: float = 10.0):
    path = folder / "s.toml"
    path.write_text(
        f'title = "byo"\nduration_s = {duration}\n{extra}\n[sumo]\n{sumo}\n'
        f"[ego]\nspeed_mps = 20.0\nset_speed_mps = 25.0\n{ROUTE}\n"
    )
    return path


def _error(path) -> ScenarioError:
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    return caught.value


def _options(folder, *options: str):
    items = ", ".join(f'"{o}"' for o in options)
    return _write(folder, f'config = "highway_ramp.sumocfg"\noptions = [{items}]')


@pytest.mark.parametrize(
    ("options", "index", "words"),
    [
        (("--fcd-output", "{other}/fcd.xml"), 0, "writes a file"),
        (("--tripinfo-output={other}/t.xml",), 0, "writes a file"),
        (("--log", "{other}/log.txt"), 0, "writes a file"),
        (("--message-log", "{other}/m.txt"), 0, "writes a file"),
        (("--save-configuration", "{other}/c.sumocfg"), 0, "writes a file"),
        (("--save-state.times", "5"), 0, "writes a file"),
        (("--output-prefix", "{other}/"), 0, "writes a file"),
        (("--device.ssm.file", "{other}/ssm.xml"), 0, "writes a file"),
        (("--remote-port", "8813"), 0, "port"),
        (("--num-clients", "2"), 0, "port"),
        (("--time-to-teleport", "300", "--no-such-option", "1"), 2, "unknown SUMO option"),
        (("--time-to-teleprt", "300"), 0, "did you mean '--time-to-teleport'"),
        (("--time-to-teleport",), 0, "needs a value"),
        (("--time-to-teleport", "--seed-x"), 0, "needs a value"),
        (("--time-to-teleport", "abc"), 0, "a time"),
        (("--max-num-vehicles", "1.5"), 0, "a whole number"),
        (("300",), 0, "not an option"),
        (("--additional-files", "{other}/add.xml"), 0, "outside"),
    ],
)
def test_a_sumo_option_that_writes_listens_or_is_unknown_is_refused(
    byo_dir, tmp_path, options, index, words
):
    other = tmp_path / "elsewhere"
    other.mkdir()
    (other / "add.xml").write_text("<additional/>")
    error = _error(_options(byo_dir, *(o.format(other=other) for o in options)))
    assert error.key == f"sumo.options[{index}]", str(error)
    assert words in error.message, str(error)
    assert str(error).startswith(str(byo_dir / "s.toml")) and "\n" not in str(error)
    assert sorted(p.name for p in other.iterdir()) == ["add.xml"]


def test_an_option_that_only_reads_or_steers_is_kept(byo_dir):
    path = _options(byo_dir, "--time-to-teleport", "300", "--ignore-route-errors", "--begin=0")
    assert load_scenario(path).sumo.options[0] == "--time-to-teleport"


def _config(folder, body: str, name: str = "c.sumocfg"):
    (folder / name).write_text(
        '<configuration>\n  <input>\n    <net-file value="highway_ramp.net.xml"/>\n'
        '    <route-files value="highway_ramp.rou.xml"/>\n  </input>\n'
        f"{body}\n</configuration>\n"
    )
    return _write(folder, f'config = "{name}"')


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ('<output><fcd-output value="{other}/fcd.xml"/></output>', "fcd-output writes a file"),
        ('<report><log value="{other}/log.txt"/></report>', "log writes a file"),
        ('<output><output-prefix value="{other}/"/></output>', "writes a file"),
        ('<traci_server><remote-port value="8813"/></traci_server>', "port"),
        ('<processing><no-such-thing value="1"/></processing>', "unknown SUMO option"),
    ],
)
def test_a_sumocfg_that_writes_or_listens_is_refused_under_config(byo_dir, tmp_path, body, words):
    other = tmp_path / "elsewhere"
    other.mkdir()
    error = _error(_config(byo_dir, body.format(other=other)))
    assert error.key == "sumo.config" and words in error.message, str(error)
    assert "c.sumocfg" in error.message
    assert list(other.iterdir()) == []


def test_files_outside_the_scenarios_folder_need_the_explicit_flag(byo_dir, tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir()
    shutil.move(byo_dir / "highway_ramp.net.xml", shared / "highway_ramp.net.xml")
    path = _write(
        byo_dir, 'net = "../shared/highway_ramp.net.xml"\nroutes = ["highway_ramp.rou.xml"]'
    )
    error = _error(path)
    assert error.key == "sumo.net" and "outside" in error.message
    assert "--allow-outside-files" in error.message
    with sumo_setup.outside_files_allowed():
        assert load_scenario(path).sumo.net == "../shared/highway_ramp.net.xml"
    assert _error(path).key == "sumo.net"  # the permission ends with the block


def _routes(folder, text: str):
    (folder / "extra.rou.xml").write_text(text)
    return _write(folder, 'config = "highway_ramp.sumocfg"\nroutes = ["extra.rou.xml"]')


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ('<routes><route id="x" edges="m1 zz"/></routes>', "edge 'zz' is not in"),
        ('<routes><trip id="t" depart="0" from="m1" to="nowhere"/></routes>', "'nowhere'"),
        ("this is not xml", "not XML"),
        (
            '<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n'
            "<routes>&x;</routes>",
            "DOCTYPE",
        ),
        (
            '<routes><flow id="f" route="r_main" begin="50" end="10" number="3"/></routes>',
            "begin 50 is after its end 10",
        ),
        (
            '<routes><vType id="v"><param key="device.ssm.file" value="/tmp/x.xml"/></vType>'
            "</routes>",
            "writes a file",
        ),
    ],
)
def test_a_bad_route_file_is_refused_naming_it(byo_dir, text, words):
    error = _error(_routes(byo_dir, text))
    assert error.key == "sumo.routes[0]" and words in error.message, str(error)
    assert "extra.rou.xml" in error.message


def test_an_additional_file_with_a_detector_output_is_refused(byo_dir):
    (byo_dir / "det.add.xml").write_text(
        '<additional><e1Detector id="d" lane="m1_0" pos="10" period="60" file="/tmp/d.xml"/>'
        "</additional>"
    )
    error = _error(_options(byo_dir, "--additional-files", "det.add.xml"))
    assert error.key == "sumo.options[0]" and "det.add.xml" in error.message
    assert "writes a file" in error.message


def test_a_lane_length_that_is_no_number_names_the_lane(byo_dir):
    net = byo_dir / "highway_ramp.net.xml"
    text = net.read_text()
    start = text.index('length="', text.index('<lane id="m1_0"'))
    end = text.index('"', start + 8)
    net.write_text(text[:start] + 'length="abc' + text[end:])
    error = _error(_write(byo_dir, 'net = "highway_ramp.net.xml"'))
    assert error.key == "sumo.net" and "m1_0" in error.message and "'abc'" in error.message


def test_a_malformed_net_of_a_config_is_reported_under_config(byo_dir):
    (byo_dir / "highway_ramp.net.xml").write_text("<net><edge id='a'>")
    error = _error(_write(byo_dir, 'config = "highway_ramp.sumocfg"'))
    assert error.key == "sumo.config" and "highway_ramp.net.xml" in error.message


def test_an_oversized_xml_is_refused(byo_dir, monkeypatch):
    monkeypatch.setattr(sumo_setup, "MAX_XML_BYTES", 1000)
    error = _error(_write(byo_dir, 'config = "highway_ramp.sumocfg"'))
    assert error.key == "sumo.config" and "larger than" in error.message


FLOW = '[[flows]]\nid = "f"\nlanes = [0]\nvehicles_per_hour = 100\nspeed_mps = 20.0\n'


def _highway(tmp_path, extra: str):
    path = tmp_path / "h.toml"
    path.write_text(
        f'title = "h"\nduration_s = 10.0\n[ego]\nspeed_mps = 20.0\nset_speed_mps = 25.0\n{extra}'
    )
    return path


@pytest.mark.parametrize(
    ("extra", "key", "words"),
    [
        (FLOW + "begin_s = 5.0\nend_s = 3.0\n", "flows[0].end_s", "after begin_s"),
        (FLOW + "begin_s = 5.0\nend_s = 5.0\n", "flows[0].end_s", "after begin_s"),
        (FLOW + "begin_s = 12.0\n", "flows[0].begin_s", "after the run ends"),
        (
            '[[faults]]\nkind = "radar_blackout"\nstart_s = 10.0\nduration_s = 1.0\n',
            "faults[0].start_s",
            "after the run ends",
        ),
    ],
)
def test_flow_and_fault_times_outside_the_run_are_refused(tmp_path, extra, key, words):
    error = _error(_highway(tmp_path, extra))
    assert error.key == key and words in error.message, str(error)
