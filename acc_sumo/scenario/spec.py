"""The scenario file as typed models: every key, its unit, its default and its limits.

A scenario is data. These frozen models (pydantic v2 dataclasses) are the one description of the
file format: :mod:`acc_sumo.scenario.load` reads TOML into them and words every problem as one
:class:`ScenarioError` line, :mod:`acc_sumo.scenario.schema` writes the same models as a JSON
Schema for editors, and everything downstream reads the attributes and trusts them.

Format (all lengths in metres, speeds in m/s, times in seconds)::

    title = "Cut-in at 7 s"          # required
    duration_s = 20.0                # required, 0 < duration_s <= 24 h
    step_s = 0.05                    # optional, control period = SUMO step
    seed = 1                         # optional
    preset = "simulation"            # optional, one of PRESETS
    [road]                           # optional
    lanes = 2
    length_m = 3000.0
    lane_width_m = 3.5
    [ego]                            # required
    speed_mps = 15.0
    set_speed_mps = 25.0
    lane = 0                         # 0 = rightmost
    [[vehicles]]                     # zero or more
    id = "cutin"
    lane = 1
    gap_m = 30.0                     # ego front bumper -> this vehicle's rear bumper
    speed_mps = 15.0
    speed_profile = [[0.0, 15.0], [20.0, 15.0]]
    lane_changes = [{ at_s = 7.0, to_lane = 0, duration_s = 1.5 }]
    [[pedestrians]]                  # zero or more
    [sensors]                        # optional, [sensors.radar], [sensors.camera], [sensors.imu]
    [sumo]                           # optional: the user's own SUMO set-up instead of [road]
    config = "x.sumocfg"             # or net = "x.net.xml" + routes = ["x.rou.xml"]
    # with [sumo], [ego] takes route = [edge ids], depart_s, depart_lane, depart_pos_m

Validation is complete at load: whatever would fail once SUMO runs, or hang, is refused here
(the ``MAX_*`` limits below say where the line is and why). Each key is checked against its own
type and range first; the checks that need several keys run once every key is valid, in three
stages: lanes against ``[road]``, ids, step against duration, people's reach and sensor rates;
then the start positions; then a lone lead that would leave the road. Of several problems, the
loader reports the one written first in the file.
"""

from __future__ import annotations

import ast
import dataclasses
import difflib
import inspect
import itertools
import math
import re
import textwrap
import typing
from bisect import bisect_right
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Literal

import pydantic.dataclasses
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    Strict,
    TypeAdapter,
    create_model,
    field_validator,
    model_validator,
)
from pydantic.json_schema import SkipJsonSchema

from acc_sumo.controller.presets import PRESET_NAMES
from acc_sumo.faults.schedule import FAULT_KINDS, MAGNITUDE_KINDS
from acc_sumo.safety.authority import AUTHORITY_PROFILES
from acc_sumo.scenario.sumo_setup import NetworkFacts, SetupProblem, network_facts, resolve_files
from acc_sumo.sensors.settings import (
    WEATHER_FACTORS,
    CameraSettings,
    RadarSettings,
    SensorSettings,
)
from acc_sumo.signals import Timing, is_whole_multiple

__all__ = [
    "PRESETS",
    "EgoSpec",
    "LaneChange",
    "PedestrianSpec",
    "RoadSpec",
    "Scenario",
    "ScenarioError",
    "SumoSpec",
    "VehicleSpec",
]

PRESETS: tuple[str, ...] = PRESET_NAMES
"""Parameter sets a scenario can select (``acc_sumo.controller.presets.PRESETS``)."""

_TIMING = Timing()
"""The default control period and the plant sub-step (``acc_sumo.signals.Timing``)."""

START_MARGIN_M = 5.0  # m
"""Distance from the road start to the rearmost body at t = 0."""
ROAD_END_MARGIN_M = 1.0  # m
"""No front bumper (and no person) may start closer than this to the road end."""
SEED_MAX = 2**31 - 1
"""Largest accepted seed: SUMO's ``--seed`` is a signed 32-bit integer."""
EGO_ID = "ego"
"""SUMO id of the ego vehicle (``acc_sumo.traffic.sumo.EGO_ID``); no road user may take it."""
MAX_SPEED_MPS = 70.0  # m/s
"""Top speed of every SUMO vehicle type and lane (``maxSpeed`` in ``traffic/sumo.py``,
``LANE_SPEED_LIMIT_MPS`` in ``traffic/road.py``): SUMO refuses a faster departure speed and
clips a faster commanded speed."""
MAX_PROFILE_DECEL_MPS2 = 10.0  # m/s^2
"""Hardest braking a speed profile may script: about 1 g, what tyres give on dry asphalt
(``TRAFFIC_MAX_DECEL_MPS2`` in ``traffic/sumo.py``, which raises each vehicle's SUMO ``decel``
to what its profile asks)."""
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


class ScenarioError(Exception):
    """A scenario file that cannot be used, with the file, the dotted key and the reason.

    ``str(error)`` reads ``"<path>: <key>: <message>"``; the key part is left out for
    problems with the whole file, the path part when no file is involved.
    """

    def __init__(self, path: Path | None, key: str, message: str) -> None:
        super().__init__(path, key, message)
        self.path: Path | None = path
        """The scenario file, or None for data that did not come from a file."""
        self.key: str = key
        """Dotted key of the offending value, e.g. ``vehicles[1].lane``; "" for the whole file."""
        self.message: str = message
        """What is wrong, in plain words."""

    def __str__(self) -> str:
        parts = [str(self.path)] if self.path is not None else []
        if self.key:
            parts.append(self.key)
        parts.append(self.message)
        return ": ".join(parts)


# --------------------------------------------------------------------------------------------
# The vocabulary of file models (also used by the sweep file, ``acc_sumo.scenario.sweep_file``)

Loc = tuple[str | int, ...]
"""Where a value sits below the value being validated: keys and list indices."""


class Problem(ValueError):
    """Raised by a validator: one or more ``(loc, message)`` pairs, ``loc`` relative to the
    value the validator checks. The loader turns the first one in file order into the error."""

    def __init__(self, *items: tuple[Loc, str]) -> None:
        super().__init__("; ".join(message for _, message in items))
        self.items: tuple[tuple[Loc, str], ...] = items


