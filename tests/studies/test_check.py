"""The maneuver suite: criteria judged on real SUMO runs, a pass/fail table, exit code 1."""

from __future__ import annotations

import shutil

import pandas as pd
import pytest
from shipped_runs import SCENARIOS

from acc_sumo.cli import main
from acc_sumo.scenario import ScenarioError, load_scenario, parse_scenario
from acc_sumo.studies.check import PASS, judge, load_suite

SUITE = SCENARIOS / "maneuvers"


def _criteria(**values):
    data = {"title": "t", "duration_s": 1.0, "ego": {"speed_mps": 1.0, "set_speed_mps": 1.0}}
    return parse_scenario({**data, "criteria": {"protocol": "p", **values}}).criteria


def test_judge_reads_each_criterion_from_its_metric():
    criteria = _criteria(min_gap_m=2.0, final_speed_mps=[0.0, 0.5], min_accel_mps2=-6.0)
    metrics = {"collision": False, "min_gap_m": 1.5, "final_speed_mps": 0.2, "max_decel_mps2": -7}
    verdicts = {v.criterion: v for v in judge(criteria, metrics)}
    assert set(verdicts) == {"no_collision", "min_gap_m", "final_speed_mps", "min_accel_mps2"}
    assert verdicts["no_collision"].passed and verdicts["final_speed_mps"].passed
    assert not verdicts["min_gap_m"].passed and "1.5" in verdicts["min_gap_m"].text
    assert not verdicts["min_accel_mps2"].passed


def test_a_collision_fails_and_a_run_without_a_closing_target_passes_min_ttc():
    criteria = _criteria(min_ttc_s=1.0)
    verdicts = {v.criterion: v for v in judge(criteria, {"collision": True, "min_ttc_s": None})}
    assert not verdicts["no_collision"].passed and verdicts["min_ttc_s"].passed


def test_every_shipped_maneuver_names_its_protocol_and_criteria():
    maneuvers = load_suite(SUITE)
    assert len(maneuvers) >= 20
    protocols = {scenario.criteria.protocol for _path, scenario in maneuvers}
    assert any("openpilot" in p for p in protocols)
    assert any("CCRs" in p for p in protocols) and any("CCRm" in p for p in protocols)
    assert any("CCRb" in p for p in protocols) and any("Assisted Driving" in p for p in protocols)


def test_a_suite_file_without_criteria_is_refused(tmp_path):
    shutil.copy(SCENARIOS / "cut_in/paper_fig7.toml", tmp_path / "fig7.toml")
    with pytest.raises(ScenarioError, match="criteria"):
        load_suite(tmp_path)


def test_check_runs_a_suite_writes_the_table_and_fails_on_a_failing_case(tmp_path, capsys):
    suite = tmp_path / "suite"
    suite.mkdir()
    shutil.copy(SUITE / "openpilot_approach_stopped_20mps_90m.toml", suite)
    impossible = (
        (SUITE / "ncap_ccrs_30kmh.toml").read_text().replace("min_gap_m = 2.0", "min_gap_m = 50.0")
    )
    (suite / "impossible.toml").write_text(impossible)
    out = tmp_path / "out"
    argv = ["check", str(suite), "--controllers", "dynamic", "--sensors", "ideal"]
    code = main([*argv, "--out", str(out), "--workers", "1", "--quiet"])
    assert code == 1
    printed = capsys.readouterr().out
    assert "impossible" in printed and "FAIL: min_gap_m" in printed
    assert "1 of 2 cases pass" in printed
    table = pd.read_csv(out / "check.csv")
    assert set(table["maneuver"]) == {"impossible", "openpilot_approach_stopped_20mps_90m"}
    approach = table[table["maneuver"] == "openpilot_approach_stopped_20mps_90m"]
    assert approach["passed"].all()
    markdown = (out / "check.md").read_text()
    assert markdown.splitlines()[0] == "| maneuver | protocol | profile | dynamic |"
    assert f"| {PASS} |" in markdown


def test_the_approach_maneuver_stops_the_ego_behind_the_stopped_car():
    scenario = load_scenario(SUITE / "openpilot_approach_stopped_25mps_120m.toml")
    assert scenario.vehicles[0].speed_mps == 0.0 and scenario.vehicles[0].gap_m == 120.0
    assert scenario.criteria.final_speed_mps == (0.0, 0.5)


