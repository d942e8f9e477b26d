"""The shared options: one definition, so one help text and one check, in every command."""

from __future__ import annotations

import argparse

import pytest

from acc_sumo.cli import build_parser, main

SHARED = (
    "--force",
    "--sensors",
    "--solver",
    "--workers",
    "--controllers",
    "--scenarios",
    "--authority",
    "--aeb",
    "--profile",
)


def _commands() -> dict[str, argparse.ArgumentParser]:
    return dict(build_parser()._subparsers._group_actions[0].choices)


def _option(parser: argparse.ArgumentParser, flag: str) -> argparse.Action | None:
    return next((a for a in parser._actions if flag in a.option_strings), None)


@pytest.mark.parametrize("flag", SHARED)
def test_a_shared_option_reads_the_same_in_every_command(flag):
    actions = {name: _option(p, flag) for name, p in _commands().items()}
    found = {name: a for name, a in actions.items() if a is not None}
    assert len(found) >= 2, f"{flag} is in {sorted(found)} only"
    described = {(a.help, a.type, a.default, tuple(a.choices or ())) for a in found.values()}
    assert len(described) == 1, f"{flag}: {described}"


@pytest.mark.parametrize("command", ["run", "compare", "check", "batch"])
def test_profile_is_an_option_of_every_command_that_runs_a_scenario(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--help"])
    assert exit_info.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--profile {paper,production}" in text
    assert "else 'production'" in text


def test_force_is_in_every_command_that_writes_a_folder():
    with_out = {name for name, p in _commands().items() if _option(p, "--out")}
    with_force = {name for name, p in _commands().items() if _option(p, "--force")}
    assert with_force == with_out


@pytest.mark.parametrize("command", ["check", "calibrate", "batch"])
def test_workers_below_one_is_refused_before_anything_runs(command, tmp_path, capsys):
    argv = {"check": [], "calibrate": [], "batch": ["sweep.toml"]}[command]
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exit_info:
        main([command, *argv, "--out", str(out), "--workers", "0"])
    assert exit_info.value.code == 2
    assert "--workers" in capsys.readouterr().err
    assert not out.exists()


def test_an_unknown_controller_in_the_list_is_one_line(capsys):
    assert main(["check", "--controllers", "lqr,pid", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pid" in err and "choose from lqr," in err