class Say:
    """``Annotated[..., Say(...)]``: how the loader words an error of this value.

    ``noun`` names a key or a choice ("preset", "distribution"); ``why`` gives the reason of an
    upper bound; ``hint`` is added when a table was written where an array belongs; ``parts``
    gives ``(name, unit)`` of each item of a fixed-size array; keyword ``texts`` replace the
    message of one pydantic error type (``too_short=...``), with ``{got}`` the value in words
    and ``{input}`` the value itself.
    """

    def __init__(
        self,
        *,
        noun: str = "",
        why: str = "",
        hint: str = "",
        parts: tuple[tuple[str, str], ...] = (),
        **texts: str,
    ) -> None:
        self.noun, self.why, self.hint, self.parts, self.texts = noun, why, hint, parts, texts


MODEL_CONFIG = ConfigDict(extra="forbid", allow_inf_nan=False, use_attribute_docstrings=True)
"""Every file model: unknown keys refused, numbers finite, attribute docstrings as descriptions."""


def file_model(cls: type) -> Any:
    """Decorator: ``cls`` as a frozen pydantic dataclass with :data:`MODEL_CONFIG`."""
    return pydantic.dataclasses.dataclass(frozen=True, config=MODEL_CONFIG)(cls)


def _drop_default(schema: dict[str, Any]) -> None:
    schema.pop("default", None)


def absent() -> Any:
    """Default of a key that may be left out and is then None (no ``null`` in the schema)."""
    return Field(default=None, json_schema_extra=_drop_default)


Number = Annotated[float, Strict()]
"""A finite number; an integer is read as a float, a string or boolean is refused."""
Positive = Annotated[float, Strict(), Field(gt=0)]
NonNegative = Annotated[float, Strict(), Field(ge=0)]
Whole = Annotated[int, Strict()]
"""An integer; ``2.0`` is refused."""
Text = Annotated[str, Strict(), Field(pattern=r"\S")]
"""A string with at least one visible character."""
Seed = Annotated[
    int,
    Strict(),
    Field(ge=0, le=SEED_MAX),
    Say(
        greater_than_equal=f"must be between 0 and {SEED_MAX}, got {{input}}",
        less_than_equal=f"must be between 0 and {SEED_MAX}, got {{input}}",
    ),
]
"""A random seed SUMO accepts."""
SumoId = Annotated[
    str,
    Strict(),
    Field(pattern=SUMO_ID_PATTERN),
    Say(
        string_pattern_mismatch="'{input}' is not an id SUMO accepts: no spaces and none of "
        "| \\ ' \" ; , < > &"
    ),
]
Lane = Annotated[
    int,
    Strict(),
    Field(ge=0),
    Say(greater_than_equal="lane {input} does not exist: lanes are numbered from 0, the rightmost"),
]
"""A lane index, 0 = rightmost; checked against ``road.lanes`` once the road is known."""
_SPEED_WHY = "the top speed of SUMO's vehicle types"
Speed = Annotated[float, Strict(), Field(ge=0, le=MAX_SPEED_MPS), Say(why=_SPEED_WHY)]
"""A speed SUMO can drive (m/s)."""
Length = Annotated[float, Strict(), Field(gt=0)]
_PAIR = "expected a [time_s, speed_mps] pair, got {got}"
ProfilePoint = Annotated[
    tuple[NonNegative, Speed],
    Say(parts=(("time", "s"), ("speed", "m/s")), tuple_type=_PAIR, too_short=_PAIR, too_long=_PAIR),
]
_LOW_HIGH = "expected a [low, high] pair of numbers, got {got}"
LowHigh = Annotated[
    tuple[Number, Number], Say(tuple_type=_LOW_HIGH, too_short=_LOW_HIGH, too_long=_LOW_HIGH)
]


def _fmt(x: float) -> str:
    """A number as a person would write it: 7.5, 3000, 0.05."""
    return f"{x:g}"


# --------------------------------------------------------------------------------------------
# The road users


@file_model
class RoadSpec:
    """A straight multi-lane road, lane 0 being the rightmost."""

    lanes: Annotated[
        int,
        Strict(),
        Field(ge=1, le=MAX_LANES),
        Say(greater_than_equal="the road needs at least 1 lane, got {input}"),
    ] = 2
    """Number of lanes (-)."""
    length_m: Annotated[float, Strict(), Field(gt=0, le=MAX_ROAD_LENGTH_M), Say(why="100 km")] = (
        3000.0
    )
    """Road length (m)."""
    lane_width_m: Annotated[float, Strict(), Field(gt=0, le=MAX_LANE_WIDTH_M)] = 3.5
    """Width of every lane (m)."""


