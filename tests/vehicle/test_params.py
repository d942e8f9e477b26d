"""Validation of the vehicle, actuator and lower-controller parameters."""

from __future__ import annotations

import dataclasses
import math

import pytest

from acc_sumo.vehicle.params import ActuatorParams, LowerControllerParams, VehicleParams


def test_defaults_are_table_2() -> None:
    p = VehicleParams()
    assert (p.mass_kg, p.drivetrain_efficiency, p.final_drive_ratio, p.wheel_radius_m) == (
        250.0,
        0.92,
        4.1,
        0.225,
    )
    assert (p.frontal_area_m2, p.air_density_kgpm3, p.brake_gain_n_per_kpa) == (1.2, 1.206, 1.635)
    assert (p.rolling_resistance_coeff, p.drag_coeff, p.rotational_mass_factor) == (
        0.018,
        0.30,
        1.0,
    )
    c = LowerControllerParams()
    assert (c.kp, c.ki, c.kd, c.switch_band_mps2) == (5.0, 15.0, 0.0, 0.1)


@pytest.mark.parametrize(
    ("cls", "field", "value"),
    [
        (VehicleParams, "mass_kg", -250.0),
        (VehicleParams, "mass_kg", 0.0),
        (VehicleParams, "drivetrain_efficiency", 1.2),
        (VehicleParams, "wheel_radius_m", 0.0),
        (VehicleParams, "brake_gain_n_per_kpa", -1.0),
        (VehicleParams, "rotational_mass_factor", 0.9),
        (VehicleParams, "road_grade_rad", 1.0),
        (VehicleParams, "mass_kg", math.nan),
        (ActuatorParams, "motor_torque_max_nm", -1.0),
        (ActuatorParams, "motor_power_max_w", 0.0),
        (ActuatorParams, "brake_time_constant_s", -0.1),
        (ActuatorParams, "dead_time_s", -0.01),
        (ActuatorParams, "brake_pressure_max_kpa", math.inf),
        (LowerControllerParams, "kp", -5.0),
        (LowerControllerParams, "switch_band_mps2", -0.1),
        (LowerControllerParams, "anti_windup", "clamp"),
    ],
    ids=lambda x: x if isinstance(x, str) else getattr(x, "__name__", repr(x)),
)
def test_invalid_parameter_raises(cls: type, field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        cls(**{field: value})


def test_params_are_frozen() -> None:
    p = VehicleParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.mass_kg = 300.0  # type: ignore[misc]
    assert dataclasses.replace(p, mass_kg=300.0).mass_kg == 300.0
