"""The choices that ``acc-sumo --help`` shows, written out.

Building the parser then imports none of the heavy modules (pandas, SciPy, libsumo, pydantic:
about 1 s, see docs/performance.md); each command imports what it runs. This module imports
nothing, and tests/cli/test_choices.py holds every tuple equal to the one its block defines.
"""

from __future__ import annotations

FOLLOW_LAWS: tuple[str, ...] = ("lqr", "constant", "dynamic")
"""``acc_sumo.controller.FOLLOW_LAWS``: the paper's follow-mode (FC) upper controllers."""
SUMO_PEERS: tuple[str, ...] = ("sumo-acc", "sumo-cacc", "sumo-idm", "sumo-eidm", "sumo-krauss")
"""``acc_sumo.controller.SUMO_PEERS``: SUMO's own car-following models driving the ego."""
CONTROLLERS: tuple[str, ...] = (*FOLLOW_LAWS, *SUMO_PEERS)
"""``acc_sumo.controller.CONTROLLERS``: our follow laws, then SUMO's own models."""
SOLVERS: tuple[str, ...] = ("osqp", "daqp")
"""``acc_sumo.controller.SOLVERS``: the QP back-ends."""
SENSORS: tuple[str, ...] = ("fusion", "ideal")
"""``acc_sumo.simulation.SENSORS``: the perceptions."""
SUMO_OUTPUTS: tuple[str, ...] = ("fcd", "tripinfo", "collisions")
"""``acc_sumo.traffic.options.SUMO_OUTPUTS``: SUMO's own outputs of ``--sumo-output``."""
AUTHORITY_PROFILES: tuple[str, ...] = ("paper", "production")
"""``acc_sumo.safety.AUTHORITY_PROFILES``: the profiles of ``--authority``."""
PROFILES: tuple[str, ...] = ("paper", "production")
"""``acc_sumo.simulation.PROFILES``: the run profiles of ``--profile``."""
