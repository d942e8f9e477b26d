"""The ME560-like camera model, its settings and the weather (no SUMO, seeded)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from acc_sumo.sensors.camera import CameraModel, camera_covers
from acc_sumo.sensors.settings import (
    WEATHER_FACTORS,
    CameraSettings,
    SensorSettings,
    camera_for_weather,
)
from acc_sumo.sensors.types import SceneObject, SensorFrame

PERIOD_S = 1.0 / 15.0

# a camera that always reports, at the bumper, to isolate one effect
CLEAN = CameraSettings(
    detection_probability=1.0,
    frame_loss_probability=0.0,
    mount_x_m=0.0,
    noise_time_constant_s=0.0,  # white noise, so few cycles give tight statistics
)


def obj(
    x_m: float = 30.0,
    y_m: float = 0.0,
    kind: str = "vehicle",
    obj_id: str = "lead",
    vx_mps: float = -1.0,
) -> SceneObject:
    return SceneObject(id=obj_id, kind=kind, x_m=x_m, y_m=y_m, vx_mps=vx_mps)  # type: ignore[arg-type]


def run(model: CameraModel, objects, cycles: int) -> list[SensorFrame | None]:
    return [model.measure(k * PERIOD_S, objects) for k in range(cycles)]


def assert_std(samples: np.ndarray, expected: float, name: str) -> None:
    mean, std = float(np.mean(samples)), float(np.std(samples))
    assert abs(mean) < 4.0 * expected / math.sqrt(len(samples)), f"{name} mean {mean:.4f}"
    assert std == pytest.approx(expected, rel=0.15), f"{name} std {std:.4f} vs {expected:.4f}"


@pytest.mark.parametrize("x_m", [2.0, 40.0, 70.0], ids=["near-floor", "mid", "far"])
def test_noise_statistics_match_the_settings(x_m: float) -> None:
    truth = obj(x_m=x_m)
    frames = run(CameraModel(CLEAN, np.random.default_rng(1)), [truth], 2000)
    e = np.array(
        [
            (f.detections[0].x_m - x_m, f.detections[0].y_m, f.detections[0].vx_mps + 1.0)
            for f in frames
        ]
    )
    assert_std(e[:, 0], max(0.2, 0.05 * x_m), "x")
    assert_std(e[:, 1], CLEAN.lat_sigma_m, "y")  # accurate lateral, at every range
    assert_std(e[:, 2], CLEAN.vx_sigma_mps, "vx")


def test_reports_vehicles_and_pedestrians_with_their_class_and_ignores_clutter() -> None:
    objects = [
        obj(x_m=20.0, obj_id="car"),
        obj(x_m=15.0, y_m=2.0, kind="pedestrian", obj_id="walker"),
        obj(x_m=25.0, y_m=-3.0, kind="clutter", obj_id="clutter-1"),
    ]
    model = CameraModel(CLEAN, np.random.default_rng(2))
    frame = model.measure(0.0, objects)
    assert frame is not None and frame.sensor == "camera"
    assert sorted(d.object_class for d in frame.detections) == ["pedestrian", "vehicle"]
    assert model._ids.get("clutter-1") is None
    assert frame.received_s == pytest.approx(CLEAN.latency_s)


def test_returns_none_when_nothing_is_visible() -> None:
    model = CameraModel(CLEAN, np.random.default_rng(3))
    assert model.measure(0.0, []) is None
    assert model.measure(PERIOD_S, [obj(x_m=200.0)]) is None
    assert model.measure(2 * PERIOD_S, [obj(kind="clutter")]) is None


@pytest.mark.parametrize(
    ("x_m", "y_m", "seen"),
    [
        pytest.param(79.0, 0.0, True, id="in-range"),
        pytest.param(81.0, 0.0, False, id="beyond-range"),
        pytest.param(20.0, 20.0 * math.tan(math.radians(18.0)), True, id="inside-19deg"),
        pytest.param(20.0, 20.0 * math.tan(math.radians(21.0)), False, id="outside-19deg"),
        pytest.param(-3.0, 0.0, False, id="behind"),
    ],
)
def test_objects_outside_fov_or_range_are_unseen(x_m: float, y_m: float, seen: bool) -> None:
    frame = CameraModel(CLEAN, np.random.default_rng(4)).measure(0.0, [obj(x_m=x_m, y_m=y_m)])
    assert (frame is not None) is seen
    assert camera_covers(CLEAN, x_m, y_m) is seen


def test_frame_loss_and_detection_rates() -> None:
    settings = CameraSettings()
    model = CameraModel(settings, np.random.default_rng(5))
    n = 6000
    frames = run(model, [obj()], n)
    # with one object, a frame arrives iff it is not lost and the object is detected
    p_arrive = (1 - settings.frame_loss_probability) * settings.detection_probability
    arrived = sum(frame is not None for frame in frames)
    assert abs(arrived / n - p_arrive) < 4.0 * math.sqrt(p_arrive * (1 - p_arrive) / n)
    # with many objects a frame (almost) always has something in it: the losses alone remain
    many = [obj(x_m=10.0 + 5 * i, obj_id=f"v{i}") for i in range(10)]
    frames = run(CameraModel(settings, np.random.default_rng(6)), many, n)
    p = settings.frame_loss_probability
    lost = sum(frame is None for frame in frames)
    assert abs(lost / n - p) < 4.0 * math.sqrt(p * (1 - p) / n)
    counts = [len(frame.detections) for frame in frames if frame is not None]
    pd = settings.detection_probability
    trials = 10 * len(counts)
    assert abs(sum(counts) / trials - pd) < 4.0 * math.sqrt(pd * (1 - pd) / trials)


def test_ids_persist_while_in_view() -> None:
    objects = [obj(x_m=10.0 + 10.0 * i, obj_id=f"v{i}") for i in range(4)]
    settings = CameraSettings(long_sigma_fraction=0.01)  # so the readings tell the objects apart
    model = CameraModel(settings, np.random.default_rng(7))
    model.measure(0.0, objects)
    ids = {o.id: model._ids.get(o.id) for o in objects}
    assert len(set(ids.values())) == 4
    for k in range(1, 300):
        frame = model.measure(k * PERIOD_S, objects)
        assert {o.id: model._ids.get(o.id) for o in objects} == ids
        if frame is not None:
            for d in frame.detections:
                truth = next(o for o in objects if ids[o.id] == d.track_id)
                assert d.x_m == pytest.approx(truth.x_m - settings.mount_x_m, abs=3.0)
    # an object that leaves the view loses its id; a newcomer gets one not in use
    model.measure(300 * PERIOD_S, [*objects[:3], obj(x_m=60.0, obj_id="new")])
    assert model._ids.get("v3") is None
    assert model._ids.get("new") not in {ids["v0"], ids["v1"], ids["v2"]}


def test_mount_offsets_shift_the_readings() -> None:
    exact = dataclasses.replace(
        CLEAN, long_sigma_fraction=0.0, long_sigma_floor_m=0.0, lat_sigma_m=0.0, vx_sigma_mps=0.0
    )
    truth = obj(x_m=30.0, y_m=1.0)
    (base,) = CameraModel(exact, np.random.default_rng(8)).measure(0.0, [truth]).detections
    windscreen = dataclasses.replace(exact, mount_x_m=-1.5, mount_y_m=-0.2)
    (moved,) = CameraModel(windscreen, np.random.default_rng(8)).measure(0.0, [truth]).detections
    assert (base.x_m, base.y_m) == pytest.approx((30.0, 1.0))
    assert (moved.x_m, moved.y_m) == pytest.approx((31.5, 1.2))
    assert CameraSettings().mount_x_m == -1.5  # default: readings 1.5 m longer than the gap


def test_weather_degrades_the_camera() -> None:
    clear = camera_for_weather(SensorSettings())
    assert clear == CameraSettings()
    fog = camera_for_weather(SensorSettings(weather="fog"))
    assert fog.range_m < clear.range_m
    assert fog.detection_probability < clear.detection_probability
    assert (
        fog.lat_sigma_m > clear.lat_sigma_m and fog.long_sigma_fraction > clear.long_sigma_fraction
    )
    for weather in WEATHER_FACTORS:
        degraded = camera_for_weather(SensorSettings(weather=weather))
        assert degraded.range_m <= clear.range_m
        assert degraded.detection_probability <= clear.detection_probability

    # fog: a car at 50 m is out of sight, a nearer one is detected less often
    far = [obj(x_m=50.0)]
    assert all(f is None for f in run(CameraModel(fog, np.random.default_rng(9)), far, 100))
    assert any(f is not None for f in run(CameraModel(clear, np.random.default_rng(9)), far, 100))
    near = [obj(x_m=20.0)]
    n = 1000
    seen_clear = sum(
        f is not None for f in run(CameraModel(clear, np.random.default_rng(10)), near, n)
    )
    seen_fog = sum(f is not None for f in run(CameraModel(fog, np.random.default_rng(10)), near, n))
    assert seen_fog < seen_clear - 100


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("period_s", 0.0),
        ("latency_s", -0.1),
        ("range_m", 0.0),
        ("fov_deg", 200.0),
        ("long_sigma_fraction", -0.05),
        ("long_sigma_floor_m", -0.2),
        ("lat_sigma_m", -0.1),
        ("vx_sigma_mps", math.inf),
        ("detection_probability", 1.5),
        ("frame_loss_probability", -0.02),
    ],
)
def test_camera_settings_validation_names_the_field(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=rf"CameraSettings\.{field}\b"):
        CameraSettings(**{field: value})
