"""``acc-sumo paper``: regenerate every figure and table of the paper, and REPORT.md."""

from __future__ import annotations

import argparse
from pathlib import Path

from acc_sumo.cli.errors import UserInputError
from acc_sumo.cli.options import (
    add_force,
    add_out,
    add_quiet,
    add_scenario_folder,
    prepare_out_dir,
)


def add_parser(commands: argparse._SubParsersAction) -> None:
    paper = commands.add_parser(
        "paper",
        help="regenerate every figure and table of the paper, and REPORT.md",
        description="Run the paper's cases (Fig. 3-4, 7, 8, 10-11, 12, 13 and Table 3) and "
        "write their figures, comparison tables and a REPORT.md that sets our numbers beside "
        "the paper's and judges each of its claims.",
    )
    add_out(paper, "results/paper")
    add_scenario_folder(paper)
    add_force(paper)
    add_quiet(paper)
    paper.set_defaults(handler=paper_command)


def paper_command(args: argparse.Namespace) -> int:
    from acc_sumo.studies.paper import run_paper
    from acc_sumo.studies.progress import ProgressBar

    out = prepare_out_dir(Path(args.out), "paper", args.force)
    try:
        report = run_paper(
            out,
            progress=None if args.quiet else ProgressBar("paper", unit="case"),
            scenarios=Path(args.scenarios) if args.scenarios else None,
        )
    except FileNotFoundError as error:
        raise UserInputError(str(error)) from None
    print(f"wrote {report} and the figures beside it")
    return 0
