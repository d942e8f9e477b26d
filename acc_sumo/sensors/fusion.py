"""Decision-level fusion of radar and camera tracks: the fusion block of Fig. 1 (paper Sec. 3).

One cycle of :class:`DecisionFusion`, after the preprocessing chains, in signal-flow order:

1. time rule: the radar is the reference; the held camera sequence is used as it is within
   ``max_sync_skew_s`` of the radar's time, carried there by Eq. (5) at constant speed up to
   ``max_age_s``, dropped beyond; with no radar sequence held the camera tracks are output
   alone (the paper: "only the target data from the camera will be outputted");
2. the fusion rule (:class:`FusionRule`, chosen once at construction): the paper's Eq. (6)-(8)
   (:mod:`acc_sumo.sensors.fusion_paper`) or the highway rule (:mod:`acc_sumo.sensors.highway`).
   Both gate pairs by the Mahalanobis distance of Eq. (6) (:func:`mahalanobis_sq`), match them by
   Global Nearest Neighbour (:func:`gnn_assign`) and fuse a matched pair by Eq. (7)
   (:func:`fuse_pair`); they differ in the gate and in what they keep unmatched;
3. target selection: the nearest fused object ahead in the corridor (or, with a cut-in horizon,
   about to enter it, :func:`~acc_sumo.sensors.ideal.enters_corridor`), passed through the
   rule's :meth:`FusionRule.select` and the near-field keeper
   (:mod:`acc_sumo.sensors.near_field`), with its acceleration ``a_f`` filtered.

All positions are in the vehicle frame of :mod:`acc_sumo.sensors.types` (ego front bumper,
+x forward, +y left).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
from scipy.optimize import linear_sum_assignment

from acc_sumo.checks import require, require_non_negative, require_pair, require_positive
from acc_sumo.kinematics import predict_constant_acceleration
from acc_sumo.sensors.ideal import enters_corridor
from acc_sumo.sensors.near_field import NearFieldKeeper, NearFieldParams
from acc_sumo.sensors.settings import CameraSettings, RadarSettings
from acc_sumo.sensors.types import FusedObject, SensorName, Track
from acc_sumo.signals import Target


@dataclass(frozen=True)
class FusionParams:
    """Parameters of the decision-level fusion, Eq. (6)-(8), and of the target selection."""

    radar_long_weight: float = 0.8
    """``mu_x``: confidence in the radar's longitudinal distance, Eq. (7) (paper: 0.8)."""
    radar_lat_weight: float = 0.1
    """``mu_y``: confidence in the radar's lateral distance, Eq. (7) (paper: 0.1)."""
    gate_threshold: float = 9.21
    """``G_0``: gate on the squared Mahalanobis distance ``D^2`` of Eq. (6). Open in the paper.
    ``V`` is 2-dimensional; if ``S`` is its covariance, ``D^2`` of a true pair is chi-square
    distributed with 2 degrees of freedom, and 9.21 is that distribution's 99 % quantile: a true
    pair is rejected once in a hundred cycles."""
    long_sigma_m: float = 1.0
    """``sqrt(S_11)``: standard deviation of ``x_E - x_C`` in Eq. (6). Open in the paper; ``S`` is
    taken diagonal, ``diag(sigma_x^2, sigma_y^2)``, the covariance of the *difference* of the two
    measurements (radar plus camera errors). 1 m: the radar's range is good (~0.25 m) but a
    monocular camera's range error is several per cent of the range (~1 m at 20-30 m). With
    ``G_0 = 9.21`` a pair with no lateral offset matches up to ``|dx| = 3.0 m``."""
    lat_sigma_m: float = 0.7
    """``sqrt(S_22)``: standard deviation of ``y_E - y_C`` in Eq. (6). Open in the paper. 0.7 m:
    the camera's lateral position is good (~0.1-0.2 m), the radar's is poor, mostly because its
    reflection point wanders over the target's width (+/- 0.9 m on a car). With ``G_0 = 9.21`` a
    pair matches up to ``|dy| = 2.1 m``, less than a lane width, so a car in the next lane
    (``dy ~ 3.5 m``, ``D^2 ~ 25``) is never fused with the one ahead."""
    safety_long_m: tuple[float, float] = (0.0, 20.0)
    """Eq. (8), ``0 m < x_E < 20 m``: longitudinal extent of the box where an unmatched radar
    track is kept for safety."""
    safety_lat_m: tuple[float, float] = (-0.8, 0.8)
    """Eq. (8), ``-0.8 m < y_E < 0.8 m``: lateral extent of that box."""
    max_sync_skew_s: float = 0.05
    """Time synchronisation (open): a camera sequence whose time differs from the radar's by at
    most this much is paired with it as it is (ROS ApproximateTime); a larger skew is first
    compensated by extrapolating the camera tracks with their ``vx`` (see
    :class:`DecisionFusion`). 0.05 s: one radar period of the Delphi ESR (20 Hz)."""
    max_age_s: float = 0.25
    """Oldest sequence still used (open): a held sequence received more than this long ago is
    discarded (sensor silent), and a camera sequence further than this from the radar time is not
    used. 0.25 s: a few cycles of either sensor, short against the plant's time constants."""
    corridor_half_width_m: float = 1.6
    """Target selection: a fused object is in path when ``|y| <`` this (half a 3.2 m lane)."""
    cut_in_horizon_s: float = 0.0
    """Target selection: an object whose lateral speed brings it into the corridor within this
    time is in path too (s; the run's ``InPathParams.cut_in_horizon_s``, 0: the paper's rule)."""
    accel_filter_s: float = 0.3
    """Time constant of the first-order filter on the derivative of the target's absolute speed,
    which estimates ``a_f`` (open; 0 gives the raw finite difference). 0.3 s: a few radar
    periods, enough to smooth the speed quantisation, fast against a braking manoeuvre."""
    compensate_latency: bool = True
    """Carry the target's gap from its measurement time to the control time with its relative
    speed (not in the paper; its sensors' latency is not discussed)."""

    def __post_init__(self) -> None:
        for name in ("radar_long_weight", "radar_lat_weight"):
            require(0.0 <= getattr(self, name) <= 1.0, self, name, "an Eq. (7) weight in [0, 1]")
        gate = self.gate_threshold
        require(math.isfinite(gate) and gate > 0.0, self, "gate_threshold", "positive and finite")
        require_positive(self, "long_sigma_m", "lat_sigma_m")  # S positive definite
        require_pair(self, "safety_long_m")  # the Eq. (8) box
        require_pair(self, "safety_lat_m")
        require_non_negative(self, "max_sync_skew_s")
        require(self.max_age_s >= self.max_sync_skew_s, self, "max_age_s", ">= max_sync_skew_s")
        require_positive(self, "corridor_half_width_m")
        require_non_negative(self, "cut_in_horizon_s")
        require_non_negative(self, "accel_filter_s")

    @property
    def covariance(self) -> np.ndarray:
        """``S`` of Eq. (6): ``diag(sigma_x^2, sigma_y^2)`` [m^2]."""
        return np.diag([self.long_sigma_m**2, self.lat_sigma_m**2])


