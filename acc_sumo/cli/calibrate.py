"""``acc-sumo calibrate``: the MPC's relaxation coefficients r (Eq. 22) against the paper."""

from __future__ import annotations

import argparse
from pathlib import Path

from acc_sumo.cli.errors import UserInputError
from acc_sumo.cli.options import (
    add_force,
    add_out,
    add_quiet,
    add_scenario_folder,
    add_workers,
    prepare_out_dir,
)


def add_parser(commands: argparse._SubParsersAction) -> None:
    calibrate = commands.add_parser(
        "calibrate",
        help="calibrate the MPC's relaxation coefficients r (Eq. 22) against the paper's numbers",
        description="Run the paper's MPC cases (Fig. 7, Fig. 8 with ideal sensing; Table 3 with "
        "the fused sensors) over a grid of r, score each value by the mean |ln(ours/paper)| "
        "over the 16 constant/dynamic MPC numbers the paper prints, write the table and "
        "figures, and print the chosen r (the lowest score among the values of r that keep "
        "the paper's Fig. 7/8 claims and its Table 3 max-jerk claim in >= 70 % of the seeds).",
    )
    add_out(calibrate, "results/paper/calibration")
    calibrate.add_argument(
        "--grid",
        type=_r_grid,
        default=None,
        metavar="R,R,...",
        help="values of r to try, comma-separated (default: 1 down to 0.07)",
    )
    calibrate.add_argument(
        "--seeds",
        type=int,
        default=10,
        metavar="N",
        help="Table 3 seeds 1..N for the ordering counts; seed 1 is scored (default: 10)",
    )
    calibrate.add_argument(
        "--output-r",
        type=float,
        default=None,
        metavar="R",
        help="hold the output families dd, dv, v at r = R and calibrate only the input "
        "families du, u (the *-fit presets: --output-r 1); default: one r for all five",
    )
    add_workers(calibrate)
    add_scenario_folder(calibrate)
    add_force(calibrate)
    add_quiet(calibrate)
    calibrate.set_defaults(handler=calibrate_command)


def _r_grid(text: str) -> tuple[float, ...]:
    """``--grid 1,0.5,0.25``: values of the relaxation coefficient r."""
    try:
        return tuple(float(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers such as 1,0.5,0.25, got {text!r}"
        ) from None


def calibrate_command(args: argparse.Namespace) -> int:
    from acc_sumo.studies.batch import BatchError
    from acc_sumo.studies.calibrate import CHOICE_RULE, DEFAULT_GRID, check_grid, run_calibration
    from acc_sumo.studies.progress import ProgressBar

    grid = args.grid or DEFAULT_GRID
    try:
        check_grid(grid, args.seeds, args.output_r)
    except ValueError as error:
        raise UserInputError(str(error)) from None
    out = prepare_out_dir(Path(args.out), "calibrate", args.force)
    progress = None if args.quiet else ProgressBar("calibrate", disable=False)
    try:
        _table, chosen, constrained = run_calibration(
            out,
            grid,
            args.seeds,
            workers=args.workers,
            progress=progress,
            scenarios=Path(args.scenarios) if args.scenarios else None,
            output_r=args.output_r,
        )
    except (FileNotFoundError, BatchError) as error:
        raise UserInputError(str(error)) from None
    finally:
        if progress is not None:
            progress.close()
    rule = CHOICE_RULE if constrained else "lowest score: no grid point keeps the claims"
    print(
        f"chosen r = {chosen['r']:g} ({rule}): score {chosen['score']:.3f}, Table 3 max-jerk "
        f"ordering in {chosen['table3_max_jerk_seeds_held']} of {chosen['table3_seeds']} seeds; "
        f"set {'FIT_INPUT' if args.output_r is not None else 'CALIBRATED'}_RELAXATION in "
        "acc_sumo/controller/presets.py to use it"
    )
    print(f"wrote {out / 'calibration.md'}, calibration.csv/.parquet and the figures beside it")
    return 0
