"""No file outside ``--out`` changes during a run, whatever a scenario's SUMO options or its
``.sumocfg`` say: ``acc-sumo run`` refuses it with one line and exit code 2, and a set-up that
only reads is run by real SUMO as before."""

from __future__ import annotations

import shutil

from shipped_runs import SCENARIOS

from acc_sumo.cli import main

EXAMPLE = SCENARIOS / "byo"


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _setup(tmp_path, sumo: str, config_body: str = ""):
    folder = tmp_path / "scenario"
    folder.mkdir()
    for name in ("highway_ramp.net.xml", "highway_ramp.rou.xml"):
        shutil.copy(EXAMPLE / name, folder / name)
    (folder / "c.sumocfg").write_text(
        "<configuration><input>"
        '<net-file value="highway_ramp.net.xml"/><route-files value="highway_ramp.rou.xml"/>'
        f"</input>{config_body}</configuration>"
    )
    path = folder / "s.toml"
    path.write_text(
        f'title = "byo"\nduration_s = 2.0\n[sumo]\nconfig = "c.sumocfg"\n{sumo}\n'
        '[ego]\nspeed_mps = 20.0\nset_speed_mps = 25.0\nroute = ["m1", "m2", "m3", "m4"]\n'
        "depart_pos_m = 20.0\n"
    )
    return path


def test_options_and_a_config_naming_files_elsewhere_change_nothing_there(tmp_path, capsys):
    victim = tmp_path / "home"
    victim.mkdir()
    for name in ("fcd.xml", "log.txt", "trips.xml", "saved.sumocfg"):
        (victim / name).write_text("the user's own file\n")
    before = _snapshot(victim)
    cases = [
        f'options = ["--fcd-output", "{victim}/fcd.xml"]',
        f'options = ["--log", "{victim}/log.txt"]',
        f'options = ["--save-configuration", "{victim}/saved.sumocfg"]',
        f'options = ["--output-prefix", "{victim}/"]',
        'options = ["--remote-port", "8813"]',
    ]
    for i, sumo in enumerate(cases):
        case = tmp_path / f"case{i}"
        case.mkdir()
        path = _setup(case, sumo)
        assert main(["run", str(path), "--out", str(case / "out")]) == 2, sumo
        err = capsys.readouterr().err
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
        assert "sumo.options[0]" in err, err
    case = tmp_path / "config"
    case.mkdir()
    body = f'<output><tripinfo-output value="{victim}/trips.xml"/></output>'
    path = _setup(case, "", body)
    assert main(["run", str(path), "--out", str(case / "out")]) == 2
    err = capsys.readouterr().err
    assert "sumo.config" in err and "tripinfo-output" in err and "Traceback" not in err
    assert _snapshot(victim) == before


def test_a_set_up_that_only_reads_runs_and_keeps_the_error_log_in_the_run_folder(tmp_path):
    path = _setup(tmp_path, 'options = ["--time-to-teleport", "300"]')
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    assert (out / "trace.parquet").is_file()
    assert sorted(p.name for p in (tmp_path / "scenario").iterdir()) == [
        "c.sumocfg",
        "highway_ramp.net.xml",
        "highway_ramp.rou.xml",
        "s.toml",
    ]


def test_a_set_up_changed_after_the_load_is_checked_again_before_sumo_starts(tmp_path):
    import pytest

    from acc_sumo.scenario import ScenarioError, load_scenario
    from acc_sumo.traffic import byo

    path = _setup(tmp_path, "")
    scenario = load_scenario(path)
    config = tmp_path / "scenario" / "c.sumocfg"
    text = config.read_text().replace(
        "</configuration>",
        f'<output><fcd-output value="{tmp_path}/x.xml"/></output></configuration>',
    )
    config.write_text(text)
    with pytest.raises(ScenarioError) as caught:
        byo.setup_files(scenario)
    assert caught.value.key == "sumo.config" and "fcd-output writes a file" in caught.value.message
