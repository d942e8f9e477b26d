"""Command-line interface: ``acc-sumo`` (also ``python -m acc_sumo``).

One module per command (or per pair of small ones), each with ``add_parser(commands)`` and its
handler; :mod:`acc_sumo.cli.options` defines the shared options and
:mod:`acc_sumo.cli.choices` the choices ``--help`` shows, so that building the parser imports
nothing heavy: each handler imports what it runs.
"""

from __future__ import annotations

import argparse
import sys

from acc_sumo.cli import batch, bench, calibrate, check, compare, figures, paper, run, schema
from acc_sumo.cli.errors import EXIT_BAD_INPUT, UserInputError

__all__ = ["build_parser", "main"]

COMMANDS = (run, bench, figures, compare, paper, calibrate, batch, check, schema)
"""The command modules, in the order ``acc-sumo --help`` lists their commands."""


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("acc-sumo")
    except PackageNotFoundError:
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    """The ``acc-sumo`` argument parser (one sub-command per job)."""
    parser = argparse.ArgumentParser(
        prog="acc-sumo",
        description="ACC co-simulation testbench: SUMO traffic, an electric-vehicle plant and "
        "the hierarchical controllers of Wu et al. (MSSP 2024).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit code."""
    args = build_parser().parse_args(argv)  # --help ends here, before any heavy import
    from acc_sumo.scenario import ScenarioError
    from acc_sumo.traffic.road import NetworkBuildError

    try:
        return args.handler(args)
    except (ScenarioError, UserInputError, NetworkBuildError) as error:
        print(f"acc-sumo: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
