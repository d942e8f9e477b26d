"""A batch against what goes wrong around it: a run stuck inside SUMO, a lock a worker could
keep, a foreign folder, a disk that fills up, a stored row edited by hand.

A stuck run is made with real SUMO: a ``sitecustomize`` module, put on the path of the processes
the test starts, adds ``--remote-port`` to SUMO's options of the scenarios titled "BLOCK", so
libsumo's start waits for a TraCI client that never comes (a call that does not return to
Python). Every wait is bounded; no outcome depends on how fast the machine is.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import errno
import hashlib
import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest

from acc_sumo.cli import main
from acc_sumo.studies.batch import storage, summarize_main
from acc_sumo.studies.batch.storage import RUNS_DIR, batch_lock, plan_runs, read_rows, write_row
from acc_sumo.studies.sweep import RunSpec

pytestmark = [
    pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc"),
    pytest.mark.usefixtures("sumo_cache"),
]

BASE = {
    "title": "Two seconds of following",
    "duration_s": 2.0,
    "step_s": 0.05,
    "seed": 1,
    "road": {"lanes": 1, "length_m": 500.0},
    "ego": {"speed_mps": 18.0, "set_speed_mps": 25.0},
    "vehicles": [{"id": "lead", "lane": 0, "gap_m": 30.0, "speed_mps": 15.0}],
}
BASE_TOML = """\
title = "Two seconds of following"
duration_s = 2.0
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
title = "Three lead speeds"
scenario = "base.toml"
controllers = ["lqr"]
sensors = "ideal"
[grid]
"vehicles[0].speed_mps" = [13.0, 15.0, 17.0]
"""
BLOCKING_SITE = """\
import os

if os.environ.get("BLOCK_PORT"):
    from acc_sumo.traffic import sumo

    _options = sumo.SumoTraffic._run_options

    def _blocking(self):
        port = {"--remote-port": os.environ["BLOCK_PORT"]}
        return {**_options(self), **(port if self.scenario.title == "BLOCK" else {})}

    sumo.SumoTraffic._run_options = _blocking
"""
BATCH_SCRIPT = """\
import json, sys
from acc_sumo.studies.batch import run_batch
from acc_sumo.studies.sweep import RunSpec

if __name__ == "__main__":
    specs = [RunSpec(**fields) for fields in json.load(open(sys.argv[1]))]
    scheduler = None
    if sys.argv[3] == "dask":
        import distributed
        cluster = distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
        )
        scheduler = distributed.Client(cluster)
    report = run_batch(specs, sys.argv[2], workers=1, scheduler=scheduler)
    print(json.dumps(dict(report.counts)), flush=True)
