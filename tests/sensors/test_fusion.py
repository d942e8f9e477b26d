"""Decision-level fusion, Eq. (6)-(8), and the target it hands the controller (no SUMO)."""

from __future__ import annotations

import numpy as np
import pytest

from acc_sumo.sensors.fusion import (
    DecisionFusion,
    FusionParams,
    _nearest_in_gate,
    _optimal_assignment,
    fuse_pair,
    gnn_assign,
    mahalanobis_sq,
)
from acc_sumo.sensors.fusion_paper import PaperRule
from acc_sumo.sensors.types import Track


def radar(track_id: int, x: float, y: float, vx: float = 0.0, t: float = 0.0) -> Track:
    return Track("radar", track_id, t, x, y, vx)


def camera(track_id: int, x: float, y: float, vx: float = 0.0, t: float = 0.0) -> Track:
    return Track("camera", track_id, t, x, y, vx)


def paper_fusion(params: FusionParams | None = None) -> DecisionFusion:
    return DecisionFusion(PaperRule(params))


# --- Eq. (6): Mahalanobis distance -----------------------------------------------------------


def test_mahalanobis_matches_hand_computation_with_correlated_S():
    # V = [1, 2], S^-1 = [[1, -0.5], [-0.5, 2]] / 1.75, so V' S^-1 V = (1 - 2 + 8) / 1.75 = 4.
    S = np.array([[2.0, 0.5], [0.5, 1.0]])
    assert mahalanobis_sq(np.array([11.0, 2.5]), np.array([10.0, 0.5]), S)[0, 0] == pytest.approx(
        4.0
    )


def test_mahalanobis_cost_matrix_for_all_pairs():
    S = FusionParams().covariance  # diag(1.0^2, 0.7^2)
    radar_xy = np.array([[10.0, 0.5], [30.0, -3.0], [12.0, 0.0]])
    camera_xy = np.array([[11.0, 0.1], [30.0, -3.7]])
    cost = mahalanobis_sq(radar_xy, camera_xy, S)
    assert cost.shape == (3, 2)
    assert cost[0, 0] == pytest.approx(1.0**2 / 1.0 + 0.4**2 / 0.49)
    assert cost[1, 1] == pytest.approx(0.7**2 / 0.49)
    assert cost[2, 1] == pytest.approx(18.0**2 + 3.7**2 / 0.49)


@pytest.mark.parametrize(
    ("n", "m"), [(0, 3), (2, 0), (0, 0)], ids=["no-radar", "no-camera", "none"]
)
def test_mahalanobis_empty_inputs_give_empty_matrix(n, m):
    cost = mahalanobis_sq(np.zeros((n, 2)), np.zeros((m, 2)), np.eye(2))
    assert cost.shape == (n, m)


# --- GNN assignment ---------------------------------------------------------------------------


def test_gnn_takes_global_optimum_not_greedy_nearest_neighbour():
    # Greedy: (0, 0) = 1 first, then (1, 1) = 100, total 101. Optimum: (0, 1) + (1, 0) = 4.
    cost = np.array([[1.0, 2.0], [2.0, 100.0]])
    assert gnn_assign(cost, gate=200.0) == [(0, 1), (1, 0)]


def test_gnn_never_assigns_pairs_above_the_gate():
    cost = np.array([[1.0, 50.0], [50.0, 50.0]])
    assert gnn_assign(cost, gate=9.21) == [(0, 0)]
    assert gnn_assign(np.full((2, 2), 9.22), gate=9.21) == []
    assert gnn_assign(np.array([[np.nan, np.inf]]), gate=9.21) == []


def test_gnn_prefers_more_gated_pairs_then_smaller_sum():
    # (0, 0) alone costs 1; (0, 1) + (1, 0) = 5 matches both radar tracks inside the gate.
    cost = np.array([[1.0, 2.0], [3.0, 20.0]])
    assert gnn_assign(cost, gate=9.21) == [(0, 1), (1, 0)]


