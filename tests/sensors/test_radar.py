"""The ESR-like radar model, its settings and the roadside clutter (no SUMO, seeded)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from acc_sumo.sensors.camera import CameraModel
from acc_sumo.sensors.clutter import roadside_clutter
from acc_sumo.sensors.radar import EMPTY_SLOT_SPEED_MPS, RadarModel, radar_covers
from acc_sumo.sensors.settings import (
    CameraSettings,
    RadarSettings,
    SensorSettings,
    radar_for_weather,
)
from acc_sumo.sensors.types import SceneObject, SensorFrame

PERIOD_S = 0.05

# a radar that always reports (no misses, no losses, no id changes) to isolate one effect
CLEAN = RadarSettings(
    detection_probability=1.0,
    frame_loss_probability=0.0,
    id_change_probability=0.0,
    lateral_bias_sigma_m=0.0,
    noise_time_constant_s=0.0,  # white noise, so few cycles give tight statistics
)


def slot_of(model: RadarModel, object_id: str) -> int | None:
    """The slot the radar's tracker gives a truth object (the model's own state: a real radar
    does not say which object a slot holds)."""
    track = model._tracks.get(object_id)
    return None if track is None else track.slot


def lead(
    x_m: float = 40.0, y_m: float = 0.0, vx_mps: float = -2.0, obj_id: str = "lead"
) -> SceneObject:
    return SceneObject(id=obj_id, kind="vehicle", x_m=x_m, y_m=y_m, vx_mps=vx_mps)


def occupied(frame: SensorFrame):
    return [d for d in frame.detections if d.vx_mps != EMPTY_SLOT_SPEED_MPS]


def run(model: RadarModel, objects, cycles: int) -> list[SensorFrame | None]:
    return [model.measure(k * PERIOD_S, objects) for k in range(cycles)]


def errors(frames, truth: SceneObject, mount=(0.0, 0.0)) -> np.ndarray:
    """(x, y, vx) errors of the single occupied slot of each frame."""
    rows = []
    for frame in frames:
        (d,) = occupied(frame)
        rows.append(
            (d.x_m - truth.x_m + mount[0], d.y_m - truth.y_m + mount[1], d.vx_mps - truth.vx_mps)
        )
    return np.array(rows)


def assert_std(samples: np.ndarray, expected: float, name: str) -> None:
    mean, std = float(np.mean(samples)), float(np.std(samples))
    assert abs(mean) < 4.0 * expected / math.sqrt(len(samples)) + 1e-12, f"{name} mean {mean:.4f}"
    assert std == pytest.approx(expected, rel=0.15), f"{name} std {std:.4f} vs {expected:.4f}"


def test_noise_statistics_match_the_settings() -> None:
    truth = lead(x_m=40.0)
    model = RadarModel(CLEAN, np.random.default_rng(1))
    e = errors(run(model, [truth], 2000), truth)
    assert_std(e[:, 0], CLEAN.range_sigma_m, "x")
    assert_std(e[:, 2], CLEAN.range_rate_sigma_mps, "vx")
    lateral = 40.0 * math.radians(CLEAN.azimuth_sigma_deg)
    assert_std(e[:, 1], lateral, "y")


def test_lateral_error_grows_with_range() -> None:
    stds = []
    for x_m in (10.0, 50.0, 150.0):
        truth = lead(x_m=x_m)
        model = RadarModel(CLEAN, np.random.default_rng(2))
        stds.append(float(np.std(errors(run(model, [truth], 1000), truth)[:, 1])))
    assert stds[0] < stds[1] < stds[2]
    assert stds[2] == pytest.approx(150.0 * math.radians(CLEAN.azimuth_sigma_deg), rel=0.15)
    # the range error does not grow with range
    model = RadarModel(CLEAN, np.random.default_rng(3))
    far = lead(x_m=150.0)
    assert np.std(errors(run(model, [far], 1000), far)[:, 0]) == pytest.approx(0.25, rel=0.15)


def test_lateral_wander_is_slow_with_the_configured_spread() -> None:
    settings = dataclasses.replace(
        CLEAN,
        azimuth_sigma_deg=0.0,
        range_sigma_m=0.0,
        lateral_bias_sigma_m=0.3,
        lateral_bias_time_constant_s=2.0,
    )
    # many objects in the mid-range cone, each with its own wander
    objects = [lead(x_m=5.0 + 0.9 * i, y_m=0.0, obj_id=f"v{i}") for i in range(60)]
    model = RadarModel(settings, np.random.default_rng(4))
    by_object = {o.id: [] for o in objects}
    for k in range(400):
        frame = model.measure(k * PERIOD_S, objects)
        for o in objects:
            slot = slot_of(model, o.id)
            by_object[o.id].append(frame.detections[slot - 1].y_m - o.y_m)
    wander = np.array(list(by_object.values()))  # objects x cycles
    assert np.std(wander) == pytest.approx(settings.lateral_bias_sigma_m, rel=0.15)
    # slowly varying: consecutive cycles are strongly correlated (phi = exp(-0.05 / 2) = 0.975)
    step = np.diff(wander, axis=1)
    assert np.std(step) < 0.3 * np.std(wander)


def wander_spread(width_m: float, reference_m: float) -> float:
    """Lateral error spread of 60 objects ``width_m`` wide over 400 cycles, wander only."""
    settings = dataclasses.replace(
        CLEAN,
        azimuth_sigma_deg=0.0,
        range_sigma_m=0.0,
        lateral_bias_sigma_m=0.5,
        wander_reference_width_m=reference_m,
    )
    objects = [
        SceneObject(f"o{i}", "clutter", x_m=5.0 + 0.9 * i, y_m=0.0, vx_mps=-2.0, width_m=width_m)
        for i in range(60)
    ]
    model = RadarModel(settings, np.random.default_rng(5))
    errors = []
    for k in range(400):
        frame = model.measure(k * PERIOD_S, objects)
        errors += [frame.detections[slot_of(model, o.id) - 1].y_m for o in objects]
    return float(np.std(errors))


def test_the_wander_scales_with_the_objects_width() -> None:
    """The reflection point wanders across the target's rear; a 0.3 m pole has little rear."""
    assert RadarSettings().wander_reference_width_m == 1.8  # a car's width: the full wander
    car, pole = wander_spread(1.8, 1.8), wander_spread(0.3, 1.8)
    assert car == pytest.approx(0.5, rel=0.15)
    assert pole == pytest.approx(car * 0.3 / 1.8, rel=1e-6)  # the same draws, scaled
    assert wander_spread(2.5, 1.8) == pytest.approx(car, rel=1e-6)  # a truck: no more
    assert wander_spread(0.3, 0.0) == pytest.approx(car, rel=1e-6)  # the first release