@file_model
class EgoSpec:
    """The ACC-equipped vehicle, driven by our plant, not by SUMO."""

    speed_mps: Speed
    """Initial speed v_h(0) (m/s)."""
    set_speed_mps: Annotated[float, Strict(), Field(gt=0, le=MAX_SPEED_MPS), Say(why=_SPEED_WHY)]
    """Driver's set speed v_set for speed-control mode (m/s)."""
    lane: Lane = 0
    """Lane the ego drives in, 0 = rightmost (-)."""
    length_m: Length = 2.5
    """Body length (m); the paper's 250 kg platform is small."""
    width_m: Length = 1.4
    """Body width (m)."""
    route: tuple[SumoId, ...] = ()
    """Edges the ego drives in a bring-your-own SUMO set-up (``[sumo]`` only), in order."""
    depart_s: NonNegative = 0.0
    """SUMO time at which the ego joins a ``[sumo]`` set-up (s); SUMO runs from its begin
    until then, and scenario time t = 0 is the instant the ego is in place."""
    depart_lane: Lane = 0
    """Lane of the first route edge the ego starts in (``[sumo]`` only; 0 = rightmost)."""
    depart_pos_m: NonNegative = 0.0
    """Front-bumper position on the first route edge at the start (``[sumo]`` only, m)."""
    sumo_model: Annotated[
        dict[Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")], Number],
        Say(noun="SUMO vType attribute"),
    ] = Field(default_factory=dict)
    """Attributes of the ego's SUMO vehicle type when SUMO drives it (``--controller sumo-acc``
    and the other SUMO peers), e.g. ``{ tau = 1.2, accel = 2.0, decel = 4.5 }``; SUMO's
    defaults for the rest. Unused by the paper's controllers."""


@file_model
class LaneChange:
    """A scripted lane change of a traffic vehicle."""

    at_s: NonNegative
    """Simulation time at which the lane change starts (s)."""
    to_lane: Lane
    """Target lane index, 0 = rightmost (-)."""
    duration_s: Positive
    """Time the manoeuvre takes (s)."""


def _constant_profile(data: dict[str, Any]) -> tuple[tuple[float, float], ...]:
    return ((0.0, data["speed_mps"]),)


@file_model
class VehicleSpec:
    """A SUMO traffic vehicle with a scripted speed profile and lane changes."""

    id: SumoId
    """SUMO vehicle id, unique among the road users and never "ego"."""
    lane: Lane
    """Initial lane, 0 = rightmost (-)."""
    gap_m: Number
    """Initial gap, ego front bumper to this vehicle's rear bumper (m); negative: behind the ego."""
    speed_mps: Speed
    """Initial speed (m/s)."""
    speed_profile: Annotated[
        tuple[ProfilePoint, ...],
        Field(min_length=1),
        Say(
            too_short="needs at least one [time_s, speed_mps] point "
            "(leave it out for a constant speed)"
        ),
    ] = Field(default_factory=_constant_profile)
    """Breakpoints [time s, speed m/s], linear in between, first/last value held outside;
    left out: the initial speed, held."""
    lane_changes: tuple[LaneChange, ...] = ()
    """Scripted lane changes in time order."""
    length_m: Length = 4.5
    """Body length (m)."""
    width_m: Length = 1.8
    """Body width (m)."""

    @field_validator("speed_profile")
    @classmethod
    def _times_increase(cls, profile: tuple[tuple[float, float], ...]) -> Any:
        for i in range(1, len(profile)):
            t, previous = profile[i][0], profile[i - 1][0]
            if t <= previous:
                raise Problem(
                    (
                        (i,),
                        f"times must strictly increase: {_fmt(t)} s is not after "
                        f"the previous point's {_fmt(previous)} s",
                    )
                )
        return profile

    @field_validator("speed_profile")
    @classmethod
    def _brakes_within_grip(cls, profile: tuple[tuple[float, float], ...]) -> Any:
        for i, ((t0, v0), (t1, v1)) in enumerate(itertools.pairwise(profile), start=1):
            if t1 > t0 and (v0 - v1) / (t1 - t0) > MAX_PROFILE_DECEL_MPS2:
                decel = (v0 - v1) / (t1 - t0)
                raise Problem(
                    (
                        (i,),
                        f"asks for {decel:.3g} m/s^2 of braking ({_fmt(v0)} to {_fmt(v1)} m/s "
                        f"from {_fmt(t0)} s to {_fmt(t1)} s); at most "
                        f"{_fmt(MAX_PROFILE_DECEL_MPS2)} m/s^2 (about 1 g, the grip of tyres "
                        "on dry asphalt)",
                    )
                )
        return profile

    @field_validator("lane_changes")
    @classmethod
    def _in_time_order(cls, changes: tuple[LaneChange, ...]) -> Any:
        for i in range(1, len(changes)):
            at, previous = changes[i].at_s, changes[i - 1].at_s
            if at <= previous:
                raise Problem(
                    (
                        (i, "at_s"),
                        f"lane changes must be in time order: {_fmt(at)} s is not after "
                        f"the previous lane change at {_fmt(previous)} s",
                    )
                )
        return changes

    @model_validator(mode="after")
    def _changes_lane(self) -> VehicleSpec:
        lane = self.lane
        for i, change in enumerate(self.lane_changes):
            if change.to_lane == lane:
                raise Problem(
                    (
                        ("lane_changes", i, "to_lane"),
                        f"the vehicle is already in lane {lane} at {_fmt(change.at_s)} s; "
                        "to_lane must be a different lane",
                    )
                )
            lane = change.to_lane
        return self

    def speed_at(self, t_s: float) -> float:
        """Commanded speed (m/s) at time ``t_s`` (s), with ``numpy.interp`` semantics."""
        times = [t for t, _ in self.speed_profile]
        speeds = [v for _, v in self.speed_profile]
        if t_s <= times[0]:
            return float(speeds[0])
        if t_s >= times[-1]:
            return float(speeds[-1])
        i = bisect_right(times, t_s)  # times[i - 1] <= t_s < times[i]
        t0, t1, v0, v1 = times[i - 1], times[i], speeds[i - 1], speeds[i]
        return float(v0 + (v1 - v0) * (t_s - t0) / (t1 - t0))

    def distance_at(self, t_s: float) -> float:
        """Distance the speed profile covers from 0 to ``t_s`` (m): the integral of
        :meth:`speed_at`, exact for the piecewise-linear profile (SUMO may lag behind it)."""
        if t_s <= 0.0:
            return 0.0
        knots = [0.0, *(t for t, _ in self.speed_profile if 0.0 < t < t_s), t_s]
        return sum(
            (b - a) * (self.speed_at(a) + self.speed_at(b)) / 2.0
            for a, b in itertools.pairwise(knots)
        )


@file_model
class PedestrianSpec:
    """A person crossing the road, moved laterally through SUMO (paper Fig. 10-11)."""

    id: SumoId
    """SUMO person id, unique among the road users and never "ego"."""
    gap_m: Positive
    """Longitudinal distance from the ego front bumper at t = 0 to the person (m)."""
    lateral_m: Number
    """Initial lateral offset from the ego's lane centre (m), positive left."""
    speed_mps: Annotated[
        float,
        Strict(),
        Field(ge=-MAX_PEDESTRIAN_SPEED_MPS, le=MAX_PEDESTRIAN_SPEED_MPS),
        Say(why="a sprint"),
    ]
    """Lateral walking speed (m/s): positive walks to the left, negative to the right."""
    start_s: NonNegative = 0.0
    """Time the person starts to walk (s); before it they stand still."""
    width_m: Length = 0.5
    """Body width (m)."""

    def lateral_at(self, t_s: float) -> float:
        """Lateral offset from the ego's lane centre at time ``t_s`` (m)."""
        return self.lateral_m + self.speed_mps * max(0.0, t_s - self.start_s)


# --------------------------------------------------------------------------------------------
# Sensor settings: the frozen dataclasses of ``acc_sumo.sensors.settings``, read through models


class FromModel:
    """Metadata of :func:`from_model`: the frozen dataclass ``target`` read through the
    pydantic ``model`` (the loader follows it to word errors inside the table)."""

    def __init__(self, target: type, model: type[BaseModel]) -> None:
        self.target = target
        self.model = model
        self.adapter: TypeAdapter[BaseModel] = TypeAdapter(model)

    def build(self, value: Any) -> Any:
        """``value`` (a table) read with the model, then built into the dataclass; an instance
        of the dataclass is taken as it is."""
        if isinstance(value, self.target):
            return value
        fields = dict(self.adapter.validate_python(value))
        try:
            return self.target(**fields)
        except ValueError as error:
            raise self.problem(error) from None

    def problem(self, error: ValueError) -> Problem:
        """``"RadarSettings.fov_deg must be ..."`` (``acc_sumo.checks``) -> ``fov_deg``."""
        text = str(error)
        match = re.fullmatch(r"(\w+)\.(\w+) (.*)", text, flags=re.DOTALL)
        names = {f.name for f in dataclasses.fields(self.target)}
        if match and match.group(1) == self.target.__name__ and match.group(2) in names:
            return Problem(((match.group(2),), match.group(3)))
        return Problem(((), text))


def from_model(target: type, model: type[BaseModel]) -> Any:
    """``Annotated`` type of a frozen settings dataclass read from a table through ``model``;
    the dataclass's ``__post_init__`` makes the final checks, and its ValueError is reported
    under the field it names. The JSON Schema is the model's."""
    marker = FromModel(target, model)
    return Annotated[target, marker, PlainValidator(marker.build, json_schema_input_type=model)]


_LATENCY = Annotated[
    float, Strict(), Field(le=MAX_SENSOR_LATENCY_S), Say(why="frames wait in memory this long")
]
_SETTINGS_FIELDS: dict[tuple[type, str], Any] = {
    (RadarSettings, "slots"): Annotated[
        int, Strict(), Field(le=MAX_RADAR_SLOTS), Say(why="one record per slot and cycle")
    ],
    (RadarSettings, "latency_s"): _LATENCY,
    (CameraSettings, "latency_s"): _LATENCY,
    (SensorSettings, "weather"): Annotated[Literal[tuple(WEATHER_FACTORS)], Say(noun="weather")],
}
"""Where the file is stricter than the dataclass: the limits above, and the weather names."""


def _attribute_docs(cls: type) -> dict[str, str]:
    """The docstring written under each field of ``cls`` (empty if the source is missing)."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError):
        return {}
    body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
    docs = {}
    for node, after in itertools.pairwise(body):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[node.target.id] = inspect.cleandoc(after.value.value)
    return docs


def _toml_type(hint: Any) -> Any:
    """The file-model type of a settings field typed ``hint``."""
    if dataclasses.is_dataclass(hint):
        return from_model(hint, settings_model(hint))
    simple = {float: Number, int: Whole, str: Text, bool: Annotated[bool, Strict()]}
    if hint in simple:
        return simple[hint]
    if hint == tuple[float, float]:
        return LowHigh
    raise TypeError(f"no scenario-file type for settings fields of type {hint!r}")


def settings_model(cls: type) -> type[BaseModel]:
    """The pydantic model of the frozen settings dataclass ``cls``: the same fields, defaults
    and docstrings (the dataclass stays their one home), file types, and the file's limits."""
    hints = typing.get_type_hints(cls)
    docs = _attribute_docs(cls)
    fields: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        annotation = _SETTINGS_FIELDS.get((cls, f.name)) or _toml_type(hints[f.name])
        if f.default is not dataclasses.MISSING:
            default = Field(default=f.default, description=docs.get(f.name))
        else:
            default = Field(default_factory=f.default_factory, description=docs.get(f.name))
        fields[f.name] = (annotation, default)
    config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)
    return create_model(
        cls.__name__, __config__=config, __doc__=inspect.getdoc(cls), __module__=__name__, **fields
    )


