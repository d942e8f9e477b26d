"""The preprocessing chain of paper Section 3 on synthetic detection sequences (no SUMO)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from acc_sumo.sensors.preprocess import PreprocessParams, TrackPreprocessor
from acc_sumo.sensors.types import Detection, SensorFrame, Track

PERIOD_S = 0.05
"""Radar cycle of the synthetic sequences (20 Hz ESR)."""


def _params(**changes) -> PreprocessParams:
    """The paper's plain mean filter unless a test asks for the lag-free one."""
    return PreprocessParams(period_s=PERIOD_S, **{"lag_free_mean": False, **changes})


def _det(raw_id: int, x: float, y: float = 0.0, vx: float = 0.0) -> Detection:
    return Detection(track_id=raw_id, x_m=x, y_m=y, vx_mps=vx)


def _feed(
    pre: TrackPreprocessor, cycles: list[list[Detection] | None], start: int = 0
) -> list[tuple[Track, ...]]:
    """One ``update`` per cycle (``None``: lost frame); the output of every cycle."""
    outputs = []
    for k, detections in enumerate(cycles, start=start):
        t_s = k * PERIOD_S
        frame = None
        if detections is not None:
            frame = SensorFrame(pre.sensor, t_s, t_s, tuple(detections))
        outputs.append(pre.update(t_s, frame))
    return outputs


def _first_valid_cycle(outputs: list[tuple[Track, ...]]) -> int | None:
    return next((k for k, tracks in enumerate(outputs) if tracks), None)


def _constant_acceleration(k: int, raw_id: int = 7) -> Detection:
    """Lead closing at 3 m/s and braking at 2 m/s^2 relative, drifting left at 0.4 m/s."""
    t = k * PERIOD_S
    return _det(raw_id, 40.0 - 3.0 * t - 1.0 * t**2, 0.5 + 0.4 * t, -3.0 - 2.0 * t)


# --- validity -------------------------------------------------------------------------------


def test_valid_after_exactly_five_cycles_not_four():
    pre = TrackPreprocessor("radar", _params())
    outputs = _feed(pre, [[_det(3, 20.0)]] * 6)
    assert [len(tracks) for tracks in outputs] == [0, 0, 0, 0, 1, 1]
    assert outputs[4][0].track_id == 1
    assert not outputs[4][0].predicted


def test_a_lost_frame_breaks_the_validity_run():
    pre = TrackPreprocessor("radar", _params())
    outputs = _feed(pre, [[_det(3, 20.0)]] * 4 + [None] + [[_det(3, 20.0)]] * 5)
    assert _first_valid_cycle(outputs) == 9


STEP_LIMITS = {"x": "max_step_long_m", "y": "max_step_lat_m", "vx": "max_step_speed_mps"}


def _stepped(field: str, k: int, step: float) -> Detection:
    values = {"x": 20.0, "y": 0.0, "vx": 0.0}
    values[field] += step * k
    return _det(3, values["x"], values["y"], values["vx"])


@pytest.mark.parametrize("field", list(STEP_LIMITS))
def test_change_just_inside_the_limit_every_cycle_is_valid(field):
    params = _params()
    step = getattr(params, STEP_LIMITS[field]) - 1e-6
    cycles = [[_stepped(field, k, step)] for k in range(5)]
    outputs = _feed(TrackPreprocessor("radar", params), cycles)
    assert _first_valid_cycle(outputs) == 4


@pytest.mark.parametrize("field", list(STEP_LIMITS))
def test_change_just_outside_the_limit_restarts_the_count(field):
    params = _params()
    jump = getattr(params, STEP_LIMITS[field]) + 1e-6
    cycles = [[_stepped(field, 0, 0.0)]] * 3 + [[_stepped(field, 1, jump)]] * 5
    outputs = _feed(TrackPreprocessor("radar", params), cycles)
    assert _first_valid_cycle(outputs) == 3 + 4  # the jump cycle counts as 1


@pytest.mark.parametrize("field", list(STEP_LIMITS))
def test_change_exactly_at_the_limit_restarts_the_count(field):
    # Limits exactly representable in binary, so "at the limit" is exact.
    params = _params(max_step_long_m=0.5, max_step_lat_m=0.5, max_step_speed_mps=0.25)
    jump = getattr(params, STEP_LIMITS[field])
    cycles = [[_stepped(field, 0, 0.0)]] * 3 + [[_stepped(field, 1, jump)]] * 5
    outputs = _feed(TrackPreprocessor("radar", params), cycles)
    assert _first_valid_cycle(outputs) == 7


