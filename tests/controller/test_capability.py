"""The ACC's capability limits are the vehicle's (Table 2 and the actuators), derived once."""

from __future__ import annotations

import math

import pytest

from acc_sumo.checks import ParameterError
from acc_sumo.controller.capability import (
    CapabilityParams,
    capability_bounds_mps2,
    released_mps2,
)
from acc_sumo.vehicle import ActuatorParams, VehicleParams


def test_the_limits_are_the_vehicles_rounded_toward_safety():
    vehicle, actuators, capability = VehicleParams(), ActuatorParams(), CapabilityParams()
    brake = vehicle.brake_gain_n_per_kpa * actuators.brake_pressure_max_kpa / vehicle.mass_kg
    torque = actuators.motor_torque_max_nm * vehicle.final_drive_ratio
    drive = torque / (vehicle.wheel_radius_m * vehicle.mass_kg)
    assert brake - 0.05 <= capability.decel_max_mps2 <= brake
    assert drive - 0.1 <= capability.accel_max_mps2 <= drive
    power = actuators.motor_power_max_w / vehicle.mass_kg
    assert capability.drive_power_per_mass_w_per_kg == pytest.approx(power)


def test_the_acceleration_limit_falls_with_speed_above_the_corner():
    params = CapabilityParams()
    assert capability_bounds_mps2(params, 0.0) == (-params.decel_max_mps2, params.accel_max_mps2)
    _, a_max = capability_bounds_mps2(params, 40.0)
    assert a_max == pytest.approx(params.drive_power_per_mass_w_per_kg / 40.0)


def test_a_released_command_rises_at_the_recovery_rate_up_to_zero():
    params = CapabilityParams()
    step = params.recovery_jerk_mps3 * 0.05
    assert released_mps2(params, -9.8, 1.5, 0.05) == pytest.approx(-9.8 + step)
    assert released_mps2(params, -0.1, 1.5, 0.05) == 0.0
    assert released_mps2(params, -3.0, -2.0, 0.05) == pytest.approx(-3.0 + step)
    assert released_mps2(params, 0.5, 1.5, 0.05) == -math.inf  # nothing to release


def test_a_non_positive_limit_is_rejected():
    with pytest.raises(ParameterError):
        CapabilityParams(decel_max_mps2=0.0)
