"""The host's inertial measurement unit: the longitudinal acceleration a_h the controllers read.

The paper's vehicle measures its own state with an IMU (its description of the ACC structure,
Fig. 1: "The states of the host vehicle are measured by the inertial measurement unit (IMU)";
the IMU's signals reach the controller over ROS in the experiment), and
its Table 3 jerk is computed from that measured acceleration. The paper gives no figure of the
IMU; :class:`ImuSettings` documents each choice.

Signal chain of :class:`Imu`, per sample (every ``sample_period_s``)::

    a_true (linear between control steps) + bias + white noise -> first-order low-pass

and the controller reads the last filtered sample at each control step (sample-and-hold).
:class:`IdealImu` returns the plant's acceleration unchanged (``--sensors ideal``, the paper's
Fig. 7 and Fig. 8 simulations). :func:`make_imu` picks one for a run.

The settings are not tuned to the paper's Table 3 jerk (see docs/decisions.md, "IMU model
and the Table 3 jerk").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from acc_sumo.checks import check_finite, require

__all__ = ["IMU_SEED_STREAM", "IdealImu", "Imu", "ImuSettings", "make_imu"]

IMU_SEED_STREAM = 14
"""Second entropy word of the IMU's generator, ``default_rng([seed, 14])``: the IMU draws from
its own stream of the scenario seed, independent of the radar and camera streams (which use
``default_rng(seed)``), so adding the IMU leaves their noise as it was."""


@dataclass(frozen=True)
class ImuSettings:
    """Longitudinal accelerometer of the host (open in the paper; each default with its reason).

    The defaults describe an automotive-grade MEMS IMU (Xsens MTi-3 / Bosch SMI-class datasheet
    figures) mounted on a small vehicle, with the vehicle's own vibration counted as noise.
    """

    sample_period_s: float = 0.01
    """Output period of the IMU (s): 100 Hz, the usual CAN/ROS output rate of automotive IMUs
    (the MTi-3 outputs up to 100 Hz over CAN-like serial links). Faster than the 20 Hz control
    period: the controller reads the newest sample. A period longer than the control period
    shows as a staircase (sample-and-hold), the reading held over several control steps."""
    noise_sigma_mps2: float = 0.05
    """Standard deviation of the white noise on each raw sample (m/s^2). The sensor alone is far
    quieter (120 ug/sqrt(Hz) over a 50 Hz bandwidth: 0.008 m/s^2); on a running vehicle the
    longitudinal reading is dominated by body and drivetrain vibration and road roughness, a few
    hundredths of a m/s^2 RMS on a smooth road. 0.05 m/s^2 stands for that total."""
    bias_sigma_mps2: float = 0.02
    """Standard deviation of the constant bias drawn once per run (m/s^2). Dominated by the
    mounting pitch: 0.1 deg of misalignment reads g sin(0.1 deg) = 0.017 m/s^2 of gravity as
    acceleration; the MEMS turn-on bias after calibration is of the same order (a few mg)."""
    filter_time_constant_s: float = 0.05
    """Time constant of the first-order low-pass on the samples (s), discretised exactly at the
    sample period: the IMU's digital output filter (about 3 Hz cut-off), as the vehicle
    signals are filtered before the controller. Short against the lower loop's T_L = 0.53 s,
    so it adds little lag to the feedback; it cuts the white noise to
    sqrt(alpha / (2 - alpha)) = 0.32 of its raw sigma at 100 Hz. 0 disables the filter."""

    def __post_init__(self) -> None:
        check_finite(self)
        require(self.sample_period_s > 0.0, self, "sample_period_s", "> 0")
        require(self.noise_sigma_mps2 >= 0.0, self, "noise_sigma_mps2", ">= 0")
        require(self.bias_sigma_mps2 >= 0.0, self, "bias_sigma_mps2", ">= 0")
        require(self.filter_time_constant_s >= 0.0, self, "filter_time_constant_s", ">= 0")

    @property
    def filter_gain(self) -> float:
        """alpha = 1 - exp(-sample period / time constant) of the low-pass (1: no filter)."""
        tau_s = self.filter_time_constant_s
        return 1.0 if tau_s <= 0.0 else 1.0 - math.exp(-self.sample_period_s / tau_s)


class IdealImu:
    """Reads the plant's acceleration exactly (the ideal sensing of ``--sensors ideal``)."""

    def reset(self) -> None:
        """Nothing to forget."""

    def read(self, t_s: float, a_true_mps2: float) -> float:
        """The true acceleration at ``t_s``."""
        return float(a_true_mps2)