def mahalanobis_sq(radar_xy: np.ndarray, camera_xy: np.ndarray, S: np.ndarray) -> np.ndarray:
    """Squared Mahalanobis distance of every radar/camera pair, Eq. (6).

    ``V = [x_E - x_C, y_E - y_C]'``, ``D^2 = V' S^-1 V``.

    Parameters
    ----------
    radar_xy
        ``(n, 2)`` radar positions ``[x_E, y_E]`` (a single ``(2,)`` point is accepted).
    camera_xy
        ``(m, 2)`` camera positions ``[x_C, y_C]``.
    S
        ``(2, 2)`` covariance of ``V``.

    Returns
    -------
    numpy.ndarray
        ``(n, m)`` cost matrix, entry ``[i, j]`` is ``D^2`` of radar ``i`` and camera ``j``.
    """
    radar = np.asarray(radar_xy, dtype=float).reshape(-1, 2)
    camera = np.asarray(camera_xy, dtype=float).reshape(-1, 2)
    V = radar[:, None, :] - camera[None, :, :]
    S_inv = np.linalg.inv(np.asarray(S, dtype=float))
    return np.einsum("nmi,ij,nmj->nm", V, S_inv, V)


def gnn_assign(cost: np.ndarray | Sequence[Sequence[float]], gate: float) -> list[tuple[int, int]]:
    """Global Nearest Neighbour assignment of radar rows to camera columns (Sec. 3).

    Among the pairs with ``cost <= gate`` (Eq. 6: ``D^2 <= G_0``), the one-to-one matching with
    the most pairs and, among those, the smallest sum of distances ("the matching scheme with the
    smallest sum of MD"); a pair above the gate is never returned. One radar or one camera track
    (most cycles) takes the plain-float path (:func:`_nearest_in_gate`): numpy's per-call
    overhead would cost more than the arithmetic; more take :func:`_optimal_assignment`.

    Parameters
    ----------
    cost
        ``(n, m)`` matrix of ``D^2`` (an array or a sequence of rows); ``n`` or ``m`` may be 0.
        ``nan``/``inf`` count as gated out.
    gate
        ``G_0``.

    Returns
    -------
    list of tuple of int
        ``(row, column)`` pairs, sorted by row.
    """
    n_rows = len(cost)
    n_columns = len(cost[0]) if n_rows else 0
    if n_rows == 0 or n_columns == 0:
        return []
    if n_rows == 1 or n_columns == 1:
        return _nearest_in_gate(cost, gate)
    return _optimal_assignment(np.asarray(cost, dtype=float), gate)


