"""Synthetic trace and results tables: the figures are drawn from these tables alone."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest


def follow_trace(speed_mps: float, lead_mps: float = 20.0, weights: bool = False) -> pd.DataFrame:
    """Twenty seconds of an ego at ``speed_mps`` closing in on a lead at ``lead_mps``."""
    t = np.arange(0.0, 20.0, 0.05)
    gap = 40.0 + (lead_mps - speed_mps) * t
    trace = pd.DataFrame(
        {
            "t_s": t,
            "v_ego_mps": np.full_like(t, speed_mps),
            "v_lead_mps": np.full_like(t, lead_mps),
            "a_ego_mps2": np.sin(t),
            "gap_m": gap,
            "d_safe_m": np.full_like(t, 25.0),
            "dd_m": gap - 25.0,
        }
    )
    if weights:
        trace["Q_d"], trace["Q_v"], trace["Q_a"] = 5.0 + np.cos(t), 3.0, 1.0
    return trace


@pytest.fixture(name="follow_trace")
def follow_trace_fixture():
    """:func:`follow_trace`, for tests that vary a run."""
    return follow_trace


@pytest.fixture
def traces() -> dict[str, pd.DataFrame]:
    """Three controllers' runs behind the same lead."""
    return {
        "lqr": follow_trace(21.0),
        "constant": follow_trace(22.0),
        "dynamic": follow_trace(23.0, weights=True),
    }


@pytest.fixture
def batch_results() -> pd.DataFrame:
    """A batch's results table: 3 controllers x 4 lead speeds (the grid) x 2 samples (a random
    initial gap, the same in every grid point), one failed run, no collision."""
    rng = np.random.default_rng(1)
    rows = []
    for controller in ("lqr", "constant", "dynamic"):
        for grid_index, speed in enumerate((11.0, 13.0, 15.0, 17.0)):
            for sample in (0, 1):
                rows.append(
                    {
                        "key": f"{controller}-{speed}-{sample}",
                        "controller": controller,
                        "status": "ok",
                        "param.sample": sample,
                        "param.grid_index": grid_index,
                        "param.vehicles[0].speed_mps": speed,
                        "param.vehicles[0].gap_m": (31.5, 27.25)[sample],
                        "collision": False,
                        "min_gap_m": speed / 2 + rng.normal(),
                        "min_ttc_s": None if speed > 15 else 3.0 + rng.normal(),
                        "max_decel_mps2": -2.0 + rng.normal(),
                        "max_abs_jerk_mps3": 3.0 + rng.normal(),
                    }
                )
    rows[0] = {**rows[0], "status": "failed", "min_gap_m": None}
    return pd.DataFrame(rows)
