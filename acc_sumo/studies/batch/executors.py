"""Where a batch's runs go: a local pool of ``spawn`` processes, or a Dask cluster.

libsumo holds one simulation per process, so parallel runs need worker *processes*: a local
``ProcessPoolExecutor`` started with ``spawn`` (libsumo's state must not be forked), or Dask
workers (give them one thread each; a lock in :func:`~acc_sumo.studies.batch.worker.run_one`
serialises the runs of a worker that has more, so extra threads only idle). Either way each row
is handed to ``store`` as its run finishes, in completion order.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from acc_sumo.studies.batch.storage import (
    RUNS_DIR,
    TRACES_DIR,
    BatchError,
    collect_results,
    plan_runs,
    write_row,
)
from acc_sumo.studies.batch.worker import failed_row, run_one
from acc_sumo.studies.progress import Progress

if TYPE_CHECKING:
    from acc_sumo.studies.sweep import RunSpec

Store = Callable[[dict], None]
"""Called with each finished run's row."""


@dataclass
class BatchReport:
    """What a batch did."""

    out: Path
    """Output folder."""
    total: int
    """Specs in the batch."""
    skipped: int = 0
    """Specs not run because an earlier batch stored their row (``resume``)."""
    counts: Counter = field(default_factory=Counter)
    """Rows by status over the whole batch (runs of this call and rows kept from before)."""
    ran: int = 0
    """Runs done by this call."""
    elapsed_s: float = 0.0
    """Wall-clock time of this call's runs."""

    @property
    def all_ok(self) -> bool:
        """Whether every spec has a row with status ``ok``."""
        return self.counts["ok"] == self.total


def run_batch(
    specs: Sequence[RunSpec],
    out: str | os.PathLike[str],
    workers: int | None = None,
    scheduler: Any = None,
    resume: bool = False,
    retry_failed: bool = False,
    traces: bool = False,
    progress: Progress | None = None,
) -> BatchReport:
    """Run ``specs`` on worker processes, storing each row in ``out/runs`` as it finishes.

    ``scheduler`` (a Dask scheduler address such as ``"tcp://host:8786"``, or a
    ``distributed.Client``) runs them on a Dask cluster, else a local spawn process pool of
    ``workers`` processes (default: the CPU count) does. Failed runs are stored, not raised.
    ``progress`` is told the runs done and the counts by status. Rebuilds
    ``out/results.parquet`` at the end, also when interrupted.
    """
    out = Path(out)
    if workers is not None and workers < 1:
        raise BatchError(f"--workers must be at least 1, got {workers}")
    todo, kept = plan_runs(specs, out, resume, retry_failed)
    (out / RUNS_DIR).mkdir(parents=True, exist_ok=True)
    traces_dir = str((out / TRACES_DIR).resolve()) if traces else None
    if traces_dir is not None:
        Path(traces_dir).mkdir(parents=True, exist_ok=True)
    report = BatchReport(out=out, total=len(specs), skipped=len(kept))
    report.counts.update(row.get("status", "failed") for row in kept.values())
    done: Counter = Counter()

    def store(row: dict) -> None:
        write_row(out, row)
        done[row["status"]] += 1
        if progress is not None:
            counts = f"ok={done['ok']}, failed={done['failed']}, timeout={done['timeout']}"
            progress(done.total(), len(todo), counts)

    start = time.perf_counter()
    try:
        if todo and progress is not None:
            progress(0, len(todo), "")
        if not todo:
            pass
        elif scheduler is not None:
            run_dask(todo, traces_dir, scheduler, store)
        else:
            run_local(todo, traces_dir, workers or os.cpu_count() or 1, store)
    finally:
        report.elapsed_s = time.perf_counter() - start
        report.ran = done.total()
        report.counts.update(done)
        collect_results(out)
    return report


def run_local(todo: Sequence[RunSpec], traces_dir: str | None, workers: int, store: Store) -> None:
    """A local pool of ``spawn`` worker processes (a forked libsumo would share its state)."""
    context = multiprocessing.get_context("spawn")
    executor = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=context)
    try:
        futures: dict[Future, RunSpec] = {
            executor.submit(run_one, spec, traces_dir): spec for spec in todo
        }
        for future in as_completed(futures):
            error = future.exception()
            store(future.result() if error is None else failed_row(futures[future], error))
    finally:
        executor.shutdown(wait=True, cancel_futures=True)


def run_dask(todo: Sequence[RunSpec], traces_dir: str | None, scheduler: Any, store: Store) -> None:
    """Dask: one task per spec, rows stored as tasks complete, in completion order."""
    import distributed

    own_client = not isinstance(scheduler, distributed.Client)
    client = distributed.Client(scheduler) if own_client else scheduler
    try:
        _warn_threaded(client)
        futures = {client.submit(run_one, spec, traces_dir, pure=False): spec for spec in todo}
        try:
            for future in distributed.as_completed(futures):
                try:
                    row = future.result()
                except Exception as error:
                    row = failed_row(futures[future], error)
                future.release()
                store(row)
        except BaseException:
            client.cancel(list(futures))
            raise
    finally:
        if own_client:
            client.close()


def _warn_threaded(client: Any) -> None:
    """Warn on stderr when Dask workers have more than one thread (their runs take turns)."""
    threaded = {w: n for w, n in client.nthreads().items() if n > 1}
    if threaded:
        print(
            f"warning: {len(threaded)} Dask workers have more than one thread; libsumo "
            "runs one simulation per process, so their runs take turns (start workers "
            "with --nthreads 1)",
            file=sys.stderr,
        )