def _nearest_in_gate(
    cost: np.ndarray | Sequence[Sequence[float]], gate: float
) -> list[tuple[int, int]]:
    """:func:`gnn_assign` of a one-row or one-column matrix: its in-gate entry of least cost,
    the first of equal ones."""
    best, k = math.inf, 0
    for index, c in enumerate(c for row in cost for c in row):
        if math.isfinite(c) and c <= gate and c < best:
            best, k = c, index
    if best == math.inf:
        return []
    return [(k, 0)] if len(cost[0]) == 1 else [(0, k)]


def _optimal_assignment(cost: np.ndarray, gate: float) -> list[tuple[int, int]]:
    """:func:`gnn_assign` by the Hungarian method. Out-of-gate entries get a finite cost larger
    than any sum of in-gate costs, so the solver uses them only when it must (rectangular or
    sparse problems) and they are dropped afterwards."""
    inside = np.isfinite(cost) & (cost <= gate)
    big = (gate + 1.0) * (min(cost.shape) + 1)
    rows, cols = linear_sum_assignment(np.where(inside, cost, big))
    return [(int(r), int(c)) for r, c in zip(rows, cols, strict=True) if inside[r, c]]


def fuse_pair(radar: Track, camera: Track, params: FusionParams) -> FusedObject:
    """Weighted fusion of a matched pair, Eq. (7); the speed is the radar's (it measures it best).

    ``x_F = mu_x x_E + (1 - mu_x) x_C``, ``y_F = mu_y y_E + (1 - mu_y) y_C``; the lateral speed
    takes the lateral weights.
    """
    mu_x, mu_y = params.radar_long_weight, params.radar_lat_weight
    return FusedObject(
        x_m=mu_x * radar.x_m + (1.0 - mu_x) * camera.x_m,
        y_m=mu_y * radar.y_m + (1.0 - mu_y) * camera.y_m,
        vy_mps=mu_y * radar.vy_mps + (1.0 - mu_y) * camera.vy_mps,
        vx_mps=radar.vx_mps,
        source="fused",
        radar_id=radar.track_id,
        camera_id=camera.track_id,
        t_s=radar.t_s,
    )


def single(track: Track) -> FusedObject:
    """A one-sensor track passed through the fusion unchanged."""
    ids = {"radar_id": track.track_id} if track.sensor == "radar" else {"camera_id": track.track_id}
    return FusedObject(
        x_m=track.x_m,
        y_m=track.y_m,
        vx_mps=track.vx_mps,
        source=track.sensor,
        t_s=track.t_s,
        vy_mps=track.vy_mps,
        **ids,
    )


