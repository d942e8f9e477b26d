"""``acc-sumo paper``: every figure and table written, claims judged on our numbers."""

from __future__ import annotations

import pytest

from acc_sumo.cli import main
from acc_sumo.studies.paper import claims

FIGURES = [
    "fig3_membership.png",
    "fig4_surfaces.png",
    "fig10_11_fusion.png",
    "fig12_weights.png",
    "paper_fig7/comparison.png",
    "paper_fig8/comparison.png",
    "paper_table3/comparison.png",
]


@pytest.fixture(scope="module")
def paper_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert main(["paper", "--out", str(out), "--quiet"]) == 0
    return out


def test_every_figure_and_table_is_written(paper_dir):
    for name in FIGURES:
        data = (paper_dir / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000, name
    for stem in ("paper_fig7", "paper_fig8", "paper_table3"):
        assert (paper_dir / stem / "comparison.md").read_text().count("|") > 50


def test_report_sets_our_numbers_beside_the_papers(paper_dir):
    report = (paper_dir / "REPORT.md").read_text()
    for heading in (
        "The paper's claims",
        "Fig. 7",
        "Fig. 8",
        "Table 3",
        "Fig. 12",
        "Fig. 10-11",
        "Why not",
    ):
        assert heading in report
    assert "| -5.5 |" in report  # the paper's number stands beside ours
    assert report.count("| yes |") + report.count("| **no** |") >= 9


def test_claims_follow_the_numbers_not_a_script():
    fig7 = {
        "lqr": {"min_gap_m": 8.0, "max_decel_mps2": -4.0},
        "constant": {"min_gap_m": 9.0, "max_decel_mps2": -4.5},
        "dynamic": {"min_gap_m": 10.0, "max_decel_mps2": -5.0},
    }
    verdicts = claims(fig7, {}, {}, {}, {})
    assert [c.holds for c in verdicts[:2]] == [True, True]
    fig7["lqr"]["min_gap_m"] = 12.0
    assert claims(fig7, {}, {}, {}, {})[0].holds is False


def test_paper_without_scenario_files_is_a_clear_error(tmp_path, capsys):
    code = main(["paper", "--out", str(tmp_path / "out"), "--scenarios", str(tmp_path), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "--scenarios" in err and len(err.strip().splitlines()) == 1