def test_slots_are_fixed_and_empty_ones_carry_no_target_speed() -> None:
    model = RadarModel(CLEAN, np.random.default_rng(5))
    frame = model.measure(0.0, [lead(), lead(x_m=60.0, obj_id="other")])
    assert frame is not None and len(frame.detections) == 64
    assert [d.track_id for d in frame.detections] == list(range(1, 65))
    empty = [d for d in frame.detections if d.vx_mps == EMPTY_SLOT_SPEED_MPS]
    assert len(empty) == 62
    assert all(d.x_m == 0.0 and d.y_m == 0.0 for d in empty)
    assert all(d.object_class == "unknown" for d in frame.detections)
    nothing = model.measure(PERIOD_S, [])
    assert nothing is not None and len(nothing.detections) == 64
    assert not occupied(nothing)
    assert nothing.received_s == pytest.approx(PERIOD_S + CLEAN.latency_s)
    assert nothing.sensor == "radar"


def test_more_objects_than_slots_keeps_the_nearest() -> None:
    settings = dataclasses.replace(CLEAN, slots=4)
    objects = [lead(x_m=10.0 + 5.0 * i, obj_id=f"v{i}") for i in range(6)]
    frame = RadarModel(settings, np.random.default_rng(6)).measure(0.0, objects)
    assert len(frame.detections) == 4
    assert sorted(d.x_m for d in occupied(frame)) == pytest.approx([10, 15, 20, 25], abs=1.5)