class FusionRule(Protocol):
    """What turns one cycle's radar and camera tracks into fused objects and a target candidate
    into the target: the paper's rule or the highway rule, chosen once per run."""

    name: str
    """``SensorSettings.fusion_rule`` value."""
    params: FusionParams
    """Eq. (6)-(8) and target-selection parameters."""
    region_label: str
    """What :meth:`unmatched_radar_region` is called in figures."""

    def reset(self) -> None:
        """Forget what the rule remembers between cycles."""

    def preprocess_fields(
        self, sensor: SensorName, settings: RadarSettings | CameraSettings
    ) -> dict[str, float | bool]:
        """``PreprocessParams`` fields this rule sets for one sensor's chain (weather-degraded
        ``settings``); the others keep the paper's defaults."""

    def fuse(
        self,
        radar: Sequence[Track],
        camera: Sequence[Track],
        t_s: float,
        v_ego_mps: float,
    ) -> tuple[FusedObject, ...]:
        """One fusion cycle at the radar's time ``t_s``, the camera tracks already brought there:
        fused pairs first, then radar-only, then camera-only objects."""

    def select(
        self,
        objects: Sequence[FusedObject],
        candidate: FusedObject | None,
        t_s: float,
        v_ego_mps: float,
    ) -> tuple[FusedObject | None, bool]:
        """The object handed to the controller, given the nearest in-path one (``candidate``),
        and whether it is a held prediction rather than a fresh measurement."""

    def counts(self) -> dict[str, int]:
        """Event counters of the rule for the metrics."""

    def unmatched_radar_region(self) -> tuple[tuple[float, float] | None, tuple[float, float]]:
        """``(x range or None: any range, y range)`` where an unmatched radar track is kept."""


@dataclass(frozen=True)
class _Held:
    """The latest sequence of one sensor and its times."""

    tracks: tuple[Track, ...]
    data_s: float
    """Time the sequence refers to: the latest track time, or the reception time if empty."""
    received_s: float
    """When :meth:`DecisionFusion.update` received it."""


