"""A full disk or a file the system refuses, in ``run``, ``compare`` and ``check``: one line
naming the file, exit code 74 (``EX_IOERR``), no partial file left, what was saved before it
kept."""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest
from shipped_runs import SCENARIOS

from acc_sumo.cli import main

VALID = """\
title = "t"
duration_s = 1.0
[ego]
speed_mps = 10.0
set_speed_mps = 12.0
[[vehicles]]
id = "lead"
lane = 0
gap_m = 30.0
speed_mps = 10.0
"""
EXIT_CANNOT_WRITE = 74


@pytest.fixture
def scenario(tmp_path: Path) -> Path:
    path = tmp_path / "inputs" / "s.toml"
    path.parent.mkdir()
    path.write_text(VALID)
    return path


def disk_full_midway(monkeypatch: pytest.MonkeyPatch, method: str, name: str) -> None:
    """``DataFrame.<method>`` writes half a file, then fails as a full disk does, when it
    writes a file whose name ends with ``name``."""
    original = getattr(pd.DataFrame, method)

    def failing(self, path, *args, **kwargs):
        if not str(path).endswith(name):
            return original(self, path, *args, **kwargs)
        Path(path).write_bytes(b"PAR1 half a file")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, method, failing)


def one_line(err: str, *fragments: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def no_partial_files(folder: Path) -> None:
    leftovers = [p for p in folder.rglob("*") if "partial" in p.name]
    assert not leftovers, leftovers


def test_run_on_a_full_disk_is_one_line_and_leaves_no_truncated_trace(
    scenario, tmp_path, monkeypatch, capsys
):
    disk_full_midway(monkeypatch, "to_parquet", "trace.parquet")
    out = tmp_path / "out"
    code = main(["run", str(scenario), "--sensors", "ideal", "--out", str(out), "--quiet"])
    assert code == EXIT_CANNOT_WRITE
    one_line(capsys.readouterr().err, str(out / "trace.parquet"), "No space left on device")
    assert not (out / "trace.parquet").exists()
    no_partial_files(out)


def test_run_with_an_unwritable_metrics_file_keeps_the_trace(scenario, tmp_path, capsys):
    """The system refuses ``metrics.json`` (a folder of that name is in the way): the trace
    written before it is kept, whole."""
    out = tmp_path / "out"
    (out / "metrics.json").mkdir(parents=True)
    argv = ["run", str(scenario), "--sensors", "ideal", "--out", str(out), "--quiet", "--force"]
    assert main(argv) == EXIT_CANNOT_WRITE
    one_line(capsys.readouterr().err, str(out / "metrics.json"), "cannot write")
    assert len(pd.read_parquet(out / "trace.parquet")) == 21
    no_partial_files(out)


def test_compare_on_a_full_disk_is_one_line(scenario, tmp_path, monkeypatch, capsys):
    disk_full_midway(monkeypatch, "to_parquet", "trace.parquet")
    out = tmp_path / "out"
    argv = ["compare", str(scenario), "--controllers", "lqr", "--sensors", "ideal"]
    assert main([*argv, "--out", str(out), "--quiet"]) == EXIT_CANNOT_WRITE
    one_line(capsys.readouterr().err, "trace.parquet", "No space left on device")
    assert not (out / "s" / "lqr" / "trace.parquet").exists()
    no_partial_files(out)


def test_compare_whose_table_cannot_be_written_keeps_the_runs(
    scenario, tmp_path, monkeypatch, capsys
):
    disk_full_midway(monkeypatch, "to_csv", "summary.csv")
    out = tmp_path / "out"
    argv = ["compare", str(scenario), "--controllers", "lqr", "--sensors", "ideal"]
    assert main([*argv, "--out", str(out), "--quiet"]) == EXIT_CANNOT_WRITE
    one_line(capsys.readouterr().err, str(out / "summary.csv"))
    assert (out / "s" / "lqr" / "metrics.json").exists()
    assert (out / "s" / "comparison.csv").exists()
    assert not (out / "summary.csv").exists()
    no_partial_files(out)


def test_check_whose_table_cannot_be_written_is_one_line(tmp_path, monkeypatch, capsys):
    suite = tmp_path / "suite"
    suite.mkdir()
    shutil.copy(SCENARIOS / "maneuvers" / "openpilot_approach_stopped_20mps_90m.toml", suite)
    disk_full_midway(monkeypatch, "to_csv", "check.csv")
    out = tmp_path / "out"
    argv = ["check", str(suite), "--controllers", "lqr", "--sensors", "ideal", "--workers", "1"]
    assert main([*argv, "--out", str(out), "--quiet"]) == EXIT_CANNOT_WRITE
    one_line(capsys.readouterr().err, str(out / "check.csv"), "No space left on device")
    assert not (out / "check.csv").exists()
    assert (out / "batch" / "results.parquet").exists()  # the runs are kept
    no_partial_files(out)


@pytest.fixture
def tiny_disk(tmp_path: Path):
    """A 64 KiB tmpfs (root only; skipped where mounting is not permitted)."""
    mount = tmp_path / "disk"
    mount.mkdir()
    tool = shutil.which("mount")
    if tool is None or os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root and mount(8)")
    mounted = subprocess.run(
        [tool, "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mount)],
        capture_output=True,
        check=False,
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", str(mount)], check=False)


def test_run_on_a_really_full_disk(scenario, tiny_disk, capsys):
    """A 64 KiB disk filled but for 12 KiB: the folder, its marker and manifest fit, the trace
    (about 24 KiB) does not."""
    free = os.statvfs(tiny_disk).f_bavail * os.statvfs(tiny_disk).f_frsize
    (tiny_disk / "filler").write_bytes(b"\0" * (free - 12 * 1024))
    out = tiny_disk / "out"
    code = main(["run", str(scenario), "--sensors", "ideal", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == EXIT_CANNOT_WRITE, err
    one_line(err, str(out), "No space left on device")
    assert not (out / "trace.parquet").exists()
    no_partial_files(out)


def test_run_onto_a_disk_with_no_room_at_all(scenario, tiny_disk, capsys):
    """Not even the folder's marker fits: the same line and exit code, before any run."""
    free = os.statvfs(tiny_disk).f_bavail * os.statvfs(tiny_disk).f_frsize
    (tiny_disk / "filler").write_bytes(b"\0" * free)
    out = tiny_disk / "out"
    code = main(["run", str(scenario), "--sensors", "ideal", "--out", str(out), "--quiet"])
    assert code == EXIT_CANNOT_WRITE
    one_line(capsys.readouterr().err, str(out), "No space left on device")
    assert not (out / "trace.parquet").exists()
