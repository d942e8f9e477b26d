"""sumo-gui on a bring-your-own set-up: the ego (red) and the fused target (cyan) highlighted.
Needs Xvfb (CI installs it); skipped without it."""

from __future__ import annotations

import matplotlib.image
from shipped_runs import SCENARIOS

from acc_sumo.cli import main


def test_the_gui_highlights_the_ego_and_the_fused_target(display, tmp_path):
    """6 s into the example, in the paper profile, the ego follows a car about 50 m ahead: both
    are highlighted (in production the set-speed cap keeps that car 95 m ahead, off the view)."""
    scenario = tmp_path / "byo.toml"
    text = (SCENARIOS / "byo/highway_ramp.toml").read_text()
    config = SCENARIOS / "byo/highway_ramp.sumocfg"
    text = text.replace('config = "highway_ramp.sumocfg"', f'config = "{config}"')
    scenario.write_text(text.replace("duration_s = 80.0", "duration_s = 6.5"))
    shot = tmp_path / "shot.png"
    argv = ["run", str(scenario), "--quiet", "--out", str(tmp_path / "out"), "--gui"]
    argv += ["--allow-outside-files", "--profile", "paper"]  # the shipped network, read in place
    assert main([*argv, "--screenshot", str(shot), "--screenshot-at", "6"]) == 0
    image = matplotlib.image.imread(shot)[..., :3]
    red = ((image[..., 0] > 0.8) & (image[..., 1] < 0.3) & (image[..., 2] < 0.3)).sum()
    cyan = ((image[..., 0] < 0.2) & (image[..., 1] > 0.6) & (image[..., 2] > 0.8)).sum()
    assert red > 20 and cyan > 20
