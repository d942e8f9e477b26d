"""Batches of real SUMO runs: local process pool, Dask, failures, kill and resume.

Every run is short (a few seconds of simulated time on a 500 m one-lane road with one lead,
``ideal`` sensors), so a 24-run batch on two workers takes a few seconds.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest

from acc_sumo.studies.batch import BatchError, batch_main, run_batch
from acc_sumo.studies.batch.storage import RESULTS_FILE, RUNS_DIR, collect_results
from acc_sumo.studies.batch.summary import summarize
from acc_sumo.studies.batch.worker import run_one
from acc_sumo.studies.sweep import RunSpec, load_sweep

TIMING_COLUMNS: tuple[str, ...] = (
    "wall_time_s",
    "sim_wall_time_s",
    "startup_s",
    "peak_rss_mb",
    "worker_pid",
    "solve_time_median_us",
    "solve_time_p99_us",
)
"""Columns of a row that measure the machine, not the run: they differ between repeats."""

BASE_SCENARIO = {
    "title": "Short follow for batch tests",
    "duration_s": 4.0,
    "step_s": 0.05,
    "seed": 1,
    "road": {"lanes": 1, "length_m": 500.0},
    "ego": {"speed_mps": 18.0, "set_speed_mps": 25.0},
    "vehicles": [{"id": "lead", "lane": 0, "gap_m": 30.0, "speed_mps": 15.0}],
}
"""A small scenario: the ego closes in on a slower lead for a few seconds."""

BASE_TOML = """\
title = "Short follow for batch tests"
duration_s = 4.0
step_s = 0.05
seed = 1
[road]
lanes = 1
length_m = 500.0
[ego]
speed_mps = 18.0
set_speed_mps = 25.0
[[vehicles]]
id = "lead"
lane = 0
gap_m = 30.0
speed_mps = 15.0
"""

SWEEP_TOML = """\
title = "Lead speed grid, random initial gap"
scenario = "base.toml"
controllers = ["lqr", "constant", "dynamic"]
sensors = "ideal"
samples = 2
seed = 3
[grid]
"vehicles[0].speed_mps" = [11.0, 13.0, 15.0, 17.0]
[random]
"vehicles[0].gap_m" = { uniform = [25.0, 40.0] }
"""
"""4 grid points x 2 samples x 3 controllers = 24 runs."""

N_SWEEP_RUNS = 24

KILL_SCRIPT = """\
import json, sys
from acc_sumo.studies.batch import run_batch
from acc_sumo.studies.sweep import RunSpec

if __name__ == "__main__":
    specs = [RunSpec(**fields) for fields in json.load(open(sys.argv[1]))]
    run_batch(specs, sys.argv[2], workers=2)
"""
"""A batch in its own process, to be killed from outside (spawn needs the main guard)."""


def make_spec(
    controller: str = "lqr",
    lead_speed_mps: float = 15.0,
    duration_s: float = 4.0,
    timeout_s: float | None = None,
    data: dict | None = None,
) -> RunSpec:
    """One run of :data:`BASE_SCENARIO` with the lead's speed (or the whole data) replaced."""
    if data is None:
        data = copy.deepcopy(BASE_SCENARIO)
        data["duration_s"] = duration_s
        data["vehicles"][0]["speed_mps"] = lead_speed_mps
    text = json.dumps([data, controller, timeout_s], sort_keys=True)
    return RunSpec(
        key=hashlib.sha256(text.encode()).hexdigest()[:16],
        scenario_data=data,
        scenario_path="batch_test.toml",
        controller=controller,
        sensors="ideal",
        timeout_s=timeout_s,
        params={"sample": 0, "grid_index": 0, "vehicles[0].speed_mps": lead_speed_mps},
    )


def metric_columns(results: pd.DataFrame) -> list[str]:
    """Columns that describe the run itself (not the machine that ran it)."""
    return [c for c in results.columns if c not in TIMING_COLUMNS]


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("sweep")
    (folder / "base.toml").write_text(BASE_TOML)
    path = folder / "sweep.toml"
    path.write_text(SWEEP_TOML)
    return path


