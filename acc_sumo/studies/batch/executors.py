"""Where a batch's runs go: a local pool of worker processes, or a Dask cluster.

libsumo holds one simulation per process, so parallel runs need worker *processes*: a local
pool of processes, one pipe each (forked from the batch process on Linux while it runs no SUMO,
else spawned: :func:`start_method`; a running libsumo must not be forked), or Dask workers
(give them one thread each; a lock in :func:`~acc_sumo.studies.batch.worker.run_one` serialises
the runs of a worker that has more, so extra threads only idle). Either way each row is handed
to ``store`` as its run finishes, in completion order, and a run still going
:data:`~acc_sumo.studies.batch.worker.KILL_GRACE_S` after its ``timeout_s`` has its process
killed and is stored as ``timeout``.
"""

from __future__ import annotations

import contextlib
import gc
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import TYPE_CHECKING, Any

from acc_sumo.studies.batch.storage import (
    RUNS_DIR,
    TRACES_DIR,
    BatchError,
    BatchStorageError,
    batch_lock,
    claim_folder,
    collect_results,
    plan_runs,
    specs_identity,
    write_row,
)
from acc_sumo.studies.batch.worker import (
    KILL_GRACE_S,
    failed_row,
    run_bounded,
    serve,
    timeout_row,
)
from acc_sumo.studies.output import portable_path
from acc_sumo.studies.progress import Progress

if TYPE_CHECKING:
    from acc_sumo.studies.sweep import RunSpec

Store = Callable[[dict], None]
"""Called with each finished run's row."""
STOP_TIMEOUT_S = 5.0
"""Longest wait for the local workers to end when a batch stops [s]; then they are killed."""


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
    sweep: tuple[str, str] | None = None,
) -> BatchReport:
    """Run ``specs`` on worker processes, storing each row in ``out/runs`` as it finishes.

    ``scheduler`` (a Dask scheduler address such as ``"tcp://host:8786"``, or a
    ``distributed.Client``) runs them on a Dask cluster, else a local process pool of
    ``workers`` processes (default: the CPU count) does. Failed runs are stored, not raised.
    ``progress`` is told the runs done and the counts by status. Rebuilds
    ``out/results.parquet`` at the end, also when interrupted. Holds ``out``'s lock file
    throughout (:func:`~acc_sumo.studies.batch.storage.batch_lock`): a second batch into the
    same folder raises :class:`BatchError` at once. ``sweep`` (identity, title) names the sweep
    the folder is marked with (:func:`~acc_sumo.studies.batch.storage.claim_folder`; default: a
    hash of the specs' keys): ``resume`` continues only a folder of the same sweep. A run still
    going :data:`KILL_GRACE_S` after its ``timeout_s`` has its worker killed and is stored as
    ``timeout``. Raises :class:`~acc_sumo.studies.batch.storage.BatchStorageError` when a row
    cannot be written (the rows written are kept).
    """
    out = Path(out)
    if workers is not None and workers < 1:
        raise BatchError(f"--workers must be at least 1, got {workers}")
    sweep_id, title = sweep if sweep is not None else (specs_identity(specs), "")
    claim_folder(out, sweep_id, title, resume, mark=False)
    with batch_lock(out):
        claim_folder(out, sweep_id, title, resume)
        return _run_locked(specs, out, workers, scheduler, resume, retry_failed, traces, progress)


def _run_locked(
    specs: Sequence[RunSpec],
    out: Path,
    workers: int | None,
    scheduler: Any,
    resume: bool,
    retry_failed: bool,
    traces: bool,
    progress: Progress | None,
) -> BatchReport:
    """:func:`run_batch` once it holds the folder's lock."""
    todo, kept = plan_runs(specs, out, resume, retry_failed)
    (out / RUNS_DIR).mkdir(parents=True, exist_ok=True)
    traces_dir = str((out / TRACES_DIR).resolve()) if traces else None
    if traces_dir is not None:
        Path(traces_dir).mkdir(parents=True, exist_ok=True)
    report = BatchReport(out=out, total=len(specs), skipped=len(kept))
    report.counts.update(row.get("status", "failed") for row in kept.values())
    done: Counter = Counter()

    def store(row: dict) -> None:
        if "scenario_path" in row:  # as the written files give paths: relative
            row = {**row, "scenario_path": portable_path(row["scenario_path"], Path.cwd(), out)}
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
    except BaseException:
        _account(report, done, start)
        with contextlib.suppress(BatchStorageError):  # the first error is the one to report
            collect_results(out, warn=False)
        raise
    _account(report, done, start)
    collect_results(out, warn=False)
    return report


