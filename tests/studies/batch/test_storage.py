"""A batch's files: row files whole or absent, the results table, what a resume still runs."""

from __future__ import annotations

import json

import pytest

from acc_sumo.studies.batch.storage import (
    RUNS_DIR,
    BatchError,
    plan_runs,
    read_rows,
    rows_table,
    write_row,
)
from acc_sumo.studies.sweep import RunSpec


def spec(key: str) -> RunSpec:
    return RunSpec(
        key=key,
        scenario_data={},
        scenario_path="s.toml",
        controller="lqr",
        sensors="ideal",
        timeout_s=None,
        params={},
    )


def test_rows_are_read_back_and_partial_files_ignored(tmp_path, capsys):
    write_row(tmp_path, {"key": "a", "status": "ok"})
    runs = tmp_path / RUNS_DIR
    (runs / ".b.json.123.tmp").write_text('{"key": "b"')  # a write cut short by a kill
    (runs / "c.json").write_text("{not json")
    assert read_rows(tmp_path) == {"a": {"key": "a", "status": "ok"}}
    assert "c.json" in capsys.readouterr().err
    assert json.loads((runs / "a.json").read_text()) == {"key": "a", "status": "ok"}


def test_table_orders_identity_then_params_then_metrics():
    rows = [
        {"min_gap_m": 3.0, "param.b": 1, "key": "k2", "status": "ok", "param.a": 2},
        {"min_gap_m": 4.0, "param.b": 2, "key": "k1", "status": "ok", "param.a": 1},
    ]
    table = rows_table(rows)
    assert list(table.columns) == ["key", "status", "param.a", "param.b", "min_gap_m"]
    assert list(table["key"]) == ["k1", "k2"]


def test_resume_runs_the_missing_and_with_retry_the_failed(tmp_path):
    specs = [spec("ok"), spec("failed"), spec("new")]
    write_row(tmp_path, {"key": "ok", "status": "ok"})
    write_row(tmp_path, {"key": "failed", "status": "failed"})
    with pytest.raises(BatchError, match="--resume"):
        plan_runs(specs, tmp_path, resume=False, retry_failed=False)
    todo, kept = plan_runs(specs, tmp_path, resume=True, retry_failed=False)
    assert [s.key for s in todo] == ["new"] and set(kept) == {"ok", "failed"}
    todo, kept = plan_runs(specs, tmp_path, resume=True, retry_failed=True)
    assert [s.key for s in todo] == ["failed", "new"] and set(kept) == {"ok"}


def test_duplicate_keys_are_refused(tmp_path):
    with pytest.raises(BatchError, match="duplicate"):
        plan_runs([spec("a"), spec("a")], tmp_path, resume=False, retry_failed=False)
