"""A batch's files: atomic writes, one row file per finished run, the results table.

Each row file appears whole or not at all (temporary file in the same folder, then
``os.replace``), so a batch killed at any moment loses at most the runs in flight. ``plan_runs``
decides, from the stored rows, what a resumed batch still has to run.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import sys
import threading
from collections import Counter
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from acc_sumo.files import EXIT_CANNOT_WRITE, write_output
from acc_sumo.studies.output import IGNORED_FILES, LOCK_FILE

if TYPE_CHECKING:
    from acc_sumo.studies.sweep import RunSpec

RUNS_DIR = "runs"
"""Folder of the per-run row files, under the batch's output folder."""
TRACES_DIR = "traces"
"""Folder of the per-run trace tables (``traces=True``)."""
BATCH_FILE = ".acc-sumo-batch.json"
"""Names the sweep of the batch that made the folder (:func:`claim_folder`)."""
RESULTS_FILE = "results.parquet"
"""All rows, one per key."""
STATUSES: tuple[str, ...] = ("ok", "failed", "timeout")
"""Status of a finished run: it ran to its end, it raised, or it hit its wall-clock limit."""
NUMERIC_TIMINGS: frozenset[str] = frozenset(
    {"wall_time_s", "sim_wall_time_s", "startup_s", "peak_rss_mb", "worker_pid"}
)
"""The worker's timing columns of a row (:func:`~acc_sumo.studies.batch.worker.run_one`)."""
RETRIED_STATUSES: tuple[str, ...] = ("failed", "timeout")
"""Statuses that ``retry_failed=True`` runs again."""
PARAM_PREFIX = "param."
"""Prefix of the columns holding a run's varied parameters (``param.sample``, ...)."""
IDENTITY_COLUMNS: tuple[str, ...] = ("key", "controller", "sensors", "scenario_path")
"""Columns that name a run; with ``status`` and ``error`` they head every row."""
TEXT_COLUMNS: tuple[str, ...] = (*IDENTITY_COLUMNS[1:], "error")
"""Columns of a row that hold text when present (``key`` and ``status`` must be there)."""


class BatchError(Exception):
    """A problem with the batch request (output folder in use, bad worker count); exit code 2."""


EXIT_STORAGE = EXIT_CANNOT_WRITE
"""Exit code of a batch that could not write one of its files (the CLI's, one home)."""


class BatchStorageError(Exception):
    """A batch file could not be written (full disk, unwritable file or folder); the message
    names the file; exit code :data:`EXIT_STORAGE`. The partial file is removed."""

    exit_code = EXIT_STORAGE

    def __init__(self, path: str | os.PathLike[str] | None, error: OSError, note: str = "") -> None:
        self.path, self.error = path, error
        reason = error.strerror or " ".join(str(error).split()) or type(error).__name__
        where = os.fspath(path) if path else "a batch file"
        super().__init__(f"cannot write {where}: {reason}" + (f"; {note}" if note else ""))


FILE_MODE = 0o666
"""Mode asked for every file a batch writes; the umask then applies, as for any new file
(typically 0644: readable by the group and others on a shared folder)."""