# --- empty targets and gates ----------------------------------------------------------------


def test_radar_empty_slots_are_dropped_and_counted():
    # literal step rule: these synthetic objects stand still whatever their reported speed
    pre = TrackPreprocessor("radar", _params(step_from_motion=False))
    cycles = [[_det(1, 20.0), _det(2, 30.0, vx=81.91), _det(3, 40.0, vx=81.91 + 1e-3)]] * 5
    outputs = _feed(pre, cycles)
    assert sorted(t.x_m for t in outputs[-1]) == [20.0, 40.0]
    assert pre.counts["empty"] == 5


def test_camera_keeps_targets_at_the_empty_speed():
    pre = TrackPreprocessor("camera", _params(drop_empty=False, step_from_motion=False))
    outputs = _feed(pre, [[_det(2, 30.0, vx=81.91)]] * 5)
    assert [t.vx_mps for t in outputs[-1]] == [pytest.approx(81.91)]
    assert pre.counts["empty"] == 0


GATE_EDGES = {
    # The gates are open intervals, as the paper writes (0, 30) m and (-3, 3) m.
    "x_on_lower_edge": ((0.0, 0.0), False),
    "x_just_inside_lower": ((1e-6, 0.0), True),
    "x_on_upper_edge": ((150.0, 0.0), False),
    "x_just_inside_upper": ((150.0 - 1e-6, 0.0), True),
    "x_behind": ((-1.0, 0.0), False),
    "y_on_left_edge": ((20.0, 4.0), False),
    "y_just_inside_left": ((20.0, 4.0 - 1e-6), True),
    "y_on_right_edge": ((20.0, -4.0), False),
    "y_just_inside_right": ((20.0, -4.0 + 1e-6), True),
}


@pytest.mark.parametrize(("xy", "kept"), list(GATE_EDGES.values()), ids=list(GATE_EDGES))
def test_gate_edges_are_exclusive(xy, kept):
    pre = TrackPreprocessor("radar", _params())
    outputs = _feed(pre, [[_det(1, *xy)]] * 5)
    assert bool(outputs[-1]) is kept
    assert pre.counts["gated"] == (0 if kept else 5)


def test_gates_apply_in_the_vehicle_frame():
    # A camera 2 m behind the bumper: 1.5 m from the camera is 0.5 m behind the bumper.
    pre = TrackPreprocessor("camera", _params(drop_empty=False, mount_x_m=-2.0))
    outputs = _feed(pre, [[_det(1, 1.5), _det(2, 2.5)]] * 5)
    assert [t.x_m for t in outputs[-1]] == [pytest.approx(0.5)]
    assert pre.counts["gated"] == 5


def test_mounting_offset_is_applied():
    pre = TrackPreprocessor("camera", _params(drop_empty=False, mount_x_m=-1.5, mount_y_m=0.3))
    (track,) = _feed(pre, [[_det(1, 20.0, 0.2, -1.0)]] * 5)[-1]
    assert (track.x_m, track.y_m, track.vx_mps) == pytest.approx((18.5, 0.5, -1.0))


# --- mean filter ----------------------------------------------------------------------------


def test_output_is_the_mean_of_the_last_five_samples():
    rng = np.random.default_rng(1)
    xyv = np.array([20.0, 0.5, -1.0]) + rng.uniform(-0.1, 0.1, size=(12, 3))
    pre = TrackPreprocessor("radar", _params())
    outputs = _feed(pre, [[_det(4, *row)] for row in xyv])
    for k in range(4, 12):
        (track,) = outputs[k]
        expected = xyv[k - 4 : k + 1].mean(axis=0)
        assert (track.x_m, track.y_m, track.vx_mps) == pytest.approx(tuple(expected), abs=1e-12)


def test_mean_uses_fewer_samples_just_after_validation():
    xs = [20.0, 20.1, 20.2, 20.3, 20.4, 20.5]
    pre = TrackPreprocessor("radar", _params(mean_window=8))
    outputs = _feed(pre, [[_det(4, x)] for x in xs])
    assert outputs[4][0].x_m == pytest.approx(np.mean(xs[:5]))
    assert outputs[5][0].x_m == pytest.approx(np.mean(xs[:6]))


