"""``acc-sumo`` itself: ``--help`` and ``--version``."""

from __future__ import annotations

import pytest

from acc_sumo.cli import main


@pytest.mark.parametrize("argv", [["--help"], ["run", "--help"]], ids=["top", "run"])
def test_help_explains_itself(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert "usage: acc-sumo" in text
    assert ("--controller" in text) if argv[0] == "run" else ("run" in text)


def test_version_is_printed(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.startswith("acc-sumo ")