class DecisionFusion:
    """The fusion block of Fig. 1: latest radar and camera sequences in, in-path target out.

    Time rule (the paper's synchronisation made explicit):

    * Each call passes the newest preprocessed sequence of each sensor, or ``None`` when that
      sensor sent nothing new; the last sequence is held. A held sequence received more than
      ``max_age_s`` ago is discarded (the sensor fell silent).
    * The radar is the reference: fusion runs when a new radar sequence arrives, at its time
      ``t_ref`` (the time of its tracks). A camera sequence within ``max_sync_skew_s`` of
      ``t_ref`` is used as it is; one further away but within ``max_age_s`` is first
      extrapolated to ``t_ref`` with each track's ``vx`` (``x += vx (t_ref - t)``, ``y``
      held); an older one is not used (radar alone).
    * With no radar sequence held, the camera becomes the reference and its tracks are output
      alone ("only the camera target is output").
    * When nothing new arrives, the previous objects and target are returned unchanged.

    Target: the nearest fused object ahead (``x > 0``) in the corridor ``|y| <
    corridor_half_width_m``, as the rule's :meth:`FusionRule.select` hands it over. Its
    acceleration ``a_f`` is the first-order filtered derivative of its absolute speed ``v_ego +
    vx`` over ``t_ref``, reset to 0 whenever the target's :attr:`FusedObject.key` changes (a new
    target, or a camera-only target gaining a radar track) or the target is lost; a held
    prediction leaves ``a_f`` as it was.
    """

    def __init__(self, rule: FusionRule, near_field: NearFieldParams | None = None) -> None:
        self.rule = rule
        self.params = rule.params
        half_width_m = self.params.corridor_half_width_m
        self.near_field = NearFieldKeeper(near_field or NearFieldParams(), half_width_m)
        self.reset()

    def reset(self) -> None:
        """Forget the held sequences, the objects, the acceleration estimate and the rule's
        memory."""
        self._held: dict[SensorName, _Held] = {}
        self._fused_at: tuple[SensorName, float] | None = None
        self.objects: tuple[FusedObject, ...] = ()  # the last fusion cycle's output, for logging
        self.target: Target | None = None  # the last fusion cycle's target
        self._last: tuple[str, float, float] | None = None  # key, t_ref, v_lead
        self._a_lead_mps2 = 0.0
        self.rule.reset()
        self.near_field.reset()

    def update(
        self,
        t_s: float,
        radar_tracks: tuple[Track, ...] | None,
        camera_tracks: tuple[Track, ...] | None,
        v_ego_mps: float,
    ) -> Target | None:
        """Take the sensors' newest sequences at time ``t_s``; return the in-path target."""
        for sensor, tracks in (("radar", radar_tracks), ("camera", camera_tracks)):
            if tracks is not None:
                data_s = max((t.t_s for t in tracks), default=t_s)
                self._held[sensor] = _Held(tuple(tracks), data_s, t_s)
        max_age = self.params.max_age_s
        self._held = {s: h for s, h in self._held.items() if t_s - h.received_s <= max_age}

        reference: SensorName | None = (
            "radar" if "radar" in self._held else "camera" if "camera" in self._held else None
        )
        if reference is None:
            self._fused_at = None
            self.objects = ()
            self._select(None, 0.0, v_ego_mps, t_s)
            return self.target
        t_ref = self._held[reference].data_s
        if self._fused_at == (reference, t_ref):
            return self.target

        self._fused_at = (reference, t_ref)
        self.objects = self._fuse(reference, t_ref, v_ego_mps)
        half_width_m, horizon_s = self.params.corridor_half_width_m, self.params.cut_in_horizon_s
        in_path = [
            obj
            for obj in self.objects
            if obj.x_m > 0.0 and enters_corridor(obj.y_m, obj.vy_mps, half_width_m, horizon_s)
        ]
        candidate = min(in_path, key=lambda o: o.x_m, default=None)
        candidate, held = self.rule.select(self.objects, candidate, t_ref, v_ego_mps)
        candidate, held = self.near_field.check(self.objects, candidate, held, t_ref, v_ego_mps)
        self._select(candidate, t_ref, v_ego_mps, t_s, held)
        return self.target

    def _fuse(self, reference: SensorName, t_ref: float, v_ego_mps: float) -> tuple:
        """The fused objects of the cycle at ``t_ref``: the rule's, or the camera's alone."""
        if reference == "camera":
            return tuple(single(track) for track in self._held["camera"].tracks)
        radar = self._held["radar"].tracks
        return self.rule.fuse(radar, self._camera_at(t_ref), t_ref, v_ego_mps)

    def _camera_at(self, t_ref: float) -> tuple[Track, ...]:
        """The held camera tracks brought to the radar time ``t_ref`` by the time rule."""
        held = self._held.get("camera")
        if held is None or not held.tracks:
            return ()
        if abs(held.data_s - t_ref) <= self.params.max_sync_skew_s:
            return held.tracks
        if abs(t_ref - held.data_s) > self.params.max_age_s:
            return ()
        # Eq. (5) at constant speed (a = 0): a camera track is carried to the radar's time.
        return tuple(
            replace(
                t,
                t_s=t_ref,
                x_m=predict_constant_acceleration(t.x_m, t.vx_mps, 0.0, t_ref - t.t_s)[0],
                predicted=True,
            )
            for t in held.tracks
        )

    def _select(
        self,
        obj: FusedObject | None,
        t_ref: float,
        v_ego_mps: float,
        t_now: float,
        held: bool = False,
    ) -> None:
        """Make ``obj`` the target and update its filtered acceleration (unless ``held``).

        The gap is carried from the measurement time ``t_ref`` to ``t_now`` with the relative
        speed (``compensate_latency``): the sensors' latency otherwise shows up as a gap that
        is too long by ``vx * latency`` while closing in. It is floored at 0 m (the near field,
        :mod:`acc_sumo.sensors.near_field`).
        """
        if obj is None:
            self._last, self._a_lead_mps2, self.target = None, 0.0, None
            return
        v_lead = v_ego_mps + obj.vx_mps
        if self._last is None or self._last[0] != obj.key:
            self._a_lead_mps2 = 0.0
        elif not held:
            _, t_prev, v_prev = self._last
            dt = t_ref - t_prev
            if dt > 0.0:
                derivative = (v_lead - v_prev) / dt
                alpha = dt / (self.params.accel_filter_s + dt)
                self._a_lead_mps2 += alpha * (derivative - self._a_lead_mps2)
        self._last = (obj.key, t_ref, v_lead)
        age_s = max(t_now - t_ref, 0.0) if self.params.compensate_latency else 0.0
        self.target = Target(
            gap_m=max(0.0, obj.x_m + obj.vx_mps * age_s),  # a body ahead is never behind us
            v_lead_mps=v_lead,
            a_lead_mps2=self._a_lead_mps2,
            lateral_m=obj.y_m,
            track_id=obj.key,
        )