Sensors = from_model(SensorSettings, settings_model(SensorSettings))


# --------------------------------------------------------------------------------------------
# The scenario


def _whole_substeps(step_s: float) -> float:
    substep = _TIMING.plant_substep_s
    if not is_whole_multiple(step_s, substep):
        raise ValueError(
            f"must be a whole multiple of the plant sub-step {_fmt(substep)} s "
            f"(the plant integrates in whole sub-steps), got {_fmt(step_s)} s"
        )
    return step_s


CAR_FOLLOW_MODELS = ("Krauss", "IDM", "EIDM", "ACC", "CACC", "W99", "Wiedemann", "KraussPS")
"""SUMO car-following models a ``[[flows]]`` table may name."""


@file_model
class FlowSpec:
    """Background traffic (``[[flows]]``): SUMO inserts it at the road start and drives it with
    its own models (car following, and lane changes when ``lane_change``), seeded by ``seed``."""

    id: SumoId
    """Flow id; its vehicles are named ``<id>.<n>`` by SUMO."""
    lanes: Annotated[tuple[Lane, ...], Field(min_length=1)]
    """Lanes it enters on (one SUMO flow per lane, each at the given rate)."""
    vehicles_per_hour: Annotated[float, Strict(), Field(gt=0, le=3600)]
    """Insertion rate per lane (veh/h; at most one a second)."""
    speed_mps: Speed
    """Mean desired speed (m/s)."""
    speed_dev: Annotated[float, Strict(), Field(ge=0, le=0.5)] = 0.1
    """Relative standard deviation of the desired speed between vehicles (-)."""
    car_follow_model: Annotated[Literal[CAR_FOLLOW_MODELS], Say(noun="car-following model")] = (
        "Krauss"
    )
    """SUMO car-following model of its vehicles (SUMO's default parameters)."""
    lane_change: Annotated[bool, Strict()] = True
    """SUMO's lane-change model decides (so cut-ins happen naturally); false keeps lanes."""
    begin_s: NonNegative = 0.0
    """First insertion time (s)."""
    end_s: Positive | None = absent()
    """Last insertion time (s); default: the scenario's end."""
    length_m: Length = 4.5
    """Body length of its vehicles (m)."""
    width_m: Length = 1.8
    """Body width of its vehicles (m)."""


