"""The highway fusion rule block by block (no SUMO): limits at range, no lateral extrapolation,
gates at range and by speed, radar-only confirmation, camera duplicates, the plausibility
guard; and the two phantom-braking mechanisms it removes (docs/decisions.md, "The highway
fusion rule"), replayed on synthetic tracks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from acc_sumo.sensors.camera import CameraModel
from acc_sumo.sensors.fusion import DecisionFusion, FusionParams
from acc_sumo.sensors.fusion_paper import PaperRule
from acc_sumo.sensors.highway import (
    HighwayParams,
    HighwayRule,
    RadarConfirmation,
    TargetGuard,
    camera_step_noise,
    radar_step_noise,
    slope_sigma,
    step_change_sigma,
)
from acc_sumo.sensors.preprocess import PreprocessParams, TrackPreprocessor
from acc_sumo.sensors.radar import RadarModel
from acc_sumo.sensors.settings import CameraSettings, RadarSettings
from acc_sumo.sensors.types import Detection, FusedObject, SceneObject, SensorFrame, Track

RADAR, CAMERA = RadarSettings(), CameraSettings()
HIGHWAY = HighwayParams.from_sensors(RADAR, CAMERA)
V_EGO = 24.0


def highway_rule() -> HighwayRule:
    return HighwayRule(FusionParams(), HIGHWAY)


def radar(track_id: int, x: float, y: float, vx: float = 0.0, t: float = 0.0, **kw) -> Track:
    return Track("radar", track_id, t, x, y, vx, **kw)


def camera(track_id: int, x: float, y: float, vx: float = 0.0, t: float = 0.0) -> Track:
    return Track("camera", track_id, t, x, y, vx)


def highway_chain(sensor: str, settings, **changes) -> PreprocessParams:
    return PreprocessParams(
        period_s=settings.period_s,
        mount_x_m=settings.mount_x_m,
        drop_empty=sensor == "radar",
        **{**highway_rule().preprocess_fields(sensor, settings), "lateral_rate": False, **changes},
    )


# --- point 1: validity limits at range ---------------------------------------------------------


def test_step_change_sigma_of_an_ar1_error():
    assert step_change_sigma(1.0, 0.0, 0.05) == pytest.approx(math.sqrt(2.0))
    assert step_change_sigma(2.0, 0.5, 0.05) == pytest.approx(
        2.0 * math.sqrt(2 * (1 - math.exp(-0.1)))
    )
    # the camera: 5 % of 80 m = 4 m of range error, moving about 1 m between its cycles
    per_m = camera_step_noise(CAMERA)["step_noise_long_per_m"]
    assert 80.0 * per_m == pytest.approx(1.03, abs=0.01)


def test_paper_limits_are_kept_where_the_sensor_is_precise():
    params = highway_chain("camera", CAMERA)
    assert params.limits(5.0)[0] == 0.7  # 4 sigma is 0.26 m at 5 m: the paper's 0.7 m stays
    assert params.limits(80.0)[0] == pytest.approx(4 * 80 * 0.05 * 0.2578, rel=0.01)
    paper = PreprocessParams(period_s=CAMERA.period_s)
    assert paper.limits(80.0) == (0.7, 0.7, 0.3) and paper.reassociation_limits(80.0) == (1.3, 0.25)


def test_slope_sigma_is_the_noise_of_the_eq5_acceleration():
    # white noise: sigma / sqrt(sum dt^2), 0.12 / sqrt(10 x 0.05^2) = 0.76 m/s^2
    assert slope_sigma(0.12, 0.0, 0.05, 5) == pytest.approx(0.12 / math.sqrt(10 * 0.05**2))
    assert radar_step_noise(RADAR)["step_noise_accel_mps2"] == pytest.approx(0.498, abs=0.001)
    assert slope_sigma(0.12, 0.5, 0.05, 1) == 0.0


def test_the_bridged_speed_margin_grows_with_the_bridged_cycles_under_the_highway_rule_only():
    params = highway_chain("radar", RADAR)
    assert params.bridged_speed_mps(0) == 0.0
    assert params.bridged_speed_mps(2) == pytest.approx(2 * 4 * 0.498 * 0.05, abs=1e-3)
    assert PreprocessParams(period_s=0.05).bridged_speed_mps(5) == 0.0


def closing_car_tracks(params: PreprocessParams, seed: int) -> list[float]:
    """Ranges at which a camera track of a car closing at 30 m/s from 80 m is valid (a camera
    that never misses a frame: a missed frame restarts the validity run under both rules)."""
    always = dataclasses.replace(CAMERA, detection_probability=1.0, frame_loss_probability=0.0)
    model = CameraModel(always, np.random.default_rng(seed))
    chain = TrackPreprocessor("camera", params)
    valid = []
    for k in range(30):
        t = k * CAMERA.period_s
        gap = 80.0 - 30.0 * t
        frame = model.measure(t, [SceneObject("car", "vehicle", gap, 0.0, -30.0)])
        if chain.update(t, frame):
            valid.append(gap)
    return valid


def test_a_car_at_60_to_80_m_validates_in_the_camera_while_closing_at_30_mps():
    """Seen from 78.5 m (the camera sits 1.5 m behind the bumper), valid 5 cycles later at
    70 m in every draw. The paper's fixed 0.7 m limit is below the camera's own change of
    range error there (about 1 m): its first valid range is spread down to 28 m."""
    paper = PreprocessParams(period_s=CAMERA.period_s, mount_x_m=CAMERA.mount_x_m, drop_empty=False)
    highway, literal = [], []
    for seed in range(20):
        highway.append(closing_car_tracks(highway_chain("camera", CAMERA), seed)[0])
        literal.append(closing_car_tracks(paper, seed)[0])
    assert min(highway) >= 68.0, highway
    assert np.median(literal) < 55.0 and min(literal) < 40.0, literal


def test_the_radar_validates_a_car_at_150_m():
    model = RadarModel(RADAR, np.random.default_rng(3))
    chain = TrackPreprocessor("radar", highway_chain("radar", RADAR))
    for k in range(20):
        frame = model.measure(k * 0.05, [SceneObject("car", "vehicle", 150.0 - k, 0.0, -20.0)])
        tracks = chain.update(k * 0.05, frame)
    assert any(abs(track.x_m - 131.0) < 2.0 for track in tracks)


# --- point 2: no lateral extrapolation while bridging --------------------------------------


def bridged_lateral(lateral_rate: bool) -> float:
    """A pole track drifting 0.2 m per cycle toward the lane, then four lost frames."""
    chain = TrackPreprocessor("radar", PreprocessParams(period_s=0.05, lateral_rate=lateral_rate))
    for k in range(8):
        x, y = 40.0 - 1.2 * k, -2.4 + 0.1 * k
        frame = SensorFrame("radar", k * 0.05, k * 0.05, (Detection(3, x, y, -24.0),))
        tracks = chain.update(k * 0.05, frame)
    for k in range(8, 12):
        tracks = chain.update(k * 0.05, None)
    (track,) = tracks
    assert track.predicted
    return track.y_m


def test_bridging_holds_the_lateral_position_under_the_highway_rule():
    # the paper's Eq. (5): carried 4 x 0.1 m further toward the lane; highway: held
    assert bridged_lateral(lateral_rate=True) == pytest.approx(-1.3)
    assert bridged_lateral(lateral_rate=False) == pytest.approx(-1.7)


# --- point 3: the Eq. (6) gate at range and by speed -----------------------------------------


def test_a_stationary_pole_is_never_paired_with_a_moving_car():
    pole = radar(229, 26.4, -1.7, vx=-23.9)
    car = camera(132, 27.4, 0.05, vx=0.2)
    assert math.isinf(highway_rule().gate_costs([pole], [car])[0][0])
    # the paper's Eq. (6) pairs them: D^2 = 1^2 / 1 + 1.75^2 / 0.49 = 7.2 < 9.21
    assert PaperRule().gate_costs([pole], [car])[0, 0] < 9.21


def test_the_gate_grows_with_the_cameras_range_error():
    # a camera 3 m short at 28 m (2 sigma of its 5 % error): the paper's gate rejects the pair
    lead, short = radar(1, 28.1, -0.7, vx=0.1), camera(92, 25.1, 0.05, vx=-1.0)
    assert PaperRule().gate_costs([lead], [short])[0, 0] > 9.21
    assert highway_rule().gate_costs([lead], [short])[0][0] < 9.21


# --- point 4: radar-only confirmation ----------------------------------------------------------


def confirm(y_m: float, vx_mps: float, cycles: int, x0: float = 150.0) -> RadarConfirmation:
    confirmation = RadarConfirmation(HIGHWAY)
    for k in range(cycles):
        track = radar(5, x0 + (vx_mps * 0.05) * k, y_m, vx=vx_mps, t=0.05 * k)
        confirmation.update(0.05 * k, [track], V_EGO)
    return confirmation


def test_a_car_standing_in_the_lane_is_confirmed_after_ten_cycles():
    assert not confirm(0.3, -V_EGO, 9).evidence[5].confirmed
    evidence = confirm(0.3, -V_EGO, 10).evidence[5]
    assert evidence.confirmed and not evidence.movable


def test_a_roadside_pole_is_never_confirmed():
    assert not confirm(-3.0, -V_EGO, 200).evidence[5].confirmed
    assert not confirm(-1.2, -V_EGO, 200).evidence[5].confirmed


def test_a_moving_car_is_movable_after_three_cycles_and_stays_so_when_it_stops():
    assert not confirm(-3.5, -4.0, 2).evidence[5].movable
    confirmation = confirm(-3.5, -4.0, 3)  # 20 m/s: movable, in the next lane
    assert confirmation.evidence[5].movable
    confirmation.update(1.0, [radar(5, 140.0, -3.5, vx=-V_EGO, t=1.0)], V_EGO)
    assert confirmation.evidence[5].confirmed


def test_the_lateral_filter_weighs_near_readings_more():
    confirmation = RadarConfirmation(HIGHWAY)
    confirmation.update(0.0, [radar(5, 170.0, 2.0, vx=-V_EGO)], V_EGO)
    confirmation.update(0.05, [radar(5, 20.0, 0.0, vx=-V_EGO, t=0.05)], V_EGO)
    far, near = HIGHWAY.lateral_noise_sq(170.0), HIGHWAY.lateral_noise_sq(20.0)
    prior = far + HIGHWAY.lateral_process_m2ps * 0.05
    assert confirmation.evidence[5].y_m == pytest.approx(2.0 * near / (prior + near))
    assert confirmation.evidence[5].y_m < 0.5  # three quarters of the way to the near reading
    before = confirmation.evidence[5].y_m
    confirmation.update(0.1, [radar(5, 20.0, 2.0, vx=-V_EGO, t=0.1, predicted=True)], V_EGO)
    assert confirmation.evidence[5].y_m == before  # a bridged cycle is not a reading


def test_the_highway_rule_keeps_confirmed_radar_only_tracks_in_the_corridor_at_any_range():
    tracks = [radar(1, 160.0, 0.2, -V_EGO), radar(2, 160.0, -3.0, -V_EGO), radar(3, 150.0, 0.1, -4)]
    rule = highway_rule()
    assert rule.fuse(tracks, (), 0.0, V_EGO) == ()  # unconfirmed: nothing
    for k in range(1, 10):
        shifted = [dataclasses.replace(t, t_s=0.05 * k) for t in tracks]
        objects = rule.fuse(shifted, (), 0.05 * k, V_EGO)
    assert {o.key for o in objects} == {"r1", "r3"}
    assert all(o.source == "radar" for o in objects)


# --- point 5: camera duplicates ---------------------------------------------------------------


def test_a_second_camera_track_of_the_fused_car_is_not_output():
    objects = highway_rule().fuse(
        [radar(131, 28.0, -0.8, 0.0)],
        [camera(131, 28.3, 0.1, 0.7), camera(132, 27.4, 0.05, 0.2)],
        0.0,
        V_EGO,
    )
    assert [(o.source, o.key) for o in objects] == [("fused", "r131")]
    person = camera(140, 27.0, -2.5, 0.0)  # beside the car: another object
    cameras = [camera(131, 28.3, 0.1), person]
    objects = highway_rule().fuse([radar(131, 28.0, -0.8, 0.0)], cameras, 0.0, V_EGO)
    assert [o.key for o in objects] == ["r131", "c140"]


def test_a_camera_track_split_from_a_radar_only_track_by_the_gate_is_its_duplicate():
    rule = highway_rule()
    lead_radar = radar(1, 30.0, 1.0, 0.0)
    for k in range(5):
        rule.fuse([dataclasses.replace(lead_radar, t_s=0.05 * k)], (), 0.05 * k, 24)
    short = camera(1, 24.0, -0.1, 0.3)  # 6 m short: D^2 = 13.5, out of the Eq. (6) gate
    assert rule.gate_costs([lead_radar], [short])[0][0] > rule.params.gate_threshold
    beside = camera(2, 26.0, -3.4, 0.0)  # a car in the next lane
    faster = camera(3, 29.0, 0.8, 8.0)  # outside the speed gate: another body
    lead_now = dataclasses.replace(lead_radar, t_s=0.25)
    objects = rule.fuse([lead_now], [short, beside, faster], 0.25, 24)
    assert [(o.source, o.key) for o in objects] == [
        ("radar", "r1"),
        ("camera", "c2"),
        ("camera", "c3"),
    ]
    assert objects[0].x_m == 30.0  # the radar's range wins


LEAD_SHORT_566_S = [
    (28.97, -0.03, 0.102, -0.08, 25.3, -0.08, -0.428),
    (28.99, 0.07, 0.128, -0.07, 25.18, -0.08, -0.392),
    (29.04, 0.19, 0.152, -0.05, 24.87, -0.08, -0.339),
    (29.07, 0.27, 0.181, -0.1, 24.87, -0.08, -0.339),
    (29.07, 0.36, 0.145, -0.08, 24.6, -0.11, -0.299),
    (29.14, 0.54, 0.123, -0.07, 24.35, -0.09, -0.133),
    (29.22, 0.7, 0.147, -0.05, 23.9, -0.07, -0.193),
    (29.3, 0.8, 0.147, -0.1, 23.9, -0.07, -0.193),
    (29.36, 0.92, 0.18, -0.08, 23.58, -0.06, -0.198),
    (29.34, 1.01, 0.184, -0.07, 23.46, -0.05, -0.113),
    (29.3, 1.08, 0.174, -0.05, 23.4, -0.08, 0.01),
    (29.23, 1.17, 0.171, -0.1, 23.4, -0.08, 0.01),
    (29.19, 1.21, 0.132, -0.08, 23.4, -0.1, 0.105),
    (29.2, 1.19, 0.086, -0.07, 23.56, -0.13, -0.033),
    (29.26, 1.14, 0.08, -0.05, 23.67, -0.13, -0.133),
    (29.26, 1.03, 0.11, -0.1, 23.67, -0.13, -0.133),
    (29.27, 0.83, 0.166, -0.08, 23.83, -0.13, -0.278),
    (29.24, 0.7, 0.248, -0.07, 23.94, -0.13, -0.431),
    (29.2, 0.6, 0.3, -0.05, 23.95, -0.13, -0.468),
    (29.19, 0.59, 0.357, -0.1, 23.95, -0.13, -0.468),
]
"""The lead's radar and camera tracks (id 3) at t = 565.95-566.90 s of the 10-minute steady
following, seed 2: radar ``x, y, vx``, the camera track's time against the radar's, camera
``x, y, vx``. The truth is 29 m; the camera reads 5.3-5.9 m short (its correlated 5 % range
error, 3.3 sigma of the Eq. 6 gate) while the radar's lateral wanders to +1.2 m."""


