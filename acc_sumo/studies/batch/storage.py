"""A batch's files: atomic writes, one row file per finished run, the results table.

Each row file appears whole or not at all (temporary file in the same folder, then
``os.replace``), so a batch killed at any moment loses at most the runs in flight. ``plan_runs``
decides, from the stored rows, what a resumed batch still has to run.
"""

from __future__ import annotations

import json
import os
import secrets
import sys
from collections import Counter
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from acc_sumo.studies.output import LOCK_FILE

if TYPE_CHECKING:
    from acc_sumo.studies.sweep import RunSpec

RUNS_DIR = "runs"
"""Folder of the per-run row files, under the batch's output folder."""
TRACES_DIR = "traces"
"""Folder of the per-run trace tables (``traces=True``)."""
RESULTS_FILE = "results.parquet"
"""All rows, one per key."""
RETRIED_STATUSES: tuple[str, ...] = ("failed", "timeout")
"""Statuses that ``retry_failed=True`` runs again."""
PARAM_PREFIX = "param."
"""Prefix of the columns holding a run's varied parameters (``param.sample``, ...)."""
IDENTITY_COLUMNS: tuple[str, ...] = ("key", "controller", "sensors", "scenario_path")
"""Columns that name a run; with ``status`` and ``error`` they head every row."""


class BatchError(Exception):
    """A problem with the batch request (output folder in use, bad worker count); exit code 2."""


FILE_MODE = 0o666
"""Mode asked for every file a batch writes; the umask then applies, as for any new file
(typically 0644: readable by the group and others on a shared folder)."""


def _create_temp(path: Path) -> tuple[int, Path]:
    """A new, empty temporary file beside ``path`` (``.<name>.<random>.tmp``): open descriptor
    and path. Created with :data:`FILE_MODE` under the umask, unlike ``tempfile.mkstemp``'s
    0600."""
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        tmp = path.parent / f".{path.name}.{secrets.token_hex(4)}.tmp"
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, FILE_MODE), tmp
        except FileExistsError:
            continue


def write_text_atomic(text: str, path: Path) -> None:
    """Write ``text`` to ``path`` whole or not at all (temporary file beside it, then rename)."""
    handle, tmp = _create_temp(path)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as file:
            file.write(text)
            file.flush()
            os.fsync(file.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_parquet_atomic(table: pd.DataFrame, path: Path) -> None:
    """Write ``table`` to the Parquet file ``path`` whole or not at all."""
    handle, tmp = _create_temp(path)
    os.close(handle)
    try:
        table.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


@contextmanager
def batch_lock(out: Path) -> Iterator[None]:
    """Hold ``out/.acc-sumo.lock`` (:data:`~acc_sumo.studies.output.LOCK_FILE`, an exclusive
    ``fcntl.flock``; its text is the holder's pid) while a batch writes there.

    Raises :class:`BatchError` at once when another batch holds it: two batches in one folder
    would both run every missing run. The lock goes with the process (also on kill -9); the
    file stays. Without ``fcntl`` (not POSIX) no lock is taken.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - POSIX only
        yield
        return
    out.mkdir(parents=True, exist_ok=True)
    path = out / LOCK_FILE
    handle = os.open(path, os.O_RDWR | os.O_CREAT, FILE_MODE)
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = path.read_text(encoding="utf-8").strip() or "unknown"
            raise BatchError(
                f"{out} is in use by another batch (pid {holder}): wait for it to end, "
                "or choose another --out folder"
            ) from None
        os.ftruncate(handle, 0)
        os.write(handle, f"{os.getpid()}\n".encode())
        yield
    finally:
        os.close(handle)


def write_row(out: str | os.PathLike[str], row: dict) -> Path:
    """Store one finished run as ``out/runs/<key>.json`` (atomically) and return the path."""
    path = Path(out) / RUNS_DIR / f"{row['key']}.json"
    write_text_atomic(json.dumps(row, allow_nan=False, indent=1) + "\n", path)
    return path


def read_rows(out: str | os.PathLike[str]) -> dict[str, dict]:
    """Every stored row of ``out/runs``, by key.

    Only whole ``<key>.json`` files count: temporary files (``.<key>.json.*.tmp``, left by a
    kill during a write) are ignored, and so is a row file that does not parse (with a warning
    on stderr; its run is then treated as not done).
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
            key = row["key"]
        except (OSError, ValueError, KeyError, TypeError) as error:
            print(f"warning: ignoring unreadable row file {path}: {error}", file=sys.stderr)
            continue
        rows[key] = row
    return rows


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


def collect_results(out: str | os.PathLike[str]) -> pd.DataFrame:
    """Rebuild ``out/results.parquet`` from the row files in ``out/runs`` and return it."""
    table = rows_table(read_rows(out).values())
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