@pytest.mark.parametrize(
    ("cost", "expected"),
    [
        ([[5.0, 1.0, 7.0]], [(0, 1)]),
        ([[5.0], [1.0], [7.0]], [(1, 0)]),
        ([[5.0, 1.0, 7.0], [0.5, 8.0, 2.0]], [(0, 1), (1, 0)]),
    ],
    ids=["1x3", "3x1", "2x3"],
)
def test_gnn_rectangular(cost, expected):
    assert gnn_assign(np.array(cost), gate=9.21) == expected


@pytest.mark.parametrize("shape", [(0, 3), (3, 0), (0, 0)], ids=["0x3", "3x0", "0x0"])
def test_gnn_empty(shape):
    assert gnn_assign(np.zeros(shape), gate=9.21) == []


def test_the_plain_float_path_picks_the_pairs_of_the_general_path():
    """On one-row and one-column matrices, :func:`gnn_assign`'s plain-float path picks exactly
    the pairs of its general (Hungarian) path, ties, gated-out, NaN and infinite entries
    included; rows given as lists or as an array give the same pairs on every shape."""
    rng = np.random.default_rng(3)
    values = [0.5, 1.0, 1.0, 9.21, 9.22, 30.0, np.inf, np.nan]
    tiny = [(1, 1), (1, 4), (4, 1), (1, 2), (3, 1)]
    for _ in range(300):
        n, m = tiny[rng.integers(len(tiny))]
        cost = rng.choice(values, size=(n, m))
        general = _optimal_assignment(cost, 9.21)
        assert _nearest_in_gate(cost.tolist(), 9.21) == general, cost
        assert gnn_assign(cost, gate=9.21) == general, cost
    shapes = [(0, 0), (0, 2), (2, 0), *tiny, (2, 2), (3, 2), (2, 5)]
    for _ in range(300):
        n, m = shapes[rng.integers(len(shapes))]
        cost = rng.choice(values, size=(n, m))
        assert gnn_assign(cost.tolist(), 9.21) == gnn_assign(cost, gate=9.21), cost


# --- Eq. (7) and Eq. (8) ----------------------------------------------------------------------


def test_fuse_pair_uses_the_paper_weights_exactly():
    fused = fuse_pair(radar(3, 20.0, 1.0, -2.0), camera(7, 22.0, 0.5, -1.0), FusionParams())
    assert fused.x_m == pytest.approx(0.8 * 20.0 + 0.2 * 22.0)
    assert fused.y_m == pytest.approx(0.1 * 1.0 + 0.9 * 0.5)
    assert fused.vx_mps == -2.0
    assert (fused.source, fused.radar_id, fused.camera_id, fused.key) == ("fused", 3, 7, "r3")


@pytest.mark.parametrize(
    ("x", "y", "kept"),
    [
        (10.0, 0.3, True),
        (10.0, 2.5, False),
        (25.0, 0.0, False),
        (0.0, 0.0, False),
        (20.0, 0.0, False),
        (5.0, -0.8, False),
    ],
    ids=["in-box", "roadside", "beyond-20m", "x=0", "x=20", "y=-0.8"],
)
def test_eq8_unmatched_radar_kept_only_inside_safety_box(x, y, kept):
    rule = PaperRule(FusionParams())
    assert rule.keep_unmatched_radar(radar(1, x, y)) is kept
    far_camera = camera(9, 40.0, -3.5)  # out of every gate: a camera-only object
    objects = rule.fuse([radar(1, x, y)], [far_camera], 0.0, 20.0)
    assert [o.source for o in objects] == (["radar", "camera"] if kept else ["camera"])
    assert objects[-1].x_m == 40.0 and objects[-1].key == "c9"


def test_out_of_gate_pair_outputs_camera_and_radar_by_eq8():
    rule = PaperRule()
    # dy = 3.2 m: D^2 = (3.2 / 0.7)^2 = 20.9 > 9.21, not the same object.
    objects = rule.fuse([radar(1, 10.0, 0.3)], [camera(2, 10.0, 3.5)], 0.0, 20.0)
    assert sorted(o.source for o in objects) == ["camera", "radar"]
    objects = rule.fuse([radar(1, 10.0, 2.5)], [camera(2, 10.0, 5.8)], 0.0, 20.0)
    assert [(o.source, o.y_m) for o in objects] == [("camera", 5.8)]