"""
BOUND_S = 120.0
"""Generous bound on a child batch that must end (a stuck run ends ~5 s after its limit)."""


def make_spec(title: str = BASE["title"], lead_speed_mps: float = 15.0, timeout_s=None) -> RunSpec:
    data = copy.deepcopy(BASE)
    data["title"] = title
    data["vehicles"][0]["speed_mps"] = lead_speed_mps
    text = json.dumps([data, timeout_s], sort_keys=True)
    return RunSpec(
        key=hashlib.sha256(text.encode()).hexdigest()[:16],
        scenario_data=data,
        scenario_path="robustness.toml",
        controller="lqr",
        sensors="ideal",
        timeout_s=timeout_s,
        params={"sample": 0, "grid_index": 0, "vehicles[0].speed_mps": lead_speed_mps},
    )


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def blocked_batch(tmp_path: Path, scheduler: str) -> tuple[dict, Path, list[RunSpec]]:
    """A batch (own process and session) of a stuck run and a normal one, limit 1 s each:
    its counts by status, its folder, its specs. Fails if it has not ended within BOUND_S."""
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(BLOCKING_SITE)
    specs = [
        make_spec("BLOCK", 15.0, timeout_s=1.0),
        make_spec(lead_speed_mps=14.0, timeout_s=30.0),
    ]
    (tmp_path / "specs.json").write_text(json.dumps([dataclasses.asdict(s) for s in specs]))
    (tmp_path / "batch.py").write_text(textwrap.dedent(BATCH_SCRIPT))
    path = os.pathsep.join([str(site), *filter(None, [os.environ.get("PYTHONPATH")])])
    env = {**os.environ, "PYTHONPATH": path, "BLOCK_PORT": str(free_port())}
    out = tmp_path / "out"
    command = [sys.executable, str(tmp_path / "batch.py"), str(tmp_path / "specs.json"), str(out)]
    child = subprocess.Popen(
        [*command, scheduler], env=env, stdout=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        stdout, _ = child.communicate(timeout=BOUND_S)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        child.communicate()
        pytest.fail(f"the batch with a stuck run did not end within {BOUND_S} s")
    assert child.returncode == 0, stdout
    # Nothing is left: no process of the batch's session, nobody listening on the port.
    wait_until(lambda: not session_processes(child.pid), 30.0, "the batch's processes to end")
    with socket.socket() as probe:
        probe.bind(("", int(env["BLOCK_PORT"])))
    return json.loads(stdout.strip().splitlines()[-1]), out, specs


def session_processes(session: int) -> set[int]:
    """Live (not zombie) processes of the session ``session``."""
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            with contextlib.suppress(OSError, IndexError, ValueError):
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                if fields[0] != "Z" and int(fields[3]) == session:
                    found.add(int(entry.name))
    return found


def wait_until(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, f"timed out after {timeout_s} s waiting for {what}"
        time.sleep(0.05)


@pytest.mark.slow
@pytest.mark.parametrize("scheduler", ["local", "dask"])
def test_a_run_stuck_inside_sumo_start_is_killed_and_recorded_as_timed_out(tmp_path, scheduler):
    if scheduler == "dask":
        pytest.importorskip("distributed")
    counts, out, (stuck, normal) = blocked_batch(tmp_path, scheduler)
    assert counts == {"timeout": 1, "ok": 1}
    rows = read_rows(out)
    assert rows[normal.key]["status"] == "ok"
    assert rows[stuck.key]["status"] == "timeout"
    assert rows[stuck.key]["error"].startswith("RunTimeout: run exceeded its 1 s limit")
    assert "was killed" in rows[stuck.key]["error"]


def test_a_forked_child_does_not_keep_the_batch_lock(tmp_path):
    """The batch process dies by kill -9 while a process it forked lives on: the folder's lock
    must be free at once (the child is only stopped at the end of the test)."""
    out = tmp_path / "out"
    script = textwrap.dedent(
        """\
        import multiprocessing, os, signal, sys, time
        from pathlib import Path
        from acc_sumo.studies.batch.storage import batch_lock

        with batch_lock(Path(sys.argv[1])):
            child = multiprocessing.get_context("fork").Process(target=time.sleep, args=(600,))
            child.start()
            print(child.pid, flush=True)
            os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    printed = tmp_path / "stdout.txt"  # a file: the forked child keeps a pipe open
    with printed.open("w") as stdout:
        batch = subprocess.Popen([sys.executable, "-c", script, str(out)], stdout=stdout)
    batch.wait(timeout=60)
    assert batch.returncode == -signal.SIGKILL
    forked = int(printed.read_text().split()[0])
    try:
        os.kill(forked, 0)  # still alive, as a worker can be a moment after its batch
        with batch_lock(out):
            pass
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.kill(forked, signal.SIGKILL)


def test_a_second_batch_of_this_process_is_refused(tmp_path):
    refused = pytest.raises(storage.BatchError, match="in use by another")
    with batch_lock(tmp_path), refused, batch_lock(tmp_path):
        pass
    with batch_lock(tmp_path):  # and the lock is free again afterwards
        pass


@pytest.fixture
def sweep_file(tmp_path: Path) -> Path:
    (tmp_path / "base.toml").write_text(BASE_TOML)
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP_TOML)
    return path


def batch(sweep: Path, out: Path, *extra: str) -> int:
    return main(["batch", str(sweep), "--out", str(out), "--workers", "1", "--quiet", *extra])


def test_resume_into_a_foreign_folder_is_refused_and_changes_nothing(sweep_file, tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "summary.md").write_text("my own notes\n")
    assert batch(sweep_file, out, "--resume") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert "--resume" in err and str(out) in err
    assert (out / "summary.md").read_text() == "my own notes\n"
    assert sorted(p.name for p in out.iterdir()) == ["summary.md"]