def test_replay_a_camera_reading_the_lead_short_is_not_a_second_car_566_s():
    """The pair leaves the Eq. (6) gate (``D^2`` 9.6-13.4) and the camera track was output as a
    second, nearer car: after 3 consistent cycles the guard handed it over, 23.4 m ahead, and
    the MPC braked at -2.05 m/s^2. It lies within 4 sigma of the unmatched radar track on each
    axis and is dropped as its duplicate; the radar's range stays the target."""
    fusion = DecisionFusion(highway_rule())
    targets, camera_only = [], 0
    for k, (x, y, vx, dt_camera, x_c, y_c, vx_c) in enumerate(LEAD_SHORT_566_S):
        t = 0.05 * k
        radar_tracks = (radar(3, x, y, vx, t=t),)
        camera_tracks = (camera(3, x_c, y_c, vx_c, t=t + dt_camera),)
        targets.append(fusion.update(t + 0.05, radar_tracks, camera_tracks, 23.9))
        camera_only += sum(o.source == "camera" for o in fusion.objects)
    assert all(target is not None and target.track_id == "r3" for target in targets)
    assert min(target.gap_m for target in targets) > 27.5  # never the camera's 23.4 m
    assert camera_only == 0


# --- point 6: the plausibility guard ------------------------------------------------------------