# --- bridging (Eq. 5) -----------------------------------------------------------------------


def test_three_lost_frames_are_bridged_by_constant_acceleration():
    n, lost = 20, range(10, 13)
    truth = [[_constant_acceleration(k)] for k in range(n)]
    reference = _feed(TrackPreprocessor("radar", _params()), truth)
    dropped = _feed(
        TrackPreprocessor("radar", _params()), [None if k in lost else truth[k] for k in range(n)]
    )
    for k in range(4, n):
        (expected,), (track,) = reference[k], dropped[k]
        assert track.predicted is (k in lost), k
        assert track.track_id == expected.track_id == 1
        # Eq. (5) is exact for this target: the bridged output is the mean of the true samples.
        assert (track.x_m, track.y_m, track.vx_mps) == pytest.approx(
            (expected.x_m, expected.y_m, expected.vx_mps), abs=1e-9
        ), k
        assert track.ax_mps2 == pytest.approx(-2.0, abs=1e-9)


def test_prediction_follows_eq5_from_the_latest_sample():
    pre = TrackPreprocessor("radar", _params())
    _feed(pre, [[_constant_acceleration(k)] for k in range(8)])
    (track,) = pre.update(8 * PERIOD_S, None)
    samples = [_constant_acceleration(k) for k in range(4, 8)]
    T, last = PERIOD_S, samples[-1]
    predicted = (
        last.x_m + last.vx_mps * T + 0.5 * -2.0 * T**2,
        last.y_m + 0.4 * T,
        last.vx_mps + -2.0 * T,
    )
    window = [(s.x_m, s.y_m, s.vx_mps) for s in samples] + [predicted]
    assert track.predicted
    assert track.t_s == pytest.approx(8 * PERIOD_S)
    assert (track.x_m, track.y_m, track.vx_mps) == pytest.approx(
        tuple(np.mean(window, axis=0)), abs=1e-9
    )


def test_an_absent_id_is_bridged_and_the_track_resumes():
    cycles = [[_constant_acceleration(k)] for k in range(8)]
    cycles[5] = cycles[6] = [_det(99, 80.0)]  # the frame arrives, the target's id is missing
    outputs = _feed(TrackPreprocessor("radar", _params()), cycles)
    assert [(t.track_id, t.predicted) for t in outputs[5]] == [(1, True)]
    assert [(t.track_id, t.predicted) for t in outputs[7]] == [(1, False)]


@pytest.mark.parametrize("max_bridged", [0, 2, 5])
def test_bridging_stops_after_max_bridged_cycles(max_bridged):
    pre = TrackPreprocessor("radar", _params(max_bridged_cycles=max_bridged))
    outputs = _feed(pre, [[_det(3, 20.0)]] * 5 + [None] * (max_bridged + 2))
    bridged = [len(tracks) for tracks in outputs[5:]]
    assert bridged == [1] * max_bridged + [0, 0]
    assert all(t.predicted for tracks in outputs[5:] for t in tracks)
    # After the drop the same raw id needs a new validity run and gets a new stable id.
    again = _feed(pre, [[_det(3, 20.0)]] * 5, start=len(outputs))
    assert _first_valid_cycle(again) == 4
    assert again[-1][0].track_id == 2


def test_a_jump_under_a_valid_id_bridges_the_track_and_restarts_the_id():
    pre = TrackPreprocessor("radar", _params())
    outputs = _feed(pre, [[_det(3, 20.0)]] * 6 + [[_det(3, 25.0)]] * 6)
    assert [(t.track_id, t.predicted, t.x_m) for t in outputs[6]] == [(1, True, 20.0)]
    # The id's new run validates at cycle 10, while the old track is still bridged (5th cycle).
    assert [(t.track_id, t.predicted) for t in outputs[10]] == [(1, True), (2, False)]
    assert [(t.track_id, t.predicted, t.x_m) for t in outputs[11]] == [(2, False, 25.0)]


# --- re-association -------------------------------------------------------------------------


def test_an_id_change_is_reassociated_at_once():
    cycles = [[_constant_acceleration(k, raw_id=7 if k < 10 else 8)] for k in range(16)]
    truth = [[_constant_acceleration(k)] for k in range(16)]
    reference = _feed(TrackPreprocessor("radar", _params()), truth)
    outputs = _feed(TrackPreprocessor("radar", _params()), cycles)
    for k in range(10, 16):
        (track,) = outputs[k]
        assert (track.track_id, track.predicted) == (1, False), k
        assert track.x_m == pytest.approx(reference[k][0].x_m, abs=1e-9)