RESERVED_SUMO_OPTIONS = {
    "--step-length": "write step_s (the control period is SUMO's step)",
    "--seed": "write seed",
    "-c": "write [sumo] config",
    "--configuration-file": "write [sumo] config",
    "-n": "write [sumo] net",
    "--net-file": "write [sumo] net",
    "-r": "write [sumo] routes",
    "--route-files": "write [sumo] routes",
    "--error-log": "SUMO's warnings are written to sumo.log in the run's folder",
}
"""SUMO options ``[sumo] options`` may not give: acc-sumo sets them from other keys."""


@file_model
class SumoSpec:
    """Bring your own SUMO set-up (``[sumo]``): a ``.sumocfg``, or a network and route files,
    paths relative to the scenario file. The traffic is the set-up's own; the ego joins it on
    ``[ego] route``. Excludes ``[road]``, ``[[vehicles]]``, ``[[flows]]`` and
    ``[[pedestrians]]`` (those script the generated highway)."""

    config: Text | None = absent()
    """A SUMO configuration (``.sumocfg``): its ``net-file`` and ``route-files`` are used."""
    net: Text | None = absent()
    """A network (``.net.xml``) when no ``config`` is given."""
    routes: tuple[Text, ...] = ()
    """Route files (vehicles, flows, persons), after the config's if there is one."""
    options: tuple[Annotated[str, Strict()], ...] = ()
    """Extra SUMO command-line options, e.g. ``["--time-to-teleport", "300"]``; an option
    given here replaces ours of the same name."""

    @model_validator(mode="after")
    def _one_network(self) -> SumoSpec:
        if (self.config is None) == (self.net is None):
            raise Problem(((), "give either config (a .sumocfg) or net (a .net.xml), not both"))
        for i, option in enumerate(self.options):
            use = RESERVED_SUMO_OPTIONS.get(option.split("=", 1)[0])
            if use is not None:
                raise Problem((("options", i), f"{option} is set by acc-sumo: {use}"))
        return self


@file_model
class FaultSpec:
    """One injected fault (``[[faults]]``): what the ACC receives goes wrong, SUMO does not."""

    kind: Annotated[Literal[FAULT_KINDS], Say(noun="fault kind")]
    """What fails (``acc_sumo.faults``): a sensor blackout, frozen sensor, radar range bias,
    latency spike, QP failure, NaN host state, vanished target or ghost target."""
    start_s: NonNegative
    """When the fault begins (s)."""
    duration_s: Positive
    """How long it lasts (s)."""
    magnitude: Number | None = absent()
    """Only for the kinds that have one: the radar bias (m), the extra latency (s, up to 1),
    the ghost's distance ahead (m, default 40)."""

    @model_validator(mode="after")
    def _magnitude_fits_the_kind(self) -> FaultSpec:
        what = MAGNITUDE_KINDS.get(self.kind)
        if what is None and self.magnitude is not None:
            raise Problem((("magnitude",), f"a {self.kind} fault takes no magnitude"))
        if self.kind in ("radar_bias", "latency_spike") and self.magnitude is None:
            raise Problem((("magnitude",), f"a {self.kind} fault needs one: the {what}"))
        if self.kind == "latency_spike" and not 0.0 < self.magnitude <= 1.0:
            raise Problem((("magnitude",), f"must be in (0, 1] s, got {_fmt(self.magnitude)} s"))
        if self.kind == "ghost_target" and self.magnitude is not None and self.magnitude <= 0.0:
            raise Problem((("magnitude",), f"must be ahead (> 0 m), got {_fmt(self.magnitude)} m"))
        return self


@file_model
class SafetySpec:
    """Production behaviour of the run (``[safety]``; not in the paper, off by default)."""

    authority: Annotated[Literal[AUTHORITY_PROFILES], Say(noun="authority profile")] | None = (
        absent()
    )
    """Authority profile between upper and lower controller: ``paper`` (pass the demand on,
    count it against Eq. 20) or ``production`` (ISO 15622-style limits); default: the
    preset's (``paper``)."""
    aeb: Annotated[bool, Strict()] = False
    """Add the staged AEB layer (FCW, partial and full braking by time to collision)."""


@file_model
class Criteria:
    """Pass criteria of a maneuver (``[criteria]``), judged by ``acc-sumo check`` on the run's
    metrics; a criterion left out is not judged."""

    protocol: Text
    """The public protocol and test the maneuver follows, e.g. "Euro NCAP AEB C2C, CCRs"."""
    no_collision: Annotated[bool, Strict()] = True
    """The ego must not touch any road user (``collision``)."""
    min_gap_m: Annotated[float, Strict(), Field(ge=0)] | None = absent()
    """Smallest allowed gap to the true in-path target (m, ``min_gap_m``)."""
    min_ttc_s: Annotated[float, Strict(), Field(ge=0)] | None = absent()
    """Smallest allowed time to collision (s, ``min_ttc_s``)."""
    final_speed_mps: LowHigh | None = absent()
    """[low, high] band of the ego's final speed (m/s, ``final_speed_mps``)."""
    min_accel_mps2: Number | None = absent()
    """Hardest allowed deceleration, a negative number (m/s^2, ``max_decel_mps2``)."""
    max_accel_mps2: Number | None = absent()
    """Largest allowed acceleration (m/s^2, ``max_accel_mps2``)."""
    max_abs_jerk_mps3: Annotated[float, Strict(), Field(gt=0)] | None = absent()
    """Largest allowed |jerk| of the ego (m/s^3, ``max_abs_jerk_mps3``)."""


