"""Shipped scenario paths and one cached run of each per test session."""

from __future__ import annotations

from pathlib import Path

from acc_sumo.scenario import load_scenario
from acc_sumo.simulation import RunResult, SimulationSettings, run_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
SHIPPED = sorted(SCENARIOS.glob("*/*.toml"))

_runs: dict[tuple[str, str], RunResult] = {}


def shipped_run(relative: str, controller: str = "lqr") -> RunResult:
    """Run a shipped scenario once per test session (SUMO runs are the slow part)."""
    key = (relative, controller)
    if key not in _runs:
        scenario = load_scenario(SCENARIOS / relative)
        _runs[key] = run_scenario(scenario, SimulationSettings(controller=controller))
    return _runs[key]
