"""Figures of ``acc-sumo calibrate`` from a hand-made table (no simulation)."""

from __future__ import annotations

import pandas as pd

from acc_sumo.figures.calibration import plot_metrics_vs_r, plot_score_vs_r

PNG = b"\x89PNG\r\n\x1a\n"


def test_score_and_metric_figures_are_written(tmp_path):
    table = pd.DataFrame(
        {
            "r": [1.0, 0.5, 0.25],
            "score": [0.5, 0.4, float("inf")],  # an infinite score is left out, not drawn
            "a.constant": [1.0, 2.0, 3.0],
            "a.dynamic": [0.5, 1.0, 1.5],
        }
    )
    score = plot_score_vs_r(table["r"], table["score"], 0.5, tmp_path / "score.png")
    panels = [("metric a", ["a.constant", "a.dynamic"], [(2.0,), (1.0, 1.2)])]
    metrics = plot_metrics_vs_r(table, panels, 0.5, tmp_path / "metrics.png")
    assert score.read_bytes()[:8] == PNG and metrics.read_bytes()[:8] == PNG
    # with the claims: the values that lose one are drawn hollow, the axis says which r
    marked = plot_score_vs_r(
        table["r"], table["score"], 1.0, tmp_path / "marked.png", [True, False, False], "r_in"
    )
    assert marked.read_bytes()[:8] == PNG
