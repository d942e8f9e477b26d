"""Batches of runs on worker processes, local or on a Dask cluster (``acc-sumo batch``).

A sweep (:mod:`acc_sumo.studies.sweep`) expands into
:class:`~acc_sumo.studies.sweep.RunSpec` records; each is one ordinary run
(:func:`acc_sumo.simulation.run_scenario`) done by :func:`run_one` in a worker process.

- :mod:`~acc_sumo.studies.batch.worker`: one run and its flat row (:func:`run_one`);
- :mod:`~acc_sumo.studies.batch.storage`: atomic writes, row files, the results table, resume;
- :mod:`~acc_sumo.studies.batch.executors`: the local process pool and Dask (:func:`run_batch`);
- :mod:`~acc_sumo.studies.batch.summary`: summary statistics, Markdown and figures;
- this module: the command-line entry points :func:`batch_main` and :func:`summarize_main`.

Output layout under ``out``::

    runs/<key>.json          one flat row per finished run, written atomically as it finishes
    traces/<key>.parquet     the run's trace table (``--traces`` only), written atomically
    results.parquet          every row of runs/, one per key (rebuilt at the end, or on demand)
    summary.csv, summary.md  per-controller counts and metric distributions (:func:`summarize`)
    summary_by_grid.csv      the same per controller and grid value (sweeps with a [grid])
    figures/distributions.png                   box plots per controller and grid value
    figures/min_gap_m_vs_<parameter>.png        min gap against each varied numeric parameter
    .acc-sumo.lock           held by the running batch: a second one into the folder is refused
    .acc-sumo-batch.json     the sweep that made the folder: --resume continues only that one

A batch killed at any moment loses at most the runs in flight: each row file appears whole or
not at all (temporary file in the same folder, then ``os.replace``), and the local workers die
with the batch process (SIGKILL included). Ctrl-C or SIGTERM stops it with one line, "N of M runs
saved; rerun with --resume", exit code 130 (143 for SIGTERM) through the CLI; a file that cannot
be written stops it with one line naming the file and the same count, exit code 74
(:class:`BatchStorageError`). A worker that dies loses only its own run (stored ``failed``,
``worker lost: ...``); a run stuck past its ``timeout_s`` has its worker killed and is stored
``timeout``. ``resume=True`` skips the specs whose valid row file exists, whatever its status;
with ``retry_failed=True`` it re-runs the failed and timed-out ones; an invalid row file is
ignored with a warning and its run done again. Files are created with the umask's mode
(``0644`` typically), readable on a shared folder.
"""

from __future__ import annotations

import math
import os
import signal
import sys
import threading
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pandas as pd

from acc_sumo.studies.batch.executors import BatchReport, run_batch
from acc_sumo.studies.batch.storage import (
    RESULTS_FILE,
    RUNS_DIR,
    BatchError,
    BatchStorageError,
    collect_results,
    read_rows,
    write_text_atomic,
)
from acc_sumo.studies.batch.summary import write_summary
from acc_sumo.studies.progress import Progress

__all__ = [
    "BatchError",
    "BatchInterrupted",
    "BatchStorageError",
    "batch_main",
    "run_batch",
    "summarize_main",
]


