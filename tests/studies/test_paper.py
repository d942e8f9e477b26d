"""``acc-sumo paper``: every figure and table written, claims judged on our numbers.

The tests on the written folder share one run of the whole command (about a minute): they are
marked slow; the others write the report from hand-made numbers."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest
from test_repository_text import missing_documents

from acc_sumo.cli import main
from acc_sumo.metrics import PAPER_TABLE3_KEYS
from acc_sumo.studies.paper.claims import CLAIMS, judge, shown
from acc_sumo.studies.paper.reference import (
    CONTROLLERS,
    FIG12_ROWS,
    FUSION_SOURCES,
    PAPER_FIG7,
    PAPER_FIG8,
    PAPER_TABLE3,
    TABLE3,
)
from acc_sumo.studies.paper.report import write_report
from acc_sumo.studies.paper.run import PaperRuns
from acc_sumo.studies.paper.why_not import why_not

FIGURES = [
    "fig3_membership.png",
    "fig4_surfaces.png",
    "fig10_11_fusion.png",
    "fig12_weights.png",
    "lower_step_response.png",
    "paper_fig7/comparison.png",
    "paper_fig8/comparison.png",
    "paper_table3/comparison.png",
]
CASE_TABLES = {
    "paper_fig7": ("Fig. 7", PAPER_FIG7),
    "paper_fig8": ("Fig. 8", PAPER_FIG8),
    "paper_table3": ("Table 3", TABLE3.paper),
}
"""Each comparison's folder: its heading in the report, and the paper's numbers set beside
ours there."""


def markdown_tables(text: str) -> dict[str, tuple[list[str], list[list[str]]]]:
    """Each Markdown table of ``text`` under the heading before it: (header cells, rows)."""
    tables: dict[str, tuple[list[str], list[list[str]]]] = {}
    heading, lines = "", text.splitlines()
    for number, line in enumerate(lines):
        if line.startswith("#"):
            heading = line.lstrip("#").strip()
        if line.startswith("|") and not lines[number - 1].startswith("|"):
            block = []
            for row in lines[number:]:
                if not row.startswith("|"):
                    break
                block.append([cell.strip() for cell in row.strip().strip("|").split("|")])
            assert set("".join(block[1])) <= set("-:"), f"no rule under the header of {heading}"
            tables[heading] = (block[0], block[2:])
    return tables


def table_under(tables: dict, prefix: str) -> tuple[list[str], list[list[str]]]:
    (name,) = [name for name in tables if name.startswith(prefix)]
    return tables[name]


def read_json(path) -> dict:
    return json.loads(path.read_text())


USER_FILES = {"summary.csv": "a user's own table\n", "notes.md": "my notes\n"}
"""Files a user keeps in the folder: ``paper --force`` writes beside them, never over them."""


@pytest.fixture(scope="module")
def paper_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    for name, text in USER_FILES.items():
        (out / name).write_text(text)
    assert main(["paper", "--out", str(out), "--quiet", "--force"]) == 0
    return out


@pytest.mark.slow
def test_a_users_files_are_kept(paper_dir):
    for name, text in USER_FILES.items():
        assert (paper_dir / name).read_text() == text, name


@pytest.mark.slow
def test_written_files_hold_no_absolute_path_and_cite_no_missing_file(paper_dir):
    for path in paper_dir.rglob("*"):
        if path.suffix in (".json", ".md", ".csv", ".toml"):
            text = path.read_text()
            assert str(paper_dir) not in text and str(Path.cwd()) not in text, path
            assert not missing_documents(text), (path, missing_documents(text))
    metrics = read_json(paper_dir / "paper_fig7" / "lqr" / "metrics.json")
    assert metrics["scenario_file"] == "scenarios/cut_in/paper_fig7.toml"


@pytest.fixture(scope="module")
def report_tables(paper_dir):
    return markdown_tables((paper_dir / "REPORT.md").read_text())


@pytest.mark.slow
def test_every_figure_is_a_png(paper_dir):
    for name in FIGURES:
        assert (paper_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


@pytest.mark.slow
@pytest.mark.parametrize("stem", list(CASE_TABLES))
def test_each_comparison_table_has_a_row_per_metric_and_a_column_per_controller(paper_dir, stem):
    tables = markdown_tables((paper_dir / stem / "comparison.md").read_text())
    ((header, rows),) = tables.values()
    assert header == ["metric", "label", "unit", "better", *CONTROLLERS]
    by_metric = {row[0].strip("`"): row for row in rows}
    assert set(CASE_TABLES[stem][1]) <= set(by_metric)
    for controller in CONTROLLERS:
        gap = read_json(paper_dir / stem / controller / "metrics.json")["min_gap_m"]
        cell = by_metric["min_gap_m"][header.index(controller)]
        assert cell.strip("*") == f"{gap:.3f}", (stem, controller)


@pytest.mark.slow
def test_claims_table_has_a_row_per_claim(report_tables, paper_dir):
    header, rows = table_under(report_tables, "The paper's claims")
    assert header == [
        "case",
        "claim",
        "reproduced",
        "margin",
        "seeds holding",
        "with r = -/+1",
        "with *-fit",
        "the paper's numbers",
        "our numbers",
    ]
    assert [row[:2] for row in rows] == [[claim.case, claim.text] for claim in CLAIMS]
    assert all(row[2] in ("yes", "**no**") for row in rows)
    gaps = {c: read_json(paper_dir / "paper_fig7" / c / "metrics.json") for c in CONTROLLERS}
    first = rows[0]  # Fig. 7: dynamic MPC keeps the largest minimum gap
    assert first[7] == "min gap: lqr 8.2, constant 8.4, dynamic 10.4 m"
    assert (
        first[8]
        == "min gap: " + ", ".join(f"{c} {shown(gaps[c]['min_gap_m'])}" for c in CONTROLLERS) + " m"
    )
    holds = max(gaps, key=lambda c: gaps[c]["min_gap_m"]) == "dynamic"
    assert first[2] == ("yes" if holds else "**no**")
    margin = gaps["dynamic"]["min_gap_m"] - max(gaps[c]["min_gap_m"] for c in ("lqr", "constant"))
    assert first[3].startswith(f"{margin:+.3g} m (")  # the margin, positive when it holds
    assert first[4] == "-"  # ideal sensing: no seeds to count
    # the variants' columns are judged on their own runs (the LQR's shared)
    for column, name in ((5, "literal"), (6, "fit")):
        fig7 = read_json(paper_dir / f"{name}_metrics.json")["fig7"]
        best = max(fig7, key=lambda c: fig7[c]["min_gap_m"])
        assert first[column].startswith("yes (" if best == "dynamic" else "**no** ("), first
        assert fig7["lqr"] == gaps["lqr"]
    for row, claim in zip(rows, CLAIMS, strict=True):
        if claim.runs in ("table3", "fig12", "fusion"):
            assert re.fullmatch(r"\d+ of 10", row[4]), row
            if row[2] == "yes":
                assert not row[4].startswith("0 of"), row  # seed 1 holds
    report = (paper_dir / "REPORT.md").read_text()
    reproduced = sum(row[2] == "yes" for row in rows)
    assert f"{reproduced} of {len(CLAIMS)} claims reproduced" in report


@pytest.mark.slow
@pytest.mark.parametrize("stem", list(CASE_TABLES))
def test_case_tables_set_our_numbers_beside_the_papers(report_tables, paper_dir, stem):
    heading, paper = CASE_TABLES[stem]
    header, rows = table_under(report_tables, heading)
    assert header == ["metric"] + [f"{who} {c}" for c in CONTROLLERS for who in ("paper", "ours")]
    measured = ["max_abs_jerk_meas_mps3", "average_abs_jerk_meas_mps3"]  # the IMU's jerk
    keys = [*PAPER_TABLE3_KEYS, *measured] if stem == "paper_table3" else list(paper)
    assert [row[0].strip("`") for row in rows] == keys
    ours = {c: read_json(paper_dir / stem / c / "metrics.json") for c in CONTROLLERS}
    for row in rows:
        key = row[0].strip("`")
        cells = dict(zip(header, row, strict=True))
        for c in CONTROLLERS:
            assert cells[f"paper {c}"] == shown(paper[key][c]), (key, c)
            assert cells[f"ours {c}"] == shown(ours[c].get(key)), (key, c)


@pytest.mark.slow
def test_fig12_and_fusion_tables(report_tables, paper_dir):
    header, rows = table_under(report_tables, "Fig. 12")
    assert header == ["metric", "[10,10,10]", "[10,10,25]"]
    fig12 = read_json(paper_dir / "fig12_metrics.json")
    assert rows == [
        [f"`{k}`", shown(fig12["[10,10,10]"][k]), shown(fig12["[10,10,25]"][k])] for k in FIG12_ROWS
    ]
    header, rows = table_under(report_tables, "Fig. 10-11")
    assert header == ["source", "longitudinal RMSE m", "lateral RMSE m", "lost fraction"]
    fusion = read_json(paper_dir / "person_crossing" / "metrics.json")
    assert [row[0] for row in rows] == list(FUSION_SOURCES)
    assert rows[-1][1:] == [
        shown(fusion[f"fused_{m}"]) for m in ("long_rmse_m", "lat_rmse_m", "lost_fraction")
    ]


@pytest.mark.slow
def test_why_not_states_numbers_of_the_runs(paper_dir):
    report = (paper_dir / "REPORT.md").read_text()
    why = report.split("## Why not", 1)[1]
    assert why.strip(), "no explanation although claims fail"
    times = [
        read_json(paper_dir / "paper_table3" / c / "metrics.json")["driving_time_s"]
        for c in CONTROLLERS
    ]
    paper = PAPER_TABLE3["driving_time_s"].values()
    if all(ours > printed for ours, printed in zip(times, paper, strict=True)):
        span = f"({shown(min(times))}-{shown(max(times))} s against 7.64-9.62 s)"
        assert span in why


def verdicts_on(**numbers):
    """Every claim judged on ``numbers`` (case key -> run name -> metrics, fusion: metrics)."""
    return [judge(claim, numbers) for claim in CLAIMS]


def test_claims_follow_the_numbers_not_a_script():
    fig7 = {
        "lqr": {"min_gap_m": 8.0, "max_decel_mps2": -4.0},
        "constant": {"min_gap_m": 9.0, "max_decel_mps2": -4.5},
        "dynamic": {"min_gap_m": 10.0, "max_decel_mps2": -5.0},
    }
    verdicts = verdicts_on(fig7=fig7)
    assert len(verdicts) == len(CLAIMS)
    assert [c.holds for c in verdicts[:2]] == [True, True]
    assert verdicts[0].evidence == "min gap: lqr 8, constant 9, dynamic 10 m"
    fig7["lqr"]["min_gap_m"] = 12.0
    assert verdicts_on(fig7=fig7)[0].holds is False
    fig7["lqr"]["min_gap_m"] = 10.0  # a tie is not "the largest"
    assert verdicts_on(fig7=fig7)[0].holds is False
    assert verdicts[2].holds is False and verdicts[2].evidence.endswith("no values m/s^2")


def test_fusion_claim_needs_all_three_checks():
    fusion = {
        "fused_lat_rmse_m": 0.1,
        "radar_lat_rmse_m": 0.3,
        "fused_long_rmse_m": 0.3,
        "camera_long_rmse_m": 1.3,
        "fused_lost_fraction": 0.0,
        "radar_raw_lost_fraction": 0.1,
        "camera_raw_lost_fraction": 0.02,
    }
    assert verdicts_on(fusion=fusion)[-1].holds is True
    fusion["fused_lost_fraction"] = 0.05  # more lost frames than the raw camera
    verdict = verdicts_on(fusion=fusion)[-1]
    assert verdict.holds is False
    assert verdict.evidence.endswith("lost fraction: fused 0.05, radar_raw 0.1, camera_raw 0.02")


TABLE3_RUNS = {
    "lqr": {
        "driving_time_s": 14.1,
        "max_abs_jerk_mps3": 2.8,
        "average_abs_jerk_mps3": 0.29,
        "min_gap_m": 3.74,
    },
    "constant": {
        "driving_time_s": 9.75,
        "max_abs_jerk_mps3": 8.7,
        "average_abs_jerk_mps3": 1.47,
        "min_gap_m": 4.03,
    },
    "dynamic": {
        "driving_time_s": 9.7,
        "max_abs_jerk_mps3": 3.8,
        "average_abs_jerk_mps3": 0.78,
        "min_gap_m": 3.88,
    },
}
"""Table 3 numbers like ours: slower than the paper, LQR smoothest, the constant MPC closest."""


def test_why_not_bullets_are_computed_and_dropped_with_their_premise():
    runs = PaperRuns(numbers={"table3": copy.deepcopy(TABLE3_RUNS)})
    bullets = "\n".join(why_not(runs))
    assert "(9.7-14.1 s against 7.64-9.62 s)" in bullets
    assert "the ranking (LQR slowest) is the paper's" in bullets
    assert "max jerk 3.8 against 8.7, mean 0.78 against 1.47 m/s^3" in bullets
    assert "All three stop within 0.26 m of the standstill distance l = 4 m" in bullets
    assert "Magnitudes" not in bullets  # no Fig. 8 runs: nothing to compare with the paper

    faster = copy.deepcopy(TABLE3_RUNS)
    faster["dynamic"]["driving_time_s"] = 7.0  # below the paper's 7.92 s
    faster["dynamic"]["min_gap_m"] = 4.5  # the paper's dynamic margin appears
    faster["constant"]["max_abs_jerk_mps3"] = 1.0  # the constant MPC has the lowest peak jerk
    bullets = "\n".join(why_not(PaperRuns(numbers={"table3": faster})))
    assert "Driving time" not in bullets
    assert "Table 3 distance" not in bullets
    assert "Table 3 jerk" not in bullets


def test_report_from_given_runs_has_every_section(tmp_path):
    report = write_report(tmp_path, PaperRuns(numbers={"table3": TABLE3_RUNS}), tmp_path)
    text = report.read_text()
    tables = markdown_tables(text)
    _, claim_rows = table_under(tables, "The paper's claims")
    assert len(claim_rows) == len(CLAIMS)
    _, fig7_rows = table_under(tables, "Fig. 7")
    assert fig7_rows[0] == ["`max_decel_mps2`", "-4.4", "-", "-4", "-", "-5.5", "-"]
    assert re.search(r"^0 of 10 claims reproduced", text, re.MULTILINE)


def test_paper_without_scenario_files_is_a_clear_error(tmp_path, capsys):
    code = main(["paper", "--out", str(tmp_path / "out"), "--scenarios", str(tmp_path), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "--scenarios" in err and len(err.strip().splitlines()) == 1
