"""The target watch's judgements on a target's history (pure: no SUMO)."""

from __future__ import annotations

import pytest

from acc_sumo.controller.target_watch import TargetWatch, TargetWatchParams
from acc_sumo.signals import Target

STEP_S = 0.05
V_HOST_MPS = 30.0


def _watch() -> TargetWatch:
    return TargetWatch(TargetWatchParams(), in_path_lateral_m=1.0, moving_speed_mps=0.5)


def _vanishes_after(watch: TargetWatch, targets: list[Target], absent_steps: int = 10) -> bool:
    """Feed ``targets``, then nothing for ``absent_steps``; whether a ghost was judged."""
    for k, target in enumerate(targets):
        watch.update(k * STEP_S, target, 0.0, V_HOST_MPS)
    judged = False
    for k in range(len(targets), len(targets) + absent_steps):
        watch.update(k * STEP_S, None, 0.0, V_HOST_MPS)
        judged = judged or watch.ghost_vanished
    return judged


def test_a_ghost_like_dropout_that_returns_is_no_ghost():
    """A stationary car seen for 1 s drops out for two cycles and is seen again."""
    watch = _watch()
    car = [Target(gap_m=14.0, v_lead_mps=0.0, track_id="t") for _ in range(20)]
    assert not _vanishes_after(watch, car, absent_steps=2)
    for k in range(22, 40):
        watch.update(k * STEP_S, car[0], 0.0, V_HOST_MPS)
        assert not watch.ghost_vanished
    assert watch.counts["likely_ghosts"] == 0


def test_a_stationary_object_that_vanishes_in_the_path_is_a_likely_ghost():
    watch = _watch()
    ghost = [
        Target(gap_m=60.0 - 1.5 * k, v_lead_mps=0.0, lateral_m=0.1, track_id="r7")
        for k in range(20)
    ]
    assert _vanishes_after(watch, ghost)
    assert watch.counts["likely_ghosts"] == 1


@pytest.mark.parametrize(
    ("v_lead_mps", "lateral_step_m"), [(0.0, 0.07), (3.0, 0.0)], ids=["crossing", "driving"]
)
def test_a_target_seen_to_move_is_no_ghost(v_lead_mps, lateral_step_m):
    """A person crossing has no forward speed but moves sideways by more than the path's
    half-width (here 1.4 m in 1 s) before it leaves the path; a car moves forward."""
    watch = _watch()
    targets = [
        Target(
            gap_m=20.0, v_lead_mps=v_lead_mps, lateral_m=-0.9 + lateral_step_m * k, track_id="p1"
        )
        for k in range(20)
    ]
    assert not _vanishes_after(watch, targets)
    assert watch.counts["likely_ghosts"] == 0


def test_a_dropout_of_a_stopped_lead_the_host_waits_behind_is_no_ghost():
    """The host stands 4.3 m behind a stopped car for 20 s; one fused cycle drops out. Taken for
    a ghost, the ACC would leave follow mode and creep toward the car."""
    watch = _watch()
    lead = [Target(gap_m=4.3, v_lead_mps=0.0, lateral_m=0.05, track_id="f3") for _ in range(400)]
    assert not _vanishes_after(watch, lead)


def test_a_stationary_object_seen_long_is_no_ghost_even_far_away():
    watch = _watch()
    far = [Target(gap_m=150.0 - 0.2 * k, v_lead_mps=0.0, track_id="r2") for k in range(60)]
    assert not _vanishes_after(watch, far)


def test_a_renumbered_track_is_the_same_object():
    """The sensors renumber their tracks; a stopped lead seen for 20 s under changing ids is no
    young object when it drops out."""
    watch = _watch()
    lead = [
        Target(gap_m=4.3, v_lead_mps=0.0, lateral_m=0.05, track_id=f"f{k // 50}")
        for k in range(400)
    ]
    assert not _vanishes_after(watch, lead)


def test_at_stop_and_go_speed_no_target_is_taken_for_a_ghost():
    watch = _watch()
    car = [Target(gap_m=14.0, v_lead_mps=0.0, track_id="t") for _ in range(20)]
    for k, target in enumerate(car):
        watch.update(k * STEP_S, target, 0.0, 1.3)
    for k in range(20, 40):
        watch.update(k * STEP_S, None, 0.0, 1.3)
        assert not watch.ghost_vanished
