"""A batch's failure modes, with real processes: interrupted, killed, a dead worker, two batches
in one folder, a sweep too large, nothing finished, and the mode of the files it writes.

Every wait is bounded; the child batches run in their own session so a failed test can kill
them whole.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from acc_sumo.cli import main
from acc_sumo.studies.batch import run_batch, summarize_main
from acc_sumo.studies.batch.storage import (
    RESULTS_FILE,
    RUNS_DIR,
    write_parquet_atomic,
    write_row,
    write_text_atomic,
)
from acc_sumo.studies.sweep import load_sweep

pytestmark = [
    pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc"),
    pytest.mark.usefixtures("sumo_cache"),
]

BASE_TOML = """\
title = "A minute of following, for batch lifecycle tests"
duration_s = 60.0
step_s = 0.05
seed = 1
[road]
lanes = 1
length_m = 3000.0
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
title = "Initial gap draws"
scenario = "base.toml"
controllers = ["lqr", "constant"]
sensors = "ideal"
samples = 8
seed = 5
[random]
"vehicles[0].gap_m" = { uniform = [25.0, 40.0] }
"""
N_RUNS = 16
"""8 samples x 2 controllers."""
BATCH = [sys.executable, "-m", "acc_sumo", "batch"]
WORKER_DEATH_S = 10.0
"""Every worker must be gone this long after its batch process stopped."""


@pytest.fixture
def sweep_file(tmp_path: Path) -> Path:
    (tmp_path / "base.toml").write_text(BASE_TOML)
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP_TOML)
    return path


def _parents() -> dict[int, int]:
    """pid -> parent pid of every live (not zombie) process, from ``/proc``."""
    parents = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            text = (entry / "stat").read_text()
        except OSError:
            continue
        state, ppid = text.rsplit(")", 1)[1].split()[:2]
        if state != "Z":
            parents[int(entry.name)] = int(ppid)
    return parents


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid``."""
    parents, found, frontier = _parents(), set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def alive(pids: set[int]) -> set[int]:
    return pids & set(_parents())