def test_fuse_matches_each_object_and_keeps_ids():
    rule = PaperRule()
    objects = rule.fuse(
        [radar(1, 30.0, 0.2), radar(2, 15.0, 3.6)],
        [camera(11, 15.5, 3.4), camera(10, 30.8, 0.0)],
        0.0,
        20.0,
    )
    assert {(o.radar_id, o.camera_id) for o in objects} == {(1, 10), (2, 11)}
    assert all(o.source == "fused" for o in objects)
    assert rule.fuse([], [], 0.0, 20.0) == ()


# --- time synchronisation ---------------------------------------------------------------------


def test_camera_within_the_sync_skew_is_used_as_it_is():
    fusion = paper_fusion()
    fusion.update(0.95, None, (camera(5, 30.0, 0.0, -5.0, t=0.96),), 20.0)
    target = fusion.update(1.0, (radar(1, 10.0, 0.4, -5.0, t=1.0),), None, 20.0)
    # 0.04 s apart (< max_sync_skew_s): not extrapolated, so not matched with a radar 20 m nearer
    assert [(o.source, o.x_m) for o in fusion.objects] == [("radar", 10.0), ("camera", 30.0)]
    assert target is not None and target.track_id == "r1"


def test_stale_camera_is_extrapolated_to_radar_time():
    fusion = paper_fusion()
    fusion.update(0.9, None, (camera(5, 30.0, 0.0, -5.0, t=0.9),), 20.0)
    target = fusion.update(1.0, (radar(1, 29.5, 0.4, -5.0, t=1.0),), None, 20.0)
    assert target is not None and target.track_id == "r1"
    # camera: 30 - 5 * 0.1 = 29.5 at the radar time; y held.
    assert target.gap_m == pytest.approx(0.8 * 29.5 + 0.2 * 29.5)
    assert target.lateral_m == pytest.approx(0.1 * 0.4)


def test_camera_older_than_max_age_is_not_used():
    fusion = paper_fusion()
    fusion.update(0.5, None, (camera(5, 30.0, 0.0, t=0.5),), 20.0)
    # Radar alone at 30 m fails Eq. (8): nothing in path.
    assert fusion.update(1.0, (radar(1, 30.0, 0.0, t=1.0),), None, 20.0) is None
    # Same data with a late-received but stale camera sequence (its tracks refer to t = 0.6).
    fusion.reset()
    fusion.update(0.95, None, (camera(5, 30.0, 0.0, t=0.6),), 20.0)
    assert fusion.update(1.0, (radar(1, 30.0, 0.0, t=1.0),), None, 20.0) is None


# --- DecisionFusion: target selection and a_f ---------------------------------------------------


def test_target_is_nearest_in_path_object_ahead():
    fusion = paper_fusion()
    radar_tracks = (
        radar(1, 30.0, 0.2, -1.0),  # in path
        radar(2, 15.0, 3.5, 0.5),  # next lane, nearer
        radar(3, 8.0, -2.0, 0.0),  # out of the corridor, nearest
        radar(4, 45.0, -0.3, 2.0),  # in path, further
    )
    camera_tracks = (
        camera(10, 30.6, 0.0),
        camera(11, 15.4, 3.3),
        camera(12, 8.3, -2.1),
        camera(13, 46.0, -0.2),
        camera(14, -2.0, 0.0),  # behind the front bumper
    )
    target = fusion.update(0.0, radar_tracks, camera_tracks, 20.0)
    assert target is not None
    assert target.track_id == "r1"
    assert target.gap_m == pytest.approx(0.8 * 30.0 + 0.2 * 30.6)
    assert target.lateral_m == pytest.approx(0.1 * 0.2)
    assert target.v_lead_mps == pytest.approx(19.0)
    assert target.a_lead_mps2 == 0.0
    assert len(fusion.objects) == 5


def test_no_in_path_object_gives_none():
    fusion = paper_fusion()
    target = fusion.update(0.0, (radar(2, 15.0, 3.5),), (camera(11, 15.4, 3.3),), 20.0)
    assert target is None and len(fusion.objects) == 1
    assert fusion.update(0.05, (), (), 20.0) is None and fusion.objects == ()


