"""Batches of runs on worker processes, local or on a Dask cluster (``acc-sumo batch``).

A sweep (:mod:`acc_sumo.studies.sweep`) expands into
:class:`~acc_sumo.studies.sweep.RunSpec` records; each is
one ordinary run (:func:`acc_sumo.simulation.run_scenario`) done by :func:`run_one` in a worker
process. libsumo holds one simulation per process, so parallel runs need worker *processes*:
a local ``ProcessPoolExecutor`` started with ``spawn`` (libsumo's state must not be forked), or
Dask workers (give them one thread each; a lock in :func:`run_one` serialises the runs of a
worker that has more, so extra threads only idle).

Output layout under ``out``::

    runs/<key>.json          one flat row per finished run, written atomically as it finishes
    traces/<key>.parquet     the run's trace table (``--traces`` only), written atomically
    results.parquet          every row of runs/, one per key (rebuilt at the end, or on demand)
    summary.csv, summary.md  per-controller counts and metric distributions (:func:`summarize`)
    figures/distributions.png                   box plots per controller
    figures/min_gap_m_vs_<parameter>.png        min gap against each varied numeric parameter

A batch killed at any moment loses at most the runs in flight: each row file appears whole or
not at all (temporary file in the same folder, then ``os.replace``). ``resume=True`` skips the
specs whose row file exists, whatever its status; with ``retry_failed=True`` it re-runs the
failed and timed-out ones.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import re
import resource
import shutil
import sys
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Iterable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from acc_sumo.scenario import parse_scenario
from acc_sumo.simulation import RunTimeout, SimulationSettings, run_scenario

if TYPE_CHECKING:
    from acc_sumo.studies.sweep import RunSpec

STATUSES: tuple[str, ...] = ("ok", "failed", "timeout")
"""Status of a finished run: it ran to its end, it raised, or it hit its wall-clock limit."""
RETRIED_STATUSES: tuple[str, ...] = ("failed", "timeout")
"""Statuses that ``retry_failed=True`` runs again."""
PARAM_PREFIX = "param."
"""Prefix of the columns holding a run's varied parameters (``param.sample``, ...)."""
INDEX_PARAMS: tuple[str, ...] = ("param.sample", "param.grid_index", "param.seed")
"""Parameter columns that number the runs or their noise realisation rather than describe
them (never plotted against)."""
TIMING_COLUMNS: tuple[str, ...] = (
    "wall_time_s",
    "sim_wall_time_s",
    "startup_s",
    "peak_rss_mb",
    "worker_pid",
    "solve_time_median_us",
    "solve_time_p99_us",
)
"""Columns that measure the machine, not the run: they differ between repeats of one spec."""
RUNS_DIR = "runs"
"""Folder of the per-run row files, under the batch's output folder."""
TRACES_DIR = "traces"
"""Folder of the per-run trace tables (``traces=True``)."""
FIGURES_DIR = "figures"
"""Folder of the batch figures."""
RESULTS_FILE = "results.parquet"
"""All rows, one per key."""

_SUMO_LOCK = threading.Lock()
"""libsumo holds one simulation per process: runs in one process take turns."""


class BatchError(Exception):
    """A problem with the batch request (output folder in use, bad worker count); exit code 2."""


# --------------------------------------------------------------------------------------------
# One run, in a worker process.


