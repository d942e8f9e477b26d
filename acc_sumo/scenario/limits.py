"""Where the scenario file draws its lines, and why: limits, margins and reserved names.

Whatever would fail once SUMO runs, or hang, is refused at load; each constant below says where
that line is. The file models (:mod:`.road_users`, :mod:`.spec`) and the checks that need several
keys (:mod:`.cross_checks`) read them, and so does the traffic adapter that drives SUMO.
"""

from __future__ import annotations

START_MARGIN_M = 5.0  # m
"""Distance from the road start to the rearmost body at t = 0."""
ROAD_END_MARGIN_M = 1.0  # m
"""No front bumper (and no person) may start closer than this to the road end."""
SEED_MAX = 2**31 - 1
"""Largest accepted seed: SUMO's ``--seed`` is a signed 32-bit integer."""
EGO_ID = "ego"
"""SUMO id of the ego vehicle (``acc_sumo.traffic.sumo.EGO_ID``); no road user may take it."""
MAX_SPEED_MPS = 70.0  # m/s
"""Top speed of every SUMO vehicle type and lane (``maxSpeed`` in ``traffic/routes.py``,
``LANE_SPEED_LIMIT_MPS`` in ``traffic/road.py``): SUMO refuses a faster departure speed and
clips a faster commanded speed."""
MAX_PROFILE_DECEL_MPS2 = 10.0  # m/s^2
"""Hardest braking a speed profile may script: about 1 g, what tyres give on dry asphalt (SUMO
is told each vehicle's ``decel`` as its profile asks, ``vehicle_decel_mps2`` in
``traffic/routes.py``)."""
MAX_DURATION_S = 86400.0  # s
"""Longest run: 24 h of simulated time."""
MAX_CONTROL_STEPS = 1_000_000
"""Most control steps in a run (``duration_s / step_s``): the trace keeps one row of some kB per
step in memory, so a million steps are a few GB."""
MAX_ROAD_LENGTH_M = 100_000.0  # m
"""Longest road: 100 km, an hour at highway speed, far beyond any ACC manoeuvre."""
MAX_LANES = 10
"""Most lanes of the road: wider than any real carriageway; SUMO's sublane model keeps state
for every 0.4 m of road width."""
MAX_LANE_WIDTH_M = 10.0  # m
"""Widest lane: beyond any real lane (3-4 m), and SUMO models each lane in 0.4 m sublanes."""
MAX_PEDESTRIAN_SPEED_MPS = 10.0  # m/s
"""Fastest lateral walking speed: a sprint."""
PEDESTRIAN_ROADSIDE_M = 50.0  # m
"""How far beyond either road edge a person may be during the run: a crossing begins and ends
beside the road; no sensor looks farther to the side (the radar's widest cone reaches 42 m)."""
MAX_RADAR_SLOTS = 256
"""Most radar track slots: each cycle builds one record per slot (the ESR sends 64)."""
MAX_SENSOR_LATENCY_S = 1.0  # s
"""Longest sensor latency: frames wait this long in memory before delivery; data a second old
is of no use to an ACC."""
MAX_SENSOR_CYCLES_PER_STEP = 100
"""Most sensor cycles simulated per control step: a period mistyped a thousand times too short
(0.00005 for 0.05 s) would otherwise look like a hang."""
MAX_CLUTTER_POLES = 1000
"""Most roadside poles in radar range (``range_m / clutter_spacing_m``): every pole is a scene
object at every step."""

SUMO_ID_PATTERN = r"^[^\s|\\'\";,<>&]+$"
"""What SUMO accepts as a vehicle or person id: no white space and none of ``|\\'";,<>&``."""
