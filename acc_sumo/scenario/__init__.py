"""Scenario files: TOML in, typed and validated :class:`Scenario` objects out.

``spec`` holds the scenario model (the file format) and ``road_users`` the models of its road
and traffic; ``vocabulary`` the error and the key types they share, ``limits`` where the file
draws its lines, ``settings_models`` the ``[sensors]`` tables, ``cross_checks`` the checks that
need several keys, ``profiles`` the run profiles that ``[safety] profile`` names. ``load``
reads and words problems, ``schema`` writes the JSON Schema of the scenario and sweep files
(``sweep_file``), ``sumo_setup`` reads a user's own SUMO files.
"""

from acc_sumo.scenario.load import load_scenario, parse_scenario
from acc_sumo.scenario.road_users import EgoSpec, LaneChange, PedestrianSpec, RoadSpec, VehicleSpec
from acc_sumo.scenario.spec import PRESETS, Scenario
from acc_sumo.scenario.vocabulary import ScenarioError

__all__ = [
    "PRESETS",
    "EgoSpec",
    "LaneChange",
    "PedestrianSpec",
    "RoadSpec",
    "Scenario",
    "ScenarioError",
    "VehicleSpec",
    "load_scenario",
    "parse_scenario",
]