@pytest.fixture(scope="module")
def local_batch(sumo_cache, sweep_file: Path, tmp_path_factory: pytest.TempPathFactory):
    """The sweep through ``batch_main`` on 2 local worker processes: (exit code, out, seconds)."""
    out = tmp_path_factory.mktemp("local") / "batch"
    start = time.perf_counter()
    code = batch_main(sweep_file, out, workers=2)
    return code, out, time.perf_counter() - start


def test_local_pool_runs_every_spec_once(local_batch, sweep_file: Path) -> None:
    code, out, seconds = local_batch
    sweep = load_sweep(sweep_file)
    assert len(sweep.runs) == N_SWEEP_RUNS
    results = pd.read_parquet(out / RESULTS_FILE)
    print(f"{N_SWEEP_RUNS} runs on 2 workers in {seconds:.1f} s (incl. pool start)")
    print(results[["startup_s", "wall_time_s", "peak_rss_mb"]].describe().to_string())
    assert code == 0
    assert sorted(results["key"]) == sorted(spec.key for spec in sweep.runs)
    assert results["key"].is_unique
    assert (results["status"] == "ok").all(), results[["key", "status", "error"]]
    assert (results["error"] == "").all()
    assert results["worker_pid"].nunique() <= 2
    assert (results["startup_s"] > 0).all()
    assert (results["startup_s"] <= results["wall_time_s"]).all()
    assert (results["peak_rss_mb"] > 10).all()
    assert {"param.sample", "param.grid_index", "param.vehicles[0].speed_mps"} <= set(
        results.columns
    )
    assert len(list((out / RUNS_DIR).glob("*.json"))) == N_SWEEP_RUNS
    for name in ("summary.csv", "summary.md", "sweep.toml", "figures/distributions.png"):
        assert (out / name).is_file(), name
    assert (out / "figures" / "min_gap_m_vs_vehicles0.speed_mps.png").is_file()
    assert (out / "figures" / "min_gap_m_vs_vehicles0.gap_m.png").is_file()
    summary = pd.read_csv(out / "summary.csv")
    assert sorted(summary["controller"]) == ["constant", "dynamic", "lqr"]
    assert (summary["runs"] == 8).all() and (summary["ok"] == 8).all()


def test_dask_cluster_gives_identical_metrics(local_batch, sweep_file: Path, tmp_path) -> None:
    distributed = pytest.importorskip("distributed")
    _, out, _ = local_batch
    local = pd.read_parquet(out / RESULTS_FILE)
    sweep = load_sweep(sweep_file)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        report = run_batch(sweep.runs, tmp_path / "dask", scheduler=client)
    assert report.all_ok and report.ran == N_SWEEP_RUNS
    remote = collect_results(tmp_path / "dask")
    columns = metric_columns(local)
    assert set(columns) == set(metric_columns(remote))
    pd.testing.assert_frame_equal(
        local[columns].reset_index(drop=True), remote[columns].reset_index(drop=True)
    )


def test_failed_and_timed_out_runs_are_recorded(sumo_cache, tmp_path) -> None:
    bad_data = copy.deepcopy(BASE_SCENARIO)
    bad_data["duration_s"] = -1.0
    good = [make_spec("lqr", 14.0), make_spec("constant", 14.0), make_spec("lqr", 16.0)]
    invalid = make_spec("lqr", data=bad_data)
    unknown = make_spec("no_such_controller", 14.0)
    timeout = make_spec("dynamic", 14.0, duration_s=30.0, timeout_s=1e-6)
    specs = [*good, invalid, unknown, timeout]
    report = run_batch(specs, tmp_path, workers=2)
    assert report.ran == 6 and not report.all_ok
    assert report.counts == {"ok": 3, "failed": 2, "timeout": 1}
    results = collect_results(tmp_path).set_index("key")
    assert (results.loc[[s.key for s in good], "status"] == "ok").all()
    assert results.loc[invalid.key, "status"] == "failed"
    assert results.loc[invalid.key, "error"].startswith("ScenarioError: ")
    assert "duration_s" in results.loc[invalid.key, "error"]
    assert results.loc[unknown.key, "status"] == "failed"
    assert "no_such_controller" in results.loc[unknown.key, "error"]
    assert results.loc[timeout.key, "status"] == "timeout"
    assert results.loc[timeout.key, "error"].startswith("RunTimeout: ")
    summary = summarize(results.reset_index()).set_index("controller")
    assert summary.loc["lqr", ["runs", "ok", "failed"]].tolist() == [3, 2, 1]
    assert summary.loc["dynamic", "timeout"] == 1

    # The folder is in use: a new batch there needs --resume.
    with pytest.raises(BatchError, match="--resume"):
        run_batch(specs, tmp_path, workers=2)
    # Resume alone re-runs nothing; with retry_failed only the three bad runs run again.
    before = {s.key: (tmp_path / RUNS_DIR / f"{s.key}.json").read_bytes() for s in good}
    again = run_batch(specs, tmp_path, workers=2, resume=True)
    assert again.ran == 0 and again.skipped == 6
    retried = run_batch(specs, tmp_path, workers=2, resume=True, retry_failed=True)
    assert retried.ran == 3 and retried.skipped == 3
    for key, content in before.items():
        assert (tmp_path / RUNS_DIR / f"{key}.json").read_bytes() == content