def test_nothing_new_returns_the_same_target():
    fusion = paper_fusion()
    first = fusion.update(0.0, (radar(1, 10.0, 0.0),), (), 20.0)
    assert first is not None
    assert fusion.update(0.02, None, None, 20.0) is first


def test_camera_only_target_when_radar_falls_silent():
    params = FusionParams()
    fusion = paper_fusion(params)
    fusion.update(0.0, (radar(1, 30.0, 0.0),), (camera(4, 30.5, 0.1),), 20.0)
    target = fusion.update(params.max_age_s + 0.05, None, (camera(4, 30.0, 0.1, t=0.3),), 20.0)
    assert target is not None and target.track_id == "c4" and target.gap_m == 30.0


def synthetic_lead(fusion: DecisionFusion, duration_s: float, a_lead: float, t0: float = 0.0):
    """Ego at 20 m/s, lead from 20 m/s and 30 m ahead braking at ``a_lead``; radar 20 Hz,
    camera 15 Hz. Yields (t, target)."""
    v_ego = 20.0
    radar_period, camera_period = 0.05, 1.0 / 15.0
    next_camera = 0.0
    for k in range(round(duration_s / radar_period) + 1):
        t = k * radar_period
        gap = 30.0 + 0.5 * a_lead * t**2
        vx = a_lead * t
        cams = None
        if t + 1e-9 >= next_camera:
            cams = (camera(7, gap + 0.3, 0.1, vx, t=t0 + t),)
            next_camera += camera_period
        yield t, fusion.update(t0 + t, (radar(1, gap, 0.3, vx, t=t0 + t),), cams, v_ego)


def test_acceleration_estimate_converges_to_constant_deceleration():
    params = FusionParams()
    fusion = paper_fusion(params)
    targets = dict(synthetic_lead(fusion, 2.0, a_lead=-3.0))
    assert all(target is not None and target.track_id == "r1" for target in targets.values())
    assert targets[0.0].a_lead_mps2 == 0.0  # first sight
    error_after_5_tau = abs(targets[5 * params.accel_filter_s].a_lead_mps2 + 3.0)
    assert error_after_5_tau < 0.05, f"a_lead error after 5 tau: {error_after_5_tau:.3f} m/s^2"
    assert targets[2.0].a_lead_mps2 == pytest.approx(-3.0, abs=0.01)


def test_target_switch_resets_acceleration_estimate():
    fusion = paper_fusion()
    *_, (_, target) = synthetic_lead(fusion, 1.5, a_lead=-3.0)
    assert target is not None and target.a_lead_mps2 < -2.8
    # A car cuts in 12 m ahead at constant speed: new key, estimate restarts at 0 and stays there.
    cut_in = (radar(1, 26.6, 0.3, -4.5, t=1.55), radar(2, 12.0, 0.2, -1.0, t=1.55))
    target = fusion.update(1.55, cut_in, (camera(8, 12.2, 0.0, -1.0, t=1.55),), 20.0)
    assert target is not None and target.track_id == "r2" and target.a_lead_mps2 == 0.0
    target = fusion.update(1.60, (radar(2, 11.95, 0.2, -1.0, t=1.60),), None, 20.0)
    assert target is not None and target.track_id == "r2" and target.a_lead_mps2 == 0.0


def test_reset_forgets_everything():
    fusion = paper_fusion()
    fusion.update(0.0, (radar(1, 10.0, 0.0),), None, 20.0)
    fusion.reset()
    assert fusion.objects == () and fusion.target is None
    assert fusion.update(0.0, None, None, 20.0) is None


# --- parameters -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "changes",
    [
        {"radar_long_weight": 1.2},
        {"gate_threshold": 0.0},
        {"gate_threshold": float("inf")},
        {"lat_sigma_m": 0.0},
        {"safety_long_m": (20.0, 0.0)},
        {"max_sync_skew_s": -0.01},
        {"max_age_s": 0.01},
        {"corridor_half_width_m": 0.0},
        {"accel_filter_s": -1.0},
    ],
    ids=lambda c: next(iter(c)),
)
def test_invalid_parameters_raise(changes):
    with pytest.raises(ValueError):
        FusionParams(**changes)
