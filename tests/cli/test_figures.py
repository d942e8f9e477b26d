"""``acc-sumo fuzzy-figures``."""

from __future__ import annotations

from acc_sumo.cli import main


def test_fuzzy_figures_command_writes_both_pngs(tmp_path, capsys):
    assert main(["fuzzy-figures", "--out", str(tmp_path)]) == 0
    for name in ("fuzzy_membership.png", "fuzzy_surfaces.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
