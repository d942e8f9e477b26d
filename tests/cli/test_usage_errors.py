"""A usage error is one line naming the command and the problem, exit code 2; the usage block
stays on ``--help``, which also lists the exit codes."""

from __future__ import annotations

import pytest

from acc_sumo.cli import build_parser, main


def _commands() -> list[str]:
    return sorted(build_parser()._subparsers._group_actions[0].choices)


@pytest.mark.parametrize("command", _commands())
def test_an_unknown_option_is_one_line_in_every_command(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--no-such-option"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"acc-sumo {command}: error: "), lines[0]
    assert "usage:" not in err
    assert f"(see acc-sumo {command} --help)" in lines[0]


@pytest.mark.parametrize(
    ("argv", "prefix", "fragment"),
    [
        ([], "acc-sumo: error: ", "COMMAND"),
        (["frobnicate"], "acc-sumo: error: ", "invalid choice: 'frobnicate'"),
        (["run"], "acc-sumo run: error: ", "scenario"),
        (["run", "s.toml", "--controller", "pid"], "acc-sumo run: error: ", "--controller"),
        (["check", "--workers", "0"], "acc-sumo check: error: ", "whole number >= 1"),
    ],
    ids=["no-command", "unknown-command", "missing-argument", "bad-choice", "bad-value"],
)
def test_usage_errors_name_what_is_wrong_in_one_line(argv, prefix, fragment, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(prefix) and fragment in err, err


@pytest.mark.parametrize("argv", [["--help"], ["run", "--help"], ["check", "--help"]])
def test_help_still_shows_the_usage_and_the_exit_codes(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 0
    out = " ".join(capsys.readouterr().out.split())
    assert out.startswith("usage: acc-sumo")
    assert "Exit codes:" in out and "74 an output file could not be written" in out