def test_check_with_aeb_reports_each_maneuver_without_and_with_it(tmp_path, capsys):
    suite = tmp_path / "suite"
    suite.mkdir()
    shutil.copy(SUITE / "ncap_ccrs_30kmh.toml", suite)
    out = tmp_path / "out"
    argv = ["check", str(suite), "--controllers", "lqr", "--sensors", "ideal", "--aeb"]
    assert main([*argv, "--authority", "production", "--out", str(out), "--quiet"]) in (0, 1)
    header = (out / "check.md").read_text().splitlines()[0]
    assert header == "| maneuver | protocol | profile | lqr | lqr+aeb |"
    rows = pd.read_parquet(out / "batch" / "results.parquet")
    assert sorted(rows["param.column"]) == ["lqr", "lqr+aeb"]
    again = main([*argv, "--out", str(out), "--quiet"])  # its own folder: run afresh
    assert again in (0, 1)


SHORT_MANEUVER = """\
title = "Short approach"
duration_s = 3.0
[ego]
speed_mps = 15.0
set_speed_mps = 20.0
[[vehicles]]
id = "lead"
lane = 0
gap_m = 40.0
speed_mps = 10.0
[criteria]
protocol = "test"
"""
"""A 3 s maneuver of the suite format: the ego closes in on a slower car."""


def test_check_prints_and_records_each_maneuvers_profile(tmp_path, capsys):
    """Without ``--profile`` each maneuver runs in its file's profile, else ``production``; with
    it every maneuver runs in that one. The table header says which, ``check.md`` and
    ``check.csv`` carry it per maneuver, the batch rows (the runs' metrics) agree."""
    suite = tmp_path / "suite"
    suite.mkdir()
    (suite / "free.toml").write_text(SHORT_MANEUVER)
    pinned = SHORT_MANEUVER.replace("[criteria]", '[safety]\nprofile = "paper"\n[criteria]')
    pinned = pinned.replace("Short approach", "Short approach, paper")
    (suite / "pinned.toml").write_text(pinned)
    argv = ["check", str(suite), "--controllers", "lqr", "--sensors", "ideal", "--quiet"]
    expected = {
        (): ("profiles: production (1 maneuver), paper (1 maneuver)", "production", "paper"),
        ("--profile", "paper"): ("profile: paper", "paper", "paper"),
    }
    for option, (header, free, paper) in expected.items():
        out = tmp_path / f"out{len(option)}"
        assert main([*argv, *option, "--out", str(out)]) == 0
        assert capsys.readouterr().out.splitlines()[0] == header
        table = pd.read_csv(out / "check.csv").groupby("maneuver")["profile"].agg(set)
        assert table.to_dict() == {"free": {free}, "pinned": {paper}}
        markdown = (out / "check.md").read_text()
        assert f"| `free` | test | {free} | pass |" in markdown
        rows = pd.read_parquet(out / "batch" / "results.parquet")
        assert sorted(rows["profile"]) == sorted([free, paper])


KNOWN_FAILURES = {
    "production": set(),
    "paper": {("ncap_ad_stationary_130kmh", "constant", "min_gap_m")},
}
"""Per profile, the MPC cases known to miss a criterion without a collision. In the paper
profile the constant-weight MPC stops 1.47 m behind the stationary car at 130 km/h, short of
the 2 m criterion: the cost of the calibrated relaxation (see docs/decisions.md, "Calibrated
relaxation coefficient r = 0.25"), with its demand capped at the vehicle's capability. Listed
so that any other failure, or this one disappearing, fails the test."""


@pytest.mark.slow
@pytest.mark.parametrize("profile", ["production", "paper"])
def test_the_mpcs_pass_every_shipped_maneuver_on_default_sensors(tmp_path, profile):
    """The whole suite: both MPCs pass every maneuver with the default highway fusion, except
    :data:`KNOWN_FAILURES`, and none collides. The LQR's failures (a braking lead) are its
    steady-state error and are not asserted here."""
    out = tmp_path / "check"
    argv = ["check", str(SUITE), "--controllers", "constant,dynamic", "--out", str(out)]
    code = main([*argv, "--profile", profile, "--quiet"])
    table = pd.read_csv(out / "check.csv")
    failed = table[~table["passed"]]
    found = set(zip(failed["maneuver"], failed["controller"], failed["criterion"], strict=True))
    expected = KNOWN_FAILURES[profile]
    assert found == expected, failed[["maneuver", "controller", "criterion", "value"]]
    collided = table[(table["criterion"] == "no_collision") & ~table["passed"]]
    assert collided.empty
    assert code == (1 if expected else 0)