def obj(key: int, x: float, vx: float = 0.0, t: float = 0.0) -> FusedObject:
    return FusedObject(x_m=x, y_m=0.0, vx_mps=vx, source="radar", radar_id=key, t_s=t)


def run_guard(frames) -> list[tuple[str | None, float | None, bool]]:
    """Feed (objects, candidate) per 50 ms cycle; (key, gap, held) handed over."""
    guard = TargetGuard(HIGHWAY)
    out = []
    for k, (objects, candidate) in enumerate(frames):
        handed, held = guard.check(objects, candidate, 0.05 * k, V_EGO)
        out.append((handed.key if handed else None, handed.x_m if handed else None, held))
    return out


def lead(k: int) -> FusedObject:
    return obj(1, 28.0, 0.0, 0.05 * k)


def test_a_one_cycle_jump_to_a_stationary_speed_is_not_handed_over():
    frames = [([lead(k)], lead(k)) for k in range(5)]
    phantom = dataclasses.replace(lead(5), vx_mps=-23.9)
    frames += [([phantom], phantom)] + [([lead(k)], lead(k)) for k in range(6, 9)]
    out = run_guard(frames)
    assert out[5] == ("r1", pytest.approx(28.0), True)
    assert [held for *_, held in out[6:]] == [False] * 3