def _whole(path: Path, writer) -> None:
    """:func:`acc_sumo.files.write_output` with its error as a :class:`BatchStorageError`."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_output(path, writer)
    except OSError as error:
        raise BatchStorageError(path, error) from None


def write_text_atomic(text: str, path: Path) -> None:
    """Write ``text`` to ``path`` whole or not at all (or raise :class:`BatchStorageError`)."""
    _whole(path, lambda partial: partial.write_text(text, encoding="utf-8"))


def write_parquet_atomic(table: pd.DataFrame, path: Path) -> None:
    """Write ``table`` to the Parquet file ``path`` whole or not at all (or raise
    :class:`BatchStorageError`)."""
    _whole(path, lambda partial: table.to_parquet(partial, index=False))


_HELD: set[Path] = set()
"""Lock files this process holds (a POSIX record lock does not stop the process that holds it)."""
_HELD_GUARD = threading.Lock()


@contextmanager
def batch_lock(out: Path) -> Iterator[None]:
    """Hold ``out/.acc-sumo.lock`` (:data:`~acc_sumo.studies.output.LOCK_FILE`; its text is the
    holder's pid) while a batch writes there.

    Raises :class:`BatchError` at once when another batch holds it: two batches in one folder
    would both run every missing run. The lock is a POSIX record lock (``fcntl.lockf``), which
    belongs to this process alone: a forked worker does not inherit it, so it ends with the batch
    process itself, also on kill -9 (docs/decisions.md, "The batch lock is a POSIX record lock").
    A second batch of this same process is refused by :data:`_HELD`. The file stays. Without
    ``fcntl`` (not POSIX) no lock is taken.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - POSIX only
        yield
        return
    out.mkdir(parents=True, exist_ok=True)
    path = (out / LOCK_FILE).resolve()
    with _HELD_GUARD:
        if path in _HELD:
            raise _in_use(out, str(os.getpid()))
        _HELD.add(path)
    try:
        # Closing any descriptor of the file drops a record lock: this process opens it once.
        handle = os.open(path, os.O_RDWR | os.O_CREAT, FILE_MODE)
        try:
            try:
                fcntl.lockf(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                raise _in_use(out, _holder(handle)) from None
            os.ftruncate(handle, 0)
            os.write(handle, f"{os.getpid()}\n".encode())
            yield
        finally:
            os.close(handle)
    finally:
        with _HELD_GUARD:
            _HELD.discard(path)


def _holder(handle: int) -> str:
    """The pid written in the lock file, read through ``handle`` (not a second descriptor)."""
    try:
        text = os.pread(handle, 64, 0).decode("utf-8", "replace").strip()
    except OSError:
        text = ""
    return text or "unknown"


def _in_use(out: Path, holder: str) -> BatchError:
    return BatchError(
        f"{out} is in use by another batch (pid {holder}): wait for it to end, "
        "or choose another --out folder"
    )


def write_row(out: str | os.PathLike[str], row: dict) -> Path:
    """Store one finished run as ``out/runs/<key>.json`` (atomically) and return the path."""
    path = Path(out) / RUNS_DIR / f"{row['key']}.json"
    write_text_atomic(json.dumps(row, allow_nan=False, indent=1) + "\n", path)
    return path


def read_rows(out: str | os.PathLike[str], warn: bool = True) -> dict[str, dict]:
    """Every valid stored row of ``out/runs``, by key.

    Only whole ``<key>.json`` files count: temporary files (``.<key>.json.*.tmp``, left by a
    kill during a write) are ignored, and so is a row file that does not parse or fails
    :func:`row_problem` (an edited value, an unknown status): its run is then treated as not
    done, so a resumed batch runs it again; ``warn`` says so in one line on stderr.
    """
    rows: dict[str, dict] = {}
    runs = Path(out) / RUNS_DIR
    if not runs.is_dir():
        return rows
    for path in sorted(runs.glob("*.json")):
        if path.name.startswith("."):
            continue
        try:
            row = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:
            problem = f"{type(error).__name__}: {error}"
        else:
            problem = row_problem(row, path.stem)
        if problem is not None:
            if warn:
                print(
                    f"warning: ignoring row file {path}: {problem}; its run counts as not "
                    "done (--resume runs it again)",
                    file=sys.stderr,
                )
            continue
        rows[row["key"]] = row
    return _mixed_columns(rows, warn)


def row_problem(row: object, key: str) -> str | None:
    """Why a stored row cannot be used (``None``: it can): not an object, a key other than its
    file's, an identity or ``error`` that is not text, a status not in :data:`STATUSES`, a
    nested value, or a metric or timing that is not a number (``null`` and, for a yes/no
    metric such as ``collision``, a boolean allowed)."""
    if not isinstance(row, dict):
        return f"not a JSON object but {type(row).__name__}"
    if row.get("key") != key:
        return f"key {row.get('key')!r} differs from the file name"
    for name in ("status", *(n for n in TEXT_COLUMNS if n in row)):
        if not isinstance(row.get(name), str):
            return f"key '{name}' is {_kind(row.get(name))}, expected text"
    if row["status"] not in STATUSES:
        return f"key 'status' is {row['status']!r}, expected one of {', '.join(STATUSES)}"
    for name, value in row.items():
        if isinstance(value, dict | list):
            return f"key '{name}' is {_kind(value)}, expected a single value"
        if name in _numeric_columns() and not isinstance(value, int | float | None):
            return f"key '{name}' is {_kind(value)}, expected a number"
    return None


def _kind(value: object) -> str:
    """``text 'abc'``, ``a list``, ``missing``: what a bad value is, for a message."""
    if value is None:
        return "missing"
    if isinstance(value, str):
        return f"text {value[:40]!r}"
    return {"bool": "a boolean", "dict": "an object", "list": "a list"}.get(
        type(value).__name__, f"a {type(value).__name__}"
    )


@functools.cache
def _numeric_columns() -> frozenset[str]:
    """Row keys that hold numbers: every catalogued metric and the worker's timings."""
    from acc_sumo.metrics import METRIC_INFO

    return frozenset(METRIC_INFO) | NUMERIC_TIMINGS


def _mixed_columns(rows: dict[str, dict], warn: bool) -> dict[str, dict]:
    """``rows`` without those that hold text in a column where other rows hold numbers (a
    table column has one type), each dropped with a warning like :func:`read_rows`'s."""
    numeric = {n for row in rows.values() for n, v in row.items() if _is_number(v)}
    kept: dict[str, dict] = {}
    for key, row in rows.items():
        bad = sorted(n for n in numeric if isinstance(row.get(n), str))
        if bad and warn:
            print(
                f"warning: ignoring row of {key}: key '{bad[0]}' is {_kind(row[bad[0]])} where "
                "other rows hold numbers; its run counts as not done (--resume runs it again)",
                file=sys.stderr,
            )
        if not bad:
            kept[key] = row
    return kept


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def claim_folder(out: Path, sweep_id: str, title: str, resume: bool, mark: bool = True) -> None:
    """Check that a batch of the sweep ``sweep_id`` may write into ``out``; with ``mark``, mark
    the folder as that sweep's.

    ``out/.acc-sumo-batch.json`` (:data:`BATCH_FILE`) names the sweep of the batch that made
    the folder. Raises :class:`BatchError` (nothing written) when it names another sweep, or, for
    ``resume``, when the folder holds anything but that marker is missing: ``--resume``
    continues only a batch of the same sweep (docs/decisions.md, "A batch folder names its
    sweep"). Called once before the lock is taken (so a refused folder gets no lock file) and
    once under it.
    """
    marker = out / BATCH_FILE
    stored = _stored_identity(marker)
    if stored is not None and stored.get("sweep") != sweep_id:
        raise BatchError(
            f"{out} holds the batch of another sweep ({stored.get('title') or 'untitled'!r}, "
            f"see {marker}): choose another --out folder"
        )
    if stored is None and resume and _entries(out):
        raise BatchError(
            f"--resume: {out} was not made by a batch of this sweep ({marker} is missing or "
            "unreadable): nothing was changed; choose another --out folder"
        )
    if stored is None and mark:
        text = json.dumps({"sweep": sweep_id, "title": title}, indent=1) + "\n"
        write_text_atomic(text, marker)


def _stored_identity(marker: Path) -> dict | None:
    try:
        stored = json.loads(marker.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return stored if isinstance(stored, dict) else None


def _entries(out: Path) -> list[str]:
    """Names in ``out`` other than the lock, the folder marker and the CLI's probe."""
    if not out.is_dir():
        return []
    return [entry.name for entry in out.iterdir() if entry.name not in IGNORED_FILES]


def specs_identity(specs: Sequence[RunSpec]) -> str:
    """The identity of a batch given as bare specs (no sweep file): a hash of their keys."""
    text = "\n".join(sorted(spec.key for spec in specs))
    return "specs:" + hashlib.sha256(text.encode()).hexdigest()[:16]


def rows_table(rows: Iterable[dict]) -> pd.DataFrame:
    """Rows as a table, one per key sorted by key: identity and status first, then params,
    then metrics."""
    table = pd.DataFrame(list(rows))
    if table.empty:
        return pd.DataFrame(columns=["key", "controller", "sensors", "status", "error"])
    table = table.sort_values("key", kind="stable").reset_index(drop=True)
    first = [c for c in (*IDENTITY_COLUMNS, "status", "error") if c in table.columns]
    params = sorted(c for c in table.columns if c.startswith(PARAM_PREFIX))
    rest = [c for c in table.columns if c not in first and c not in params]
    return table[first + params + rest]


def collect_results(out: str | os.PathLike[str], warn: bool = True) -> pd.DataFrame:
    """Rebuild ``out/results.parquet`` from the valid row files in ``out/runs`` and return it
    (``warn``: see :func:`read_rows`)."""
    table = rows_table(read_rows(out, warn).values())
    write_parquet_atomic(table, Path(out) / RESULTS_FILE)
    return table


def plan_runs(
    specs: Sequence[RunSpec], out: Path, resume: bool, retry_failed: bool
) -> tuple[list[RunSpec], dict[str, dict]]:
    """The specs to run now, and the stored rows of the others (kept from an earlier batch).

    Raises :class:`BatchError` for duplicate keys, and for a folder that holds rows when not
    ``resume``.
    """
    keys = [spec.key for spec in specs]
    duplicates = sorted(k for k, n in Counter(keys).items() if n > 1)
    if duplicates:
        raise BatchError(
            f"the sweep has {len(duplicates)} duplicate run keys, e.g. {duplicates[0]}"
        )
    runs = out / RUNS_DIR
    if not resume:
        if runs.is_dir() and any(runs.iterdir()):
            raise BatchError(
                f"{out} already holds the rows of a batch ({runs}): pass --resume to continue "
                "it, or choose another --out folder"
            )
        return list(specs), {}
    stored = read_rows(out)
    kept: dict[str, dict] = {}
    todo: list[RunSpec] = []
    for spec in specs:
        row = stored.get(spec.key)
        if row is None or (retry_failed and row.get("status") in RETRIED_STATUSES):
            todo.append(spec)
        else:
            kept[spec.key] = row
    return todo, kept
