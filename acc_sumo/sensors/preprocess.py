"""One sensor's preprocessing chain: detections -> valid, filtered tracks (paper Section 3).

The rules of the paper's Sec. 3, applied once per sensor cycle in this order:

1. bad values: a detection with a NaN or infinite field is dropped (counted ``"nan"``);
2. empty targets: the ESR's "No Target" slots (speed 81.91 m/s) are dropped, radar only
   (``drop_empty=False`` for the camera, which sends nothing when it sees nothing);
3. gates, in the vehicle frame: kept only strictly inside ``long_gate_m`` and ``lat_gate_m``,
   open intervals as the paper writes them ("(0, 30) m and (-3, 3) m"): a detection exactly on
   an edge is dropped (``"gated"``);
4. duplicate ids: when several surviving detections of one frame carry the same id, all of them
   are dropped (the history of that id is ambiguous) and each is counted (``"duplicate_id"``);
5. validity: a raw id becomes a valid track once seen in ``valid_cycles`` consecutive cycles
   with every cycle-to-cycle change strictly below the three limits; a change at or above a
   limit restarts the count at 1 (a lost frame breaks the run too);
6. mean filter: a track's output is the mean of its last ``mean_window`` samples of ``x``,
   ``y`` and ``vx`` (fewer just after it became valid);
7. bridging, Eq. (5): when a valid track's id is missing (frame lost or id absent), its latest
   sample is propagated by the constant-acceleration model over ``T_E = period_s``
   (``x += vx T + a T^2 / 2``, ``vx += a T``, ``y += vy T``) and the prediction takes that
   cycle's slot in the mean-filter window, so the output is still the mean of the last
   ``mean_window`` samples (measured or predicted) and resumes without a step when the
   measurements return; such outputs carry ``predicted=True``. A track is bridged for at most
   ``max_bridged_cycles`` consecutive cycles, then dropped;
8. re-association: a new raw id (not yet valid) whose detection differs from a bridged track's
   prediction by strictly less than 1.3 m longitudinally, 0.25 m/s in speed and 12 degrees in
   azimuth (``atan2(y, x)`` in the sensor frame) takes that track over at once: same stable id,
   same history, no new validity run. Several candidates: greedy, closest pair first (sum of the
   three differences, each divided by its limit).

Choices where the paper is silent:

- ``a`` and ``vy`` of Eq. (5) are the least-squares slopes of ``vx`` and ``y`` against time over
  the track's window, re-estimated at every measured cycle and held while bridging (Eq. (5)
  keeps ``a_{n+1|n} = a_n``); ``ax_mps2`` of every output ``Track`` is that slope.
- Stable track ids are issued by a counter (1, 2, ...) per preprocessor, never reused until
  ``reset()``: the sensor's raw ids are recycled for other objects, so they are not reused.
- A valid track whose own raw id comes back with a change at or above a validity limit has lost
  that id (another object took it, or the report is a glitch): the track is bridged as if its id
  were missing, and the detection starts a new validity run; it cannot re-associate with the
  track it just broke from in that same cycle.
- An out-of-order (``t_s`` at or before the previous cycle's) or non-finite-time call is ignored
  as a whole (counted ``"out_of_order"`` / ``"nan"``) and returns the previous cycle's output.
- ``t_s`` (the argument) is the cycle's time; ``frame.t_s`` is not read.

Highway rule (``SensorSettings.fusion_rule = "highway"``, :mod:`acc_sumo.sensors.highway`):
three of the paper's choices do not survive highway speeds and ranges, so that rule's chains
change them and the paper's keep them (``PreprocessParams`` defaults are the paper's):

- the validity and re-association limits are at least ``step_noise_multiple`` standard
  deviations of the sensor's own cycle-to-cycle noise at the sample's range
  (:meth:`PreprocessParams.limits`): a camera's range error moves about 1 m between two
  cycles at 80 m, above the fixed 0.7 m;
- ``lateral_rate=False`` for the radar: Eq. (5) and the step check hold ``y`` instead of
  carrying it with the window's lateral slope, which for a radar is mostly its wander;
- bridged-speed margin: after ``k`` bridged cycles the ``vx`` limits of the step check and of
  re-association grow by ``step_noise_multiple`` standard deviations of the error of ``a``
  (``step_noise_accel_mps2``) times ``k T`` (:meth:`PreprocessParams.bridged_speed_mps`),
  since the prediction carries that error.

See docs/decisions.md, "Highway rule: preprocessing limits at range" for the evidence.

Sensor frame -> vehicle frame: ``x_vehicle = x_sensor + mount_x_m``, ``y`` likewise.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import NamedTuple

from acc_sumo.checks import (
    check_finite,
    require,
    require_non_negative,
    require_pair,
    require_positive,
)
from acc_sumo.kinematics import predict_constant_acceleration
from acc_sumo.sensors.types import Detection, SensorFrame, SensorName, Track

COUNT_REASONS = ("nan", "empty", "gated", "duplicate_id", "out_of_order")
"""Keys of ``TrackPreprocessor.counts``: why detections (or whole frames) were dropped."""

EMPTY_SPEED_TOLERANCE_MPS = 1e-6
"""A radar slot whose speed is within this of ``empty_speed_mps`` is an empty slot."""


@dataclass(frozen=True)
class PreprocessParams:
    """Settings of one sensor's preprocessing chain (paper Sec. 3)."""

    period_s: float
    """The sensor's cycle ``T_E`` of Eq. (5) (ESR: 0.05 s)."""
    long_gate_m: tuple[float, float] = (0.0, 150.0)
    """Open interval of kept longitudinal positions, vehicle frame (paper's low-speed (0, 30))."""
    lat_gate_m: tuple[float, float] = (-4.0, 4.0)
    """Open interval of kept lateral positions, vehicle frame (paper: (-3, 3))."""
    empty_speed_mps: float = 81.91
    """Speed the ESR puts in its "No Target" slots."""
    drop_empty: bool = True
    """Drop empty slots (radar); False for the camera chain."""
    valid_cycles: int = 5
    """Consecutive cycles a raw id must be seen, with small changes, to become valid."""
    max_step_long_m: float = 0.7
    """Largest cycle-to-cycle change of ``x`` of a valid run (exclusive)."""
    max_step_lat_m: float = 0.7
    """Largest cycle-to-cycle change of ``y`` of a valid run (exclusive)."""
    max_step_speed_mps: float = 0.3
    """Largest cycle-to-cycle change of ``vx`` of a valid run (exclusive)."""
    step_from_motion: bool = True
    """Measure the changes against the object's own motion (Eq. 5 from the history's ``vx``,
    ``a``, ``vy``), not against the last sample. The paper's literal rule, made on a low-speed
    platform, would never validate a target closing faster than 0.7 m per cycle (14 m/s at
    20 Hz, 10.5 m/s at 15 Hz), nor one whose speed changes by 0.3 m/s per cycle while the ego
    brakes hard; at the paper's speeds the two rules agree. ``False``: literal."""
    mean_window: int = 5
    """Samples averaged by the mean filter ("the five nearest data points")."""
    lag_free_mean: bool = True
    """Carry each sample to the newest cycle with the track's own motion (``vx``, ``a``,
    ``vy``) before averaging. A plain mean of 5 samples lags a moving target by 2 cycles:
    1 m at 10 m/s closing and 20 Hz, which on the highway costs metres of minimum gap; on the
    paper's slow platform the two agree. ``False``: the paper's plain mean."""
    reassoc_long_m: float = 1.3
    """Re-association: largest ``x`` difference to a bridged track's prediction (exclusive)."""
    reassoc_speed_mps: float = 0.25
    """Re-association: largest ``vx`` difference to the prediction (exclusive)."""
    reassoc_azimuth_deg: float = 12.0
    """Re-association: largest azimuth difference, sensor frame (exclusive)."""
    max_bridged_cycles: int = 5
    """Consecutive cycles a valid track may be predicted before it is dropped.

    5 cycles (0.25 s for a 20 Hz radar) equals the validity run: a track is never bridged longer
    than it took to confirm it, and an acceleration error of 3 m/s^2 moves the Eq. (5)
    prediction by only ``0.5 * 3 * 0.25^2 = 0.09 m`` over that time, well inside the 1.3 m
    re-association gate, so a target that comes back is still picked up.
    """
    mount_x_m: float = 0.0
    """Sensor position ahead of the ego front bumper (negative: behind it)."""
    mount_y_m: float = 0.0
    """Sensor position left of the ego centre line."""
    lateral_rate: bool = True
    """Carry ``y`` with the window's lateral slope in Eq. (5), in the step check and in the
    lag-free mean (the paper's rule). ``False`` (highway rule): ``y`` is held, since a radar's
    lateral slope over 5 samples is mostly its wander (see the module docstring)."""
    step_noise_multiple: float = 0.0
    """Highway rule: every validity and re-association limit is at least this many standard
    deviations of the cycle-to-cycle noise below. 0: the paper's fixed limits only."""
    step_noise_long_m: float = 0.0
    """Standard deviation of the cycle-to-cycle change of the ``x`` error at zero range (m)."""
    step_noise_long_per_m: float = 0.0
    """Growth of that standard deviation per metre of range (m/m): a camera's range error."""
    step_noise_lat_m: float = 0.0
    """Standard deviation of the cycle-to-cycle change of the ``y`` error at zero range (m)."""
    step_noise_lat_per_m: float = 0.0
    """Growth per metre of range (m/m): a radar's azimuth error."""
    step_noise_speed_mps: float = 0.0
    """Standard deviation of the cycle-to-cycle change of the ``vx`` error (m/s)."""
    step_noise_accel_mps2: float = 0.0
    """Standard deviation of the error of ``a`` of Eq. (5), the window's least-squares slope of
    ``vx`` (m/s^2): the bridged-speed margin (:meth:`bridged_speed_mps`). 0: none."""

    def __post_init__(self) -> None:
        check_finite(self)
        require_positive(self, "period_s")
        require_pair(self, "long_gate_m")
        require_pair(self, "lat_gate_m")
        require_positive(  # the change and re-association limits
            self,
            "max_step_long_m",
            "max_step_lat_m",
            "max_step_speed_mps",
            "reassoc_long_m",
            "reassoc_speed_mps",
            "reassoc_azimuth_deg",
        )
        require_non_negative(  # the step noise figures
            self,
            "step_noise_multiple",
            "step_noise_long_m",
            "step_noise_long_per_m",
            "step_noise_lat_m",
            "step_noise_lat_per_m",
            "step_noise_speed_mps",
            "step_noise_accel_mps2",
        )
        require(self.reassoc_azimuth_deg < 180.0, self, "reassoc_azimuth_deg", "below 180")
        require(self.valid_cycles >= 1, self, "valid_cycles", ">= 1")
        require(self.mean_window >= 1, self, "mean_window", ">= 1")
        require_non_negative(self, "max_bridged_cycles")

    def noise_limits(self, x_m: float) -> tuple[float, float, float]:
        """``k sigma(x)`` for ``x``, ``y`` and ``vx`` at range ``x_m``: ``k =
        step_noise_multiple`` and ``sigma(x) = hypot(noise at 0 m, noise per m * x)``
        (all 0 under the paper's rule)."""
        k, x = self.step_noise_multiple, abs(x_m)
        return (
            k * math.hypot(self.step_noise_long_m, self.step_noise_long_per_m * x),
            k * math.hypot(self.step_noise_lat_m, self.step_noise_lat_per_m * x),
            k * self.step_noise_speed_mps,
        )

    def limits(self, x_m: float) -> tuple[float, float, float]:
        """Validity limits ``(x, y, vx)`` for a sample at range ``x_m``: the paper's limits
        where the sensor is precise, :meth:`noise_limits` where it is not."""
        long_m, lat_m, speed_mps = self.noise_limits(x_m)
        return (
            max(self.max_step_long_m, long_m),
            max(self.max_step_lat_m, lat_m),
            max(self.max_step_speed_mps, speed_mps),
        )

    def reassociation_limits(self, x_m: float) -> tuple[float, float]:
        """Re-association limits ``(x, vx)`` at range ``x_m``: the paper's 1.3 m and
        0.25 m/s, or :meth:`noise_limits` where those are wider (highway rule)."""
        long_m, _lat_m, speed_mps = self.noise_limits(x_m)
        return max(self.reassoc_long_m, long_m), max(self.reassoc_speed_mps, speed_mps)

    def bridged_speed_mps(self, bridged_cycles: int) -> float:
        """Highway rule: what the ``vx`` limits of the step check and of re-association grow
        by after ``bridged_cycles`` Eq. (5) predictions (m/s): ``k sigma_a`` times the bridged
        time, ``k = step_noise_multiple``, ``sigma_a = step_noise_accel_mps2`` (module
        docstring, "bridged-speed margin"). 0 under the paper's rule or when not bridged."""
        return (
            self.step_noise_multiple * self.step_noise_accel_mps2 * bridged_cycles * self.period_s
        )