def test_a_jump_that_persists_is_accepted_once_it_is_consistent_with_itself():
    frames = [([lead(k)], lead(k)) for k in range(5)]
    frames += [([obj(1, 20.0, -5.0, 0.05 * k)], obj(1, 20.0, -5.0)) for k in range(5, 11)]
    out = run_guard(frames)
    held = [h for *_, h in out[5:]]
    assert held == [True, True, False, False, False, False]  # 3 consistent cycles: real
    assert out[-1][1] == 20.0


def test_a_jump_that_is_never_consistent_is_accepted_after_the_hold_time():
    frames = [([lead(k)], lead(k)) for k in range(5)]
    flicker = [obj(1, 20.0 + 3.0 * (k % 2), -5.0 + 4.0 * (k % 2)) for k in range(5, 11)]
    frames += [([f], f) for f in flicker]
    held = [h for *_, h in run_guard(frames)[5:]]
    # held for hold_s = 0.15 s, then accepted; the next flick is held, the one after continues
    assert held == [True, True, True, False, True, False]


def test_an_established_object_entering_the_path_is_handed_over_at_once():
    # a car cutting in, output for three cycles beside the lead before it becomes nearest
    cut_in = [obj(2, 15.0 - 0.05 * k * 2.0, -2.0) for k in range(8)]
    frames = [([lead(k), cut_in[k]], lead(k)) for k in range(5)]
    frames += [([lead(k), cut_in[k]], cut_in[k]) for k in range(5, 8)]
    assert run_guard(frames)[5][0] == "r2" and not run_guard(frames)[5][2]


