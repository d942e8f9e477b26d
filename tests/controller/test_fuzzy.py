"""Fuzzy weight scheduler (Eq. 25-26): Table 1, the paper's rule logic, saturation, and agreement
with scikit-fuzzy as an independent Mamdani oracle built on the same sets and rules."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from acc_sumo.controller.fuzzy import (
    FITTED_OUTPUT_SHAPE,
    INPUT_SETS,
    INPUTS,
    OUTPUT_SETS,
    OUTPUTS,
    PRINTED_WEIGHTS,
    FuzzyParams,
    FuzzyWeightScheduler,
    fit_output_shapes,
    membership,
    printed_weight_errors,
    rule_table,
)

PARAMS = FuzzyParams()
SCHEDULER = FuzzyWeightScheduler(PARAMS)
RANGES = {v: PARAMS.universe(v) for v in OUTPUTS}
SPAN = {v: hi - lo for v, (lo, hi) in RANGES.items()}

# Table 1 of the paper, typed again cell by cell: (dd set, dv set) -> (w_d, w_v, w_a).
PAPER_TABLE_1 = {
    ("SN", "SN"): ("L", "L", "T"), ("SN", "MN"): ("L", "L", "T"), ("SN", "ZO"): ("L", "M", "S"),
    ("SN", "MP"): ("L", "S", "M"), ("SN", "SP"): ("L", "S", "L"),
    ("MN", "SN"): ("M", "L", "T"), ("MN", "MN"): ("M", "M", "S"), ("MN", "ZO"): ("M", "M", "M"),
    ("MN", "MP"): ("M", "S", "M"), ("MN", "SP"): ("M", "S", "L"),
    ("ZO", "SN"): ("M", "M", "S"), ("ZO", "MN"): ("S", "M", "S"), ("ZO", "ZO"): ("S", "M", "M"),
    ("ZO", "MP"): ("S", "S", "M"), ("ZO", "SP"): ("S", "T", "L"),
    ("MP", "SN"): ("S", "M", "S"), ("MP", "MN"): ("T", "M", "S"), ("MP", "ZO"): ("T", "S", "M"),
    ("MP", "MP"): ("T", "S", "M"), ("MP", "SP"): ("T", "S", "L"),
    ("SP", "SN"): ("T", "M", "M"), ("SP", "MN"): ("T", "M", "M"), ("SP", "ZO"): ("T", "S", "L"),
    ("SP", "MP"): ("T", "T", "M"), ("SP", "SP"): ("T", "T", "L"),
}  # fmt: skip

# Peaks of the inner input sets (MN, ZO, MP): -1/2, 0, +1/2 of the half-range.
CELL_CENTRES = {
    "dd": {"MN": -15.0, "ZO": 0.0, "MP": 15.0},
    "dv": {"MN": -10.0, "ZO": 0.0, "MP": 10.0},
}


def fraction(variable: str, value: float) -> float:
    """Position of ``value`` in its output universe, 0 at the low end, 1 at the high end."""
    return (value - RANGES[variable][0]) / SPAN[variable]


# --- (d) Table 1 -------------------------------------------------------------------------------


def test_table_1_matches_the_paper_cell_by_cell():
    table = rule_table()
    assert len(table) == 25
    assert table == PAPER_TABLE_1


# --- (a) scikit-fuzzy oracle -------------------------------------------------------------------


@pytest.fixture(scope="module")
def skfuzzy_system():
    """scikit-fuzzy Mamdani system (min/max, clipping, centroid) on the same sets and rules.

    Antecedent universes have a 0.01 step so the grid points lie on samples (no interpolation);
    consequents use the scheduler's own discretisation. The membership arrays come from the
    module's ``membership`` on those universes: the oracle checks inference, not shapes.
    """
    ctrl = pytest.importorskip("skfuzzy.control")
    variables = {}
    for name in INPUTS:
        lo, hi = PARAMS.universe(name)
        universe = np.round(np.linspace(lo, hi, round((hi - lo) / 0.01) + 1), 10)
        var = ctrl.Antecedent(universe, name)
        for label, mu in membership(name, universe, PARAMS).items():
            var[label] = mu
        variables[name] = var
    for name in OUTPUTS:
        universe = PARAMS.output_universe(name)
        var = ctrl.Consequent(universe, name, defuzzify_method="centroid")
        for label, mu in membership(name, universe, PARAMS).items():
            var[label] = mu
        variables[name] = var
    rules = [
        ctrl.Rule(
            variables["dd"][dd_set] & variables["dv"][dv_set],
            [variables[out][s] for out, s in zip(OUTPUTS, outs, strict=True)],
        )
        for (dd_set, dv_set), outs in PAPER_TABLE_1.items()
    ]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # inside scikit-fuzzy 0.5.0
def test_agrees_with_scikit_fuzzy_on_a_21_by_21_grid(skfuzzy_system):
    dd, dv = np.meshgrid(np.linspace(*PARAMS.dd_range_m, 21), np.linspace(*PARAMS.dv_range_mps, 21))
    skfuzzy_system.input["dd"] = dd  # array input: one compute() for all 441 points
    skfuzzy_system.input["dv"] = dv
    skfuzzy_system.compute()
    ours = SCHEDULER.weights_grid(dd, dv)
    pointwise = np.array(
        [SCHEDULER.weights(a, b) for a, b in zip(dd.ravel(), dv.ravel(), strict=True)]
    )
    np.testing.assert_allclose(np.stack([o.ravel() for o in ours], axis=1), pointwise, atol=1e-12)
    report = {}
    for j, name in enumerate(OUTPUTS):
        err = np.abs(pointwise[:, j] - skfuzzy_system.output[name].ravel()) / SPAN[name]
        k = int(np.argmax(err))
        report[name] = (float(err[k]), (float(dd.ravel()[k]), float(dv.ravel()[k])))
    print(
        "max disagreement vs scikit-fuzzy [% of range]:",
        {name: f"{100 * e:.4f} at (dd, dv) = {at}" for name, (e, at) in report.items()},
    )
    for name, (err, at) in report.items():
        assert err < 0.01, f"{name}: {100 * err:.3f} % of its range at (dd, dv) = {at}"


# --- (b) rule logic of the paper (Sec. 4.2, items 1-4) -----------------------------------------


def test_close_and_closing_fast_weights_distance_and_speed_not_comfort():
    w = dict(zip(OUTPUTS, SCHEDULER.weights(-30.0, -20.0), strict=True))
    assert fraction("w_d", w["w_d"]) > 0.75
    assert fraction("w_v", w["w_v"]) > 0.75
    assert fraction("w_a", w["w_a"]) < 0.25


def test_far_and_opening_weights_comfort_not_distance():
    w = dict(zip(OUTPUTS, SCHEDULER.weights(30.0, 20.0), strict=True))
    assert fraction("w_d", w["w_d"]) < 0.25
    assert fraction("w_v", w["w_v"]) < 0.25
    assert fraction("w_a", w["w_a"]) > 0.75


def test_close_but_opening_keeps_distance_and_comfort_high():
    w = dict(zip(OUTPUTS, SCHEDULER.weights(-30.0, 20.0), strict=True))
    assert fraction("w_d", w["w_d"]) > 0.75
    assert fraction("w_a", w["w_a"]) > 0.75


# Triangle peaks of the output sets S and M sit at 1/3 and 2/3 of the range. At an inner cell
# centre that cell's rule fires at 1 and the neighbouring triangles at 0, but an adjacent outer
# sigmoid is still 0.05 there (1 - sigmoid_edge_membership), so its rules fire weakly and pull
# the centroid by up to 2.4 % of the range: hence the 3 % tolerance.
SET_FRACTION = {"S": 1.0 / 3.0, "M": 2.0 / 3.0}
INNER = ("MN", "ZO", "MP")


@pytest.mark.parametrize(
    ("dd_set", "dv_set"), [(a, b) for a in INNER for b in INNER], ids=lambda s: s
)
def test_inner_cell_centres_give_the_table_sets(dd_set, dv_set):
    dd, dv = CELL_CENTRES["dd"][dd_set], CELL_CENTRES["dv"][dv_set]
    w = SCHEDULER.weights(dd, dv)
    for name, out_set, value in zip(OUTPUTS, PAPER_TABLE_1[(dd_set, dv_set)], w, strict=True):
        got = fraction(name, value)
        if out_set in SET_FRACTION:
            assert got == pytest.approx(SET_FRACTION[out_set], abs=0.03), (name, out_set)
        elif out_set == "T":
            assert got < 0.25, (name, out_set, got)
        else:
            assert got > 0.75, (name, out_set, got)


def test_zero_error_gives_small_distance_and_moderate_speed_and_comfort():
    w_d, w_v, w_a = SCHEDULER.weights(0.0, 0.0)
    assert (w_d, w_v, w_a) == pytest.approx((0.5, 2.0 / 3.0, 2.0 / 3.0), abs=0.005)


# --- (c) saturation and output bounds ----------------------------------------------------------


@pytest.mark.parametrize(
    ("outside", "edge"),
    [
        ((-80.0, -50.0), (-30.0, -20.0)),
        ((80.0, 50.0), (30.0, 20.0)),
        ((-31.0, 5.0), (-30.0, 5.0)),
        ((12.0, 21.0), (12.0, 20.0)),
        ((1e9, -1e9), (30.0, -20.0)),
    ],
    ids=["low-low", "high-high", "dd-low", "dv-high", "huge"],
)
def test_inputs_saturate_at_the_universe_edge(outside, edge):
    assert SCHEDULER.weights(*outside) == SCHEDULER.weights(*edge)
    grid = SCHEDULER.weights_grid(np.array([outside[0]]), np.array([outside[1]]))
    assert tuple(float(g[0]) for g in grid) == pytest.approx(SCHEDULER.weights(*edge))


def test_outputs_stay_inside_their_universes():
    rng = np.random.default_rng(1)
    dd = rng.uniform(-60.0, 60.0, 2000)
    dv = rng.uniform(-40.0, 40.0, 2000)
    for name, values in zip(OUTPUTS, SCHEDULER.weights_grid(dd, dv), strict=True):
        lo, hi = RANGES[name]
        assert np.all((values >= lo) & (values <= hi)), name


def test_grid_equals_pointwise_evaluation():
    rng = np.random.default_rng(2)
    dd = rng.uniform(-35.0, 35.0, 300)
    dv = rng.uniform(-25.0, 25.0, 300)
    grid = np.stack(SCHEDULER.weights_grid(dd, dv), axis=1)
    pointwise = np.array([SCHEDULER.weights(a, b) for a, b in zip(dd, dv, strict=True)])
    np.testing.assert_allclose(grid, pointwise, atol=1e-12)
    mesh = SCHEDULER.weights_grid(*np.meshgrid(np.linspace(-30, 30, 7), np.linspace(-20, 20, 5)))
    assert all(m.shape == (5, 7) for m in mesh)


def test_weights_are_plain_floats():
    """Speed is measured by ``acc-sumo bench``, not asserted here."""
    w = SCHEDULER.weights(3.0, -2.0)
    assert all(type(x) is float for x in w)


# --- shapes and parameters ---------------------------------------------------------------------


def test_sets_are_evenly_spread_and_cover_the_universe():
    for name in INPUTS + OUTPUTS:
        lo, hi = PARAMS.universe(name)
        x = np.linspace(lo, hi, 1001)
        mu = membership(name, x, PARAMS)
        assert tuple(mu) == (INPUT_SETS if name in INPUTS else OUTPUT_SETS)
        if name in INPUTS:  # the inputs stay evenly spread: no gaps
            assert np.all(np.max(np.stack(list(mu.values())), axis=0) >= 0.45), name
        outer = list(mu)
        edge = PARAMS.sigmoid_shape(name)[1]
        assert mu[outer[0]][0] == pytest.approx(edge)
        assert mu[outer[-1]][-1] == pytest.approx(edge)
    dd_mu = membership("dd", np.array([-22.5, -15.0, 0.0, 15.0, 22.5]), PARAMS)
    assert dd_mu["SN"][0] == pytest.approx(0.5)
    assert dd_mu["SP"][-1] == pytest.approx(0.5)
    assert (dd_mu["MN"][1], dd_mu["ZO"][2], dd_mu["MP"][3]) == (1.0, 1.0, 1.0)


@pytest.mark.parametrize(
    "change",
    [
        {"dd_range_m": (5.0, -5.0)},
        {"w_v_range": (0.0, 0.0)},
        {"output_points": 3},
        {"sigmoid_crossover": 1.0},
        {"sigmoid_edge_membership": 0.4},
    ],
    ids=lambda c: next(iter(c)),
)
def test_invalid_parameters_raise(change):
    with pytest.raises(ValueError):
        dataclasses.replace(PARAMS, **change)


def test_unknown_variable_raises():
    with pytest.raises(KeyError):
        membership("speed", 0.0)  # type: ignore[arg-type]


# --- output shapes fitted to the paper's printed weights ------------------------------------


def test_the_default_output_shapes_are_the_fit():
    assert (PARAMS.output_sigmoid_crossover, PARAMS.output_sigmoid_edge_membership) == (
        FITTED_OUTPUT_SHAPE
    )
    assert fit_output_shapes() == pytest.approx(FITTED_OUTPUT_SHAPE, abs=2e-3)


def test_the_fit_meets_the_printed_q_d_where_evenly_spread_sets_miss_it():
    even = FuzzyParams(output_sigmoid_crossover=None, output_sigmoid_edge_membership=None)
    before = np.exp(printed_weight_errors(even)) * 0.22
    after = np.exp(printed_weight_errors(PARAMS)) * 0.22
    assert before.min() > 0.9  # Q_d 0.94-0.99 where the paper prints 0.22
    saturated = [dd >= 30.0 for dd, _ in PRINTED_WEIGHTS[0].inputs]
    np.testing.assert_allclose(after[saturated], 0.22, rtol=0.05)
    assert after.max() < 0.5


def test_the_fitted_shapes_keep_the_papers_weight_orderings():
    scheduler = FuzzyWeightScheduler(PARAMS)
    for dd, dv in PRINTED_WEIGHTS[0].inputs:  # Fig. 8(e): Q_a and Q_v above Q_d
        w_d, w_v, w_a = scheduler.weights(dd, dv)
        assert 5 * w_v > 5 * w_d and 5 * w_a > 5 * w_d
    before = scheduler.weights(20.0, 0.0)  # Fig. 7(e): at the cut-in (too close, closing)
    cut_in = scheduler.weights(-17.0, -8.8)
    assert cut_in[0] > 2 * before[0]  # Q_d increases sharply
    assert cut_in[1] >= before[1]  # Q_v increases (slightly)
    assert cut_in[2] < before[2]  # Q_a decreases