class _Sample(NamedTuple):
    """One cycle's state of an object, vehicle frame (a named tuple: immutable, and several
    are made per track and cycle, where a frozen dataclass costs about 1 us each)."""

    t_s: float
    x_m: float
    y_m: float
    vx_mps: float
    predicted: bool = False


@dataclass(eq=False)
class _History:
    """The recent samples of one raw id (a candidate) or of one valid track."""

    samples: deque[_Sample]
    """The last ``mean_window`` samples, measured or predicted."""
    run_cycles: int = 1
    """Consecutive cycles seen with small changes (candidates)."""
    track_id: int | None = None
    """Stable id once valid."""
    raw_id: int | None = None
    """The sensor id currently feeding a valid track (None after it lost it)."""
    missed_cycles: int = 0
    """Consecutive cycles bridged by prediction."""
    ax_mps2: float = 0.0
    """Slope of ``vx`` over the window (``a`` of Eq. (5)), held while bridging."""
    vy_mps: float = 0.0
    """Slope of ``y`` over the window, held while bridging."""

    def append(self, sample: _Sample, lateral_rate: bool = True) -> None:
        """Add a measured sample and re-estimate the slopes (``vy`` stays 0 without
        ``lateral_rate``)."""
        self.samples.append(sample)
        t = [s.t_s for s in self.samples]
        self.ax_mps2 = _slope(t, [s.vx_mps for s in self.samples])
        if lateral_rate:
            self.vy_mps = _slope(t, [s.y_m for s in self.samples])

    def predict(self, t_s: float, period_s: float) -> _Sample:
        """Eq. (5): the latest sample propagated one cycle at constant acceleration."""
        last = self.samples[-1]
        x_m, vx_mps = predict_constant_acceleration(last.x_m, last.vx_mps, self.ax_mps2, period_s)
        y_m = last.y_m + self.vy_mps * period_s
        return _Sample(t_s=t_s, x_m=x_m, y_m=y_m, vx_mps=vx_mps, predicted=True)