def test_a_new_object_appearing_nearer_waits_and_a_vanished_target_coasts():
    frames = [([lead(k)], lead(k)) for k in range(5)]
    new = obj(9, 18.5, -23.9)
    frames += [([lead(5), new], new), ([], None), ([], None), ([], None), ([], None)]
    out = run_guard(frames)
    assert out[5][:1] == ("r1",) and out[5][2]  # the pole-like newcomer is held off
    assert [key for key, *_ in out[6:]] == ["r1", "r1", None, None]  # 0.15 s of coasting


# --- the two phantom-braking mechanisms the rule removes, replayed --------------------------


def test_replay_a_pole_paired_with_a_duplicate_camera_track_240_s():
    """Steady following at 24 m/s, t = 240.3 s of the 10-minute run: the lead's radar track
    r131, a roadside pole r229 whose lateral reads -1.67 m, and two camera tracks of the lead
    (c131 bridged after a failed step check, c132 newly valid). The paper's rule paired the
    pole with c132 and handed over a stationary target 25.4 m ahead."""
    radar_tracks = (radar(131, 27.96, -0.84, 0.04, t=1.0), radar(229, 26.42, -1.67, -23.89, t=1.0))
    camera_tracks = (camera(131, 28.29, 0.14, 0.71, t=1.0), camera(132, 27.42, 0.05, 0.16, t=1.0))
    paper = DecisionFusion(PaperRule()).update(1.0, radar_tracks, camera_tracks, 23.87)
    assert paper is not None and paper.track_id == "r229" and paper.v_lead_mps < 1.0
    fusion = DecisionFusion(highway_rule())
    target = fusion.update(1.0, radar_tracks, camera_tracks, 23.87)
    assert target is not None and target.track_id == "r131"
    assert target.v_lead_mps == pytest.approx(23.91, abs=0.05)