@file_model
class Scenario:
    """One validated test scenario: road, ego vehicle and scripted traffic."""

    title: Text
    """Human-readable title, used in reports and figures."""
    duration_s: Annotated[float, Strict(), Field(gt=0, le=MAX_DURATION_S), Say(why="24 h")]
    """Simulated time (s)."""
    ego: EgoSpec
    """The ACC vehicle."""
    step_s: Annotated[float, Strict(), Field(gt=0), pydantic.AfterValidator(_whole_substeps)] = (
        _TIMING.step_s
    )
    """Control period, equal to the SUMO step (s); a whole multiple of the plant sub-step."""
    seed: Seed = 1
    """Random seed for sensor noise and SUMO (-)."""
    preset: Annotated[Literal[PRESET_NAMES], Say(noun="preset")] = "simulation"
    """Parameter set, one of PRESETS."""
    road: RoadSpec = Field(default_factory=RoadSpec)
    """The road."""
    vehicles: Annotated[
        tuple[VehicleSpec, ...], Say(hint=" (write [[vehicles]], not [vehicles])")
    ] = ()
    """SUMO traffic vehicles."""
    pedestrians: Annotated[
        tuple[PedestrianSpec, ...], Say(hint=" (write [[pedestrians]], not [pedestrians])")
    ] = ()
    """People crossing the road."""
    sensors: Sensors = Field(default_factory=SensorSettings)
    """Radar, camera and weather settings (``[sensors]``; the default profile if absent)."""
    flows: Annotated[tuple[FlowSpec, ...], Say(hint=" (write [[flows]], not [flows])")] = ()
    """Background traffic driven by SUMO (``[[flows]]``)."""
    faults: Annotated[tuple[FaultSpec, ...], Say(hint=" (write [[faults]], not [faults])")] = ()
    """Injected faults (``[[faults]]``)."""
    safety: SafetySpec = Field(default_factory=SafetySpec)
    """Authority profile and AEB (``[safety]``)."""
    criteria: Criteria | None = absent()
    """Pass criteria of a maneuver (``[criteria]``, for ``acc-sumo check``); None if absent."""
    sumo: SumoSpec | None = absent()
    """Bring your own SUMO set-up (``[sumo]``) instead of the generated highway; None if
    absent."""
    source: SkipJsonSchema[Path | None] = None
    """File the scenario was loaded from, None if built in code (not a key of the file)."""

    @model_validator(mode="wrap")
    @classmethod
    def _check_together(cls, data: Any, handler: Any) -> Scenario:
        """The checks that need several keys, once each key is valid (module docstring)."""
        scenario = handler(data)
        step_given = _given(data, "step_s", position=3)
        stages: list[Callable[[], list[tuple[Loc, str]]]] = [
            lambda: _sumo_problems(scenario, _given(data, "road", position=6)),
            lambda: _setting_problems(scenario, step_given),
            lambda: _start_problems(scenario),
            lambda: _lone_lead_problems(scenario),
            lambda: _lane_change_problems(scenario),
        ]
        for stage in stages:
            items = stage()
            if items:
                raise Problem(*items)
        return scenario

    @property
    def ego_start_m(self) -> float:
        """Ego front-bumper position along the road at t = 0 (m).

        Far enough in that the ego's rear, and every vehicle behind it, start at least
        START_MARGIN_M after the road start.
        """
        if self.sumo is not None:
            return self.ego.depart_pos_m
        behind_m = min((v.gap_m for v in self.vehicles if v.gap_m < 0.0), default=0.0)
        return max(self.ego.length_m + START_MARGIN_M, START_MARGIN_M - behind_m)

    def vehicle_start_front_m(self, v: VehicleSpec) -> float:
        """Front-bumper position of ``v`` along the road at t = 0 (m), SUMO's departPos."""
        return self.ego_start_m + v.gap_m + v.length_m

    def road_edges_m(self) -> tuple[float, float]:
        """Right and left road edge, lateral offsets from the ego's lane centre (m)."""
        width = self.road.lane_width_m
        right = -(self.ego.lane + 0.5) * width
        return right, right + self.road.lanes * width


def _given(data: Any, name: str, position: int) -> bool:
    """Whether ``name`` was written: a key of the table, or a constructor argument (pydantic
    hands a constructor call over as ``ArgsKwargs``, with ``args`` and ``kwargs``)."""
    if isinstance(data, dict):
        return name in data
    return (
        name in (getattr(data, "kwargs", None) or {}) or len(getattr(data, "args", ())) > position
    )


# --------------------------------------------------------------------------------------------
# Checks that need several keys


_BYO_ONLY = ("route", "depart_s", "depart_lane", "depart_pos_m")
"""``[ego]`` keys of a bring-your-own set-up."""
_GENERATED_ONLY = ("vehicles", "flows", "pedestrians")
"""Tables that script the generated highway, refused with ``[sumo]``."""


def _sumo_problems(sc: Scenario, road_given: bool) -> list[tuple[Loc, str]]:
    """``[sumo]`` excludes the generated highway's tables; its files exist; the ego's route
    is a path of the network and its start lies on the first edge."""
    defaults = EgoSpec(speed_mps=0.0, set_speed_mps=1.0)
    if sc.sumo is None:
        return [
            (("ego", key), "is used only with a [sumo] set-up")
            for key in _BYO_ONLY
            if getattr(sc.ego, key) != getattr(defaults, key)
        ]
    items: list[tuple[Loc, str]] = [
        ((table,), "cannot be used with [sumo]: the traffic comes from the SUMO set-up")
        for table in _GENERATED_ONLY
        if getattr(sc, table)
    ]
    if road_given:
        items.append((("road",), "cannot be used with [sumo]: the network is the set-up's"))
    if sc.ego.lane != defaults.lane:
        items.append((("ego", "lane"), "with [sumo], write depart_lane (on the first edge)"))
    base = sc.source.parent if sc.source is not None else Path.cwd()
    try:
        files = resolve_files(base, sc.sumo.config, sc.sumo.net, sc.sumo.routes)
        facts = network_facts(files.net)
    except SetupProblem as problem:
        return [*items, (("sumo", *problem.key), str(problem))]
    return items + _route_problems(sc.ego, facts, files.net.name)


