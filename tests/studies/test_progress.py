"""A study's progress: a callable told (done, total, label), or None."""

from __future__ import annotations

from acc_sumo.studies.progress import ProgressBar


def test_progress_bar_follows_the_calls_and_closes_when_done():
    bar = ProgressBar("test", disable=False)
    bar(0, 3, "")
    bar(2, 3, "second")
    assert bar._bar.n == 2 and bar._bar.total == 3
    assert bar._bar.postfix == "second"
    bar(3, 3, "third")
    assert bar._bar.n == 3 and bar._bar.disable  # closed
