"""The plant's scalar force balance is the one of ``dynamics`` to the bit."""

from __future__ import annotations

import numpy as np

from acc_sumo.vehicle import dynamics
from acc_sumo.vehicle.params import VehicleParams
from acc_sumo.vehicle.plant import ElectricVehiclePlant


def test_substep_acceleration_equals_the_dynamics_functions_exactly():
    for vehicle in (VehicleParams(), VehicleParams(road_grade_rad=0.04)):
        plant = ElectricVehiclePlant(vehicle)
        rng = np.random.default_rng(3)
        for torque, pressure, v in rng.uniform((0, 0, 0.01), (400, 3000, 45), (500, 3)):
            force = (
                dynamics.drive_force_n(vehicle, torque)
                - dynamics.brake_force_n(vehicle, pressure)
                - dynamics.resistance_force_n(vehicle, v)
            )
            expected = float(force) / (vehicle.rotational_mass_factor * vehicle.mass_kg)
            assert plant._acceleration_mps2(float(torque), float(pressure), float(v)) == expected
        assert plant._acceleration_mps2(0.0, 100.0, 0.0) == 0.0  # no reversing at standstill