def test_resume_continues_only_a_batch_of_the_same_sweep(sweep_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert batch(sweep_file, out) == 0
    other = sweep_file.parent / "other.toml"
    other.write_text(SWEEP_TOML.replace("Three lead speeds", "Another sweep"))
    rows = {p.name: p.read_bytes() for p in (out / RUNS_DIR).glob("*.json")}
    capsys.readouterr()
    assert batch(other, out, "--resume") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "another sweep" in err, err
    # The same sweep with one more value is the same sweep: only the new run runs.
    grown = sweep_file.parent / "grown.toml"
    grown.write_text(SWEEP_TOML.replace("17.0]", "17.0, 19.0]"))
    assert batch(grown, out, "--resume") == 0
    assert "3 runs kept from an earlier batch" in capsys.readouterr().out
    for name, content in rows.items():
        assert (out / RUNS_DIR / name).read_bytes() == content


def _failing_fsync(fail_from: int):
    """``os.fsync`` that fails with "No space left on device" from its ``fail_from``-th call on
    a row file (the bytes already written stay in the temporary file)."""
    real, calls = os.fsync, []

    def fsync(fd: int) -> None:
        if "/runs/" in os.readlink(f"/proc/self/fd/{fd}"):
            calls.append(fd)
            if len(calls) >= fail_from:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(fd)

    return fsync


def test_a_row_that_cannot_be_written_is_one_line_and_keeps_what_was_saved(
    sweep_file, tmp_path, capsys, monkeypatch
):
    out = tmp_path / "out"
    monkeypatch.setattr(storage.os, "fsync", _failing_fsync(2))
    code = batch(sweep_file, out)
    monkeypatch.undo()
    err = capsys.readouterr().err.strip()
    assert code == storage.EXIT_STORAGE == 74
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert f"cannot write {out / RUNS_DIR}" in err and "No space left on device" in err
    assert "1 of 3 runs saved; rerun with --resume" in err
    runs = out / RUNS_DIR
    assert len(list(runs.glob("*.json"))) == 1
    assert not [p for p in runs.iterdir() if p.name.endswith(".tmp")], "partial file left"
    assert batch(sweep_file, out, "--resume") == 0
    assert len(list(runs.glob("*.json"))) == 3


def test_a_batch_with_failures_says_what_to_rerun(sweep_file, tmp_path, capsys):
    hopeless = sweep_file.parent / "hopeless.toml"
    hopeless.write_text(
        SWEEP_TOML.replace('sensors = "ideal"', 'sensors = "ideal"\ntimeout_s = 1e-6')
    )
    assert batch(hopeless, tmp_path / "out") == 1
    out = capsys.readouterr().out
    assert "3 of 3 runs saved; rerun with --resume --retry-failed" in out, out


def write_rows(out: Path, n: int) -> list[dict]:
    rows = []
    for i in range(n):
        row = {
            "key": f"k{i}",
            "controller": "lqr",
            "sensors": "ideal",
            "scenario_path": "s.toml",
            "status": "ok",
            "error": "",
            "min_gap_m": 10.0 + i,
            "collision": False,
        }
        write_row(out, row)
        rows.append(row)
    return rows


def test_an_edited_row_is_left_out_of_the_summary_with_one_note(tmp_path, capsys):
    write_rows(tmp_path, 3)
    path = tmp_path / RUNS_DIR / "k1.json"
    path.write_text(path.read_text().replace('"min_gap_m": 11.0', '"min_gap_m": "eleven"'))
    assert summarize_main(tmp_path) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and "'min_gap_m'" in err[0], err
    results = pd.read_parquet(tmp_path / "results.parquet")
    assert sorted(results["key"]) == ["k0", "k2"]


def test_a_row_with_an_unknown_status_is_run_again(tmp_path, capsys):
    specs = [make_spec(lead_speed_mps=v) for v in (13.0, 15.0)]
    for spec in specs:
        write_row(tmp_path, {"key": spec.key, "controller": "lqr", "status": "ok"})
    path = tmp_path / RUNS_DIR / f"{specs[1].key}.json"
    path.write_text(path.read_text().replace('"ok"', '"done"'))
    todo, kept = plan_runs(specs, tmp_path, resume=True, retry_failed=False)
    assert [s.key for s in todo] == [specs[1].key] and list(kept) == [specs[0].key]
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'status'" in err[0] and "'done'" in err[0], err
