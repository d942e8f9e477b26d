"""The table of the MPC's soft-constraint families (Eq. 18-22), read by MPC, metrics, report."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from acc_sumo.controller.mpc import MpcParams, MpcProblem, grouped_relaxation
from acc_sumo.controller.soft_constraints import (
    SOFT_CONSTRAINTS,
    family_index,
    family_names,
    input_family_names,
    output_family_names,
    soft_constraint,
)
from acc_sumo.metrics import METRIC_INFO, mpc_bounds


def test_families_in_the_slack_order_of_eq_22():
    assert family_names() == ("dd", "dv", "du", "u", "v")
    assert [c.slack for c in SOFT_CONSTRAINTS] == [f"eps_{i}" for i in range(1, 6)]
    assert [family_index(name) for name in family_names()] == list(range(5))


def test_inputs_are_the_move_and_the_input_of_eq_20():
    assert input_family_names() == ("du", "u")
    assert output_family_names() == ("dd", "dv", "v")
    assert {soft_constraint(n).equation for n in input_family_names()} == {"Eq. (20)"}


def test_each_family_reads_its_bounds_from_the_mpc_parameters():
    mpc = MpcParams()
    names = {f.name for f in dataclasses.fields(MpcParams)}
    for constraint in SOFT_CONSTRAINTS:
        assert constraint.params_field in names
        assert constraint.bounds(mpc) == getattr(mpc, constraint.params_field)
    assert mpc_bounds(mpc) == {c.name: c.bounds(mpc) for c in SOFT_CONSTRAINTS}


def test_unknown_family_is_a_key_error_naming_the_families():
    with pytest.raises(KeyError, match="dd"):
        soft_constraint("a")


def test_mpc_rows_follow_the_table():
    """Each family's rows of ``A`` (lower, then upper bounds) in table order; dd, dv, v over
    N_p steps, du and u over N_c."""
    params = MpcParams(horizon_steps=6, control_steps=2)
    problem = MpcProblem(params)
    lengths = {"dd": 6, "dv": 6, "du": 2, "u": 2, "v": 6}
    one_side = np.concatenate(
        [np.full(lengths[name], family_index(name)) for name in family_names()]
    )
    expected = np.concatenate([one_side, one_side, np.arange(len(SOFT_CONSTRAINTS))])
    assert np.array_equal(problem.constraint_family, expected)


def test_grouped_relaxation_splits_inputs_from_outputs():
    pairs = dict(zip(family_names(), grouped_relaxation(1.0, 0.25), strict=True))
    assert all(pairs[n] == (-0.25, 0.25) for n in input_family_names())
    assert all(pairs[n] == (-1.0, 1.0) for n in output_family_names())


def test_metric_units_are_the_tables():
    for constraint in SOFT_CONSTRAINTS:
        assert METRIC_INFO[f"soft_{constraint.name}_max_relaxation"].unit == constraint.unit
        assert METRIC_INFO[f"exceed_{constraint.name}_max"].unit == constraint.unit
