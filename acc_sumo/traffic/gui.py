"""sumo-gui instead of headless SUMO: the options, and the view of a watched run (the ego
tracked, the fused target highlighted, screenshots at given times).

The calls go through the adapter's API object (TraCI, which has libsumo's API), so this module
imports no SUMO package of its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from acc_sumo.scenario.limits import EGO_ID
from acc_sumo.signals import Target, TrafficTruth
from acc_sumo.traffic.road import wheel_binary

VIEW = "View #0"
"""sumo-gui's one view."""
EGO_COLOUR = (255, 0, 0, 255)
"""sumo-gui highlight of the ego (red)."""
TARGET_COLOUR = (0, 200, 255, 255)
"""sumo-gui highlight of the fused target (cyan; the ego's is red)."""
TARGET_MATCH_RADIUS_M = 3.0
"""A fused target is "that road user" within this distance of its true gap and lateral offset."""


@dataclass(frozen=True)
class GuiOptions:
    """sumo-gui instead of headless SUMO (``acc-sumo run --gui``): the ego highlighted and
    tracked, the simulation paced to real time (``delay`` = one control period), and optional
    screenshots at given times, so a run can be watched or recorded without a person (on a
    headless machine under Xvfb)."""

    screenshots: tuple[tuple[float, Path], ...] = ()
    """``(time s, PNG path)`` pairs, in time order."""
    realtime: bool = True
    """Pace the GUI to real time; False runs as fast as it draws."""
    zoom: float = 800.0
    """sumo-gui zoom of the view that follows the ego (percent)."""

    def options(self, step_s: float) -> dict[str, str]:
        delay_ms = round(step_s * 1000) if self.realtime else 0
        return {
            "--start": "true",
            "--quit-on-end": "true",
            "--delay": str(delay_ms),
            "--window-size": "1280,600",
        }


def sumo_gui_binary() -> str:
    """``sumo-gui`` of the eclipse-sumo wheel, else ``sumo-gui`` on PATH."""
    candidate = wheel_binary("sumo-gui")
    return str(candidate) if candidate is not None and candidate.exists() else "sumo-gui"


class GuiView:
    """The sumo-gui view of one run, driven through ``api`` (TraCI)."""

    def __init__(self, api: Any, options: GuiOptions) -> None:
        self.api, self.options = api, options
        self._screenshots = list(options.screenshots)
        self._shown_target: str | None = None

    def watch_the_ego(self) -> None:
        """The ego highlighted in red, the view following it."""
        self.api.vehicle.highlight(EGO_ID, EGO_COLOUR)
        self.api.gui.trackVehicle(VIEW, EGO_ID)
        self.api.gui.setZoom(VIEW, self.options.zoom)

    def take_due_screenshots(self, t_s: float) -> None:
        """Ask sumo-gui for the screenshots due by ``t_s`` (written when it next draws)."""
        while self._screenshots and self._screenshots[0][0] <= t_s + 1e-9:
            _due, path = self._screenshots.pop(0)
            self.api.gui.setZoom(VIEW, self.options.zoom)
            self.api.gui.trackVehicle(VIEW, EGO_ID)
            self.api.gui.screenshot(VIEW, str(path), width=1280, height=480)

    def show_target(self, truth: TrafficTruth, target: Target | None) -> None:
        """Highlight the road user the fused ``target`` is (:func:`matching_user`) in
        :data:`TARGET_COLOUR`, when it changes; the previous one loses its highlight."""
        shown = matching_user(truth, target)
        if shown == self._shown_target:
            return
        if self._shown_target is not None:  # sumo-gui names a highlight "<id>_hl<n>"
            for polygon in self.api.polygon.getIDList():
                if polygon.startswith(f"{self._shown_target}_hl"):
                    self.api.polygon.remove(polygon)
        if shown is not None:
            self.api.vehicle.highlight(shown, TARGET_COLOUR)
        self._shown_target = shown


def matching_user(truth: TrafficTruth, target: Target | None) -> str | None:
    """Id of the road user nearest the ``target``'s gap and lateral offset, within
    :data:`TARGET_MATCH_RADIUS_M`."""
    if target is None:
        return None
    best, best_m = None, TARGET_MATCH_RADIUS_M
    for user in truth.vehicles:
        distance = math.hypot(user.gap_m - target.gap_m, user.lateral_m - target.lateral_m)
        if distance <= best_m:
            best, best_m = user.id, distance
    return best
