"""Energy metrics: battery power and energy of the run (Eq. 3, Table 2)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from acc_sumo.vehicle.params import VehicleParams


def battery_power_w(trace: pd.DataFrame, vehicle: VehicleParams) -> np.ndarray:
    """Battery power per step (W): positive drawn, negative regenerated.

    Mechanical motor power ``P_m = T omega`` from ``torque_actual_nm`` (the torque the plant
    delivers) and the motor speed ``omega = v_ego i0 / r`` (Eq. 3: i0 final drive ratio, r
    wheel radius). The battery supplies ``P_m / eta`` when ``P_m > 0`` and takes back
    ``P_m eta`` when ``P_m < 0`` (eta drivetrain efficiency, Table 2). Motor and battery
    losses beyond eta are not modelled, so a torque at standstill costs nothing.
    """
    torque = trace["torque_actual_nm"].to_numpy(dtype=float)
    omega = trace["v_ego_mps"].to_numpy(dtype=float) * vehicle.final_drive_ratio
    omega = omega / vehicle.wheel_radius_m
    mechanical = torque * omega
    eta = vehicle.drivetrain_efficiency
    return np.where(mechanical > 0.0, mechanical / eta, mechanical * eta)


ENERGY_KEYS = ("energy_drawn_wh", "energy_regenerated_wh", "energy_net_wh", "energy_per_km_wh")
"""The keys :func:`energy_metrics` returns."""


def energy_metrics(trace: pd.DataFrame, vehicle: VehicleParams) -> dict:
    """Battery energy of the run, from :func:`battery_power_w` integrated over ``t_s``.

    - ``energy_drawn_wh``: trapezoidal integral of the positive part of the battery power (Wh).
    - ``energy_regenerated_wh``: the same of the negative part, as a positive number (Wh). It
      is 0 for our runs: the plant has no regenerative braking (braking is by brake pressure
      only, Eq. 4), so ``torque_actual_nm >= 0`` and, with ``v >= 0``, ``P_m >= 0``.
    - ``energy_net_wh``: drawn minus regenerated (Wh).
    - ``energy_per_km_wh``: net energy per driven kilometre, distance
      ``x_ego_m[-1] - x_ego_m[0]`` (Wh/km); ``None`` when the host did not move forward.

    All ``None`` for a trace without ``torque_actual_nm`` (written before it was logged).
    """
    if "torque_actual_nm" not in trace.columns or len(trace) == 0:
        return dict.fromkeys(ENERGY_KEYS)
    power = battery_power_w(trace, vehicle)
    t = trace["t_s"].to_numpy(dtype=float)
    joule_per_wh = 3600.0
    drawn = float(np.trapezoid(np.maximum(power, 0.0), t)) / joule_per_wh
    regenerated = float(np.trapezoid(np.maximum(-power, 0.0), t)) / joule_per_wh
    net = drawn - regenerated
    x = trace["x_ego_m"].to_numpy(dtype=float)
    distance_km = float(x[-1] - x[0]) / 1000.0
    return {
        "energy_drawn_wh": drawn,
        "energy_regenerated_wh": regenerated,
        "energy_net_wh": net,
        "energy_per_km_wh": net / distance_km if distance_km > 0.0 else None,
    }
