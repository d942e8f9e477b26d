"""The lower controller's scalar inverse model is the one of ``dynamics`` to the bit."""

from __future__ import annotations

import numpy as np

from acc_sumo.vehicle import dynamics
from acc_sumo.vehicle.lower_controller import LowerController
from acc_sumo.vehicle.params import VehicleParams


def test_coasting_and_feedforward_equal_the_dynamics_functions_exactly():
    for vehicle in (VehicleParams(), VehicleParams(road_grade_rad=0.04)):
        forces = LowerController(vehicle)._scalar_forces()
        rng = np.random.default_rng(5)
        for a_des, v in rng.uniform((-9.0, 0.0), (4.0, 45.0), (500, 2)):
            a_des, v = float(a_des), float(v)
            assert forces.coasting_acceleration_mps2(v) == float(
                dynamics.coasting_acceleration_mps2(vehicle, v)
            )
            assert forces.feedforward_torque_nm(a_des, v) == float(
                dynamics.feedforward_torque_nm(vehicle, a_des, v)
            )
            assert forces.feedforward_pressure_kpa(a_des, v) == float(
                dynamics.feedforward_pressure_kpa(vehicle, a_des, v)
            )
        assert forces.coasting_acceleration_mps2(0.0) == float(
            dynamics.coasting_acceleration_mps2(vehicle, 0.0)
        )


def test_a_replaced_vehicle_gets_its_own_inverse_model():
    controller = LowerController()
    steep = VehicleParams(road_grade_rad=0.04)
    controller.vehicle = steep
    assert controller._scalar_forces().coasting_acceleration_mps2(20.0) == float(
        dynamics.coasting_acceleration_mps2(steep, 20.0)
    )