class BatchInterrupted(Exception):
    """The batch was stopped by SIGINT (Ctrl-C) or SIGTERM; its saved runs are kept."""

    def __init__(self, signum: int, saved: int, total: int, out: Path) -> None:
        self.signum, self.saved, self.total, self.out = signum, saved, total, out
        super().__init__(
            f"interrupted: {saved} of {total} runs saved; rerun with --resume to finish the "
            f"others (in {out})"
        )

    @property
    def exit_code(self) -> int:
        """``128 + signal number``, the shell's convention: 130 for SIGINT, 143 for SIGTERM."""
        return 128 + self.signum


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like a Ctrl-C's KeyboardInterrupt."""


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """Inside the block SIGTERM stops the batch as SIGINT does (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        raise _Terminated()

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def batch_main(
    sweep_path: str | os.PathLike[str],
    out: str | os.PathLike[str],
    workers: int | None = None,
    scheduler: Any = None,
    resume: bool = False,
    retry_failed: bool = False,
    traces: bool = False,
    progress: Progress | None = None,
    profile: str | None = None,
) -> int:
    """``acc-sumo batch``: run a sweep file's runs, then write results, summary and figures.

    Returns 0 when every run of the sweep is ok, else 1 (failures are reported, not raised).
    Raises :class:`BatchError` for an unusable request and lets the sweep loader's
    ``ScenarioError`` through (both exit code 2), and :class:`BatchInterrupted` when SIGINT or
    SIGTERM stops it (the runs in flight are lost, the saved ones kept for ``--resume``), and
    :class:`BatchStorageError` when a file cannot be written (its message ends with the count
    of saved runs). ``progress``: see :func:`run_batch`. ``profile``: every run's
    (``--profile``; ``None``: the sweep's scenario's, else ``production``).
    """
    from acc_sumo.studies.sweep import load_sweep

    sweep = load_sweep(sweep_path, profile)
    out = Path(out)
    if retry_failed and not resume:
        raise BatchError("--retry-failed continues an earlier batch: pass --resume as well")
    sweep_keys = {spec.key for spec in sweep.runs}
    try:
        with _sigterm_as_interrupt():
            report = run_batch(
                sweep.runs,
                out,
                workers,
                scheduler,
                resume,
                retry_failed,
                traces,
                progress,
                sweep=(sweep.identity, sweep.title),
            )
            _finish(Path(sweep_path), out, report, sweep_keys)
    except KeyboardInterrupt as stop:
        signum = signal.SIGTERM if isinstance(stop, _Terminated) else signal.SIGINT
        saved = len(sweep_keys & set(read_rows(out, warn=False)))
        raise BatchInterrupted(int(signum), saved, len(sweep_keys), out) from None
    except (BatchStorageError, OSError) as error:  # a row, table or figure not written
        path, cause = (
            (error.path, error.error)
            if isinstance(error, BatchStorageError)
            else (error.filename, error)
        )
        raise BatchStorageError(path, cause, saved_line(out, sweep_keys)) from None
    if not report.all_ok:
        print(saved_line(out, sweep_keys))
    return 0 if report.all_ok else 1


def saved_line(out: Path, sweep_keys: set[str]) -> str:
    """``N of M runs saved; rerun with --resume ...``: what a rerun would still do."""
    rows = {k: r for k, r in read_rows(out, warn=False).items() if k in sweep_keys}
    bad = sum(row["status"] != "ok" for row in rows.values())
    text = f"{len(rows)} of {len(sweep_keys)} runs saved; rerun with --resume"
    if len(rows) < len(sweep_keys):
        return f"{text} to finish the others"
    return f"{text} --retry-failed to run the {bad} failed or timed-out again" if bad else text


def _finish(sweep_path: Path, out: Path, report: BatchReport, sweep_keys: set[str]) -> None:
    """After the runs: the sweep file's copy, the report, summary and figures."""
    _copy_sweep_file(sweep_path, out)
    results = pd.read_parquet(out / RESULTS_FILE)
    extra = int((~results["key"].isin(sweep_keys)).sum()) if len(results) else 0
    if extra:
        print(
            f"warning: {out / RUNS_DIR} holds {extra} rows of runs not in this sweep; "
            "they are kept in results and summary",
            file=sys.stderr,
        )
    _print_report(report)
    paths = write_summary(out, results)
    _print_outcome(out, results[results["key"].isin(sweep_keys)], paths)


def summarize_main(out: str | os.PathLike[str]) -> int:
    """``acc-sumo summarize``: rebuild results from ``out/runs``, write summary and figures.

    Works on a finished, interrupted or running batch, also one where no run finished (the
    summary then holds the counts of the failed ones). Returns 0 when every stored row is ok,
    else 1; raises :class:`BatchError` when ``out`` holds no rows.
    """
    out = Path(out)
    if not (out / RUNS_DIR).is_dir():
        raise BatchError(f"{out} holds no batch rows ({out / RUNS_DIR} does not exist)")
    results = collect_results(out)
    if results.empty:
        raise BatchError(f"{out / RUNS_DIR} holds no finished runs yet")
    paths = write_summary(out, results)
    _print_outcome(out, results, paths)
    return 0 if bool((results["status"] == "ok").all()) else 1


def _copy_sweep_file(source: Path, out: Path) -> None:
    """Keep a copy of the sweep file as ``out/sweep.toml`` (unless it is that file)."""
    copy = out / "sweep.toml"
    if source.is_file() and not (copy.exists() and copy.samefile(source)):
        write_text_atomic(source.read_text(encoding="utf-8"), copy)


def _print_report(report: BatchReport) -> None:
    """Runs kept from an earlier batch, and this call's runs and rate."""
    if report.skipped:
        print(f"{report.skipped} runs kept from an earlier batch")
    if report.ran:
        rate = report.ran / report.elapsed_s * 60.0 if report.elapsed_s > 0 else math.nan
        print(f"{report.ran} runs in {report.elapsed_s:.1f} s ({rate:.0f} runs/min)")


def _print_outcome(out: Path, results: pd.DataFrame, paths: dict[str, Path]) -> None:
    """Counts per status, the first failures, and where the outputs are."""
    counts = Counter(results["status"]) if len(results) else Counter()
    print(
        f"{len(results)} runs: {counts['ok']} ok, {counts['failed']} failed, "
        f"{counts['timeout']} timeout"
    )
    bad = results[results["status"] != "ok"] if len(results) else results
    for row in bad.head(10).itertuples(index=False):
        print(f"  {row.status}: {row.key} ({row.controller}): {row.error}")
    if len(bad) > 10:
        print(f"  ... and {len(bad) - 10} more (see {out / RESULTS_FILE})")
    print(f"results: {out / RESULTS_FILE}")
    for name, path in paths.items():
        print(f"{name}: {path}")
