"""Host electric vehicle: plant (Eq. 3-4, Table 2) and lower controller (Eq. 27-29)."""

from acc_sumo.vehicle import dynamics
from acc_sumo.vehicle.lower_controller import LowerController
from acc_sumo.vehicle.params import ActuatorParams, LowerControllerParams, VehicleParams
from acc_sumo.vehicle.plant import Actuator, ActuatorCommand, ElectricVehiclePlant, PlantState

__all__ = [
    "Actuator",
    "ActuatorCommand",
    "ActuatorParams",
    "ElectricVehiclePlant",
    "LowerController",
    "LowerControllerParams",
    "PlantState",
    "VehicleParams",
    "dynamics",
]
