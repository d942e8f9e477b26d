"""The correlated (Gauss-Markov) noise behind the radar and camera errors."""

import math

import numpy as np
import pytest

from acc_sumo.sensors.noise import CorrelatedNoise


def test_unit_stationary_variance_and_lag_one_correlation():
    tau, dt = 0.5, 0.05
    noise = CorrelatedNoise(1, tau, np.random.default_rng(0))
    keys = [f"o{i}" for i in range(200)]
    samples = np.array([[noise.draw(k, n * dt)[0] for k in keys] for n in range(300)])
    assert samples.std() == pytest.approx(1.0, rel=0.05)
    lag1 = np.corrcoef(samples[:-1].ravel(), samples[1:].ravel())[0, 1]
    assert lag1 == pytest.approx(math.exp(-dt / tau), abs=0.02)


def test_zero_time_constant_is_white_and_keys_are_independent():
    noise = CorrelatedNoise(2, 0.0, np.random.default_rng(1))
    a = np.array([noise.draw("a", n * 0.05) for n in range(4000)])
    assert abs(np.corrcoef(a[:-1, 0], a[1:, 0])[0, 1]) < 0.05
    correlated = CorrelatedNoise(1, 1.0, np.random.default_rng(2))
    pairs = np.array(
        [
            (correlated.draw("x", n * 0.05)[0], correlated.draw("y", n * 0.05)[0])
            for n in range(4000)
        ]
    )
    assert abs(np.corrcoef(pairs[:, 0], pairs[:, 1])[0, 1]) < 0.15


def test_negative_time_constant_is_rejected():
    with pytest.raises(ValueError):
        CorrelatedNoise(1, -1.0, np.random.default_rng(0))