def test_an_id_change_after_a_gap_is_reassociated():
    cycles = [[_constant_acceleration(k, raw_id=7 if k < 10 else 8)] for k in range(14)]
    cycles[10] = cycles[11] = None
    outputs = _feed(TrackPreprocessor("radar", _params()), cycles)
    assert [(t.track_id, t.predicted) for t in outputs[11]] == [(1, True)]
    assert [(t.track_id, t.predicted) for t in outputs[12]] == [(1, False)]


def _after_id_change(new: Detection, **changes) -> list[tuple[Track, ...]]:
    """Object at (10, 0) at rest relative to the ego as id 7, then reported as ``new``."""
    pre = TrackPreprocessor("radar", _params(**changes))
    return _feed(pre, [[_det(7, 10.0)]] * 6 + [[new]] * 6)


def _at_azimuth(degrees: float) -> Detection:
    return _det(8, 10.0, 10.0 * math.tan(math.radians(degrees)))


REASSOC_JUMPS = {
    # (new detection just inside the limit, just outside it)
    "longitudinal": (_det(8, 10.0 + 1.29), _det(8, 10.0 + 1.31)),
    "speed": (_det(8, 10.0, vx=0.24), _det(8, 10.0, vx=0.26)),
    "azimuth": (_at_azimuth(11.9), _at_azimuth(12.1)),
}


@pytest.mark.parametrize(("inside", "outside"), REASSOC_JUMPS.values(), ids=list(REASSOC_JUMPS))
def test_reassociation_limits(inside, outside):
    taken_over = _after_id_change(inside)
    assert [(t.track_id, t.predicted) for t in taken_over[6]] == [(1, False)]
    assert [t.track_id for t in taken_over[-1]] == [1]

    not_taken = _after_id_change(outside)
    assert [(t.track_id, t.predicted) for t in not_taken[6]] == [(1, True)]
    # The new id becomes a track of its own after its validity run; the old one is dropped
    # after max_bridged_cycles.
    assert [(t.track_id, t.predicted) for t in not_taken[10]] == [(1, True), (2, False)]
    assert [(t.track_id, t.predicted) for t in not_taken[11]] == [(2, False)]


def test_azimuth_is_measured_in_the_sensor_frame():
    # Sensor 2 m behind the bumper: the reports at (10, 0) and (10, 2.11) from the sensor are
    # 11.9 deg apart for it (taken over), but 14.8 deg apart seen from the bumper.
    new = _at_azimuth(11.9)
    taken_over = _after_id_change(new, mount_x_m=-2.0)
    assert [(t.track_id, t.predicted) for t in taken_over[6]] == [(1, False)]
    assert taken_over[6][0].x_m == pytest.approx(8.0)
    assert taken_over[6][0].y_m == pytest.approx(new.y_m / 5)


def test_two_id_changes_take_the_nearest_tracks():
    near = [_det(1, 20.0), _det(2, 22.0)]
    swapped = [_det(11, 22.1), _det(10, 20.1)]
    outputs = _feed(TrackPreprocessor("radar", _params()), [near] * 5 + [swapped] * 2)
    assert [(t.track_id, t.predicted) for t in outputs[6]] == [(1, False), (2, False)]
    assert [round(t.x_m, 2) for t in outputs[6]] == [20.04, 22.04]


# --- bad data -------------------------------------------------------------------------------


def test_bad_values_and_duplicate_ids_are_dropped_and_counted():
    bad = [
        _det(5, math.nan),
        _det(6, 20.0, math.inf),
        _det(7, 20.0, 0.0, -math.inf),
        _det(8, 30.0),
        _det(8, 31.0),
    ]
    pre = TrackPreprocessor("radar", _params())
    outputs = _feed(pre, [[_det(1, 20.0), *bad]] * 5)
    assert [t.x_m for t in outputs[-1]] == [20.0]
    assert pre.counts["nan"] == 3 * 5
    assert pre.counts["duplicate_id"] == 2 * 5