def test_frame_loss_and_detection_rates() -> None:
    settings = RadarSettings(id_change_probability=0.0)
    model = RadarModel(settings, np.random.default_rng(7))
    n = 5000
    frames = run(model, [lead()], n)
    lost = sum(frame is None for frame in frames)
    p = settings.frame_loss_probability
    assert abs(lost / n - p) < 4.0 * math.sqrt(p * (1 - p) / n)
    received = [frame for frame in frames if frame is not None]
    hits = sum(len(occupied(frame)) for frame in received)
    pd = settings.detection_probability
    assert abs(hits / len(received) - pd) < 4.0 * math.sqrt(pd * (1 - pd) / len(received))


def test_ids_persist_and_change_at_the_configured_rate() -> None:
    objects = [lead(x_m=20.0 + 10.0 * i, obj_id=f"v{i}") for i in range(5)]
    steady = RadarModel(CLEAN, np.random.default_rng(8))
    first = steady.measure(0.0, objects)
    ids = {o.id: slot_of(steady, o.id) for o in objects}
    assert len(set(ids.values())) == 5
    for k in range(1, 200):
        frame = steady.measure(k * PERIOD_S, objects)
        assert {o.id: slot_of(steady, o.id) for o in objects} == ids
        assert [d.track_id for d in occupied(frame)] == [d.track_id for d in occupied(first)]

    settings = dataclasses.replace(CLEAN, id_change_probability=0.01)
    model = RadarModel(settings, np.random.default_rng(9))
    n = 4000
    model.measure(0.0, objects)
    previous = {o.id: slot_of(model, o.id) for o in objects}
    changes = 0
    for k in range(1, n):
        frame = model.measure(k * PERIOD_S, objects)
        now = {o.id: slot_of(model, o.id) for o in objects}
        changes += sum(now[key] != previous[key] for key in now)
        assert len(set(now.values())) == 5  # a new id is a free slot
        for o in objects:  # the object is reported in its (new) slot
            assert frame.detections[now[o.id] - 1].x_m == pytest.approx(o.x_m, abs=2.0)
        previous = now
    trials = 5 * (n - 1)
    p = settings.id_change_probability
    assert abs(changes / trials - p) < 4.0 * math.sqrt(p * (1 - p) / trials)


def test_an_object_that_leaves_the_coverage_loses_its_track() -> None:
    model = RadarModel(CLEAN, np.random.default_rng(10))
    model.measure(0.0, [lead(x_m=40.0)])
    assert slot_of(model, "lead") is not None
    frame = model.measure(PERIOD_S, [lead(x_m=200.0)])
    assert slot_of(model, "lead") is None and not occupied(frame)


@pytest.mark.parametrize(
    ("x_m", "y_m", "seen"),
    [
        pytest.param(170.0, 0.0, True, id="long-range-far"),
        pytest.param(180.0, 0.0, False, id="beyond-long-range"),
        pytest.param(100.0, 100.0 * math.tan(math.radians(12.0)), False, id="outside-10deg"),
        pytest.param(40.0, 40.0 * math.tan(math.radians(40.0)), True, id="mid-range-40deg"),
        pytest.param(70.0, 70.0 * math.tan(math.radians(20.0)), False, id="wide-beyond-mid"),
        pytest.param(10.0, 11.0, False, id="outside-45deg"),
        pytest.param(-5.0, 0.0, False, id="behind"),
    ],
)
def test_objects_outside_range_or_fov_are_unseen(x_m: float, y_m: float, seen: bool) -> None:
    frame = RadarModel(CLEAN, np.random.default_rng(11)).measure(0.0, [lead(x_m=x_m, y_m=y_m)])
    assert bool(occupied(frame)) is seen
    assert radar_covers(CLEAN, x_m, y_m) is seen