def wait_until(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, f"timed out after {timeout_s} s waiting for {what}"
        time.sleep(0.05)


def saved_rows(out: Path) -> list[Path]:
    return sorted((out / RUNS_DIR).glob("*.json")) if (out / RUNS_DIR).is_dir() else []


def start_batch(sweep: Path, out: Path) -> subprocess.Popen:
    """``acc-sumo batch`` in its own session, once two runs are saved and both workers run.

    Its stderr goes to ``out.parent / "stderr.txt"`` (a file, not a pipe: a surviving worker
    would hold a pipe open)."""
    child = subprocess.Popen(
        [*BATCH, str(sweep), "--out", str(out), "--workers", "2", "--quiet"],
        stdout=subprocess.DEVNULL,
        stderr=(out.parent / "stderr.txt").open("w"),
        start_new_session=True,
    )
    try:
        wait_until(lambda: len(saved_rows(out)) >= 2, 90.0, "two saved runs")
        wait_until(lambda: len(descendants(child.pid)) >= 2, 30.0, "two worker processes")
    except BaseException:
        os.killpg(child.pid, signal.SIGKILL)
        raise
    assert child.poll() is None, "the batch finished before the test could stop it"
    return child


def stop_and_check_workers(child: subprocess.Popen, out: Path, signum: int, group: bool) -> str:
    """Send ``signum`` (to the whole process group, as a terminal's Ctrl-C does, or to the
    batch process alone); every process below it must be gone within WORKER_DEATH_S. Returns
    the batch's stderr."""
    below = descendants(child.pid)
    try:
        (os.killpg if group else os.kill)(child.pid, signum)
        child.wait(timeout=30)
        wait_until(lambda: not alive(below), WORKER_DEATH_S, f"workers {alive(below)} to die")
    finally:
        if child.poll() is None or alive(below):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(child.pid, signal.SIGKILL)
            for pid in alive(below):
                os.kill(pid, signal.SIGKILL)
    return (out.parent / "stderr.txt").read_text()


def check_resume_completes_every_run_once(sweep: Path, out: Path) -> None:
    """The rows saved before stay as they are; ``--resume`` runs each missing one once."""
    before = {path.name: path.read_bytes() for path in saved_rows(out)}
    assert all(json.loads(content)["status"] == "ok" for content in before.values()), (
        "a run that was in flight (or never started) was stored as failed"
    )
    assert main(["batch", str(sweep), "--out", str(out), "--resume", "--quiet"]) == 0
    results = pd.read_parquet(out / RESULTS_FILE)
    assert results["key"].is_unique and len(results) == N_RUNS
    assert sorted(results["key"]) == sorted(spec.key for spec in load_sweep(sweep).runs)
    assert (results["status"] == "ok").all()
    for name, content in before.items():
        assert (out / RUNS_DIR / name).read_bytes() == content, f"{name} was run again"


@pytest.mark.parametrize(
    ("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["ctrl-c", "sigterm"]
)
def test_an_interrupted_batch_says_what_is_saved_and_leaves_no_worker(
    sweep_file, tmp_path, signum, code
):
    out = tmp_path / "out"
    child = start_batch(sweep_file, out)
    stderr = stop_and_check_workers(child, out, signum, group=signum == signal.SIGINT)
    assert child.returncode == code, stderr
    assert "Traceback" not in stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    saved = len(saved_rows(out))
    assert f"{saved} of {N_RUNS} runs saved" in lines[0] and "--resume" in lines[0]
    check_resume_completes_every_run_once(sweep_file, out)


def test_a_batch_killed_with_sigkill_leaves_no_worker(sweep_file, tmp_path):
    out = tmp_path / "out"
    child = start_batch(sweep_file, out)
    stop_and_check_workers(child, out, signal.SIGKILL, group=False)
    assert child.returncode == -signal.SIGKILL
    check_resume_completes_every_run_once(sweep_file, out)


def _kill_one_worker(out: Path, killed: list[int]) -> None:
    """Once two runs are saved, SIGKILL one worker process of this (the test's) process."""
    deadline = time.monotonic() + 90.0
    while time.monotonic() < deadline and len(saved_rows(out)) < 2:
        time.sleep(0.02)
    for pid in sorted(descendants(os.getpid())):
        try:
            command = Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            continue
        if b"spawn_main" in command:
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)
            return


def test_a_dead_worker_loses_only_its_own_run(sweep_file, tmp_path):
    specs = load_sweep(sweep_file).runs
    out = tmp_path / "out"
    killed: list[int] = []
    killer = threading.Thread(target=_kill_one_worker, args=(out, killed))
    killer.start()
    try:
        report = run_batch(specs, out, workers=2)
    finally:
        killer.join(timeout=120)
    assert len(killed) == 1, "no worker was found to kill"
    results = pd.read_parquet(out / RESULTS_FILE)
    lost = results[results["error"].str.startswith("worker lost")]
    assert len(lost) == 1, results[["key", "status", "error"]]
    assert f"worker pid {killed[0]} ended with signal SIGKILL" in lost["error"].iloc[0]
    assert len(results) == N_RUNS and results["key"].is_unique
    assert (results.drop(lost.index)["status"] == "ok").all()
    assert report.ran == N_RUNS and report.counts == {"ok": N_RUNS - 1, "failed": 1}
    again = run_batch(specs, out, workers=2, resume=True, retry_failed=True)
    assert again.ran == 1 and again.all_ok


def test_a_second_batch_into_a_folder_in_use_is_refused(sweep_file, tmp_path, capsys):
    from acc_sumo.studies.batch.storage import batch_lock

    out = tmp_path / "out"
    with batch_lock(out):  # a batch runs there (its own open file: flock sees two holders)
        code = main(["batch", str(sweep_file), "--out", str(out), "--resume", "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "in use by another batch" in err and f"pid {os.getpid()}" in err
    assert not saved_rows(out)


def test_a_huge_sweep_is_refused_before_it_is_expanded(sweep_file, tmp_path):
    huge = sweep_file.parent / "huge.toml"
    huge.write_text(SWEEP_TOML.replace("samples = 8", "samples = 1000000"))
    completed = subprocess.run(
        [sys.executable, "-m", "acc_sumo", "batch", str(huge), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    lines = completed.stderr.strip().splitlines()
    assert completed.returncode == 2 and len(lines) == 1, completed.stderr
    assert str(huge) in lines[0] and "samples" in lines[0] and "runs" in lines[0]


def test_summarize_when_no_run_succeeded(tmp_path, capsys):
    for i in range(3):
        row = {"key": f"k{i}", "controller": "lqr", "sensors": "ideal", "scenario_path": "s"}
        write_row(tmp_path, {**row, "status": "failed", "error": "ValueError: no"})
    assert summarize_main(tmp_path) == 1
    assert "3 runs: 0 ok, 3 failed, 0 timeout" in capsys.readouterr().out
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert summary[["controller", "runs", "ok", "failed"]].values.tolist() == [["lqr", 3, 0, 3]]
    assert "| lqr | 3 | 0 | 3 |" in (tmp_path / "summary.md").read_text()


def test_batch_files_get_the_umasks_mode(tmp_path):
    previous = os.umask(0o022)
    try:
        paths = [
            write_row(tmp_path, {"key": "k", "status": "ok"}),
            tmp_path / "t.txt",
            tmp_path / "t.parquet",
        ]
        write_text_atomic("x", paths[1])
        write_parquet_atomic(pd.DataFrame({"a": [1]}), paths[2])
    finally:
        os.umask(previous)
    for path in paths:
        assert stat.S_IMODE(path.stat().st_mode) == 0o644, path