def test_out_of_order_and_repeated_frames_are_ignored_and_counted():
    pre = TrackPreprocessor("radar", _params())
    outputs = _feed(pre, [[_det(1, 20.0)]] * 6)
    stale = SensorFrame("radar", 0.1, 0.1, (_det(1, 40.0),))
    assert pre.update(0.1, stale) == outputs[-1]
    repeated = SensorFrame("radar", 0.25, 0.25, (_det(1, 40.0),))
    assert pre.update(0.25, repeated) == outputs[-1]
    assert pre.update(math.nan, None) == outputs[-1]
    assert pre.counts["out_of_order"] == 2
    assert pre.counts["nan"] == 1
    (track,) = pre.update(0.30, SensorFrame("radar", 0.3, 0.3, (_det(1, 20.0),)))
    assert (track.track_id, track.predicted, track.x_m) == (1, False, 20.0)


def test_counts_start_at_zero_for_every_reason():
    pre = TrackPreprocessor("radar", _params())
    assert pre.counts == {"nan": 0, "empty": 0, "gated": 0, "duplicate_id": 0, "out_of_order": 0}


def test_reset_forgets_tracks_counts_and_ids():
    pre = TrackPreprocessor("radar", _params())
    _feed(pre, [[_det(1, 20.0), _det(2, 200.0)]] * 5)
    pre.reset()
    assert pre.counts["gated"] == 0
    outputs = _feed(pre, [[_det(9, 30.0)]] * 5)
    assert _first_valid_cycle(outputs) == 4
    assert outputs[-1][0].track_id == 1


def test_a_frame_of_the_other_sensor_is_refused():
    pre = TrackPreprocessor("radar", _params())
    with pytest.raises(ValueError, match="camera"):
        pre.update(0.0, SensorFrame("camera", 0.0, 0.0, ()))


# --- parameters -----------------------------------------------------------------------------


INVALID = {
    "zero_period": {"period_s": 0.0},
    "reversed_gate": {"long_gate_m": (30.0, 0.0)},
    "nan_gate": {"lat_gate_m": (-3.0, math.nan)},
    "zero_step": {"max_step_speed_mps": 0.0},
    "negative_reassoc": {"reassoc_long_m": -1.0},
    "zero_valid_cycles": {"valid_cycles": 0},
    "zero_window": {"mean_window": 0},
    "negative_bridging": {"max_bridged_cycles": -1},
}


@pytest.mark.parametrize("changes", INVALID.values(), ids=list(INVALID))
def test_invalid_parameters_are_refused(changes):
    with pytest.raises(ValueError):
        dataclasses.replace(_params(), **changes)


def test_defaults_are_the_papers_thresholds():
    p = _params()
    assert (p.valid_cycles, p.mean_window) == (5, 5)
    assert (p.max_step_long_m, p.max_step_lat_m, p.max_step_speed_mps) == (0.7, 0.7, 0.3)
    assert (p.reassoc_long_m, p.reassoc_speed_mps, p.reassoc_azimuth_deg) == (1.3, 0.25, 12.0)
    assert p.empty_speed_mps == 81.91


def test_fast_closing_target_is_valid_with_the_motion_step_rule():
    """At 20 m/s closing the literal rule sees 1 m per cycle and never validates it."""
    cycles = [[_det(1, 40.0 - 20.0 * PERIOD_S * k, vx=-20.0)] for k in range(6)]
    moving = _feed(TrackPreprocessor("radar", _params()), cycles)
    literal = _feed(TrackPreprocessor("radar", _params(step_from_motion=False)), cycles)
    assert len(moving[4]) == 1 and len(moving[3]) == 0
    assert all(len(out) == 0 for out in literal)


def test_lag_free_mean_has_no_lag_on_a_constant_speed_target():
    """The plain mean of 5 samples lags 2 cycles; carried samples do not."""
    speed = -10.0
    cycles = [[_det(1, 40.0 + speed * PERIOD_S * k, vx=speed)] for k in range(8)]
    plain = _feed(TrackPreprocessor("radar", _params()), cycles)[-1][0]
    carried = _feed(TrackPreprocessor("radar", _params(lag_free_mean=True)), cycles)[-1][0]
    newest = 40.0 + speed * PERIOD_S * 7
    assert carried.x_m == pytest.approx(newest, abs=1e-9)
    assert plain.x_m == pytest.approx(newest - 2 * speed * PERIOD_S, abs=1e-9)