def run_one(spec: RunSpec, traces_dir: str | None = None) -> dict:
    """Do one run of a sweep and return its flat, JSON-friendly row; never raises.

    Columns: ``key``, ``controller``, ``sensors``, ``scenario_path``, ``status`` (one of
    :data:`STATUSES`), ``error`` (``"Type: message"``, empty when ok), the timings below,
    ``param.<name>`` for each varied parameter, and every metric of the run (nested values
    flattened to dotted keys, NaN and infinity as ``None``).

    Timings, all wall-clock seconds measured in the worker:

    - ``wall_time_s``: the whole call: scenario parsing, the run, writing its trace;
    - ``sim_wall_time_s``: :func:`run_scenario`'s own ``wall_time_s`` metric (controller set-up,
      SUMO start, the time loop, metrics);
    - ``startup_s``: from entering this function to the end of the first control step (scenario
      parsing, road network lookup or build, SUMO start, controller set-up and that one step);
      ``None`` if the run stopped before it.

    ``peak_rss_mb`` is the worker process's peak resident memory so far (``ru_maxrss``, MiB):
    a worker that did several runs reports the largest of them. ``worker_pid`` names the worker.
    With ``traces_dir`` the trace is also written to ``<traces_dir>/<key>.parquet`` (atomically;
    the folder must be visible to the worker, e.g. a shared file system on a cluster).
    """
    entered = time.perf_counter()
    first_step: list[float] = []

    def on_step(_t_s: float) -> None:
        if not first_step:
            first_step.append(time.perf_counter())

    row: dict[str, Any] = {
        "key": spec.key,
        "controller": spec.controller,
        "sensors": spec.sensors,
        "scenario_path": str(spec.scenario_path),
        "status": "ok",
        "error": "",
    }
    metrics: dict = {}
    with _SUMO_LOCK:
        try:
            scenario = parse_scenario(spec.scenario_data, Path(spec.scenario_path))
            settings = SimulationSettings(
                controller=spec.controller, sensors=spec.sensors, timeout_s=spec.timeout_s
            )
            result = run_scenario(scenario, settings, on_step)
            metrics = dict(result.metrics)
            if traces_dir is not None:
                write_parquet_atomic(result.trace, Path(traces_dir) / f"{spec.key}.parquet")
        except RunTimeout as error:
            row.update(status="timeout", error=_error_text(error))
        except Exception as error:
            row.update(status="failed", error=_error_text(error))
    row.update(
        {
            "wall_time_s": time.perf_counter() - entered,
            "sim_wall_time_s": metrics.pop("wall_time_s", None),
            "startup_s": first_step[0] - entered if first_step else None,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
            "worker_pid": os.getpid(),
        }
    )
    try:
        row.update(_flatten(dict(spec.params), PARAM_PREFIX))
        for name, value in _flatten(metrics).items():
            row.setdefault(name, value)
        return _json_friendly(row)
    except Exception as error:  # a row that cannot be stored is a failed run, not a crash
        bare = {k: row[k] for k in ("key", "controller", "sensors", "scenario_path")}
        return {**bare, "status": "failed", "error": f"row not storable: {_error_text(error)}"}


def _error_text(error: BaseException) -> str:
    """``"Type: message"`` of an exception, on one line."""
    message = " ".join(str(error).split())
    return f"{type(error).__name__}: {message}" if message else type(error).__name__


def _flatten(values: dict, prefix: str = "") -> dict[str, Any]:
    """Nested dicts to dotted keys; lists and tuples stay whole (JSON text in the table)."""
    flat: dict[str, Any] = {}
    for name, value in values.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f"{prefix}{name}."))
        else:
            flat[f"{prefix}{name}"] = value
    return flat


