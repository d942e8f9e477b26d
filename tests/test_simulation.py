"""Closed-loop behaviour on the shipped scenarios and the physics of steady following."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from shipped_runs import SCENARIOS, SHIPPED, shipped_run

from acc_sumo.controller import PRESETS
from acc_sumo.controller.acc import AccParams
from acc_sumo.controller.lqr import LqrParams, lqr_gain
from acc_sumo.controller.model import FollowingModelParams
from acc_sumo.controller.spacing import SpacingParams
from acc_sumo.metrics import energy_metrics, limit_exceedance, mpc_bounds
from acc_sumo.scenario import Scenario, load_scenario, parse_scenario
from acc_sumo.scenario.profiles import profile_settings
from acc_sumo.simulation import SimulationSettings, resolve_profile, run_scenario
from acc_sumo.vehicle.params import VehicleParams

REQUIRED_COLUMNS = [
    "t_s",
    "mode",
    "x_ego_m",
    "v_ego_mps",
    "a_ego_mps2",
    "a_des_mps2",
    "jerk_mps3",
    "gap_m",
    "v_lead_mps",
    "d_safe_m",
    "dd_m",
    "dv_mps",
    "torque_nm",
    "brake_pressure_kpa",
    "actuator",
]


def test_cut_in_cruises_then_settles_behind_the_cut_in_car():
    trace = shipped_run("cut_in/paper_fig7.toml").trace
    before = trace[trace["t_s"] < 7.0]
    assert (before["mode"] == "cruise").all()
    assert before["v_ego_mps"].iloc[-1] > 23.5, "host should approach its 25 m/s set speed"
    assert before["v_ego_mps"].is_monotonic_increasing
    after = trace[trace["t_s"] > 7.2]
    assert (after["mode"] == "follow").all()
    assert trace["v_ego_mps"].iloc[-1] == pytest.approx(15.0, abs=0.5)
    assert not trace["collision"].any()


def test_lqr_a_des_on_the_trace_is_minus_k_x():
    trace = shipped_run("cut_in/paper_fig7.toml").trace
    follow = trace[(trace["mode"] == "follow") & (trace["mode_transfer"] == 0)]
    x = follow[["dd_m", "dv_mps", "a_ego_mps2"]].to_numpy()
    expected = -x @ lqr_gain(LqrParams(), FollowingModelParams())
    np.testing.assert_allclose(follow["a_des_mps2"], expected, atol=1e-9)
    assert len(follow) > 200


def test_steady_following_gap_equals_the_spacing_formula():
    """A lead at constant 20 m/s: the host settles at d = tau1 v + l (dv = 0)."""
    scenario = parse_scenario(
        {
            "title": "steady follow",
            "duration_s": 60.0,
            "ego": {"speed_mps": 18.0, "set_speed_mps": 30.0},
            "vehicles": [{"id": "lead", "lane": 0, "gap_m": 30.0, "speed_mps": 20.0}],
        }
    )
    trace = run_scenario(scenario, SimulationSettings(sensors="ideal")).trace
    end = trace[trace["t_s"] > 55.0]
    spacing = SpacingParams()
    expected_gap = spacing.time_gap_s * 20.0 + spacing.min_spacing_m
    assert end["v_ego_mps"].to_numpy() == pytest.approx(20.0, abs=0.05)
    assert end["gap_m"].to_numpy() == pytest.approx(expected_gap, abs=0.1)
    assert end["d_safe_m"].to_numpy() == pytest.approx(expected_gap, abs=0.1)


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_scenarios_run_with_lqr_and_look_plausible(path):
    relative = f"{path.parent.name}/{path.name}"
    result = shipped_run(relative)
    trace, metrics = result.trace, result.metrics
    assert set(REQUIRED_COLUMNS) <= set(trace.columns)
    assert not metrics["collision"]
    assert metrics["ended_by"] == "duration"
    assert (trace["v_ego_mps"] >= 0).all()
    assert trace["a_ego_mps2"].between(-10.0, 8.0).all()
    assert set(trace["actuator"]) <= {"drive", "brake"}
    driving = trace["actuator"] == "drive"
    assert (trace.loc[driving, "brake_pressure_kpa"] == 0).all()
    assert (trace.loc[~driving, "torque_nm"] == 0).all()
    assert np.allclose(np.diff(trace["t_s"]), 0.05)


def test_stopped_target_host_creeps_up_and_stops_at_the_minimum_spacing():
    trace = shipped_run("stop_and_go/paper_table3.toml").trace
    spacing = SpacingParams()
    assert trace["v_ego_mps"].max() > 0.5
    assert trace["v_ego_mps"].iloc[-1] < 0.05
    assert trace["gap_m"].iloc[-1] == pytest.approx(spacing.min_spacing_m, abs=0.5)


def test_stop_and_go_host_comes_to_rest_and_pulls_away():
    """The paper's LQR as printed (the paper profile: no AEB to add margin)."""
    scenario = load_scenario(SCENARIOS / "stop_and_go/lead_stop_and_go.toml")
    trace = run_scenario(scenario, SimulationSettings(sensors="ideal", profile="paper")).trace
    stops = trace[(trace["t_s"] > 14) & (trace["t_s"] < 22)]
    assert stops["v_ego_mps"].min() < 0.05
    # the paper's LQR trails a braking lead by dd = -5.17 b (b = 1 m/s^2): it stops ~0.6 m short
    assert 0.3 < trace["gap_m"].min() < 2.0
    assert trace["v_ego_mps"].iloc[-1] == pytest.approx(10.0, abs=1.0)


