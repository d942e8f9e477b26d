"""Decision-level fusion of radar and camera tracks, Section 3 of the paper (SPEC section 9).

Signal flow of one fusion cycle, as the paper describes it after preprocessing:

1. time synchronisation: pair the radar and camera sequences by nearest timestamps
   (:func:`pair_by_time`, the paper's ROS message synchronisation);
2. matching, Eq. (6): Mahalanobis distance of every radar/camera pair (:func:`mahalanobis_sq`),
   Global Nearest Neighbour assignment over the gated pairs (:func:`gnn_assign`);
3. fusion, Eq. (7): weighted positions of each matched pair (:func:`fuse_pair`);
4. unmatched or out-of-gate, Eq. (8): a radar track inside the safety box is kept, anything else
   is roadside clutter (:func:`keep_unmatched_radar`); camera tracks are output on their own.

That is the paper's rule (``FusionParams.highway is None``). The default highway rule
(``FusionParams.highway``, :mod:`acc_sumo.sensors.highway`) gates pairs at range and by speed,
replaces Eq. (8) by confirmed radar-only tracks in the corridor, drops camera duplicates and
checks the target's plausibility before the controller sees it.

:func:`fuse` chains 2-4 for one synchronised pair of sequences. :class:`DecisionFusion` is the
stateful block of Fig. 1: it holds the latest sequence of each sensor, applies the time rule,
fuses, and picks the in-path target the upper controller follows.

All positions are in the vehicle frame of :mod:`acc_sumo.sensors.types` (ego front bumper,
+x forward, +y left).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from acc_sumo.kinematics import predict_constant_acceleration
from acc_sumo.sensors.highway import HighwayParams, RadarConfirmation, TargetGuard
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
    accel_filter_s: float = 0.3
    """Time constant of the first-order filter on the derivative of the target's absolute speed,
    which estimates ``a_f`` (open; 0 gives the raw finite difference). 0.3 s: a few radar
    periods, enough to smooth the speed quantisation, fast against a braking manoeuvre."""
    compensate_latency: bool = True
    """Carry the target's gap from its measurement time to the control time with its relative
    speed (not in the paper; its sensors' latency is not discussed)."""
    highway: HighwayParams | None = None
    """The highway rule's parameters; ``None``: the paper's Eq. (6)-(8) exactly."""

    def __post_init__(self) -> None:
        if not (0.0 <= self.radar_long_weight <= 1.0 and 0.0 <= self.radar_lat_weight <= 1.0):
            raise ValueError(f"Eq. (7) weights must lie in [0, 1]: {self}")
        if not (math.isfinite(self.gate_threshold) and self.gate_threshold > 0.0):
            raise ValueError(f"gate threshold G_0 must be positive and finite: {self}")
        if self.long_sigma_m <= 0.0 or self.lat_sigma_m <= 0.0:
            raise ValueError(f"S must be positive definite (sigmas > 0): {self}")
        for low, high in (self.safety_long_m, self.safety_lat_m):
            if not low < high:
                raise ValueError(f"Eq. (8) box bounds must satisfy low < high: {self}")
        if self.max_sync_skew_s < 0.0 or self.max_age_s < self.max_sync_skew_s:
            raise ValueError(f"need 0 <= max_sync_skew_s <= max_age_s: {self}")
        if self.corridor_half_width_m <= 0.0 or self.accel_filter_s < 0.0:
            raise ValueError(f"corridor must be > 0 and filter time constant >= 0: {self}")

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


def gnn_assign(cost: np.ndarray, gate: float) -> list[tuple[int, int]]:
    """Global Nearest Neighbour assignment of radar rows to camera columns (Section 3).

    Among the pairs with ``cost <= gate`` (Eq. 6: ``D^2 <= G_0``), the one-to-one matching with
    the most pairs and, among those, the smallest sum of distances ("the matching scheme with the
    smallest sum of MD"). Out-of-gate entries get a finite cost larger than any sum of in-gate
    costs, so the solver uses them only when it must (rectangular or sparse problems) and they
    are dropped afterwards: a pair above the gate is never returned.

    Parameters
    ----------
    cost
        ``(n, m)`` matrix of ``D^2``; ``n`` or ``m`` may be 0. ``nan``/``inf`` count as gated out.
    gate
        ``G_0``.

    Returns
    -------
    list of tuple of int
        ``(row, column)`` pairs, sorted by row.
    """
    cost = np.asarray(cost, dtype=float)
    if cost.ndim != 2 or cost.size == 0:
        return []
    inside = np.isfinite(cost) & (cost <= gate)
    if min(cost.shape) == 1:  # one radar or one camera track (most cycles): the nearest in gate
        flat = np.where(inside, cost, np.inf).ravel()
        k = int(np.argmin(flat))
        if not np.isfinite(flat[k]):
            return []
        return [(k, 0)] if cost.shape[1] == 1 else [(0, k)]
    big = (gate + 1.0) * (min(cost.shape) + 1)
    rows, cols = linear_sum_assignment(np.where(inside, cost, big))
    return [(int(r), int(c)) for r, c in zip(rows, cols, strict=True) if inside[r, c]]


def fuse_pair(radar: Track, camera: Track, params: FusionParams) -> FusedObject:
    """Weighted fusion of a matched pair, Eq. (7); the speed is the radar's (it measures it best).

    ``x_F = mu_x x_E + (1 - mu_x) x_C``, ``y_F = mu_y y_E + (1 - mu_y) y_C``.
    """
    mu_x, mu_y = params.radar_long_weight, params.radar_lat_weight
    return FusedObject(
        x_m=mu_x * radar.x_m + (1.0 - mu_x) * camera.x_m,
        y_m=mu_y * radar.y_m + (1.0 - mu_y) * camera.y_m,
        vx_mps=radar.vx_mps,
        source="fused",
        radar_id=radar.track_id,
        camera_id=camera.track_id,
        t_s=radar.t_s,
    )


def keep_unmatched_radar(track: Track, params: FusionParams) -> bool:
    """Eq. (8): keep an unmatched radar track only inside ``0 < x_E < 20 m, -0.8 < y_E < 0.8 m``.

    Outside that box it is taken for roadside clutter (trees, posts) and dropped.
    """
    (x_low, x_high), (y_low, y_high) = params.safety_long_m, params.safety_lat_m
    return x_low < track.x_m < x_high and y_low < track.y_m < y_high


def _single(track: Track) -> FusedObject:
    """A one-sensor track passed through the fusion unchanged."""
    ids = {"radar_id": track.track_id} if track.sensor == "radar" else {"camera_id": track.track_id}
    return FusedObject(
        x_m=track.x_m, y_m=track.y_m, vx_mps=track.vx_mps, source=track.sensor, t_s=track.t_s, **ids
    )


def fuse(
    radar_tracks: Sequence[Track], camera_tracks: Sequence[Track], params: FusionParams
) -> tuple[FusedObject, ...]:
    """One decision-level fusion cycle of two synchronised sequences, Eq. (6)-(8).

    Matched pairs (GNN over ``D^2 <= G_0``) are fused by Eq. (7). A radar track with no match,
    or whose best pair is out of the gate, is kept by Eq. (8) or dropped as clutter. Every
    unmatched camera track is output as a camera-only object (the paper: "only the target data
    from the camera will be outputted"). Order: fused pairs, then radar-only, then camera-only.
    """
    radar, camera = tuple(radar_tracks), tuple(camera_tracks)
    cost = mahalanobis_sq(
        np.array([[t.x_m, t.y_m] for t in radar]).reshape(-1, 2),
        np.array([[t.x_m, t.y_m] for t in camera]).reshape(-1, 2),
        params.covariance,
    )
    pairs = gnn_assign(cost, params.gate_threshold)
    matched_radar = {i for i, _ in pairs}
    matched_camera = {j for _, j in pairs}
    fused = [fuse_pair(radar[i], camera[j], params) for i, j in pairs]
    radar_only = [
        _single(t)
        for i, t in enumerate(radar)
        if i not in matched_radar and keep_unmatched_radar(t, params)
    ]
    camera_only = [_single(t) for j, t in enumerate(camera) if j not in matched_camera]
    return (*fused, *radar_only, *camera_only)


def gate_cost(radar: Sequence[Track], camera: Sequence[Track], params: FusionParams) -> np.ndarray:
    """``D^2`` of every radar/camera pair: Eq. (6) with the paper's ``S``, or, under the highway
    rule, with ``S`` at each radar track's range and ``inf`` where the speeds differ by more
    than the speed gate."""
    if params.highway is None:
        radar_xy = np.array([[t.x_m, t.y_m] for t in radar]).reshape(-1, 2)
        camera_xy = np.array([[t.x_m, t.y_m] for t in camera]).reshape(-1, 2)
        return mahalanobis_sq(radar_xy, camera_xy, params.covariance)
    return np.array(_highway_costs(radar, camera, params), dtype=float).reshape(
        len(radar), len(camera)
    )


def _highway_costs(
    radar: Sequence[Track], camera: Sequence[Track], params: FusionParams
) -> list[list[float]]:
    """:func:`gate_cost` under the highway rule as rows of plain floats (a few tracks: numpy's
    per-call overhead cost more than the arithmetic)."""
    highway = params.highway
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


def _assign(costs: list[list[float]], n_columns: int, gate: float) -> list[tuple[int, int]]:
    """:func:`gnn_assign` of a cost matrix given as rows, the one-row or one-column case (most
    cycles) in plain floats: the in-gate entry of least cost, the first of equal ones, as
    ``numpy.argmin`` takes it."""
    if not costs or n_columns == 0:
        return []
    if len(costs) > 1 and n_columns > 1:
        return gnn_assign(np.array(costs, dtype=float), gate)
    flat = [c for row in costs for c in row]
    best, k = math.inf, 0
    for index, c in enumerate(flat):
        if math.isfinite(c) and c <= gate and c < best:
            best, k = c, index
    if best == math.inf:
        return []
    return [(k, 0)] if n_columns == 1 else [(0, k)]


def _diagonal_mahalanobis_sq(
    a: Track | FusedObject, b: Track | FusedObject, s_xx: float, s_yy: float
) -> float:
    """Eq. (6) for one pair and a diagonal ``S = diag(s_xx, s_yy)`` (the highway rule's), in
    plain floats: the very products :func:`mahalanobis_sq` forms (the inverse of a diagonal is
    its reciprocals), without numpy's overhead on a 2-vector."""
    dx, dy = a.x_m - b.x_m, a.y_m - b.y_m
    return dx * (1.0 / s_xx) * dx + dy * (1.0 / s_yy) * dy


def _duplicates(track: Track, kept: Sequence[FusedObject], params: FusionParams) -> bool:
    """Highway rule: a camera track near an object already output, at its speed, is that object.

    Near a fused object: inside its Eq. (6) gate. Near a radar-only object (a radar track no
    camera track matched): within ``HighwayParams.duplicate_sigmas`` of the gate's standard
    deviations on each axis, the radar's range winning (the camera track is dropped).
    """
    highway = params.highway
    for obj in kept:
        if abs(obj.vx_mps - track.vx_mps) > highway.speed_gate_mps:
            continue
        s_xx, s_yy = highway.variances(obj.x_m, params.long_sigma_m, params.lat_sigma_m)
        if obj.source != "radar":
            # The camera already has a partner here: a second camera track outside the gate is
            # the camera telling two bodies apart.
            if _diagonal_mahalanobis_sq(obj, track, s_xx, s_yy) <= params.gate_threshold:
                return True
            continue
        # The 99 % gate of Eq. (6) decides whether to *fuse* two readings; a true pair it
        # rejects leaves an unmatched radar track and an unmatched camera track of one car.
        # Output apart, the camera's (its range error is 5 % and correlated over 2 s) is a
        # second car a few metres nearer, in path: a phantom target. No second body can stand
        # that close to the radar's, at its lateral position and speed, without the radar
        # tracking it too (and that track would have taken the camera's as its pair).
        dx_max, dy_max = (highway.duplicate_sigmas * math.sqrt(v) for v in (s_xx, s_yy))
        if abs(obj.x_m - track.x_m) <= dx_max and abs(obj.y_m - track.y_m) <= dy_max:
            return True
    return False


def fuse_highway(
    radar_tracks: Sequence[Track],
    camera_tracks: Sequence[Track],
    params: FusionParams,
    evidence: dict | None = None,
) -> tuple[FusedObject, ...]:
    """One fusion cycle under the highway rule (:mod:`acc_sumo.sensors.highway`).

    Pairs gated at range and by speed (:func:`gate_cost`) and fused by Eq. (7). An unmatched
    radar track is kept when its ``evidence`` (:class:`RadarConfirmation`) confirms it and its
    filtered lateral position is inside the corridor; it is output at that lateral position.
    An unmatched camera track is output unless it duplicates a kept object (:func:`_duplicates`).
    Order: fused pairs, radar-only, camera-only.
    """
    radar, camera = tuple(radar_tracks), tuple(camera_tracks)
    evidence = evidence or {}
    costs = _highway_costs(radar, camera, params)
    pairs = _assign(costs, len(camera), params.gate_threshold)
    matched_radar = {i for i, _ in pairs}
    matched_camera = {j for _, j in pairs}
    kept = [fuse_pair(radar[i], camera[j], params) for i, j in pairs]
    for i, track in enumerate(radar):
        known = evidence.get(track.track_id)
        if i in matched_radar or known is None or not known.confirmed:
            continue
        if abs(known.y_m) < params.corridor_half_width_m:
            kept.append(replace(_single(track), y_m=known.y_m))
    camera_only = [
        _single(t)
        for j, t in enumerate(camera)
        if j not in matched_camera and not _duplicates(t, kept, params)
    ]
    return (*kept, *camera_only)


def pair_by_time(
    radar_times: Sequence[float], camera_times: Sequence[float], max_skew: float
) -> list[int | None]:
    """Nearest-timestamp pairing of the radar and camera streams (the paper's ROS synchronisation).

    For each radar cycle, the index of the camera cycle with the nearest timestamp, if it lies
    within ``max_skew``; ``None`` otherwise (that radar cycle has no synchronous camera
    sequence). The radar is the reference stream since it runs fastest and supplies ``x`` and
    ``vx``. Unlike ROS ApproximateTime, a camera cycle may serve several radar cycles, so that
    every radar cycle is fused when the camera is slower. Ties go to the later camera cycle.
    """
    camera = np.asarray(camera_times, dtype=float)
    pairs: list[int | None] = []
    for t in radar_times:
        if camera.size == 0:
            pairs.append(None)
            continue
        skew = np.abs(camera - t)
        best = int(np.flatnonzero(skew == skew.min())[-1])
        pairs.append(best if skew[best] <= max_skew else None)
    return pairs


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
      ``t_ref`` is used as it is (:func:`pair_by_time`); one further away but within
      ``max_age_s`` is first extrapolated to ``t_ref`` with each track's ``vx``
      (``x += vx (t_ref - t)``, ``y`` held); an older one is not used (radar alone, Eq. 8).
    * With no radar sequence held, the camera becomes the reference and its tracks are output
      alone ("only the camera target is output").
    * When nothing new arrives, the previous objects and target are returned unchanged.

    Target: the nearest fused object ahead (``x > 0``) in the corridor ``|y| <
    corridor_half_width_m``. Its acceleration ``a_f`` is the first-order filtered derivative
    of its absolute speed ``v_ego + vx`` over ``t_ref``, reset to 0 whenever the target's
    :attr:`FusedObject.key` changes (a new target, or a camera-only target gaining a radar
    track) or the target is lost.

    Under the highway rule the radar sequences also feed a :class:`RadarConfirmation`, whose
    evidence :func:`fuse_highway` uses, and the in-path object passes a :class:`TargetGuard`
    before it becomes the target; a held prediction leaves ``a_f`` as it was.
    """

    def __init__(self, params: FusionParams | None = None) -> None:
        self.params = params if params is not None else FusionParams()
        self.reset()

    def reset(self) -> None:
        """Forget the held sequences, the objects and the acceleration estimate."""
        self._held: dict[SensorName, _Held] = {}
        self._fused_at: tuple[SensorName, float] | None = None
        self.objects: tuple[FusedObject, ...] = ()  # the last fusion cycle's output, for logging
        self.target: Target | None = None  # the last fusion cycle's target
        self._last: tuple[str, float, float] | None = None  # key, t_ref, v_lead
        self._a_lead_mps2 = 0.0
        highway = self.params.highway
        self.confirmation = RadarConfirmation(highway) if highway is not None else None
        self.guard = TargetGuard(highway) if highway is not None else None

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
        in_path = [
            obj
            for obj in self.objects
            if obj.x_m > 0.0 and abs(obj.y_m) < self.params.corridor_half_width_m
        ]
        candidate, held = min(in_path, key=lambda o: o.x_m, default=None), False
        if self.guard is not None:
            candidate, held = self.guard.check(self.objects, candidate, t_ref, v_ego_mps)
        self._select(candidate, t_ref, v_ego_mps, t_s, held)
        return self.target

    def _fuse(self, reference: SensorName, t_ref: float, v_ego_mps: float) -> tuple:
        """The fused objects of the cycle at ``t_ref`` under the configured rule."""
        if self.params.highway is None:
            if reference == "radar":
                return fuse(self._held["radar"].tracks, self._camera_at(t_ref), self.params)
            return fuse((), self._held["camera"].tracks, self.params)
        if reference == "camera":
            return fuse_highway((), self._held["camera"].tracks, self.params)
        radar = self._held["radar"].tracks
        evidence = self.confirmation.update(t_ref, radar, v_ego_mps)
        return fuse_highway(radar, self._camera_at(t_ref), self.params, evidence)

    def _camera_at(self, t_ref: float) -> tuple[Track, ...]:
        """The held camera tracks brought to the radar time ``t_ref`` by the time rule."""
        held = self._held.get("camera")
        if held is None or not held.tracks:
            return ()
        if abs(held.data_s - t_ref) <= self.params.max_sync_skew_s:  # pair_by_time of one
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
        is too long by ``vx * latency`` while closing in.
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
            gap_m=obj.x_m + obj.vx_mps * age_s,
            v_lead_mps=v_lead,
            a_lead_mps2=self._a_lead_mps2,
            lateral_m=obj.y_m,
            track_id=obj.key,
        )