def test_mount_offsets_shift_the_readings() -> None:
    settings = dataclasses.replace(
        CLEAN, range_sigma_m=0.0, azimuth_sigma_deg=0.0, range_rate_sigma_mps=0.0
    )
    truth = lead(x_m=30.0, y_m=1.0)
    base = occupied(RadarModel(settings, np.random.default_rng(12)).measure(0.0, [truth]))[0]
    moved = dataclasses.replace(settings, mount_x_m=-0.5, mount_y_m=0.4)
    shifted = occupied(RadarModel(moved, np.random.default_rng(12)).measure(0.0, [truth]))[0]
    assert (base.x_m, base.y_m) == pytest.approx((30.0, 1.0))
    assert (shifted.x_m, shifted.y_m) == pytest.approx((30.5, 0.6))


def test_clutter_at_the_configured_spacing() -> None:
    settings = RadarSettings(clutter_spacing_m=40.0, clutter_lateral_m=-3.0)
    poles = roadside_clutter(x_ego_m=1010.0, v_ego_mps=20.0, settings=settings, horizon_m=150.0)
    assert [p.x_m for p in poles] == pytest.approx([30.0, 70.0, 110.0, 150.0])
    assert [p.id for p in poles] == ["clutter-26", "clutter-27", "clutter-28", "clutter-29"]
    assert all(p.kind == "clutter" and p.y_m == -3.0 and p.vx_mps == -20.0 for p in poles)
    # a pole keeps its id as the ego drives by; the default horizon is the radar's range
    later = roadside_clutter(1040.0, 20.0, settings)
    assert later[0].id == "clutter-27" and later[0].x_m == pytest.approx(40.0)
    assert max(p.x_m for p in later) <= settings.range_m
    # exactly at a pole: it is alongside, not ahead
    assert roadside_clutter(1040.0, 20.0, settings)[0].x_m > 0.0
    assert roadside_clutter(0.0, 20.0, dataclasses.replace(settings, clutter_spacing_m=0.0)) == ()


def test_clutter_is_reported_by_the_radar_and_never_by_the_camera() -> None:
    settings = dataclasses.replace(CLEAN, clutter_spacing_m=20.0)
    poles = roadside_clutter(0.0, 20.0, settings, horizon_m=60.0)
    radar = RadarModel(settings, np.random.default_rng(13)).measure(0.0, poles)
    seen = sorted(d.x_m for d in occupied(radar))
    assert seen == pytest.approx([20.0, 40.0, 60.0], abs=1.5)
    camera_settings = CameraSettings(detection_probability=1.0, frame_loss_probability=0.0)
    camera = CameraModel(camera_settings, np.random.default_rng(14))
    assert all(camera.measure(k / 15.0, poles) is None for k in range(50))


def test_rain_barely_affects_the_radar() -> None:
    radar = radar_for_weather(SensorSettings(weather="rain"))
    assert radar.detection_probability == pytest.approx(0.95 * 0.98)
    assert radar_for_weather(SensorSettings(weather="fog")).range_m == RadarSettings().range_m


def test_reset_forgets_tracks() -> None:
    model = RadarModel(CLEAN, np.random.default_rng(15))
    model.measure(0.0, [lead()])
    model.reset()
    assert slot_of(model, "lead") is None


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("period_s", 0.0),
        ("latency_s", -0.01),
        ("slots", 0),
        ("slots", 2.5),
        ("range_m", -1.0),
        ("fov_deg", 0.0),
        ("mid_range_m", -5.0),
        ("range_sigma_m", -0.1),
        ("azimuth_sigma_deg", math.nan),
        ("lateral_bias_sigma_m", -0.3),
        ("lateral_bias_time_constant_s", 0.0),
        ("detection_probability", 1.1),
        ("frame_loss_probability", -0.1),
        ("id_change_probability", 2.0),
        ("clutter_spacing_m", -40.0),
    ],
)
def test_radar_settings_validation_names_the_field(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=rf"RadarSettings\.{field}\b"):
        RadarSettings(**{field: value})


def test_sensor_settings_validation() -> None:
    with pytest.raises(ValueError, match=r"SensorSettings\.weather"):
        SensorSettings(weather="snow")
    defaults = RadarSettings()
    assert (defaults.period_s, defaults.slots, defaults.range_m, defaults.fov_deg) == (
        0.05,
        64,
        174.0,
        20.0,
    )
