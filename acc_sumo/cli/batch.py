"""``acc-sumo batch`` (a sweep file's runs, locally or on Dask) and ``summarize`` (its tables)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from acc_sumo.cli.errors import UserInputError
from acc_sumo.cli.options import (
    add_allow_outside_files,
    add_force,
    add_out,
    add_profile,
    add_quiet,
    add_workers,
    prepare_out_dir,
)

EXIT_INTERRUPTED = 130
"""Exit code of a batch stopped by Ctrl-C (128 + SIGINT, as a shell reports it)."""


def add_parser(commands: argparse._SubParsersAction) -> None:
    _add_batch_parser(commands)
    summarize = commands.add_parser(
        "summarize",
        help="per-controller summary and figures of a batch folder",
        description="Rebuild DIR/results.parquet from the saved runs and write the "
        "per-controller summary (collision rate, percentiles of minimum gap and TTC, comfort, "
        "energy) as DIR/summary.csv/.md with distribution figures.",
    )
    summarize.add_argument("out", metavar="DIR", help="a folder written by acc-sumo batch")
    summarize.set_defaults(handler=summarize_command)


def _add_batch_parser(commands: argparse._SubParsersAction) -> None:
    batch = commands.add_parser(
        "batch",
        help="run a sweep file's (sample, controller) runs on local processes or a Dask cluster",
        description="Expand a sweep file (a base scenario, grid and random parameters, "
        "controllers, samples) and run every (sample, controller) pair: on a local process "
        "pool by default, or on a running Dask cluster with --scheduler. Each finished run is "
        "saved at once (DIR/runs/<key>.json), so a killed batch loses at most the runs in "
        "flight; --resume continues it. Writes DIR/results.parquet (a row per run), "
        "DIR/summary.csv/.md and figures.",
    )
    batch.add_argument("sweep", help="sweep TOML file, e.g. scenarios/sweeps/cut_in.toml")
    add_out(batch)
    add_workers(batch)
    batch.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run on a Dask cluster, e.g. tcp://scheduler:8786 (needs "
        "pip install 'acc-sumo[dask]' on every worker)",
    )
    batch.add_argument(
        "--resume",
        action="store_true",
        help="skip runs already saved in DIR (any status); writes into a used DIR as --force does",
    )
    batch.add_argument(
        "--retry-failed",
        action="store_true",
        help="with --resume: run failed and timed-out runs again",
    )
    batch.add_argument(
        "--traces",
        action="store_true",
        help="also save every run's trace as DIR/traces/<key>.parquet",
    )
    add_profile(batch)
    add_force(batch)
    add_allow_outside_files(batch)
    add_quiet(batch)
    batch.set_defaults(handler=batch_command)


def batch_command(args: argparse.Namespace) -> int:
    from acc_sumo.studies.batch import BatchError, BatchInterrupted, BatchStorageError, batch_main
    from acc_sumo.studies.progress import ProgressBar

    out = prepare_out_dir(
        Path(args.out), "batch", args.force or args.resume, override="--resume or --force"
    )
    progress = None if args.quiet else ProgressBar("batch", disable=False)
    try:
        try:
            return batch_main(
                Path(args.sweep),
                out,
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                retry_failed=args.retry_failed,
                traces=args.traces,
                progress=progress,
                profile=args.profile,
            )
        finally:
            if progress is not None:
                progress.close()  # a bar cut short ends before the line below
    except BatchError as error:
        raise UserInputError(str(error)) from None
    except BatchStorageError as error:
        print(f"acc-sumo: error: {error}", file=sys.stderr)
        return error.exit_code
    except BatchInterrupted as stopped:
        print(f"acc-sumo: {stopped}", file=sys.stderr)
        return stopped.exit_code
    except KeyboardInterrupt:  # while the sweep file was read: nothing ran yet
        print("acc-sumo: interrupted before any run started", file=sys.stderr)
        return EXIT_INTERRUPTED


def summarize_command(args: argparse.Namespace) -> int:
    from acc_sumo.studies.batch import BatchError, BatchStorageError, summarize_main

    try:
        return summarize_main(Path(args.out))
    except BatchError as error:
        raise UserInputError(str(error)) from None
    except BatchStorageError as error:
        print(f"acc-sumo: error: {error}", file=sys.stderr)
        return error.exit_code
