"""How a study reports its progress: a callable, or ``None`` for silence.

The closed loop (:func:`acc_sumo.simulation.run_scenario`) takes ``progress``: a callable told
each new simulated time, or ``None``. The studies (compare, paper, batch) take the same kind: a
:data:`Progress` callable told ``(done, total, label)`` once before the first unit of work
(``done = 0``) and after each finished unit (a run, a case), or ``None``. What to show is the
caller's business; :class:`ProgressBar` is the tqdm bar the command line shows.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

Progress = Callable[[int, int, str], None]
"""``progress(done, total, label)``: ``done`` of ``total`` units finished; ``label`` names the
last one (or holds running counts), empty before the first."""


class ProgressBar:
    """A tqdm bar on stderr as a :data:`Progress` callable; it closes itself when done.

    ``disable=None`` hides it when stderr is not a terminal (tqdm's rule).
    """

    def __init__(self, desc: str, unit: str = "run", disable: bool | None = None) -> None:
        self.desc = desc
        """Text before the bar (the study's name)."""
        self.unit = unit
        """What one unit of work is (``run``, ``case``)."""
        self.disable = disable
        """tqdm's ``disable``: True hides, False shows, None shows on a terminal only."""
        self._bar: Any = None

    def __call__(self, done: int, total: int, label: str = "") -> None:
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(
                total=total,
                desc=self.desc,
                unit=self.unit,
                file=sys.stderr,
                disable=self.disable,
                dynamic_ncols=True,
            )
        self._bar.total = total
        if label:
            self._bar.set_postfix_str(label, refresh=False)
        self._bar.update(done - self._bar.n)
        if done >= total:
            self.close()

    def close(self) -> None:
        """Close the bar (also when the study stopped before its end)."""
        if self._bar is not None:
            self._bar.close()
