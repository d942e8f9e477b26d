"""Run profiles: ``paper`` (the laws as printed) and ``production`` (what a deployable ACC ships).

A profile is one name for the settings that separate the paper's controllers from a product: the
authority between upper and lower controller, the AEB, the set-speed cap in follow mode and the
cut-in anticipation horizon. The bench's fail-safes are in both. A run's profile is ``--profile``,
else the scenario's ``[safety] profile``, else :data:`DEFAULT_PROFILE`; the finer options
(``--authority``, ``--aeb``, ``--limit-to-set-speed``, ``[safety] authority`` and ``aeb``) then
override single settings of it (docs/decisions.md, "Profiles: production by default, paper
pinned").
"""

from __future__ import annotations

from dataclasses import dataclass

from acc_sumo.checks import require_non_negative, require_one_of
from acc_sumo.safety.authority import AUTHORITY_PROFILES
from acc_sumo.sensors.ideal import PRODUCTION_CUT_IN_HORIZON_S

PROFILES: tuple[str, ...] = ("paper", "production")
"""Profiles of ``--profile`` and ``[safety] profile``."""
DEFAULT_PROFILE = "production"
"""The profile of a run that neither the command line nor the scenario pins."""


@dataclass(frozen=True)
class Profile:
    """The settings one profile name stands for."""

    name: str
    """``paper`` or ``production`` (:data:`PROFILES`)."""
    authority: str
    """Authority between upper and lower controller (``acc_sumo.safety``): ``paper`` passes
    the demand on (Eq. 20 lives inside the MPC), ``production`` applies ISO 15622 limits."""
    aeb: bool
    """The staged AEB layer on."""
    limit_to_set_speed: bool
    """Never exceed the set speed in follow mode (``AccParams.limit_to_set_speed``)."""
    cut_in_horizon_s: float
    """Cut-in anticipation horizon (s, ``InPathParams.cut_in_horizon_s``): 0 is the paper's
    in-path rule (the body overlaps the corridor now)."""

    def __post_init__(self) -> None:
        require_one_of(self, "name", PROFILES)
        require_one_of(self, "authority", AUTHORITY_PROFILES)
        require_non_negative(self, "cut_in_horizon_s")


_SETTINGS: dict[str, Profile] = {
    "paper": Profile(
        name="paper", authority="paper", aeb=False, limit_to_set_speed=False, cut_in_horizon_s=0.0
    ),
    "production": Profile(
        name="production",
        authority="production",
        aeb=True,
        limit_to_set_speed=True,
        cut_in_horizon_s=PRODUCTION_CUT_IN_HORIZON_S,
    ),
}


def profile_settings(name: str) -> Profile:
    """The settings of the profile called ``name`` (one of :data:`PROFILES`)."""
    if name not in _SETTINGS:
        raise KeyError(f"unknown profile {name!r}; choose one of {', '.join(PROFILES)}")
    return _SETTINGS[name]
