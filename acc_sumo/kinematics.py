"""The constant-acceleration prediction of Eq. (5), written once.

``x(t + T) = x + v T + a T^2 / 2``, ``v(t + T) = v + a T``: the radar/camera preprocessing
bridges missed cycles with it, measures cycle-to-cycle changes against it and carries window
samples to a common time; the ACC coasts a briefly lost target with it. A leaf module: any block
may import it. Works on floats and on numpy arrays alike.
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np

Number = TypeVar("Number", float, np.ndarray)


def predict_constant_acceleration(
    x_m: Number, v_mps: Number, a_mps2: float, dt_s: Number
) -> tuple[Number, Number]:
    """Eq. (5): position and speed after ``dt_s`` at constant acceleration ``a_mps2``."""
    return x_m + v_mps * dt_s + 0.5 * a_mps2 * dt_s**2, v_mps + a_mps2 * dt_s


def predict_until_stop(x_m: float, v_mps: float, a_mps2: float, dt_s: float) -> tuple[float, float]:
    """Eq. (5) for a road user that cannot reverse: the speed stops at 0 (trapezoidal position,
    exact while the speed stays positive, the stop inside the step approximated)."""
    v_next = max(0.0, v_mps + a_mps2 * dt_s)
    return x_m + 0.5 * (v_mps + v_next) * dt_s, v_next
