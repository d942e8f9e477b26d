"""SUMO's own outputs and SUMO's warnings reach the user."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from shipped_runs import SCENARIOS

from acc_sumo.cli import main

RAM = """\
title = "ram a parked car"
duration_s = 10.0
[ego]
speed_mps = 25.0
set_speed_mps = 25.0
[[vehicles]]
id = "parked"
lane = 0
gap_m = 10.0
speed_mps = 0.0
"""


def test_run_writes_the_sumo_outputs_asked_for(tmp_path):
    out = tmp_path / "out"
    scenario = SCENARIOS / "cut_in/paper_fig7.toml"
    argv = ["run", str(scenario), "--sensors", "ideal", "--out", str(out), "--quiet"]
    assert main([*argv, "--sumo-output", "fcd,tripinfo,collisions"]) == 0
    roots = {k: ET.parse(out / f"sumo_{k}.xml").getroot().tag for k in ("fcd", "tripinfo")}
    assert roots == {"fcd": "fcd-export", "tripinfo": "tripinfos"}
    timesteps = ET.parse(out / "sumo_fcd.xml").getroot().findall("timestep")
    assert len(timesteps) > 300
    assert {v.get("id") for v in timesteps[10].findall("vehicle")} >= {"ego", "cutin"}
    assert ET.parse(out / "sumo_collisions.xml").getroot().tag == "collisions"


def test_an_unknown_sumo_output_is_one_line(tmp_path, capsys):
    scenario = SCENARIOS / "cut_in/paper_fig7.toml"
    try:
        main(["run", str(scenario), "--out", str(tmp_path / "o"), "--sumo-output", "fcd,gps"])
    except SystemExit as error:
        assert error.code == 2
    assert "unknown SUMO output gps" in capsys.readouterr().err


def test_sumo_warnings_are_logged_and_shown(tmp_path, capsys):
    scenario = tmp_path / "ram.toml"
    scenario.write_text(RAM)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--sensors", "ideal", "--out", str(out), "--quiet"]) == 0
    log = (out / "sumo.log").read_text()
    assert "collision" in log.lower()
    err = capsys.readouterr().err
    assert "SUMO: Warning:" in err
    assert '"sumo_warnings": ' in (out / "metrics.json").read_text()
