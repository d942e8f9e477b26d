"""Fault injection between the sensors and the controller (``[[faults]]`` in a scenario).

A fault acts on what the ACC receives, never on SUMO: a blackout or a frozen sensor, a range
bias, a latency spike, a target that vanishes from the sensors' view, a ghost object, a host
state that reads NaN, a QP that fails. :class:`FaultSchedule` says which faults are active at a
time; :class:`~acc_sumo.faults.perception.FaultyPerception` applies the sensor faults around any
perception, the loop applies the host-state and QP faults. The responses (fail-safes) are the
ACC's own (:mod:`acc_sumo.controller.acc`), tested by injecting each fault in SUMO.
"""

from acc_sumo.faults.schedule import (
    FAULT_KINDS,
    MAGNITUDE_KINDS,
    Fault,
    FaultSchedule,
)

__all__ = ["FAULT_KINDS", "MAGNITUDE_KINDS", "Fault", "FaultSchedule"]