NOISE_BLOCK = 256
"""IMU noise samples drawn per call of the random generator (2.56 s at 100 Hz)."""


class Imu:
    """Noisy, biased, sampled and filtered longitudinal acceleration.

    Parameters
    ----------
    settings
        Noise, bias, sample period and filter.
    seed
        The scenario seed; :meth:`reset` restarts the stream ``default_rng([seed,
        IMU_SEED_STREAM])`` and draws a new bias, so each run of one seed reads the same.

    Notes
    -----
    The truth is known at the control steps only (the plant's state after each period); samples
    between two control steps see it interpolated linearly. Samples fall at whole multiples of
    ``sample_period_s`` from the first reading; each :meth:`read` processes the samples up to
    ``t_s`` (none if the next sample is later: the previous reading is held).
    """

    def __init__(self, settings: ImuSettings, seed: int) -> None:
        self.settings = settings
        self.seed = seed
        self._gain = settings.filter_gain  # once, not per sample
        self.reset()

    def reset(self) -> None:
        """Restart the random stream, draw the run's bias, forget the samples and the filter."""
        self._rng = np.random.default_rng([self.seed, IMU_SEED_STREAM])
        self._bias = float(self._rng.normal(0.0, self.settings.bias_sigma_mps2))
        self._noise: list[float] = []  # drawn ahead, NOISE_BLOCK at a time, used first to last
        self._last: tuple[float, float] | None = None  # (t_s, a_true) of the previous read
        self._next_sample = 0
        self._t0_s = 0.0
        self._filtered: float | None = None

    def read(self, t_s: float, a_true_mps2: float) -> float:
        """The IMU's output at control time ``t_s`` given the plant's acceleration then."""
        s = self.settings
        if self._last is None:
            self._last, self._t0_s = (t_s, a_true_mps2), t_s
        t_prev, a_prev = self._last
        tolerance_s = 1e-9 * max(1.0, abs(t_s))
        while self._t0_s + self._next_sample * s.sample_period_s <= t_s + tolerance_s:
            t_k = self._t0_s + self._next_sample * s.sample_period_s
            share = 1.0 if t_s <= t_prev else (t_k - t_prev) / (t_s - t_prev)
            truth = a_prev + min(max(share, 0.0), 1.0) * (a_true_mps2 - a_prev)
            raw = truth + self._bias + self._next_noise()
            if self._filtered is None:
                self._filtered = raw
            else:
                self._filtered += self._gain * (raw - self._filtered)
            self._next_sample += 1
        self._last = (t_s, a_true_mps2)
        return float(self._filtered) if self._filtered is not None else float(a_true_mps2)

    def _next_noise(self) -> float:
        """The next sample's white noise (m/s^2). Drawn :data:`NOISE_BLOCK` at a time: the
        stream is the IMU's own, and ``normal(0, sigma, size=n)`` gives the very values of
        ``n`` scalar draws in turn, so the readings are those of one draw per sample."""
        if not self._noise:
            block = self._rng.normal(0.0, self.settings.noise_sigma_mps2, size=NOISE_BLOCK)
            self._noise = block.tolist()[::-1]  # popped from the end: first drawn, first used
        return self._noise.pop()


def make_imu(sensors: str, settings: ImuSettings, seed: int) -> Imu | IdealImu:
    """The IMU of a run: ideal with ``--sensors ideal`` (the paper's Fig. 7 and Fig. 8 are ideal
    simulations on the true acceleration), the noisy :class:`Imu` with any other sensing."""
    return IdealImu() if sensors == "ideal" else Imu(settings, seed)