def _json_friendly(value: Any) -> Any:
    """numpy scalars to Python, NaN and infinity to ``None``, sequences to JSON text."""
    if isinstance(value, dict):
        return {str(k): _json_friendly(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return json.dumps(_plain(value), allow_nan=False)
    return _plain(value)


def _plain(value: Any) -> Any:
    """``value`` as plain JSON data: lists, Python scalars, ``None`` for NaN and infinity."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return str(value)


# --------------------------------------------------------------------------------------------
# Storage.


def write_text_atomic(text: str, path: Path) -> None:
    """Write ``text`` to ``path`` whole or not at all (temporary file beside it, then rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as file:
            file.write(text)
            file.flush()
            os.fsync(file.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_parquet_atomic(table: pd.DataFrame, path: Path) -> None:
    """Write ``table`` to the Parquet file ``path`` whole or not at all."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(handle)
    try:
        table.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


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
    first = [c for c in ("key", "controller", "sensors", "scenario_path", "status", "error")]
    params = sorted(c for c in table.columns if c.startswith(PARAM_PREFIX))
    rest = [c for c in table.columns if c not in first and c not in params]
    return table[[c for c in first if c in table.columns] + params + rest]


def collect_results(out: str | os.PathLike[str]) -> pd.DataFrame:
    """Rebuild ``out/results.parquet`` from the row files in ``out/runs`` and return it."""
    table = rows_table(read_rows(out).values())
    write_parquet_atomic(table, Path(out) / RESULTS_FILE)
    return table


# --------------------------------------------------------------------------------------------
# Running a batch.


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


def plan_runs(
    specs: Sequence[RunSpec], out: Path, resume: bool, retry_failed: bool
) -> tuple[list[RunSpec], dict[str, dict]]:
    """The specs to run now, and the stored rows of the others (kept from an earlier batch)."""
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


def run_batch(
    specs: Sequence[RunSpec],
    out: str | os.PathLike[str],
    workers: int | None = None,
    scheduler: Any = None,
    resume: bool = False,
    retry_failed: bool = False,
    traces: bool = False,
    progress: bool = True,
) -> BatchReport:
    """Run ``specs`` on worker processes, storing each row in ``out/runs`` as it finishes.

    ``scheduler`` (a Dask scheduler address such as ``"tcp://host:8786"``, or a
    ``distributed.Client``) runs them on a Dask cluster, else a local spawn process pool of
    ``workers`` processes (default: the CPU count) does. Failed runs are stored, not raised.
    Rebuilds ``out/results.parquet`` at the end, also when interrupted.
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

    from tqdm import tqdm

    bar = tqdm(
        total=len(todo),
        unit="run",
        desc="batch",
        file=sys.stderr,
        disable=not progress or not todo,
        dynamic_ncols=True,
    )
    done: Counter = Counter()

    def store(row: dict) -> None:
        write_row(out, row)
        done[row["status"]] += 1
        bar.set_postfix(ok=done["ok"], failed=done["failed"], timeout=done["timeout"])
        bar.update(1)

    start = time.perf_counter()
    try:
        if not todo:
            pass
        elif scheduler is not None:
            _run_dask(todo, traces_dir, scheduler, store)
        else:
            _run_local(todo, traces_dir, workers or os.cpu_count() or 1, store)
    finally:
        bar.close()
        report.elapsed_s = time.perf_counter() - start
        report.ran = sum(done.values())
        report.counts.update(done)
        collect_results(out)
    return report


def _failed_row(spec: RunSpec, error: BaseException) -> dict:
    """The row of a run whose worker did not return (it died, or the pool broke)."""
    row = {
        "key": spec.key,
        "controller": spec.controller,
        "sensors": spec.sensors,
        "scenario_path": str(spec.scenario_path),
        "status": "failed",
        "error": f"worker lost: {_error_text(error)}",
    }
    row.update(_flatten(dict(spec.params), PARAM_PREFIX))
    return _json_friendly(row)


def _run_local(todo: Sequence[RunSpec], traces_dir: str | None, workers: int, store) -> None:
    """A local pool of ``spawn`` worker processes (a forked libsumo would share its state)."""
    context = multiprocessing.get_context("spawn")
    executor = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=context)
    try:
        futures: dict[Future, RunSpec] = {
            executor.submit(run_one, spec, traces_dir): spec for spec in todo
        }
        for future in as_completed(futures):
            error = future.exception()
            store(future.result() if error is None else _failed_row(futures[future], error))
    finally:
        executor.shutdown(wait=True, cancel_futures=True)


def _run_dask(todo: Sequence[RunSpec], traces_dir: str | None, scheduler: Any, store) -> None:
    """Dask: one task per spec, rows stored as tasks complete, in completion order."""
    import distributed

    own_client = not isinstance(scheduler, distributed.Client)
    client = distributed.Client(scheduler) if own_client else scheduler
    try:
        threaded = {w: n for w, n in client.nthreads().items() if n > 1}
        if threaded:
            print(
                f"warning: {len(threaded)} Dask workers have more than one thread; libsumo "
                "runs one simulation per process, so their runs take turns (start workers "
                "with --nthreads 1)",
                file=sys.stderr,
            )
        futures = {client.submit(run_one, spec, traces_dir, pure=False): spec for spec in todo}
        try:
            for future in distributed.as_completed(futures):
                spec = futures[future]
                try:
                    row = future.result()
                except Exception as error:
                    row = _failed_row(spec, error)
                future.release()
                store(row)
        except BaseException:
            client.cancel(list(futures))
            raise
    finally:
        if own_client:
            client.close()


# --------------------------------------------------------------------------------------------
# Summary.

SUMMARY_STATS: tuple[tuple[str, str, str | float], ...] = (
    ("min_gap_m", "p5", 5.0),
    ("min_gap_m", "p50", 50.0),
    ("min_gap_m", "p95", 95.0),
    ("min_ttc_s", "p5", 5.0),
    ("min_ttc_s", "p50", 50.0),
    ("max_decel_mps2", "p50", 50.0),
    ("max_abs_jerk_mps3", "p50", 50.0),
    ("max_abs_jerk_mps3", "p95", 95.0),
    ("rms_jerk_mps3", "p50", 50.0),
    ("energy_drawn_wh", "mean", "mean"),
    ("solve_time_median_us", "median", 50.0),
)
"""Summary columns ``<metric>_<name>``: percentile (or ``"mean"``) over a group's ok runs,
ignoring missing values (``min_ttc_s`` is ``None`` when the ego never closed in)."""


def summarize(results: pd.DataFrame | str | os.PathLike[str]) -> pd.DataFrame:
    """One row per controller (per controller and sensors if a batch mixes sensors).

    Columns: ``runs``, ``ok``, ``failed``, ``timeout``, ``collision_rate`` (share of the ok runs
    that collided), then :data:`SUMMARY_STATS` over the ok runs (a metric absent from every row,
    e.g. solve times without an MPC run, is left out). ``results`` is a results table, or an
    output folder whose rows are collected first.
    """
    if not isinstance(results, pd.DataFrame):
        results = collect_results(results)
    groups = _group_columns(results)
    summary_rows = []
    for names, group in results.groupby(groups, sort=True) if len(results) else []:
        names = names if isinstance(names, tuple) else (names,)
        ok = group[group["status"] == "ok"]
        row: dict[str, Any] = dict(zip(groups, names, strict=True))
        row["runs"] = len(group)
        for status in STATUSES:
            row[status] = int((group["status"] == status).sum())
        collided = ok["collision"].astype(bool) if "collision" in ok else pd.Series([], bool)
        row["collision_rate"] = float(collided.mean()) if len(collided) else None
        for metric, name, how in SUMMARY_STATS:
            if metric not in results.columns:
                continue
            values = pd.to_numeric(ok[metric], errors="coerce").dropna().to_numpy(dtype=float)
            if not len(values):
                row[f"{metric}_{name}"] = None
            elif how == "mean":
                row[f"{metric}_{name}"] = float(values.mean())
            else:
                row[f"{metric}_{name}"] = float(np.percentile(values, how))
        summary_rows.append(row)
    columns = [*groups, "runs", *STATUSES, "collision_rate"] + [
        f"{m}_{n}" for m, n, _ in SUMMARY_STATS if m in results.columns
    ]
    return pd.DataFrame(summary_rows, columns=columns)


def _group_columns(results: pd.DataFrame) -> list[str]:
    """``controller``, plus ``sensors`` when the batch has more than one."""
    if "sensors" in results.columns and results["sensors"].nunique() > 1:
        return ["controller", "sensors"]
    return ["controller"]


def summary_markdown(summary: pd.DataFrame, decimals: int = 3) -> str:
    """The summary as a Markdown table (numbers to ``decimals``, missing values as ``-``)."""

    def cell(value: Any) -> str:
        if value is None or (isinstance(value, float) and not math.isfinite(value)):
            return "-"
        if isinstance(value, bool | np.bool_):
            return str(bool(value))
        if isinstance(value, int | np.integer):
            return str(int(value))
        if isinstance(value, float | np.floating):
            return f"{float(value):.{decimals}f}"
        return str(value).replace("|", "/")

    header = "| " + " | ".join(summary.columns) + " |"
    rule = "|" + "|".join("---" for _ in summary.columns) + "|"
    body = [
        "| " + " | ".join(cell(v) for v in row) + " |"
        for row in summary.astype(object).itertuples(index=False)
    ]
    return "\n".join([header, rule, *body]) + "\n"


def varied_parameters(results: pd.DataFrame) -> list[str]:
    """The ``param.*`` columns that are numeric and take more than one value, except the run
    numbers (:data:`INDEX_PARAMS`)."""
    columns = []
    for column in results.columns:
        if not column.startswith(PARAM_PREFIX) or column in INDEX_PARAMS:
            continue
        values = pd.to_numeric(results[column], errors="coerce")
        if values.notna().all() and values.nunique() > 1:
            columns.append(column)
    return sorted(columns)


def write_summary(out: str | os.PathLike[str], results: pd.DataFrame) -> dict[str, Path]:
    """Write ``summary.csv``, ``summary.md`` and the figures; return the written paths by name."""
    from acc_sumo.figures.batch import plot_against_parameter, plot_distributions

    out = Path(out)
    summary = summarize(results)
    paths = {"summary.csv": out / "summary.csv", "summary.md": out / "summary.md"}
    write_text_atomic(summary.to_csv(index=False), paths["summary.csv"])
    write_text_atomic(summary_markdown(summary), paths["summary.md"])
    figures = out / FIGURES_DIR
    paths["distributions"] = plot_distributions(results, figures / "distributions.png")
    for column in varied_parameters(results):
        name = re.sub(r"\[(\d+)\]", r"\1", column.removeprefix(PARAM_PREFIX))
        name = re.sub(r"[^A-Za-z0-9_.-]+", "_", name)  # vehicles[0].gap_m -> vehicles0.gap_m
        paths[column] = plot_against_parameter(
            results, column, "min_gap_m", figures / f"min_gap_m_vs_{name}.png"
        )
    return paths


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


# --------------------------------------------------------------------------------------------
# Command-line entry points (wired in acc_sumo.cli).


def batch_main(
    sweep_path: str | os.PathLike[str],
    out: str | os.PathLike[str],
    workers: int | None = None,
    scheduler: Any = None,
    resume: bool = False,
    retry_failed: bool = False,
    traces: bool = False,
    progress: bool = True,
) -> int:
    """``acc-sumo batch``: run a sweep file's runs, then write results, summary and figures.

    Returns 0 when every run of the sweep is ok, else 1 (failures are reported, not raised).
    Raises :class:`BatchError` for an unusable request and lets the sweep loader's
    ``ScenarioError`` through (both exit code 2).
    """
    from acc_sumo.studies.sweep import load_sweep

    sweep = load_sweep(sweep_path)
    out = Path(out)
    if retry_failed and not resume:
        raise BatchError("--retry-failed continues an earlier batch: pass --resume as well")
    report = run_batch(sweep.runs, out, workers, scheduler, resume, retry_failed, traces, progress)
    source = Path(sweep_path)
    copy = out / "sweep.toml"
    if source.is_file() and not (copy.exists() and copy.samefile(source)):
        shutil.copyfile(source, copy)
    results = pd.read_parquet(out / RESULTS_FILE)
    sweep_keys = {spec.key for spec in sweep.runs}
    extra = int((~results["key"].isin(sweep_keys)).sum()) if len(results) else 0
    if extra:
        print(
            f"warning: {out / RUNS_DIR} holds {extra} rows of runs not in this sweep; "
            "they are kept in results and summary",
            file=sys.stderr,
        )
    if report.skipped:
        print(f"{report.skipped} runs kept from an earlier batch")
    if report.ran:
        rate = report.ran / report.elapsed_s * 60.0 if report.elapsed_s > 0 else math.nan
        print(f"{report.ran} runs in {report.elapsed_s:.1f} s ({rate:.0f} runs/min)")
    paths = write_summary(out, results)
    _print_outcome(out, results[results["key"].isin(sweep_keys)], paths)
    return 0 if report.all_ok else 1


def summarize_main(out: str | os.PathLike[str]) -> int:
    """``acc-sumo summarize``: rebuild results from ``out/runs``, write summary and figures.

    Works on a finished, interrupted or running batch. Returns 0 when every stored row is ok,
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
