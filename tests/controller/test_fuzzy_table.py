"""The tabulated fuzzy surfaces against the Mamdani evaluation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from acc_sumo.controller import FollowLawOptions, make_controller
from acc_sumo.controller.fuzzy import OUTPUTS, FuzzyParams, FuzzyWeightScheduler
from acc_sumo.controller.fuzzy_table import (
    GRID_POINTS,
    FuzzyWeightTable,
    fingerprint,
    load_or_build,
)
from acc_sumo.controller.presets import PRESETS

TOLERANCE = 0.001
"""Largest error allowed, as a fraction of each output's range (0.1 %)."""


@pytest.fixture(scope="module")
def table() -> FuzzyWeightTable:
    return FuzzyWeightTable()


def test_within_0_1_percent_of_each_output_range_on_random_inputs(table):
    exact = FuzzyWeightScheduler(table.params)
    rng = np.random.default_rng(15)
    dd = rng.uniform(-40.0, 40.0, 3000)  # beyond the universes too: both saturate
    dv = rng.uniform(-25.0, 25.0, 3000)
    reference = np.array(exact.weights_grid(dd, dv)).T
    interpolated = np.array([table.weights(a, b) for a, b in zip(dd, dv, strict=True)])
    ranges = np.array([np.ptp(table.params.universe(name)) for name in OUTPUTS])
    error = np.abs(interpolated - reference).max(axis=0) / ranges
    assert np.all(error < TOLERANCE), f"largest errors (fraction of range): {error}"
    assert np.all(error > 0.0)  # it is an interpolation, not a copy of the exact answers


def test_grid_points_are_the_exact_values_and_the_edges_saturate(table):
    exact = FuzzyWeightScheduler(table.params)
    for dd, dv in [(-30.0, -20.0), (30.0, 20.0), (0.0, 0.0), (-30.0, 20.0)]:
        assert table.weights(dd, dv) == pytest.approx(exact.weights(dd, dv), abs=1e-6)
    assert table.weights(1e9, -1e9) == table.weights(30.0, -20.0)


def test_a_nan_input_gets_the_exact_answer(table):
    exact = FuzzyWeightScheduler(table.params).weights(math.nan, 3.0)
    np.testing.assert_array_equal(table.weights(math.nan, 3.0), exact)


def test_the_table_follows_the_parameters_and_is_stored_once(tmp_path):
    other = FuzzyParams(sigmoid_edge_membership=0.9)
    base, changed = FuzzyWeightScheduler(), FuzzyWeightScheduler(other)
    assert fingerprint(base) != fingerprint(changed)
    built = load_or_build(changed, tmp_path)
    assert built.shape == (*GRID_POINTS, len(OUTPUTS))
    assert len(list(tmp_path.glob("table-*.npy"))) == 1
    np.testing.assert_array_equal(load_or_build(changed, tmp_path), built)  # read back
    middle = (GRID_POINTS[0] // 2, GRID_POINTS[1] // 2)  # dd = dv = 0
    assert built[middle] == pytest.approx(changed.weights(0.0, 0.0), abs=1e-6)


def test_the_dynamic_mpc_uses_the_table_by_default_and_exact_on_request():
    preset = PRESETS[next(iter(PRESETS))]
    scheduler_of = {}
    for evaluation in ("table", "exact"):
        options = FollowLawOptions(fuzzy_evaluation=evaluation)
        law = make_controller("dynamic", preset, options).follow_law
        scheduler_of[evaluation] = law.weights.__closure__  # the scheduler the weights call
    kinds = {
        evaluation: {type(cell.cell_contents).__name__ for cell in cells}
        for evaluation, cells in scheduler_of.items()
    }
    assert "FuzzyWeightTable" in kinds["table"] and "FuzzyWeightScheduler" in kinds["exact"]
    with pytest.raises(ValueError, match="fuzzy_evaluation"):
        FollowLawOptions(fuzzy_evaluation="lookup")