def test_replay_a_bridged_pole_walking_into_the_lane_12_s():
    """t = 12.25 s: a pole's radar track whose lateral reading rose 0.2 m per cycle (its
    wander), lost for four frames, is carried by Eq. (5) with that slope into Eq. (8)'s box
    (x < 20 m, |y| < 0.8 m): the paper's fusion keeps it, a stationary target 19.7 m ahead."""
    outputs = {}
    for lateral_rate in (True, False):
        chain = TrackPreprocessor(
            "radar", PreprocessParams(period_s=0.05, lateral_rate=lateral_rate)
        )
        for k in range(8):
            detection = Detection(11, 33.0 - 1.2 * k, -2.9 + 0.22 * k, -24.0)
            chain.update(0.05 * k, SensorFrame("radar", 0.05 * k, 0.05 * k, (detection,)))
        for k in range(8, 12):
            (outputs[lateral_rate],) = chain.update(0.05 * k, None)
    paper = DecisionFusion(PaperRule()).update(0.6, (outputs[True],), (), V_EGO)
    assert paper is not None and paper.gap_m < 20.0 and paper.v_lead_mps < 0.5
    assert outputs[False].y_m == pytest.approx(-2.9 + 0.22 * 7)  # held at its last reading
    highway = DecisionFusion(highway_rule())
    assert highway.update(0.6, (outputs[False],), (), V_EGO) is None


LEAD_471_S = [
    (28.19, -0.32, 0.176), (28.26, -0.39, 0.182), (28.17, -0.21, 0.185), (28.14, -0.36, 0.219),
    (28.27, -0.36, 0.199), (28.18, -0.45, 0.192), (28.28, -0.73, 0.165), (28.26, -0.66, 0.146),
    (28.05, -0.36, 0.166), None, (28.02, -0.27, 0.087), (27.9, -0.24, 0.092), (27.9, -0.36, 0.069),
    (27.88, -0.28, -0.033), (28.07, 0.07, -0.22), (28.05, 0.4, -0.239), (28.1, -0.01, -0.27),
    None, (27.99, -0.16, -0.144), (27.96, -0.09, -0.082), (27.94, -0.14, 0.042),
    (28.06, -0.22, 0.056), (27.98, -0.32, 0.156),
]  # fmt: skip
"""The lead's radar reports (raw id 22: x, y, vx) at t = 470.80-471.90 s of the 10-minute
steady following, seed 1; None: not reported. The truth's relative speed is +0.14 to +0.21."""


def replay_lead_471_s(params: PreprocessParams) -> list[Track]:
    """The lead's radar track, one per cycle from its validation on."""
    chain, tracks = TrackPreprocessor("radar", params), []
    for k, report in enumerate(LEAD_471_S):
        detections = () if report is None else (Detection(22, *report),)
        tracks += chain.update(0.05 * k, SensorFrame("radar", 0.05 * k, 0.05 * k, detections))
    return tracks


def test_replay_a_lead_track_coasting_away_from_its_own_reports_471_s():
    """A 3.4-sigma dip of the radar's speed (-0.27 m/s) made the window's slope
    ``a = -1.8 m/s^2``; one report is missing, and the next (-0.144 m/s) missed the Eq. (5)
    prediction by 0.303 m/s, at the fixed 0.3 m/s limit. Without the bridged-speed margin the
    track coasted on the prediction for 5 cycles while the radar saw the lead, to 0.9 m/s
    below the truth (a -2.1 m/s^2 phantom demand); with it, the track resumes at once."""
    without = replay_lead_471_s(highway_chain("radar", RADAR, step_noise_accel_mps2=0.0))
    assert [t.predicted for t in without[-6:-1]] == [True] * 5 and without[-1].track_id == 2
    assert min(t.vx_mps for t in without) == pytest.approx(-0.71, abs=0.01)
    tracks = replay_lead_471_s(highway_chain("radar", RADAR))
    assert {t.track_id for t in tracks} == {1}
    assert [t.predicted for t in tracks[-6:]] == [True] + [False] * 5
    assert min(t.vx_mps for t in tracks) > -0.45  # the raw reports' own dip and one prediction


@pytest.mark.parametrize(
    "changes",
    [
        {"speed_gate_mps": 0.0},
        {"stationary_half_width_m": -1.0},
        {"stationary_confirm_cycles": 0},
        {"hold_s": math.nan},
    ],
    ids=lambda c: next(iter(c)),
)
def test_invalid_highway_parameters_raise(changes):
    with pytest.raises(ValueError):
        dataclasses.replace(HIGHWAY, **changes)
