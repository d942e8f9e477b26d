"""The AEB against a braking lead, in real SUMO runs: its trigger sees the lead's deceleration."""

from __future__ import annotations

from pathlib import Path

import pytest

from acc_sumo.scenario import load_scenario, parse_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario

MANEUVERS = Path(__file__).resolve().parents[2] / "scenarios" / "maneuvers"


def _lead_brakes(v_mps: float, time_gap_s: float, decel_mps2: float, brake_at_s: float = 2.0):
    """Steady following at ``v_mps`` and ``time_gap_s``; the lead brakes to a stop."""
    stop_s = brake_at_s + v_mps / decel_mps2
    return {
        "title": f"lead brakes at {decel_mps2} m/s^2 from {v_mps} m/s at {time_gap_s} s",
        "duration_s": stop_s + 6.0,
        "ego": {"speed_mps": v_mps, "set_speed_mps": v_mps},
        "vehicles": [
            {
                "id": "lead",
                "lane": 0,
                "gap_m": time_gap_s * v_mps,
                "speed_mps": v_mps,
                "speed_profile": [[0.0, v_mps], [brake_at_s, v_mps], [stop_s, 0.0]],
            }
        ],
    }


@pytest.mark.parametrize("profile", ["paper", "production"])
def test_lqr_with_aeb_avoids_a_lead_braking_at_6mps2_from_60kmh_at_1_6s(profile):
    """Plain TTC (gap / closing speed) stays long while the closing speed builds up: a trigger
    on it braked too late, and the LQR hit the lead."""
    scenario = parse_scenario(_lead_brakes(60.0 / 3.6, 1.6, 6.0))
    result = run_scenario(scenario, SimulationSettings("lqr", profile=profile, aeb=True))
    metrics = result.metrics
    assert not metrics["collision"], f"min gap {metrics['min_gap_m']:.2f} m"
    assert metrics["min_gap_m"] > 0.5 and metrics["aeb_activations"] >= 1


@pytest.mark.parametrize("profile", ["paper", "production"])
def test_lqr_with_aeb_avoids_euro_ncap_ccrb_6mps2_12m(profile):
    scenario = load_scenario(MANEUVERS / "ncap_ccrb_6mps2_12m.toml")
    settings = SimulationSettings("lqr", profile=profile, aeb=True)
    metrics = run_scenario(scenario, settings).metrics
    assert not metrics["collision"], f"min gap {metrics['min_gap_m']:.2f} m"
    assert metrics["min_gap_m"] > 0.5