def _account(report: BatchReport, done: Counter, start: float) -> None:
    """This call's runs and time into ``report``."""
    report.elapsed_s = time.perf_counter() - start
    report.ran = done.total()
    report.counts.update(done)


class WorkerLost(Exception):
    """A local worker process ended while it ran a spec (killed, out of memory, a crash)."""


@dataclass
class _Worker:
    """One local worker process, the pipe to it, and the spec it runs (``None``: idle)."""

    process: Any
    conn: Connection
    spec: RunSpec | None = None
    deadline: float | None = None
    """``time.monotonic()`` past which the spec's run is killed (``None``: no limit)."""

    @property
    def sentinel(self) -> int:
        """Becomes ready when the process ends."""
        return self.process.sentinel


def run_local(todo: Sequence[RunSpec], traces_dir: str | None, workers: int, store: Store) -> None:
    """A local pool of worker processes (forked or spawned: :func:`start_method`).

    Each worker runs one spec at a time, handed to it over a pipe when it is free, so the runs
    in flight are exactly the specs the workers hold. A worker that dies loses only its own
    run (stored as ``failed``, error ``worker lost: ...``); a new worker takes its place and the
    specs not yet handed out are run as usual. Workers die with this process (SIGKILL included,
    :func:`~acc_sumo.studies.batch.worker.die_with_parent`); on any exception here (Ctrl-C,
    SIGTERM) they are terminated and the runs in flight are lost, not stored.
    """
    pool = _LocalPool(deque(todo), traces_dir, store)
    try:
        pool.run(workers)
    finally:
        pool.stop()


@dataclass
class _LocalPool:
    """The worker processes of :func:`run_local` and the specs not handed out yet."""

    pending: deque
    traces_dir: str | None
    store: Store
    workers: list[_Worker] = field(default_factory=list)

    def run(self, size: int) -> None:
        for _ in range(min(size, len(self.pending))):
            self.workers.append(self._start())
            self._hand_out(len(self.workers) - 1)
        while busy := [i for i, w in enumerate(self.workers) if w.spec is not None]:
            handles = [h for i in busy for h in (self.workers[i].conn, self.workers[i].sentinel)]
            ready = set(wait(handles, self._time_left(busy)))
            for i in busy:
                if {self.workers[i].conn, self.workers[i].sentinel} & ready:
                    self._collect(i)
                elif _overdue(self.workers[i]):
                    self._kill_overdue(i)

    def _time_left(self, busy: list[int]) -> float | None:
        """Seconds until the first deadline of the ``busy`` workers (``None``: none has one)."""
        deadlines = [w.deadline for i in busy if (w := self.workers[i]).deadline is not None]
        return max(0.0, min(deadlines) - time.monotonic()) if deadlines else None

    def _kill_overdue(self, index: int) -> None:
        """Kill worker ``index``, whose run passed its deadline; store it as ``timeout``."""
        worker = self.workers[index]
        worker.process.kill()
        worker.process.join(STOP_TIMEOUT_S)
        spec, worker.spec = worker.spec, None
        self.store(timeout_row(spec, KILL_GRACE_S, worker.process.pid))
        self._replace(index)

    def _start(self) -> _Worker:
        """A new worker process (SIGINT blocked while it starts, so a Ctrl-C is the batch's)."""
        method = start_method()
        context = multiprocessing.get_context(method)
        mine, theirs = context.Pipe()
        if method == "fork":  # the child need not import anything: it starts at once
            target: Callable[..., None] = _serve_forked
            args: tuple = (theirs, os.getpid(), self.traces_dir, [w.conn for w in self.workers])
        else:
            target, args = serve, (theirs, os.getpid(), self.traces_dir)
        process = context.Process(target=target, args=args, name="acc-sumo-worker", daemon=True)
        block = hasattr(signal, "pthread_sigmask")
        if block:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        if method == "fork":  # the copy's collector skips what it inherits (no copy-on-write)
            gc.freeze()
        try:
            process.start()
        finally:
            if method == "fork":
                gc.unfreeze()
            if block:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
            theirs.close()
        return _Worker(process, mine)

    def _hand_out(self, index: int) -> None:
        """Give worker ``index`` the next pending spec (none left: it is told to end). A worker
        found dead here never got the spec: it goes back to the pending ones."""
        worker = self.workers[index]
        worker.spec = self.pending.popleft() if self.pending else None
        limit_s = getattr(worker.spec, "timeout_s", None)
        worker.deadline = None if limit_s is None else time.monotonic() + limit_s + KILL_GRACE_S
        try:
            worker.conn.send(worker.spec)
        except OSError:
            if worker.spec is not None:
                self.pending.appendleft(worker.spec)
            worker.spec = None
            self._replace(index)

    def _collect(self, index: int) -> None:
        """Store what worker ``index`` sent and give it the next spec; or, if it died, store
        its run as lost and start a worker in its place."""
        worker = self.workers[index]
        try:
            row = worker.conn.recv()
        except (EOFError, OSError):
            row = None
        if row is not None:
            self.store(row)
            self._hand_out(index)
            return
        worker.process.join(STOP_TIMEOUT_S)
        lost = WorkerLost(f"worker pid {worker.process.pid} ended with {_exit_text(worker)}")
        spec, worker.spec = worker.spec, None
        self.store(failed_row(spec, lost))
        self._replace(index)

    def _replace(self, index: int) -> None:
        """A new worker instead of the dead worker ``index``, if specs are left."""
        old = self.workers[index]
        with contextlib.suppress(OSError):
            old.conn.close()
        if old.process.is_alive():
            old.process.kill()
        if self.pending:
            self.workers[index] = self._start()
            self._hand_out(index)

    def stop(self) -> None:
        """End every worker: idle ones are told to, busy ones terminated; a few seconds at
        most, then killed."""
        for worker in self.workers:
            if worker.spec is not None and worker.process.is_alive():
                worker.process.terminate()
            with contextlib.suppress(OSError):
                worker.conn.close()
        deadline = time.monotonic() + STOP_TIMEOUT_S
        for worker in self.workers:
            worker.process.join(max(0.0, deadline - time.monotonic()))
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join(1.0)


