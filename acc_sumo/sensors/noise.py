"""Temporally correlated measurement noise: first-order Gauss-Markov (AR(1)) per object.

Real radar and camera outputs are the sensors' own tracker outputs: their error against the
truth is mostly slow (a range bias, a wandering reflection point) and changes little from one
cycle to the next. White noise of the datasheet size would make every target jump by more than
the paper's 0.7 m / 0.3 m/s validity limits (Sec. 3) in most cycles, which no real
sensor does. Each error is therefore ``e_k = phi e_(k-1) + sqrt(1 - phi^2) n_k`` with
``phi = exp(-dt / tau)``: unit stationary variance, scaled by the datasheet sigma.
"""

from __future__ import annotations

import math

import numpy as np


class CorrelatedNoise:
    """Unit-variance AR(1) noise vectors, one independent process per key."""

    def __init__(self, size: int, time_constant_s: float, rng: np.random.Generator) -> None:
        if time_constant_s < 0:
            raise ValueError(f"time_constant_s must be >= 0, got {time_constant_s}")
        self.size = size
        self.time_constant_s = time_constant_s
        self.rng = rng
        self.reset()

    def reset(self) -> None:
        """Forget every process."""
        self._state: dict[str, tuple[float, tuple[float, ...]]] = {}

    def draw(self, key: str, t_s: float) -> tuple[float, ...]:
        """The noise vector of process ``key`` at time ``t_s`` (white when tau = 0).

        Plain floats: the vector has 3 elements, on which numpy's per-call overhead cost more
        than the arithmetic (the same operations, so the same values).
        """
        fresh = tuple(self.rng.standard_normal(self.size).tolist())
        previous = self._state.get(key)
        if previous is None or self.time_constant_s == 0.0:
            value = fresh
        else:
            t_previous, e_previous = previous
            phi = math.exp(-max(t_s - t_previous, 0.0) / self.time_constant_s)
            scale = math.sqrt(1.0 - phi * phi)
            value = tuple([phi * e + scale * n for e, n in zip(e_previous, fresh, strict=True)])
        self._state[key] = (t_s, value)
        return value
