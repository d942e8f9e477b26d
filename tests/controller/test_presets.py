"""Each parameter has one home: the preset's following model (tau1, tau2, l, K_L, T_L)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from acc_sumo.controller import PRESET_NAMES, PRESETS, FollowLawOptions, make_controller
from acc_sumo.controller.lqr import lqr_gain
from acc_sumo.controller.model import continuous_model
from acc_sumo.signals import Timing


def _changed_preset(**spacing_changes):
    preset = PRESETS["simulation"]
    spacing = replace(preset.model.spacing, **spacing_changes)
    return replace(preset, model=replace(preset.model, spacing=spacing))


@pytest.mark.parametrize("controller", ["lqr", "constant", "dynamic"])
def test_changing_tau1_once_changes_spacing_model_and_law(controller):
    base, changed = PRESETS["simulation"], _changed_preset(time_gap_s=2.0)
    acc_base = make_controller(controller, base)
    acc = make_controller(controller, changed)
    assert acc.spacing.time_gap_s == 2.0
    assert acc.follow_law.model is changed.model
    a_base, _, _ = continuous_model(base.model)
    a_changed, _, _ = continuous_model(acc.follow_law.model)
    assert a_changed[0, 2] == pytest.approx(-(2.0 + 1.0))
    assert a_changed[0, 2] != a_base[0, 2]
    if controller == "lqr":
        np.testing.assert_allclose(acc.follow_law.gain, lqr_gain(changed.lqr, changed.model))
        assert not np.allclose(acc.follow_law.gain, acc_base.follow_law.gain)
    else:
        ts = acc.follow_law.problem.timing.step_s
        np.testing.assert_allclose(acc.follow_law.problem.a_c[:3, :3], np.eye(3) + a_changed * ts)


def test_changing_the_lower_time_constant_reaches_lqr_and_mpc():
    preset = PRESETS["simulation"]
    slow = replace(preset, model=replace(preset.model, lower_time_constant_s=1.0))
    for name in ("lqr", "dynamic"):
        law = make_controller(name, slow).follow_law
        a, b, _ = continuous_model(law.model)
        assert a[2, 2] == pytest.approx(-1.0)
        assert b[2, 0] == pytest.approx(0.98)


def test_the_minimum_spacing_floor_is_the_models():
    acc = make_controller("lqr", _changed_preset(min_spacing_m=7.0))
    assert acc.spacing.min_spacing_m == 7.0


def test_the_control_period_reaches_the_mpc_and_the_cruise_law():
    options = FollowLawOptions(timing=Timing(step_s=0.1, plant_substep_s=0.005))
    acc = make_controller("constant", PRESETS["simulation"], options)
    assert acc.timing.step_s == 0.1
    assert acc.follow_law.problem.timing.step_s == 0.1


def test_preset_names_are_the_preset_table_keys():
    assert (
        PRESET_NAMES
        == tuple(PRESETS)
        == (
            "simulation",
            "experiment",
            "simulation-literal",
            "experiment-literal",
            "simulation-fit",
            "experiment-fit",
        )
    )


def test_the_fit_presets_relax_only_the_input_families_by_the_fitted_r():
    from acc_sumo.controller.mpc import SLACK_FAMILIES
    from acc_sumo.controller.presets import FIT_INPUT_RELAXATION

    for name in ("simulation-fit", "experiment-fit"):
        mpc = PRESETS[name].mpc
        r = {family: mpc.relaxation_of(family) for family in SLACK_FAMILIES}
        assert r["du"] == r["u"] == (-FIT_INPUT_RELAXATION, FIT_INPUT_RELAXATION)
        assert r["dd"] == r["dv"] == r["v"] == (-1.0, 1.0)
        base = PRESETS[name.removesuffix("-fit")]
        assert PRESETS[name].constant_weights == base.constant_weights
        assert PRESETS[name].fuzzy_gains == base.fuzzy_gains