def test_run_one_never_raises_and_writes_the_trace(sumo_cache, tmp_path) -> None:
    spec = make_spec("lqr", 14.0, duration_s=2.0)
    profile = [[0.0, 14.0], [2.0, 12.0]]
    spec.scenario_data["vehicles"][0]["speed_profile"] = profile
    spec.params["vehicles[0].speed_profile"] = profile  # a list-valued parameter
    row = run_one(spec, str(tmp_path))
    assert row["status"] == "ok", row["error"]
    assert json.loads(row["param.vehicles[0].speed_profile"]) == profile
    trace = pd.read_parquet(tmp_path / f"{row['key']}.parquet")
    assert len(trace) == row["steps"]
    assert json.loads(json.dumps(row, allow_nan=False)) == row  # JSON-friendly as it is
    broken = run_one(make_spec("lqr", data={"title": "no duration"}))
    assert broken["status"] == "failed" and broken["error"].startswith("ScenarioError")
    assert not list(tmp_path.glob(".partial-*"))  # the shared writer's partial files


def _saved_rows(runs: Path) -> dict[str, bytes]:
    """The row files a batch reads back: the complete ones (a write cut short by a kill is a
    hidden ``.partial-`` file, which ``read_rows`` passes over)."""
    return {p.name: p.read_bytes() for p in runs.glob("*.json") if not p.name.startswith(".")}


def test_killed_batch_resumes_with_every_run_once(sumo_cache, tmp_path) -> None:
    specs = [
        make_spec(controller, 10.0 + 0.5 * i, duration_s=6.0)
        for i in range(10)
        for controller in ("lqr", "constant", "dynamic")
    ]
    spec_file = tmp_path / "specs.json"
    spec_file.write_text(json.dumps([dataclasses.asdict(spec) for spec in specs]))
    script = tmp_path / "batch_child.py"
    script.write_text(textwrap.dedent(KILL_SCRIPT))
    out = tmp_path / "out"
    runs = out / RUNS_DIR
    child = subprocess.Popen(
        [sys.executable, str(script), str(spec_file), str(out)], start_new_session=True
    )
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and child.poll() is None:
            if runs.is_dir() and len(_saved_rows(runs)) >= 4:
                break
            time.sleep(0.01)
    finally:
        # The whole batch dies at once: the parent and its worker processes (its own session).
        # No wait for the workers: the lock is the batch process's alone, so --resume works
        # the moment that process is gone.
        if child.poll() is None:
            os.killpg(child.pid, signal.SIGKILL)
        child.wait(timeout=30)
    assert child.returncode == -signal.SIGKILL, "the batch finished before it was killed"
    survivors = _saved_rows(runs)
    assert 4 <= len(survivors) < len(specs)
    assert not (out / RESULTS_FILE).exists()
    # A write cut short by a kill leaves a partial file: it must be ignored.
    (runs / f".partial-{specs[-1].key}.json").write_text('{"key": "' + specs[-1].key)

    report = run_batch(specs, out, workers=2, resume=True)
    assert report.skipped == len(survivors)
    assert report.ran == len(specs) - len(survivors)
    assert report.all_ok
    results = pd.read_parquet(out / RESULTS_FILE)
    assert results["key"].is_unique
    assert sorted(results["key"]) == sorted(spec.key for spec in specs)
    assert (results["status"] == "ok").all()
    for name, content in survivors.items():
        assert (runs / name).read_bytes() == content, f"{name} was run again"