def _route_problems(ego: EgoSpec, facts: NetworkFacts, net_name: str) -> list[tuple[Loc, str]]:
    if not ego.route:
        return [(("ego", "route"), "a [sumo] set-up needs the ego's route: its edge ids")]
    for i, edge in enumerate(ego.route):
        if edge not in facts.lanes:
            close = difflib.get_close_matches(edge, list(facts.lanes), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            return [(("ego", "route", i), f"edge '{edge}' is not in {net_name}{hint}")]
        if i and edge not in facts.successors.get(ego.route[i - 1], frozenset()):
            message = f"no connection from edge '{ego.route[i - 1]}' to '{edge}' in {net_name}"
            return [(("ego", "route", i), message)]
    first = ego.route[0]
    if ego.depart_lane >= facts.lanes[first]:
        return [(("ego", "depart_lane"), f"edge '{first}' has {facts.lanes[first]} lane(s)")]
    if ego.depart_pos_m > facts.length_m[first]:
        length = _fmt(facts.length_m[first])
        return [(("ego", "depart_pos_m"), f"edge '{first}' is {length} m long")]
    return []


def _setting_problems(sc: Scenario, step_given: bool) -> list[tuple[Loc, str]]:
    """Step against duration, lanes against the road, ids, people's reach, sensor rates."""
    items: list[tuple[Loc, str]] = []
    if sc.step_s > sc.duration_s:
        if step_given:
            message = f"must not exceed duration_s ({_fmt(sc.duration_s)} s), got {_fmt(sc.step_s)}"
            items.append((("step_s",), message + " s"))
        else:
            message = f"must be at least step_s (default {_fmt(sc.step_s)} s)"
            items.append((("duration_s",), f"{message}, got {_fmt(sc.duration_s)} s"))
    elif sc.duration_s / sc.step_s > MAX_CONTROL_STEPS:
        items.append(
            (
                ("duration_s",),
                f"{_fmt(sc.duration_s)} s at step_s = {_fmt(sc.step_s)} s is "
                f"{round(sc.duration_s / sc.step_s)} control steps, more than the "
                f"{MAX_CONTROL_STEPS} a run may have (each keeps a trace row in memory): "
                "shorten the run or lengthen step_s",
            )
        )
    return items + _lane_problems(sc) + _id_problems(sc) + _reach_problems(sc) + _rate_problems(sc)


def _lanes_text(lanes: int) -> str:
    if lanes == 1:
        return "the road has 1 lane (0)"
    return f"the road has {lanes} lanes (0..{lanes - 1})"


def _lane_problems(sc: Scenario) -> list[tuple[Loc, str]]:
    lanes = sc.road.lanes
    used: list[tuple[Loc, int]] = [(("ego", "lane"), sc.ego.lane)]
    for i, v in enumerate(sc.vehicles):
        used.append((("vehicles", i, "lane"), v.lane))
        used += [
            (("vehicles", i, "lane_changes", j, "to_lane"), change.to_lane)
            for j, change in enumerate(v.lane_changes)
        ]
    for i, flow in enumerate(sc.flows):
        used += [(("flows", i, "lanes", j), lane) for j, lane in enumerate(flow.lanes)]
    return [
        (loc, f"lane {lane} does not exist: {_lanes_text(lanes)}")
        for loc, lane in used
        if lane >= lanes
    ]


def _id_problems(sc: Scenario) -> list[tuple[Loc, str]]:
    """Ids are unique among vehicles and people together, and none is the ego's."""
    users = [("vehicles", i, v.id, "vehicle") for i, v in enumerate(sc.vehicles)]
    users += [("pedestrians", i, p.id, "pedestrian") for i, p in enumerate(sc.pedestrians)]
    users += [("flows", i, f.id, "flow") for i, f in enumerate(sc.flows)]
    seen: dict[str, str] = {}
    items: list[tuple[Loc, str]] = []
    for table, i, uid, kind in users:
        loc = (table, i, "id")
        if uid == EGO_ID:
            items.append((loc, f"'{EGO_ID}' is reserved for the ego vehicle; choose another id"))
        elif uid in seen:
            items.append((loc, f"duplicate {kind} id '{uid}' (already used by {seen[uid]})"))
        else:
            seen[uid] = f"{table}[{i}]"
    return items


def _reach_problems(sc: Scenario) -> list[tuple[Loc, str]]:
    """Every person stays beside the road, within PEDESTRIAN_ROADSIDE_M of its edges."""
    right, left = sc.road_edges_m()
    low, high = right - PEDESTRIAN_ROADSIDE_M, left + PEDESTRIAN_ROADSIDE_M
    allowed = (
        f"the road spans {_fmt(right)}..{_fmt(left)} m from the ego's lane centre, and a person "
        f"may be at most {_fmt(PEDESTRIAN_ROADSIDE_M)} m beyond its edges "
        f"({_fmt(low)}..{_fmt(high)} m)"
    )
    items: list[tuple[Loc, str]] = []
    for i, p in enumerate(sc.pedestrians):
        end = p.lateral_at(sc.duration_s)
        if not low <= p.lateral_m <= high:
            items.append((("pedestrians", i, "lateral_m"), f"starts too far out: {allowed}"))
        elif not low <= end <= high:
            message = (
                f"walking at {_fmt(p.speed_mps)} m/s from {_fmt(p.start_s)} s, the person is "
                f"{_fmt(end)} m to the side at the end of the run ({_fmt(sc.duration_s)} s), "
                f"but {allowed}: walk slower, start later or shorten duration_s"
            )
            items.append((("pedestrians", i, "speed_mps"), message))
    return items


def _rate_problems(sc: Scenario) -> list[tuple[Loc, str]]:
    """Sensor cycles per control step and clutter poles in range stay within their limits."""
    items: list[tuple[Loc, str]] = []
    for name, sensor in (("radar", sc.sensors.radar), ("camera", sc.sensors.camera)):
        cycles = sc.step_s / sensor.period_s
        if cycles > MAX_SENSOR_CYCLES_PER_STEP:
            least = sc.step_s / MAX_SENSOR_CYCLES_PER_STEP
            message = (
                f"a {name} cycle of {_fmt(sensor.period_s)} s is {cycles:.0f} cycles per "
                f"control step (step_s = {_fmt(sc.step_s)} s), more than the "
                f"{MAX_SENSOR_CYCLES_PER_STEP} simulated: period_s must be at least "
                f"{_fmt(least)} s"
            )
            items.append((("sensors", name, "period_s"), message))
    radar = sc.sensors.radar
    poles = radar.range_m / radar.clutter_spacing_m if radar.clutter_spacing_m > 0.0 else 0.0
    if poles > MAX_CLUTTER_POLES:
        least = radar.range_m / MAX_CLUTTER_POLES
        message = (
            f"one pole every {_fmt(radar.clutter_spacing_m)} m puts "
            f"{poles:.0f} poles in the radar's "
            f"{_fmt(radar.range_m)} m range, more than {MAX_CLUTTER_POLES}: clutter_spacing_m "
            f"must be at least {_fmt(least)} m (or 0 for no clutter)"
        )
        items.append((("sensors", "radar", "clutter_spacing_m"), message))
    return items


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """True if two (rear, front) extents share more than a point."""
    return a[0] < b[1] and b[0] < a[1]


def _span(body: tuple[float, float]) -> str:
    return f"{_fmt(body[0])}..{_fmt(body[1])} m"


def _start_problems(sc: Scenario) -> list[tuple[Loc, str]]:
    """Every body and person starts on the road; no two bodies in one lane overlap at t = 0."""
    last_m = sc.road.length_m - ROAD_END_MARGIN_M
    road = f"the road is {_fmt(sc.road.length_m)} m long (fronts must start by {_fmt(last_m)} m)"
    ego_front = sc.ego_start_m
    if ego_front > last_m:
        message = (
            f"the road is too short: the ego vehicle starts with its front bumper at "
            f"{_fmt(ego_front)} m (room for the vehicles behind it), but {road}"
        )
        return [(("road", "length_m"), message)]
    items: list[tuple[Loc, str]] = []
    ego_body = (ego_front - sc.ego.length_m, ego_front)
    placed: list[tuple[int, VehicleSpec, tuple[float, float]]] = []
    for i, v in enumerate(sc.vehicles):
        key: Loc = ("vehicles", i, "gap_m")
        front = sc.vehicle_start_front_m(v)
        body = (front - v.length_m, front)
        if front > last_m:
            where = f"its front bumper would be at {_fmt(front)} m, but {road}"
            items.append((key, f"the vehicle starts beyond the road end: {where}"))
        elif v.lane == sc.ego.lane and _overlap(body, ego_body):
            message = (
                f"overlaps the ego vehicle in lane {v.lane} at t = 0: the ego occupies "
                f"{_span(ego_body)} along the road, this vehicle {_span(body)}"
            )
            items.append((key, message))
        for j, other, other_body in placed:
            if v.lane == other.lane and _overlap(body, other_body):
                message = (
                    f"overlaps vehicles[{j}] ('{other.id}') in lane {v.lane} at t = 0: "
                    f"it occupies {_span(other_body)} along the road, this vehicle {_span(body)}"
                )
                items.append((key, message))
        placed.append((i, v, body))
    for i, p in enumerate(sc.pedestrians):
        x = ego_front + p.gap_m
        if x > last_m:
            where = f"the person would stand at {_fmt(x)} m along the road, but {road}"
            items.append((("pedestrians", i, "gap_m"), f"beyond the road end: {where}"))
    return items


def _lane_at(v: VehicleSpec, t_s: float) -> int:
    """The lane a scripted vehicle is in (or moving to) at ``t_s``."""
    lane = v.lane
    for change in v.lane_changes:
        if change.at_s <= t_s:
            lane = change.to_lane
    return lane


def _lane_change_problems(sc: Scenario) -> list[tuple[Loc, str]]:
    """A scripted lane change must not start with the mover's body overlapping another body in
    the lane it moves into: another scripted vehicle (both positions follow from their
    profiles), or the ego at t = 0. SUMO would merge them. Overlaps that depend on the ego's
    own motion cannot be known here: the run reports them (``lane_change_into_occupied``).
    """
    items: list[tuple[Loc, str]] = []
    for i, v in enumerate(sc.vehicles):
        for j, change in enumerate(v.lane_changes):
            t = change.at_s
            front = sc.vehicle_start_front_m(v) + v.distance_at(t)
            body = (front - v.length_m, front)
            others = [
                (f"vehicles[{k}] ('{o.id}')", sc.vehicle_start_front_m(o) + o.distance_at(t), o)
                for k, o in enumerate(sc.vehicles)
                if o is not v and _lane_at(o, t - 1e-9) == change.to_lane
            ]
            bodies = [(name, (x - o.length_m, x)) for name, x, o in others]
            if t == 0.0 and sc.ego.lane == change.to_lane:
                bodies.append(("the ego", (sc.ego_start_m - sc.ego.length_m, sc.ego_start_m)))
            for name, other in bodies:
                if _overlap(body, other):
                    where = ("vehicles", i, "lane_changes", j, "at_s")
                    items.append(
                        (
                            where,
                            f"the lane change into lane {change.to_lane} at {_fmt(t)} s starts "
                            f"with '{v.id}' ({_span(body)}) beside {name} ({_span(other)}): "
                            "their bodies overlap; start it earlier or later",
                        )
                    )
    return items


def _lone_lead_problems(sc: Scenario) -> list[tuple[Loc, str]]:
    """A vehicle that is the only road user must not leave the road before the run ends.

    SUMO removes a vehicle whose front reaches the road end; if it was the only one, the ego
    has nothing left to follow. Its position is known from its speed profile (an upper bound:
    SUMO may lag behind the profile, never run ahead of it).
    """
    if len(sc.vehicles) != 1 or sc.pedestrians or sc.flows:
        return []
    (v,) = sc.vehicles
    start = sc.vehicle_start_front_m(v)
    room = sc.road.length_m - start
    if v.distance_at(sc.duration_s) <= room:
        return []
    low, high = 0.0, sc.duration_s  # the profile covers `room` between low and high
    for _ in range(60):
        mid = (low + high) / 2.0
        low, high = (low, mid) if v.distance_at(mid) >= room else (mid, high)
    needed = math.ceil(start + v.distance_at(sc.duration_s) + ROAD_END_MARGIN_M)
    message = (
        f"the road is too short for vehicles[0] ('{v.id}'), the only road user: following its "
        f"speed profile it reaches the road end at {high:.1f} s and leaves the road, before the "
        f"run ends at {_fmt(sc.duration_s)} s; make the road at least {needed} m long or "
        "shorten duration_s"
    )
    return [(("road", "length_m"), message)]
