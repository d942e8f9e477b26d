"""The highway fusion rule, the default (``SensorSettings.fusion_rule = "highway"``).

The paper's Sec. 3 was written for a low-speed platform with 30 m gates; its fixed limits and
its Eq. (8) box do not survive highway speeds and ranges (see docs/decisions.md, "The highway
fusion rule"). This rule keeps the paper's blocks (validity runs, mean filter, Eq. 5 bridging,
Eq. 6 matching by Global Nearest Neighbour, Eq. 7 weights) and changes what follows:

1. *Limits at range* (:meth:`HighwayRule.preprocess_fields`): every validity and
   re-association limit of the preprocessing is at least ``STEP_NOISE_MULTIPLE`` standard
   deviations of the sensor's own cycle-to-cycle noise at the sample's range
   (:func:`radar_step_noise`, :func:`camera_step_noise`); a bridged track's speed limits also
   grow with its bridged time by that many deviations of the Eq. (5) acceleration's error
   (:func:`slope_sigma`).
2. *No lateral extrapolation of radar tracks*: Eq. (5) holds the radar's ``y`` while bridging
   (its lateral slope over 5 samples is its wander); the camera's chain keeps the slope.
3. *Gate at range and by speed* (:meth:`HighwayRule.gate_costs`): the Eq. (6) covariance grows
   with the camera's range noise and the radar's azimuth noise at the radar track's range, and
   a pair whose speeds differ by more than ``speed_gate_mps`` is never matched.
4. *Radar-only tracks* (:class:`RadarConfirmation`): an unmatched radar track is kept at any
   range when it is *confirmed* (seen moving, as the ESR's "was moving" flag, or standing
   inside ``stationary_half_width_m`` for ``stationary_confirm_cycles`` cycles) and inside the
   ego's corridor by its filtered lateral position.
5. *Camera duplicates* (:meth:`HighwayRule.fuse`): a camera-only track in the gate of an object
   already output is that object; next to a radar-only object each axis within
   ``duplicate_sigmas`` of the gate's deviation suffices, and the radar's range wins.
6. *Plausibility guard* (:class:`TargetGuard`): a target whose gap or speed jumps by more than
   physics allows, or a switch to an object not output consistently before, is replaced by the
   previous target's prediction for at most ``hold_s``; a jump that persists is then accepted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from acc_sumo.checks import require, require_non_negative, require_positive
from acc_sumo.sensors.fusion import FusionParams, fuse_pair, gnn_assign, single
from acc_sumo.sensors.ideal import enters_corridor
from acc_sumo.sensors.settings import (
    CameraSettings,
    RadarSettings,
    SensorSettings,
    camera_for_weather,
    radar_for_weather,
)
from acc_sumo.sensors.types import FusedObject, SensorName, Track

__all__ = [
    "STEP_NOISE_MULTIPLE",
    "HighwayParams",
    "HighwayRule",
    "RadarConfirmation",
    "TargetGuard",
    "camera_step_noise",
    "radar_step_noise",
    "slope_sigma",
    "step_change_sigma",
]

STEP_NOISE_MULTIPLE = 4.0
"""Validity limits of the highway rule, in standard deviations of a sensor's cycle-to-cycle
noise: a true object fails one axis of the check once in about 16 000 cycles."""


def step_change_sigma(sigma: float, time_constant_s: float, period_s: float) -> float:
    """Standard deviation of the change of an AR(1) error between two cycles.

    The sensors' errors are first-order Gauss-Markov with stationary deviation ``sigma`` and
    correlation time ``tau`` (``noise.py``): ``e_k - e_(k-1)`` has deviation
    ``sigma sqrt(2 (1 - exp(-T / tau)))``; white noise (``tau = 0``) gives ``sigma sqrt(2)``.
    """
    if time_constant_s <= 0.0:
        return sigma * math.sqrt(2.0)
    return sigma * math.sqrt(2.0 * (1.0 - math.exp(-period_s / time_constant_s)))


def slope_sigma(sigma: float, time_constant_s: float, period_s: float, window: int) -> float:
    """Standard deviation of the least-squares slope of an AR(1) error over ``window`` samples
    ``period_s`` apart: the error of Eq. (5)'s ``a`` when the error is the speed's (m/s^2).

    The slope is ``sum w_i e_i`` with ``w_i = (t_i - t_mean) / sum (t_j - t_mean)^2``; its
    variance is ``sum w_i w_j sigma^2 phi^|i - j|``, ``phi = exp(-T / tau)`` (0: white noise).
    The radar over 5 samples: 0.50 m/s^2 (0.76 if its 0.12 m/s were white).
    """
    if window < 2:
        return 0.0
    phi = math.exp(-period_s / time_constant_s) if time_constant_s > 0.0 else 0.0
    offsets = [(i - 0.5 * (window - 1)) * period_s for i in range(window)]
    spread = sum(dt * dt for dt in offsets)
    weights = [dt / spread for dt in offsets]
    variance = 0.0
    for i, wi in enumerate(weights):
        for j, wj in enumerate(weights):
            variance += wi * wj * phi ** abs(i - j)
    return sigma * math.sqrt(variance)


def radar_step_noise(radar: RadarSettings, window: int = 5) -> dict[str, float]:
    """``PreprocessParams`` step-noise fields of the radar chain, from its settings
    (``window``: the chain's ``mean_window``, over which ``a`` is the slope of ``vx``)."""
    tau, period = radar.noise_time_constant_s, radar.period_s
    return {
        "step_noise_long_m": step_change_sigma(radar.range_sigma_m, tau, period),
        "step_noise_lat_m": step_change_sigma(
            radar.lateral_bias_sigma_m, radar.lateral_bias_time_constant_s, period
        ),
        "step_noise_lat_per_m": step_change_sigma(
            math.radians(radar.azimuth_sigma_deg), tau, period
        ),
        "step_noise_speed_mps": step_change_sigma(radar.range_rate_sigma_mps, tau, period),
        "step_noise_accel_mps2": slope_sigma(radar.range_rate_sigma_mps, tau, period, window),
    }


def camera_step_noise(camera: CameraSettings, window: int = 5) -> dict[str, float]:
    """``PreprocessParams`` step-noise fields of the camera chain, from its (weather-degraded)
    settings: ``hypot(floor, fraction x)`` bounds its ``max(floor, fraction x)`` range error."""
    tau, period = camera.noise_time_constant_s, camera.period_s
    return {
        "step_noise_long_m": step_change_sigma(camera.long_sigma_floor_m, tau, period),
        "step_noise_long_per_m": step_change_sigma(camera.long_sigma_fraction, tau, period),
        "step_noise_lat_m": step_change_sigma(camera.lat_sigma_m, tau, period),
        "step_noise_speed_mps": step_change_sigma(camera.vx_sigma_mps, tau, period),
        "step_noise_accel_mps2": slope_sigma(camera.vx_sigma_mps, tau, period, window),
    }


@dataclass(frozen=True)
class HighwayParams:
    """Parameters of the highway rule (module docstring, points 3-6).

    The first three fields are the sensors' own noise figures (build them with
    :meth:`from_sensors`); the others are choices, each with its reason.
    """

    camera_long_sigma_per_m: float
    """Growth of the camera's range error per metre of range (m/m): its
    ``long_sigma_fraction``. Added to ``FusionParams.long_sigma_m`` in the Eq. (6) gate."""
    radar_lat_sigma_per_m: float
    """Growth of the radar's lateral error per metre of range (rad): its azimuth noise.
    Added to ``FusionParams.lat_sigma_m`` in the gate, and to the lateral filter's noise."""
    radar_lat_sigma_m: float
    """Lateral error of the radar at zero range (m): its lateral wander."""
    speed_gate_mps: float = 6.0
    """Largest difference of radar and camera relative speeds of one matched pair (m/s): above
    the camera's lagging speed error while the ego brakes hard, far below the 20-30 m/s by which
    a roadside pole closes faster than the car ahead (see docs/decisions.md, "Highway rule:
    speed gate")."""
    duplicate_sigmas: float = STEP_NOISE_MULTIPLE
    """A camera-only track within this many of the Eq. (6) gate's standard deviations of a
    radar-only object on both axes (at the radar's range), and inside ``speed_gate_mps``, is
    that object (-). Wider than the 99 % fusing gate because a true duplicate missed becomes a
    phantom car (see docs/decisions.md, "Highway rule: camera duplicates")."""
    movable_speed_mps: float = 3.0
    """A radar track whose absolute speed ``|v_ego + vx|`` reached this for
    ``movable_cycles`` cycles is movable (the ESR's "was moving"). 3 m/s is 25 sigma of the
    radar's range-rate noise: no pole ever moves."""
    movable_cycles: int = 3
    """Consecutive measured cycles above ``movable_speed_mps`` that make a track movable."""
    stationary_half_width_m: float = 1.0
    """A track that never moved is confirmed when its filtered lateral position stays within
    this of the ego's centre (m): the poles stand 3 m off, a car in the lane is centred (see
    docs/decisions.md, "Highway rule: stationary confirmation")."""
    stationary_confirm_cycles: int = 10
    """Consecutive radar cycles (0.5 s) the filtered lateral position of a never-moving track
    must stay within ``stationary_half_width_m``: the radar's azimuth error is correlated over
    0.5 s, so one brief excursion of a pole's track is not enough (see docs/decisions.md,
    "Highway rule: stationary confirmation")."""
    lateral_process_m2ps: float = 1.0
    """Random-walk intensity of the lateral filter (m^2/s): it follows a lane change (3.5 m in
    2-4 s) within a few cycles and still weighs each reading by the radar's lateral variance at
    its range (see docs/decisions.md, "Highway rule: lateral filter")."""
    gap_jump_m: float = 1.0
    """Guard: a gap that differs from the previous target's prediction by more than
    ``gap_jump_m + gap_jump_fraction * gap`` is implausible (m). The fused gap's noise between
    cycles is a few centimetres from the radar, plus 20 % of the camera's error when the
    pairing changes (0.8 m at 80 m); a car cannot move 1 m against its own motion in 50 ms."""
    gap_jump_fraction: float = 0.04
    """Range-proportional part of the gap tolerance (-): 4 % (the camera's 5 % error, weighted
    0.2 by Eq. 7, at 4 sigma)."""
    speed_jump_mps: float = 2.0
    """Guard: a target speed that differs from the previous one by more than this is
    implausible (m/s): braking at 10 m/s^2 changes a car's speed by 0.5 m/s per radar cycle;
    the margin covers a switch between radar and camera speeds (0.5 m/s camera noise)."""
    established_cycles: int = 3
    """Guard: a new target is handed over at once when it was output, with a consistent gap and
    speed, in this many consecutive fusion cycles (a car cutting in, a car revealed by a
    cut-out); otherwise it waits, as an implausible jump does."""
    hold_s: float = 0.15
    """Guard: longest time the previous target's prediction replaces implausible or missing
    measurements (s): 3 radar cycles, longer than a one-cycle phantom, short enough that a real
    change (a cut-in) is accepted after 0.15 s at the latest."""

    def __post_init__(self) -> None:
        names = tuple(self.__dataclass_fields__)
        for name in names:
            value = getattr(self, name)
            finite = isinstance(value, int | float) and math.isfinite(value)
            require(finite, self, name, "a finite number")
        require_non_negative(self, *names)
        require_positive(self, "speed_gate_mps")
        require(self.movable_cycles >= 1, self, "movable_cycles", ">= 1")
        require(self.stationary_confirm_cycles >= 1, self, "stationary_confirm_cycles", ">= 1")

    @classmethod
    def from_sensors(cls, radar: RadarSettings, camera: CameraSettings, **choices) -> HighwayParams:
        """The rule for these sensors (already degraded for the weather)."""
        return cls(
            camera_long_sigma_per_m=camera.long_sigma_fraction,
            radar_lat_sigma_per_m=math.radians(radar.azimuth_sigma_deg),
            radar_lat_sigma_m=radar.lateral_bias_sigma_m,
            **choices,
        )

    def variances(self, x_m: float, long_sigma_m: float, lat_sigma_m: float) -> tuple[float, float]:
        """The diagonal ``(S_xx, S_yy)`` of the Eq. (6) covariance at range ``x_m`` (m^2): the
        paper's constant sigmas plus the camera's range noise and the radar's azimuth noise
        there, added in quadrature."""
        long_sq = long_sigma_m**2 + (self.camera_long_sigma_per_m * x_m) ** 2
        lat_sq = lat_sigma_m**2 + (self.radar_lat_sigma_per_m * x_m) ** 2
        return long_sq, lat_sq

    def lateral_noise_sq(self, x_m: float) -> float:
        """Variance of one radar lateral reading at range ``x_m`` (m^2): wander and azimuth."""
        return self.radar_lat_sigma_m**2 + (self.radar_lat_sigma_per_m * x_m) ** 2

    def gap_tolerance_m(self, gap_m: float) -> float:
        """Largest plausible change of the target's gap against its prediction (m)."""
        return self.gap_jump_m + self.gap_jump_fraction * abs(gap_m)


@dataclass
class _Evidence:
    """What the fusion knows of one radar track beyond its latest sample."""

    y_m: float
    """Filtered lateral position (m)."""
    variance_m2: float
    """Its variance (m^2)."""
    t_s: float
    """Time of the last update (s)."""
    moving_cycles: int = 0
    movable: bool = False
    in_lane_cycles: int = 0
    stationary_confirmed: bool = False
    seen_by_camera: bool = False
    """Once matched with a camera track: a vehicle, whose lateral speed is known."""
    vy_mps: float = 0.0
    """Lateral speed of its last fused pair (the camera's, Eq. 7 weights), held after."""

    @property
    def confirmed(self) -> bool:
        """Movable, or standing in the lane long enough (module docstring, point 4)."""
        return self.movable or self.stationary_confirmed


class RadarConfirmation:
    """Per radar track: a lateral Kalman filter, the movable flag and the stationary
    confirmation (module docstring, point 4).

    The filter is scalar, a random walk observed by the track's lateral position with the
    radar's variance at that range (:meth:`HighwayParams.lateral_noise_sq`): near readings
    count more than far ones.
    Bridged (predicted) cycles only age the estimate. Stable track ids are never reused
    (``preprocess.py``), so a track's evidence is dropped when its id leaves the list.
    """

    def __init__(self, params: HighwayParams) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        """Forget every track."""
        self.evidence: dict[int, _Evidence] = {}

    def update(self, t_s: float, tracks: Sequence[Track], v_ego_mps: float) -> dict[int, _Evidence]:
        """Take one radar sequence (time ``t_s``); the evidence of each of its tracks."""
        current = {}
        for track in tracks:
            evidence = self.evidence.get(track.track_id)
            if evidence is None:
                noise = self.params.lateral_noise_sq(track.x_m)
                evidence = _Evidence(y_m=track.y_m, variance_m2=noise, t_s=t_s)
            elif not track.predicted and t_s > evidence.t_s:
                self._filter(evidence, track, t_s)
            if not track.predicted:
                self._classify(evidence, track, v_ego_mps)
            current[track.track_id] = evidence
        self.evidence = current
        return current

    def _filter(self, evidence: _Evidence, track: Track, t_s: float) -> None:
        """One Kalman step: random-walk prediction, then the track's lateral reading."""
        p = self.params
        prior = evidence.variance_m2 + p.lateral_process_m2ps * (t_s - evidence.t_s)
        gain = prior / (prior + p.lateral_noise_sq(track.x_m))
        evidence.y_m += gain * (track.y_m - evidence.y_m)
        evidence.variance_m2 = (1.0 - gain) * prior
        evidence.t_s = t_s

    def _classify(self, evidence: _Evidence, track: Track, v_ego_mps: float) -> None:
        """Movable once seen moving; stationary-confirmed once in the lane long enough."""
        p = self.params
        moving = abs(v_ego_mps + track.vx_mps) >= p.movable_speed_mps
        evidence.moving_cycles = evidence.moving_cycles + 1 if moving else 0
        if evidence.moving_cycles >= p.movable_cycles:
            evidence.movable = True
        in_lane = abs(evidence.y_m) < p.stationary_half_width_m
        evidence.in_lane_cycles = evidence.in_lane_cycles + 1 if in_lane else 0
        if evidence.in_lane_cycles >= p.stationary_confirm_cycles:
            evidence.stationary_confirmed = True


@dataclass(frozen=True)
class _State:
    """An object's gap and absolute speed at one fusion cycle."""

    t_s: float
    x_m: float
    v_mps: float
    cycles: int = 1
    """Consecutive cycles it was output with consistent values (:class:`TargetGuard`)."""


class TargetGuard:
    """The plausibility check between the fusion and the controller (module docstring, 6).

    Each fusion cycle it sees every output object and the nearest in-path one (the
    candidate). The candidate is handed over as a fresh measurement when it continues the
    previous target (gap and speed within the tolerances of its prediction, whatever its key),
    when it is another object that was output consistently in the last
    ``established_cycles`` cycles, or when there was no previous target. Otherwise, for at
    most ``hold_s`` after the last fresh measurement, the previous target's constant-speed
    prediction is handed over instead (also when the candidate vanished), and ``held`` counts
    it.
    """

    def __init__(self, params: HighwayParams) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        """Forget the target and every object's history."""
        self._states: dict[str, _State] = {}
        self._accepted: tuple[FusedObject, _State] | None = None
        self.held = 0

    def check(
        self,
        objects: Sequence[FusedObject],
        candidate: FusedObject | None,
        t_s: float,
        v_ego_mps: float,
    ) -> tuple[FusedObject | None, bool]:
        """The object to hand the controller at fusion time ``t_s``, and whether it is held."""
        self._follow(objects, t_s, v_ego_mps)
        if candidate is not None and self._fresh(candidate, t_s, v_ego_mps):
            return self._accept(candidate, t_s, v_ego_mps), False
        if self._accepted is None or t_s - self._accepted[1].t_s > self.params.hold_s + 1e-9:
            return self._accept(candidate, t_s, v_ego_mps), False
        self.held += 1
        return self._prediction(t_s, v_ego_mps), True

    def _consistent(
        self, previous: _State, x_m: float, v_mps: float, t_s: float, v_ego: float
    ) -> bool:
        """Gap and speed within the tolerances of ``previous`` carried to ``t_s``."""
        p = self.params
        x_predicted = previous.x_m + (previous.v_mps - v_ego) * (t_s - previous.t_s)
        return (
            abs(x_m - x_predicted) <= p.gap_tolerance_m(x_predicted)
            and abs(v_mps - previous.v_mps) <= p.speed_jump_mps
        )

    def _follow(self, objects: Sequence[FusedObject], t_s: float, v_ego: float) -> None:
        """Update every output object's run of consistent cycles."""
        states = {}
        for obj in objects:
            v_mps = v_ego + obj.vx_mps
            previous = self._states.get(obj.key)
            cycles = 1
            if previous is not None and self._consistent(previous, obj.x_m, v_mps, t_s, v_ego):
                cycles = previous.cycles + 1
            states[obj.key] = _State(t_s, obj.x_m, v_mps, cycles)
        self._states = states

    def _fresh(self, candidate: FusedObject, t_s: float, v_ego: float) -> bool:
        """No previous target; or the candidate continues it (whatever its key: a camera-only
        target gaining its radar track is the same car); or it is an established object."""
        if self._accepted is None:
            return True
        _accepted, state = self._accepted
        if self._consistent(state, candidate.x_m, v_ego + candidate.vx_mps, t_s, v_ego):
            return True
        own = self._states.get(candidate.key)
        return own is not None and own.cycles >= self.params.established_cycles

    def _accept(self, obj: FusedObject | None, t_s: float, v_ego: float) -> FusedObject | None:
        self._accepted = None if obj is None else (obj, _State(t_s, obj.x_m, v_ego + obj.vx_mps))
        return obj

    def _prediction(self, t_s: float, v_ego: float) -> FusedObject:
        """The last fresh target carried to ``t_s`` at its own constant speed."""
        accepted, state = self._accepted
        x_m = state.x_m + (state.v_mps - v_ego) * (t_s - state.t_s)
        return replace(accepted, x_m=x_m, vx_mps=state.v_mps - v_ego, t_s=t_s)


def _diagonal_mahalanobis_sq(
    a: Track | FusedObject, b: Track | FusedObject, s_xx: float, s_yy: float
) -> float:
    """Eq. (6) for one pair and a diagonal ``S = diag(s_xx, s_yy)``, in plain floats: the very
    products :func:`~acc_sumo.sensors.fusion.mahalanobis_sq` forms (the inverse of a diagonal
    is its reciprocals), without numpy's overhead on a 2-vector."""
    dx, dy = a.x_m - b.x_m, a.y_m - b.y_m
    return dx * (1.0 / s_xx) * dx + dy * (1.0 / s_yy) * dy


class HighwayRule:
    """The highway rule (module docstring; honours :class:`~acc_sumo.sensors.fusion.FusionRule`):
    its radar confirmation and target guard are its memory between cycles."""

    name = "highway"
    region_label = "highway rule corridor"

    def __init__(self, params: FusionParams, highway: HighwayParams) -> None:
        self.params, self.highway = params, highway
        self.confirmation = RadarConfirmation(highway)
        self.guard = TargetGuard(highway)

    @classmethod
    def for_sensors(cls, settings: SensorSettings, params: FusionParams) -> HighwayRule:
        """The rule of a run with ``settings``: its noise figures are the weather-degraded
        sensors'."""
        radar, camera = radar_for_weather(settings), camera_for_weather(settings)
        return cls(params, HighwayParams.from_sensors(radar, camera))

    def reset(self) -> None:
        """Forget every radar track's evidence and the guard's history."""
        self.confirmation.reset()
        self.guard.reset()

    def preprocess_fields(
        self, sensor: SensorName, settings: RadarSettings | CameraSettings
    ) -> dict[str, float | bool]:
        """Points 1-2: limits at range from the sensor's noise; the radar's ``y`` held."""
        noise = radar_step_noise(settings) if sensor == "radar" else camera_step_noise(settings)
        return {
            "lateral_rate": sensor != "radar",  # a radar's lateral slope is its wander
            "step_noise_multiple": STEP_NOISE_MULTIPLE,
            **noise,
        }

    def gate_costs(self, radar: Sequence[Track], camera: Sequence[Track]) -> list[list[float]]:
        """Point 3: ``D^2`` of every radar/camera pair as rows of plain floats, with ``S`` at
        each radar track's range and ``inf`` where the speeds differ by more than the speed gate
        (a few tracks: numpy's per-call overhead cost more than the arithmetic)."""
        highway, params = self.highway, self.params
        rows = []
        for track in radar:
            s_xx, s_yy = highway.variances(track.x_m, params.long_sigma_m, params.lat_sigma_m)
            rows.append(
                [
                    math.inf
                    if abs(track.vx_mps - c.vx_mps) > highway.speed_gate_mps
                    else _diagonal_mahalanobis_sq(track, c, s_xx, s_yy)
                    for c in camera
                ]
            )
        return rows

    def fuse(
        self,
        radar: Sequence[Track],
        camera: Sequence[Track],
        t_s: float,
        v_ego_mps: float,
    ) -> tuple[FusedObject, ...]:
        """One fusion cycle: pairs gated at range and by speed, fused by Eq. (7); an unmatched
        radar track kept when its evidence (:class:`RadarConfirmation`, updated here) confirms
        it and its filtered lateral position, at which it is output, is inside the corridor;
        an unmatched camera track output unless it duplicates a kept object. Order: fused
        pairs, radar-only, camera-only."""
        radar, camera = tuple(radar), tuple(camera)
        evidence = self.confirmation.update(t_s, radar, v_ego_mps)
        pairs = gnn_assign(self.gate_costs(radar, camera), self.params.gate_threshold)
        matched_radar = {i for i, _ in pairs}
        matched_camera = {j for _, j in pairs}
        kept = [fuse_pair(radar[i], camera[j], self.params) for i, j in pairs]
        for (i, _j), pair in zip(pairs, kept, strict=True):
            known = evidence[radar[i].track_id]
            known.seen_by_camera, known.vy_mps = True, pair.vy_mps
        for i, track in enumerate(radar):
            known = evidence.get(track.track_id)
            if i in matched_radar or known is None or not known.confirmed:
                continue
            if self._in_corridor(known):
                kept.append(replace(single(track), y_m=known.y_m, vy_mps=known.vy_mps))
        camera_only = [
            single(t)
            for j, t in enumerate(camera)
            if j not in matched_camera and not self._duplicates(t, kept)
        ]
        return (*kept, *camera_only)

    def _in_corridor(self, known: _Evidence) -> bool:
        """A radar-only track is output inside the corridor by its filtered lateral position,
        or, once the camera saw it as a vehicle, entering it within the cut-in horizon at the
        last fused lateral speed: the camera loses a cut-in at the bumper's corner (its 38 deg
        view) before its body overlaps the corridor."""
        half_width_m = self.params.corridor_half_width_m
        if abs(known.y_m) < half_width_m:
            return True
        horizon_s = self.params.cut_in_horizon_s if known.seen_by_camera else 0.0
        return enters_corridor(known.y_m, known.vy_mps, half_width_m, horizon_s)

    def _duplicates(self, track: Track, kept: Sequence[FusedObject]) -> bool:
        """Point 5: a camera track near an object already output, at its speed, is that object.

        Near a fused object: inside its Eq. (6) gate. Near a radar-only object (a radar track no
        camera track matched): within ``duplicate_sigmas`` of the gate's standard deviations on
        each axis, the radar's range winning (the camera track is dropped).
        """
        highway, params = self.highway, self.params
        for obj in kept:
            if abs(obj.vx_mps - track.vx_mps) > highway.speed_gate_mps:
                continue
            s_xx, s_yy = highway.variances(obj.x_m, params.long_sigma_m, params.lat_sigma_m)
            if obj.source != "radar":
                # The camera already has a partner here: a second camera track outside the gate
                # is the camera telling two bodies apart.
                if _diagonal_mahalanobis_sq(obj, track, s_xx, s_yy) <= params.gate_threshold:
                    return True
                continue
            # A true pair the 99 % gate rejected: no second body can stand that close to the
            # radar's, at its lateral position and speed, without the radar tracking it too.
            dx_max, dy_max = (highway.duplicate_sigmas * math.sqrt(v) for v in (s_xx, s_yy))
            if abs(obj.x_m - track.x_m) <= dx_max and abs(obj.y_m - track.y_m) <= dy_max:
                return True
        return False

    def select(
        self,
        objects: Sequence[FusedObject],
        candidate: FusedObject | None,
        t_s: float,
        v_ego_mps: float,
    ) -> tuple[FusedObject | None, bool]:
        """Point 6: the candidate as the plausibility guard hands it over."""
        return self.guard.check(objects, candidate, t_s, v_ego_mps)

    def counts(self) -> dict[str, int]:
        """``target_implausible``: fusion cycles whose target the guard replaced by the previous
        target's prediction."""
        return {"target_implausible": self.guard.held}

    def unmatched_radar_region(self) -> tuple[tuple[float, float] | None, tuple[float, float]]:
        """Any range the radar covers, inside the corridor."""
        half = self.params.corridor_half_width_m
        return None, (-half, half)