def start_method() -> str:
    """How local workers start: ``fork`` on Linux when it is safe, else ``spawn``.

    A forked worker is a copy of this process, which has imported the whole stack already
    (:mod:`~acc_sumo.studies.batch.worker`), so it starts at once where a spawned one imports it
    all again (see docs/decisions.md, "Local batch workers are forked"). Forking is safe only
    while this process runs no SUMO simulation (libsumo's state would be shared) and no other
    thread (a lock held by one would stay held in the copy); otherwise, and off Linux, ``spawn``.
    A worker's runs are the same either way: each builds its scenario, controllers and SUMO
    afresh."""
    if not sys.platform.startswith("linux") or threading.active_count() > 1:
        return "spawn"
    from acc_sumo.traffic import sumo

    return "spawn" if sumo.simulation_running() else "fork"


def _serve_forked(
    conn: Connection, parent_pid: int, traces_dir: str | None, inherited: list[Connection]
) -> None:
    """:func:`~acc_sumo.studies.batch.worker.serve` in a forked worker. It first puts back the
    default action of every signal the batch process handles in Python (SIGTERM, which stops a
    batch like a Ctrl-C, must end a worker quietly, as it ends a spawned one) and closes its
    copies of the batch process's ends of the other workers' pipes."""
    for signum in signal.valid_signals():
        with contextlib.suppress(OSError, ValueError):
            if callable(signal.getsignal(signum)):
                signal.signal(signum, signal.SIG_DFL)
    for other in inherited:
        with contextlib.suppress(OSError):
            other.close()
    serve(conn, parent_pid, traces_dir)


def _overdue(worker: _Worker) -> bool:
    return worker.deadline is not None and time.monotonic() >= worker.deadline


def _exit_text(worker: _Worker) -> str:
    """``exit code 3`` or ``signal SIGKILL``."""
    code = worker.process.exitcode
    if code is not None and code < 0:
        with contextlib.suppress(ValueError):
            return f"signal {signal.Signals(-code).name}"
    return f"exit code {code}"


def run_dask(todo: Sequence[RunSpec], traces_dir: str | None, scheduler: Any, store: Store) -> None:
    """Dask: one task per spec, rows stored as tasks complete, in completion order.

    A spec with a ``timeout_s`` runs in a child process of the Dask worker, killed when it
    passes its deadline (:func:`~acc_sumo.studies.batch.worker.run_bounded`): cancelling a
    Dask task does not stop a thread stuck inside SUMO."""
    import distributed

    own_client = not isinstance(scheduler, distributed.Client)
    client = distributed.Client(scheduler) if own_client else scheduler
    try:
        _warn_threaded(client)
        submit = client.submit
        futures = {submit(run_bounded, spec, traces_dir, pure=False): spec for spec in todo}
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