def _mean(values: list[float]) -> float:
    """Arithmetic mean summed left to right: for fewer than 8 values the very sum
    ``numpy.mean`` forms, without its overhead (about 5 us a call on a window of 5)."""
    total = 0.0
    for value in values:
        total += value
    return total / len(values)


def _slope(t: list[float], values: list[float]) -> float:
    """Least-squares slope of ``values`` against ``t`` (0 with fewer than two samples).

    Plain float arithmetic on the window's few samples (numpy's overhead dominated the chain);
    the sums run left to right, so they may differ from a BLAS dot product in the last bit.
    """
    t_mean, value_mean = _mean(t), _mean(values)
    numerator = denominator = 0.0
    for t_s, value in zip(t, values, strict=True):
        dt = t_s - t_mean
        numerator += dt * (value - value_mean)
        denominator += dt * dt
    return numerator / denominator if denominator > 0 else 0.0


class TrackPreprocessor:
    """Empty/gate/bad-value filtering, validity, mean filter, Eq. (5) bridging, re-association."""

    def __init__(self, sensor: SensorName, params: PreprocessParams) -> None:
        self.sensor = sensor
        self.params = params
        self.reset()

    def reset(self) -> None:
        """Forget every track, candidate and count; stable ids start again at 1."""
        self.counts: dict[str, int] = dict.fromkeys(COUNT_REASONS, 0)
        self._tracks: list[_History] = []
        self._candidates: dict[int, _History] = {}
        self._next_track_id = 1
        self._last_t_s: float | None = None
        self._output: tuple[Track, ...] = ()

    def update(self, t_s: float, frame: SensorFrame | None) -> tuple[Track, ...]:
        """Process one sensor cycle (``frame=None``: its frame was lost); the valid tracks."""
        if frame is not None and frame.sensor != self.sensor:
            raise ValueError(f"{self.sensor} preprocessor given a {frame.sensor} frame")
        if not math.isfinite(t_s):
            self.counts["nan"] += 1
            return self._output
        if self._last_t_s is not None and t_s <= self._last_t_s:
            self.counts["out_of_order"] += 1
            return self._output
        self._last_t_s = t_s
        samples = self._accepted(t_s, frame.detections) if frame is not None else {}

        # Valid tracks whose own raw id is reported with a small change: measured.
        missed: list[_History] = []
        broken: set[int] = set()
        for track in self._tracks:
            sample = samples.get(track.raw_id) if track.raw_id is not None else None
            if sample is not None and self._small_step(track, sample):
                track.append(samples.pop(track.raw_id), self.params.lateral_rate)
                track.missed_cycles = 0
            else:
                if sample is not None:
                    broken.add(track.raw_id)
                    track.raw_id = None
                missed.append(track)

        # The others are predicted (Eq. 5); a new raw id near a prediction takes the track over.
        predictions = {track.track_id: track.predict(t_s, self.params.period_s) for track in missed}
        for track, raw_id in self._reassociate(missed, predictions, samples, broken):
            track.raw_id = raw_id
            track.append(samples.pop(raw_id), self.params.lateral_rate)
            track.missed_cycles = 0
            missed.remove(track)
        for track in missed:
            track.missed_cycles += 1
            if track.missed_cycles > self.params.max_bridged_cycles:
                self._tracks.remove(track)
            else:
                track.samples.append(predictions[track.track_id])

        self._advance_candidates(samples)
        self._tracks.sort(key=lambda track: track.track_id)
        self._output = tuple(self._track(track) for track in self._tracks)
        return self._output

    def _accepted(self, t_s: float, detections: tuple[Detection, ...]) -> dict[int, _Sample]:
        """Rules 1-4: the frame's usable detections by raw id, in the vehicle frame."""
        p, counts, isfinite = self.params, self.counts, math.isfinite
        (x_low, x_high), (y_low, y_high) = p.long_gate_m, p.lat_gate_m
        empty, drop_empty = p.empty_speed_mps, p.drop_empty
        kept: list[tuple[int, _Sample]] = []
        n_empty = 0
        for d in detections:  # a radar frame: 64 slots, most of them empty
            is_empty = drop_empty and abs(d.vx_mps - empty) < EMPTY_SPEED_TOLERANCE_MPS
            if is_empty and isfinite(d.x_m) and isfinite(d.y_m):  # the speed is finite too
                n_empty += 1
                continue
            if not (isfinite(d.x_m) and isfinite(d.y_m) and isfinite(d.vx_mps)):
                counts["nan"] += 1
                continue
            if drop_empty and abs(d.vx_mps - empty) < EMPTY_SPEED_TOLERANCE_MPS:
                counts["empty"] += 1
                continue
            x_m, y_m = d.x_m + p.mount_x_m, d.y_m + p.mount_y_m
            if not (x_low < x_m < x_high and y_low < y_m < y_high):
                counts["gated"] += 1
                continue
            kept.append((d.track_id, _Sample(t_s, x_m, y_m, d.vx_mps)))
        counts["empty"] += n_empty
        ids = [raw_id for raw_id, _ in kept]
        duplicated = {raw_id for raw_id in ids if ids.count(raw_id) > 1}
        counts["duplicate_id"] += sum(raw_id in duplicated for raw_id in ids)
        return {raw_id: sample for raw_id, sample in kept if raw_id not in duplicated}

    def _small_step(self, history: _History, current: _Sample) -> bool:
        """Rule 4: every cycle-to-cycle change strictly below its limit.

        With ``step_from_motion`` the change is measured against the history's own motion
        (Eq. 5 with its estimated ``vx``, ``a`` and ``vy``), so a target that closes fast or
        whose relative speed changes while the ego brakes hard stays valid; the limits then
        bound what is left: noise, jumps to another object.
        """
        p = self.params
        previous = history.samples[-1]
        dt = current.t_s - previous.t_s
        expected = (previous.x_m, previous.y_m, previous.vx_mps)
        if p.step_from_motion:
            x_m, vx_mps = predict_constant_acceleration(
                previous.x_m, previous.vx_mps, history.ax_mps2, dt
            )
            expected = (x_m, previous.y_m + history.vy_mps * dt, vx_mps)
        long_m, lat_m, speed_mps = p.limits(current.x_m)
        if history.missed_cycles:  # a bridged track: its prediction carries a's error
            speed_mps += p.bridged_speed_mps(history.missed_cycles)
        return (
            abs(current.x_m - expected[0]) < long_m
            and abs(current.y_m - expected[1]) < lat_m
            and abs(current.vx_mps - expected[2]) < speed_mps
        )

    def _azimuth_rad(self, sample: _Sample) -> float:
        """Bearing of a sample seen from the sensor (its own frame)."""
        return math.atan2(sample.y_m - self.params.mount_y_m, sample.x_m - self.params.mount_x_m)

    def _reassociate(
        self,
        missed: list[_History],
        predictions: dict[int, _Sample],
        samples: dict[int, _Sample],
        excluded: set[int],
    ) -> list[tuple[_History, int]]:
        """Rule 8: (track, new raw id) pairs within the three limits, closest pairs first."""
        p = self.params
        pairs: list[tuple[float, int, int, _History]] = []
        for track in missed:
            predicted = predictions[track.track_id]
            long_m, speed_mps = p.reassociation_limits(predicted.x_m)
            if track.missed_cycles:  # bridged before this cycle too
                speed_mps += p.bridged_speed_mps(track.missed_cycles)
            for raw_id, sample in samples.items():
                if raw_id in excluded:
                    continue
                d_long = abs(sample.x_m - predicted.x_m) / long_m
                d_speed = abs(sample.vx_mps - predicted.vx_mps) / speed_mps
                d_azimuth = abs(
                    math.remainder(
                        self._azimuth_rad(sample) - self._azimuth_rad(predicted), math.tau
                    )
                ) / math.radians(p.reassoc_azimuth_deg)
                if max(d_long, d_speed, d_azimuth) < 1.0:
                    pairs.append((d_long + d_speed + d_azimuth, track.track_id, raw_id, track))
        pairs.sort(key=lambda pair: pair[:3])
        taken_tracks: set[int] = set()
        taken_ids: set[int] = set()
        matches = []
        for _score, track_id, raw_id, track in pairs:
            if track_id not in taken_tracks and raw_id not in taken_ids:
                taken_tracks.add(track_id)
                taken_ids.add(raw_id)
                matches.append((track, raw_id))
        return matches

    def _advance_candidates(self, samples: dict[int, _Sample]) -> None:
        """Rule 5 for the raw ids left: extend or restart their runs; promote complete runs."""
        p = self.params
        candidates: dict[int, _History] = {}
        for raw_id, sample in samples.items():
            history = self._candidates.get(raw_id)
            if history is not None and self._small_step(history, sample):
                history.run_cycles += 1
            else:
                history = _History(samples=deque(maxlen=p.mean_window))
            history.append(sample, p.lateral_rate)
            if history.run_cycles >= p.valid_cycles:
                history.track_id, history.raw_id = self._next_track_id, raw_id
                self._next_track_id += 1
                self._tracks.append(history)
            else:
                candidates[raw_id] = history
        self._candidates = candidates

    def _track(self, history: _History) -> Track:
        """Rule 6: the mean-filtered output of one valid track.

        One pass over the window: each sample (carried to the newest one's time with the
        track's motion under ``lag_free_mean``, Eq. 5) summed left to right, as :func:`_mean`
        sums, so the means are the same floats."""
        samples = history.samples
        t_last = samples[-1].t_s
        sum_x = sum_y = sum_vx = 0.0
        if self.params.lag_free_mean:  # each sample carried to t_last with the track's motion
            a_mps2, vy_mps = history.ax_mps2, history.vy_mps
            for s in samples:
                age_s = t_last - s.t_s
                x_m, vx_mps = predict_constant_acceleration(s.x_m, s.vx_mps, a_mps2, age_s)
                sum_x += x_m
                sum_y += s.y_m + vy_mps * age_s
                sum_vx += vx_mps
        else:
            for s in samples:
                sum_x += s.x_m
                sum_y += s.y_m
                sum_vx += s.vx_mps
        n = len(samples)
        return Track(
            sensor=self.sensor,
            track_id=history.track_id,
            t_s=t_last,
            x_m=sum_x / n,
            y_m=sum_y / n,
            vx_mps=sum_vx / n,
            ax_mps2=history.ax_mps2,
            vy_mps=history.vy_mps,
            predicted=samples[-1].predicted,
        )