def test_approach_settles_behind_the_slower_car():
    trace = shipped_run("approach/paper_fig8.toml").trace
    assert trace["v_ego_mps"].iloc[-1] == pytest.approx(25.0, abs=0.5)
    assert (trace["mode"] == "follow").all()


def test_a_run_over_its_wall_clock_limit_stops_with_run_timeout():
    from acc_sumo.simulation import RunTimeout

    scenario = parse_scenario(
        {"title": "long", "duration_s": 600.0, "ego": {"speed_mps": 0.0, "set_speed_mps": 1.0}}
    )
    with pytest.raises(RunTimeout, match="limit"):
        run_scenario(scenario, SimulationSettings(sensors="ideal", timeout_s=0.5))
    # libsumo was closed: the next run starts normally
    assert (
        run_scenario(
            parse_scenario(
                {
                    "title": "short",
                    "duration_s": 1.0,
                    "ego": {"speed_mps": 0.0, "set_speed_mps": 1.0},
                }
            ),
            SimulationSettings(sensors="ideal"),
        ).metrics["ended_by"]
        == "duration"
    )


def test_fig7_metrics_carry_the_cruise_speed_error():
    """Fig. 7 starts with 7 s of cruise toward the 25 m/s set speed: the error is a number."""
    result = shipped_run("cut_in/paper_fig7.toml")
    trace = result.trace
    cruise = trace[trace["mode"] == "cruise"]
    expected = float(np.sqrt(np.mean((cruise["v_ego_mps"] - 25.0) ** 2)))
    assert result.metrics["cruise_speed_error_rms_mps"] == pytest.approx(expected)
    assert result.metrics["cruise_speed_error_rms_mps"] > 1.0


def test_energy_metrics_use_the_runs_vehicle():
    scenario = load_scenario(SCENARIOS / "cut_in/paper_fig7.toml")
    vehicle = replace(VehicleParams(), drivetrain_efficiency=0.6)
    settings = SimulationSettings(sensors="ideal", vehicle=vehicle)
    result = run_scenario(replace(scenario, duration_s=3.0), settings)
    own = energy_metrics(result.trace, vehicle)["energy_drawn_wh"]
    default = energy_metrics(result.trace, VehicleParams())["energy_drawn_wh"]
    assert result.metrics["energy_drawn_wh"] == pytest.approx(own)
    assert own != pytest.approx(default)


def test_soft_limit_bounds_are_the_runs_mpc_parameters(monkeypatch):
    """The exceedance metrics measure the run against its own preset's Eq. (18)-(21) bounds."""
    preset = PRESETS["simulation"]
    tight = replace(preset, mpc=replace(preset.mpc, u_bounds_mps2=(-0.5, 0.5)))
    monkeypatch.setitem(PRESETS, "simulation", tight)
    result = shipped_run_fresh("cut_in/paper_fig7.toml", "constant")
    expected = limit_exceedance(result.trace, mpc_bounds(tight.mpc))
    assert result.metrics["exceed_u_max"] == pytest.approx(expected["exceed_u_max"])
    loose = limit_exceedance(result.trace, mpc_bounds(preset.mpc))
    assert result.metrics["exceed_u_max"] > (loose["exceed_u_max"] or 0.0)


def shipped_run_fresh(relative: str, controller: str):
    scenario = load_scenario(SCENARIOS / relative)
    return run_scenario(scenario, SimulationSettings(controller=controller, sensors="ideal"))


DOCUMENTED_TRANSFER_JERK_MPS3 = 25.0
"""``AccParams.transfer_jerk_mps3`` as its docstring documents it."""


@pytest.mark.parametrize("sensors", ["ideal", "fusion"])
@pytest.mark.parametrize("controller", ["lqr", "constant", "dynamic"])
@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_mode_switches_are_bumpless(path, controller, sensors):
    """At every CC/FC switch, and while the transfer lasts, the command moves by at most the
    documented transfer jerk (``AccParams.transfer_jerk_mps3``) times the step."""
    trace = shipped_run(f"{path.parent.name}/{path.name}", controller, sensors).trace
    assert AccParams().transfer_jerk_mps3 == DOCUMENTED_TRANSFER_JERK_MPS3
    limit = DOCUMENTED_TRANSFER_JERK_MPS3 * 0.05 + 1e-9
    command = trace["a_demand_mps2"]
    step = command.diff().abs()
    step.iloc[0] = abs(command.iloc[0])  # the ACC starts from a zero command, in cruise
    switched = trace["mode"] != trace["mode"].shift(fill_value="cruise")
    at_switch = step[switched]
    assert (at_switch <= limit).all(), at_switch.max()
    assert (step[trace["mode_transfer"] == 1] <= limit).all()


