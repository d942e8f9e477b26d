"""sumo-gui smoke test: a run watched through TraCI writes its screenshots.

Needs an X server: the test starts Xvfb (CI installs it, `.ci/run`); without it the test is
skipped and says so.
"""

from __future__ import annotations

import matplotlib.image
from shipped_runs import SCENARIOS

from acc_sumo.cli import main


def test_a_gui_run_writes_screenshots_of_the_road_and_the_highlighted_ego(display, tmp_path):
    out = tmp_path / "gui"
    argv = ["run", str(SCENARIOS / "cut_in/paper_fig7.toml"), "--sensors", "ideal", "--quiet"]
    shot = tmp_path / "shot.png"
    argv += ["--gui", "--screenshot", str(shot), "--screenshot-at", "6,8.5", "--out", str(out)]
    assert main(argv) == 0
    for name in ("shot_t6.png", "shot_t8.5.png"):
        image = matplotlib.image.imread(tmp_path / name)[..., :3]
        assert image.shape[1] == 1280
        road = (image.max(axis=2) < 0.15).mean()  # the black road surface
        red = ((image[..., 0] > 0.8) & (image[..., 1] < 0.3) & (image[..., 2] < 0.3)).sum()
        assert road > 0.01 and red > 20  # the road, and the ego's red highlight


def test_a_screenshot_without_the_gui_is_refused(tmp_path, capsys):
    argv = ["run", str(SCENARIOS / "cut_in/paper_fig7.toml"), "--out", str(tmp_path / "o")]
    assert main([*argv, "--screenshot", str(tmp_path / "x.png")]) == 2
    assert "--screenshot needs --gui" in capsys.readouterr().err