# --------------------------------------------------------------------------------------------
# Run profiles: --profile > [safety] profile > production

PAPER_FILES = (
    "cut_in/paper_fig7.toml",
    "approach/paper_fig8.toml",
    "experiment/paper_fig12.toml",
    "stop_and_go/paper_table3.toml",
)
"""The scenario files that reproduce the paper: they pin the paper profile."""


def _closing_in(profile: str | None = None) -> Scenario:
    """3 s at 20 m/s, 15 m behind a car holding 15 m/s: the follow law asks about -4.9 m/s^2 at
    once, beyond the ISO authority's -3.6 m/s^2 at this speed."""
    data = {
        "title": "closing in",
        "duration_s": 3.0,
        "ego": {"speed_mps": 20.0, "set_speed_mps": 25.0},
        "vehicles": [{"id": "lead", "lane": 0, "gap_m": 15.0, "speed_mps": 15.0}],
    }
    if profile is not None:
        data["safety"] = {"profile": profile}
    return parse_scenario(data)


@pytest.mark.parametrize(
    ("pinned", "option", "expected"),
    [
        (None, None, "production"),
        ("paper", None, "paper"),
        ("paper", "production", "production"),
        ("production", "paper", "paper"),
    ],
    ids=["default", "scenario", "command-line-over-paper", "command-line-over-production"],
)
def test_the_profile_is_the_command_lines_then_the_scenarios_then_production(
    pinned, option, expected
):
    """Recorded in the metrics; production runs with the AEB (a count, not None) and the ISO
    authority (it limits the hard braking demand), the paper profile with neither."""
    settings = SimulationSettings(sensors="ideal", profile=option)
    result = run_scenario(_closing_in(pinned), settings)
    production = expected == "production"
    assert result.metrics["profile"] == expected
    assert (result.metrics["aeb_activations"] is not None) == production
    assert bool(result.trace["authority_limited"].any()) == production


@pytest.mark.parametrize("relative", PAPER_FILES)
def test_the_paper_scenario_files_pin_the_paper_profile(relative):
    scenario = load_scenario(SCENARIOS / relative)
    assert scenario.safety.profile == "paper"
    assert resolve_profile(scenario, SimulationSettings()) == profile_settings("paper")


def test_a_paper_file_runs_in_the_paper_profile():
    metrics = shipped_run("cut_in/paper_fig7.toml").metrics
    assert metrics["profile"] == "paper" and metrics["aeb_activations"] is None


def test_production_caps_the_follow_speed_at_the_set_speed_and_paper_does_not():
    """Fig. 8's approach: the paper's follow mode passes the 30 m/s set speed on its way to the
    slower car; ``--profile production`` (over the file's ``paper``) holds it, and so does the
    finer ``--limit-to-set-speed`` in the paper profile."""
    scenario = replace(load_scenario(SCENARIOS / "approach/paper_fig8.toml"), duration_s=10.0)
    set_speed = scenario.ego.set_speed_mps

    def max_speed(**settings) -> float:
        return run_scenario(scenario, SimulationSettings(sensors="ideal", **settings)).metrics[
            "max_speed_mps"
        ]

    assert max_speed() > set_speed + 2.0
    assert max_speed(profile="production") <= set_speed + 0.1
    assert max_speed(limit_to_set_speed=True) <= set_speed + 0.1


def test_the_finer_overrides_change_one_setting_of_the_profile():
    scenario = _closing_in()
    resolved = resolve_profile(scenario, SimulationSettings(authority="paper", aeb=False))
    production = profile_settings("production")
    assert resolved == replace(production, authority="paper", aeb=False)
    pinned = parse_scenario(
        {
            "title": "t",
            "duration_s": 1.0,
            "ego": {"speed_mps": 1.0, "set_speed_mps": 1.0},
            "safety": {"profile": "paper", "aeb": True},
        }
    )
    assert resolve_profile(pinned, SimulationSettings()) == replace(
        profile_settings("paper"), aeb=True
    )


@pytest.mark.parametrize("profile", ["paper", "production"])
def test_the_profiles_cut_in_horizon_reaches_the_perception(profile):
    from acc_sumo.simulation import ClosedLoop

    expected = profile_settings(profile).cut_in_horizon_s
    scenario = _closing_in(profile)
    ideal = ClosedLoop(scenario, SimulationSettings(sensors="ideal")).perception
    fused = ClosedLoop(scenario, SimulationSettings(sensors="fusion")).perception
    assert ideal.params.cut_in_horizon_s == expected
    assert fused.fusion.params.cut_in_horizon_s == expected
    assert (expected > 0.0) == (profile == "production")
