"""Scenario files: TOML in, typed and validated :class:`Scenario` objects out.

A scenario is data. It is read once, here, and every problem is reported as one
:class:`ScenarioError` that names the file, the dotted key (``vehicles[1].speed_profile[2]``)
and what is wrong, in words a non-programmer can act on. Everything downstream trusts the
objects this module returns.

Format (all lengths in metres, speeds in m/s, times in seconds)::

    title = "Cut-in at 7 s"          # required
    duration_s = 20.0                # required, > 0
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

Validation walks the file in order and stops at the first problem. Checks that need another
part of the file are made as soon as that part is known: lanes are checked against ``[road]``
wherever ``[road]`` is written, ``step_s <= duration_s`` as soon as both are read, and the
start positions (overlaps at t = 0, the road end) once the whole file has been read.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import tomllib
import typing
from bisect import bisect_right
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from datetime import date, datetime, time
from pathlib import Path
from typing import Any

from acc_sumo.sensors.settings import SensorSettings

__all__ = [
    "PRESETS",
    "EgoSpec",
    "LaneChange",
    "PedestrianSpec",
    "RoadSpec",
    "Scenario",
    "ScenarioError",
    "VehicleSpec",
    "load_scenario",
    "parse_scenario",
]

PRESETS: tuple[str, ...] = ("simulation", "experiment")
"""Parameter sets a scenario can select: the paper's simulation study or its experiment."""

START_MARGIN_M = 5.0  # m
"""Distance from the road start to the rearmost body at t = 0."""

ROAD_END_MARGIN_M = 1.0  # m
"""No front bumper may start closer than this to the road end."""

SEED_MAX = 2**31 - 1
"""Largest accepted seed: SUMO's ``--seed`` is a signed 32-bit integer."""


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


@dataclass(frozen=True)
class RoadSpec:
    """A straight multi-lane road, lane 0 being the rightmost."""

    lanes: int = 2
    """Number of lanes (-)."""
    length_m: float = 3000.0
    """Road length (m)."""
    lane_width_m: float = 3.5
    """Width of every lane (m)."""


@dataclass(frozen=True)
class EgoSpec:
    """The ACC-equipped vehicle, driven by our plant, not by SUMO."""

    speed_mps: float
    """Initial speed v_h(0) (m/s)."""
    set_speed_mps: float
    """Driver's set speed v_set for speed-control mode (m/s)."""
    lane: int = 0
    """Lane the ego drives in, 0 = rightmost (-)."""
    length_m: float = 2.5
    """Body length (m); the paper's 250 kg platform is small."""
    width_m: float = 1.4
    """Body width (m)."""


@dataclass(frozen=True)
class LaneChange:
    """A scripted lane change of a traffic vehicle."""

    at_s: float
    """Simulation time at which the lane change starts (s)."""
    to_lane: int
    """Target lane index, 0 = rightmost (-)."""
    duration_s: float
    """Time the manoeuvre takes (s)."""


@dataclass(frozen=True)
class VehicleSpec:
    """A SUMO traffic vehicle with a scripted speed profile and lane changes."""

    id: str
    """SUMO vehicle id, unique within the scenario and never "ego"."""
    lane: int
    """Initial lane, 0 = rightmost (-)."""
    gap_m: float
    """Initial gap, ego front bumper to this vehicle's rear bumper (m); negative: behind the ego."""
    speed_mps: float
    """Initial speed (m/s)."""
    speed_profile: tuple[tuple[float, float], ...]
    """Breakpoints (time s, speed m/s), linear in between, first/last value held outside."""
    lane_changes: tuple[LaneChange, ...] = ()
    """Scripted lane changes in time order."""
    length_m: float = 4.5
    """Body length (m)."""
    width_m: float = 1.8
    """Body width (m)."""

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


@dataclass(frozen=True)
class PedestrianSpec:
    """A person crossing the road, moved laterally through SUMO (paper Fig. 10-11)."""

    id: str
    """SUMO person id, unique within the scenario."""
    gap_m: float
    """Longitudinal distance from the ego front bumper at t = 0 to the person (m)."""
    lateral_m: float
    """Initial lateral offset from the ego's lane centre (m), positive left."""
    speed_mps: float
    """Lateral walking speed (m/s): positive walks to the left, negative to the right."""
    start_s: float = 0.0
    """Time the person starts to walk (s); before it they stand still."""
    width_m: float = 0.5
    """Body width (m)."""

    def lateral_at(self, t_s: float) -> float:
        """Lateral offset from the ego's lane centre at time ``t_s`` (m)."""
        return self.lateral_m + self.speed_mps * max(0.0, t_s - self.start_s)


@dataclass(frozen=True)
class Scenario:
    """One validated test scenario: road, ego vehicle and scripted traffic."""

    title: str
    """Human-readable title, used in reports and figures."""
    duration_s: float
    """Simulated time (s)."""
    ego: EgoSpec
    """The ACC vehicle."""
    step_s: float = 0.05
    """Control period, equal to the SUMO step (s)."""
    seed: int = 1
    """Random seed for sensor noise and SUMO (-)."""
    preset: str = "simulation"
    """Parameter set, one of PRESETS."""
    road: RoadSpec = field(default_factory=RoadSpec)
    """The road."""
    vehicles: tuple[VehicleSpec, ...] = ()
    """SUMO traffic vehicles."""
    pedestrians: tuple[PedestrianSpec, ...] = ()
    """People crossing the road."""
    sensors: SensorSettings = field(default_factory=SensorSettings)
    """Radar, camera and weather settings (``[sensors]``; the default profile if absent)."""
    source: Path | None = None
    """File the scenario was loaded from, None if built in code."""

    @property
    def ego_start_m(self) -> float:
        """Ego front-bumper position along the road at t = 0 (m).

        Far enough in that the ego's rear, and every vehicle behind it, start at least
        START_MARGIN_M after the road start.
        """
        behind_m = min((v.gap_m for v in self.vehicles if v.gap_m < 0.0), default=0.0)
        return max(self.ego.length_m + START_MARGIN_M, START_MARGIN_M - behind_m)

    def vehicle_start_front_m(self, v: VehicleSpec) -> float:
        """Front-bumper position of ``v`` along the road at t = 0 (m), SUMO's departPos."""
        return self.ego_start_m + v.gap_m + v.length_m


# --------------------------------------------------------------------------------------------
# Loading


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read and validate a scenario TOML file; raise :class:`ScenarioError` on any problem."""
    p = Path(path)
    if not p.exists():
        raise ScenarioError(p, "", "scenario file not found")
    try:
        raw = p.read_bytes()
    except OSError as e:
        raise ScenarioError(p, "", f"cannot read scenario file: {e.strerror or e}") from e
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioError(p, "", f"not valid TOML: the file is not UTF-8 text ({e})") from e
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(p, "", f"not valid TOML: {e}") from e
    return parse_scenario(data, p)


def parse_scenario(data: dict[str, Any], path: Path | None = None) -> Scenario:
    """Validate already-parsed TOML data; raise :class:`ScenarioError` on the first problem."""
    return _Parser(path).scenario(data)


# --------------------------------------------------------------------------------------------
# Validation helpers

_TOP_KEYS = (
    "title",
    "duration_s",
    "step_s",
    "seed",
    "preset",
    "road",
    "ego",
    "vehicles",
    "pedestrians",
    "sensors",
)
_TABLE_HEADERS = {
    "road": "[road]",
    "ego": "[ego]",
    "vehicles": "[[vehicles]]",
    "pedestrians": "[[pedestrians]]",
}


def _fmt(x: float) -> str:
    """A number as a person would write it: 7.5, 3000, 0.05."""
    return f"{x:g}"


def _describe(value: Any) -> str:
    """A TOML value as it would be named in an error message."""
    if isinstance(value, bool):
        return f"boolean {'true' if value else 'false'}"
    if isinstance(value, int):
        return f"integer {value}"
    if isinstance(value, float):
        return f"number {value!r}"
    if isinstance(value, str):
        text = value if len(value) <= 40 else value[:37] + "..."
        return f"string {text!r}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        if value and all(isinstance(item, dict) for item in value):
            return "an array of tables"
        return f"an array of {len(value)} item{'' if len(value) == 1 else 's'}"
    if isinstance(value, datetime | date | time):
        return f"date/time {value.isoformat()}"
    return type(value).__name__


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _lanes_text(lanes: int) -> str:
    if lanes == 1:
        return "the road has 1 lane (0)"
    return f"the road has {lanes} lanes (0..{lanes - 1})"


@dataclass(frozen=True)
class _Field:
    """How one key of a table is read."""

    read: Callable[[Any, str], Any]
    required: bool = False


class _Parser:
    """Walks parsed TOML in file order, raising a ScenarioError at the first problem."""

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.lanes: int | None = None  # known once [road] is valid (or absent)

    def error(self, key: str, message: str) -> ScenarioError:
        return ScenarioError(self.path, key, message)

    # -- scalars ---------------------------------------------------------------------------

    def number(self, value: Any, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"expected a number, got {_describe(value)}")
        if not math.isfinite(value):
            raise self.error(key, f"expected a finite number, got {value!r}")
        return float(value)

    def positive(self, value: Any, key: str) -> float:
        x = self.number(value, key)
        if x <= 0.0:
            raise self.error(key, f"must be greater than 0, got {_fmt(x)}")
        return x

    def non_negative(self, value: Any, key: str) -> float:
        x = self.number(value, key)
        if x < 0.0:
            raise self.error(key, f"must not be negative, got {_fmt(x)}")
        return x

    def integer(self, value: Any, key: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected a whole number (integer), got {_describe(value)}")
        return value

    def text(self, value: Any, key: str) -> str:
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {_describe(value)}")
        if not value.strip():
            raise self.error(key, "must not be empty")
        return value

    def lane(self, value: Any, key: str) -> int:
        lane = self.integer(value, key)
        if self.lanes is not None and not 0 <= lane < self.lanes:
            raise self.error(key, f"lane {lane} does not exist: {_lanes_text(self.lanes)}")
        return lane

    def seed(self, value: Any, key: str) -> int:
        seed = self.integer(value, key)
        if not 0 <= seed <= SEED_MAX:
            raise self.error(key, f"must be between 0 and {SEED_MAX}, got {seed}")
        return seed

    def preset(self, value: Any, key: str) -> str:
        name = self.text(value, key)
        if name not in PRESETS:
            close = difflib.get_close_matches(name, PRESETS, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            choices = ", ".join(PRESETS)
            raise self.error(key, f"unknown preset '{name}'{hint} (choose one of: {choices})")
        return name

    # -- containers ------------------------------------------------------------------------

    def table(self, value: Any, key: str) -> dict[str, Any]:
        if isinstance(value, dict):
            return value
        name = key.rsplit(".", 1)[-1]
        hint = ""
        if isinstance(value, list) and name in ("road", "ego"):
            hint = f" (write [{name}], not [[{name}]])"
        raise self.error(key, f"expected a table, got {_describe(value)}{hint}")

    def array(self, value: Any, key: str) -> list[Any]:
        if isinstance(value, list):
            return value
        hint = ""
        if isinstance(value, dict):
            name = key.rsplit(".", 1)[-1]
            hint = (
                " (write [[vehicles]], not [vehicles])"
                if name == "vehicles"
                else " (put it in square brackets, [ ... ], even for a single entry)"
            )
        raise self.error(key, f"expected an array, got {_describe(value)}{hint}")

    def fields(
        self,
        data: Mapping[str, Any],
        prefix: str,
        spec: Mapping[str, _Field],
        after_key: Callable[[str, dict[str, Any]], None] | None = None,
    ) -> dict[str, Any]:
        """Read every key of one table in file order, then report missing required keys."""
        out: dict[str, Any] = {}
        for name, value in data.items():
            key = _join(prefix, name)
            if name not in spec:
                raise self.error(key, self.unknown_key_message(name, spec, prefix))
            out[name] = spec[name].read(value, key)
            if after_key is not None:
                after_key(name, out)
        for name, f in spec.items():
            if f.required and name not in out:
                if name in _TABLE_HEADERS:
                    message = f"missing required table {_TABLE_HEADERS[name]}"
                else:
                    message = f"missing required key '{name}'"
                raise self.error(_join(prefix, name), message)
        return out

    @staticmethod
    def unknown_key_message(name: str, spec: Mapping[str, _Field], prefix: str) -> str:
        message = f"unknown key '{name}'"
        if prefix and name in _TOP_KEYS:
            # A top-level key written below a [table] header lands inside that table.
            return (
                f"{message}; '{name}' belongs at the top of the file, "
                "above the first [table] header"
            )
        close = difflib.get_close_matches(name, list(spec), n=1)
        return f"{message}; did you mean '{close[0]}'?" if close else message

    # -- tables ----------------------------------------------------------------------------

    def scenario(self, data: Any) -> Scenario:
        if not isinstance(data, dict):
            raise self.error("", f"expected a table of settings, got {_describe(data)}")
        self.lanes = self.lanes_of(data)

        def after_key(name: str, out: dict[str, Any]) -> None:
            if name in ("step_s", "duration_s") and "step_s" in out and "duration_s" in out:
                self.check_step(out["step_s"], out["duration_s"], "step_s")

        spec = {
            "title": _Field(self.text, required=True),
            "duration_s": _Field(self.positive, required=True),
            "step_s": _Field(self.positive),
            "seed": _Field(self.seed),
            "preset": _Field(self.preset),
            "road": _Field(self.road),
            "ego": _Field(self.ego, required=True),
            "vehicles": _Field(self.vehicles),
            "pedestrians": _Field(self.pedestrians),
            "sensors": _Field(lambda value, key: self.settings(SensorSettings, value, key)),
        }
        out = self.fields(data, "", spec, after_key)
        if "step_s" not in out:
            self.check_step(Scenario.step_s, out["duration_s"], "duration_s")
        scenario = Scenario(**out, source=self.path)
        self.check_start_positions(scenario)
        return scenario

    def lanes_of(self, data: dict[str, Any]) -> int | None:
        """Lane count of [road] if it is valid, read ahead so lanes can be checked anywhere."""
        if "road" not in data:
            return RoadSpec.lanes
        try:
            return self.road(data["road"], "road").lanes
        except ScenarioError:
            return None  # reported when the walk reaches [road]

    def check_step(self, step_s: float, duration_s: float, key: str) -> None:
        if step_s > duration_s:
            if key == "step_s":
                message = f"must not exceed duration_s ({_fmt(duration_s)} s), got {_fmt(step_s)}"
            else:
                message = (
                    f"must be at least step_s (default {_fmt(step_s)} s), got {_fmt(duration_s)}"
                )
            raise self.error(key, message)

    def road(self, value: Any, key: str) -> RoadSpec:
        spec = {
            "lanes": _Field(self.road_lanes),
            "length_m": _Field(self.positive),
            "lane_width_m": _Field(self.positive),
        }
        return RoadSpec(**self.fields(self.table(value, key), key, spec))

    def road_lanes(self, value: Any, key: str) -> int:
        lanes = self.integer(value, key)
        if lanes < 1:
            raise self.error(key, f"the road needs at least 1 lane, got {lanes}")
        return lanes

    def ego(self, value: Any, key: str) -> EgoSpec:
        spec = {
            "speed_mps": _Field(self.non_negative, required=True),
            "set_speed_mps": _Field(self.positive, required=True),
            "lane": _Field(self.lane),
            "length_m": _Field(self.positive),
            "width_m": _Field(self.positive),
        }
        return EgoSpec(**self.fields(self.table(value, key), key, spec))

    def vehicles(self, value: Any, key: str) -> tuple[VehicleSpec, ...]:
        seen: dict[str, str] = {}  # id -> key of the vehicle that uses it
        result = []
        for i, item in enumerate(self.array(value, key)):
            item_key = f"{key}[{i}]"
            vehicle = self.vehicle(item, item_key, seen)
            seen[vehicle.id] = item_key
            result.append(vehicle)
        return tuple(result)

    def vehicle(self, value: Any, key: str, seen: Mapping[str, str]) -> VehicleSpec:
        def vehicle_id(raw: Any, id_key: str) -> str:
            vid = self.text(raw, id_key)
            if vid == "ego":
                raise self.error(id_key, "'ego' is reserved for the ego vehicle; choose another id")
            if vid in seen:
                raise self.error(
                    id_key, f"duplicate vehicle id '{vid}' (already used by {seen[vid]})"
                )
            return vid

        spec = {
            "id": _Field(vehicle_id, required=True),
            "lane": _Field(self.lane, required=True),
            "gap_m": _Field(self.number, required=True),
            "speed_mps": _Field(self.non_negative, required=True),
            "speed_profile": _Field(self.speed_profile),
            "lane_changes": _Field(self.lane_changes),
            "length_m": _Field(self.positive),
            "width_m": _Field(self.positive),
        }
        out = self.fields(self.table(value, key), key, spec)
        out.setdefault("speed_profile", ((0.0, out["speed_mps"]),))
        vehicle = VehicleSpec(**out)
        self.check_lane_sequence(vehicle, key)
        return vehicle

    def pedestrians(self, value: Any, key: str) -> tuple[PedestrianSpec, ...]:
        seen: set[str] = set()
        result = []
        for i, item in enumerate(self.array(value, key)):
            item_key = f"{key}[{i}]"

            def person_id(raw: Any, id_key: str) -> str:
                pid = self.text(raw, id_key)
                if pid == "ego" or pid in seen:
                    raise self.error(id_key, f"duplicate or reserved pedestrian id '{pid}'")
                return pid

            spec = {
                "id": _Field(person_id, required=True),
                "gap_m": _Field(self.positive, required=True),
                "lateral_m": _Field(self.number, required=True),
                "speed_mps": _Field(self.number, required=True),
                "start_s": _Field(self.non_negative),
                "width_m": _Field(self.positive),
            }
            person = PedestrianSpec(**self.fields(self.table(item, item_key), item_key, spec))
            seen.add(person.id)
            result.append(person)
        return tuple(result)

    def settings(self, cls: type, value: Any, key: str) -> Any:
        """Read a table onto the frozen settings dataclass ``cls``, field by field.

        Field types map to readers (float, int, bool, str, a pair of floats, a nested
        settings dataclass); the dataclass's own ``__post_init__`` checks ranges, and its
        ValueError is reported under this table's key.
        """
        hints = typing.get_type_hints(cls)
        spec = {f.name: _Field(self.reader_for(hints[f.name])) for f in dataclasses.fields(cls)}
        out = self.fields(self.table(value, key), key, spec)
        try:
            return cls(**out)
        except ValueError as error:
            raise self.error(key, str(error)) from None

    def reader_for(self, hint: Any) -> Callable[[Any, str], Any]:
        if dataclasses.is_dataclass(hint):
            return lambda value, key: self.settings(hint, value, key)
        if hint is float:
            return self.number
        if hint is int:
            return self.integer
        if hint is bool:
            return self.boolean
        if hint is str:
            return self.text
        if typing.get_origin(hint) is tuple:
            return self.number_pair
        raise TypeError(f"no TOML reader for settings fields of type {hint!r}")

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {_describe(value)}")
        return value

    def number_pair(self, value: Any, key: str) -> tuple[float, float]:
        if not isinstance(value, list) or len(value) != 2:
            raise self.error(key, f"expected a [low, high] pair of numbers, got {_describe(value)}")
        return (self.number(value[0], f"{key}[0]"), self.number(value[1], f"{key}[1]"))

    def speed_profile(self, value: Any, key: str) -> tuple[tuple[float, float], ...]:
        points = self.array(value, key)
        if not points:
            raise self.error(
                key,
                "needs at least one [time_s, speed_mps] point (leave it out for a constant speed)",
            )
        result: list[tuple[float, float]] = []
        for i, point in enumerate(points):
            point_key = f"{key}[{i}]"
            if not isinstance(point, list) or len(point) != 2:
                raise self.error(
                    point_key, f"expected a [time_s, speed_mps] pair, got {_describe(point)}"
                )
            t_raw, v_raw = point
            t, v = (
                self.number_in(t_raw, point_key, "time"),
                self.number_in(v_raw, point_key, "speed"),
            )
            if t < 0.0:
                raise self.error(point_key, f"time must not be negative, got {_fmt(t)} s")
            if result and t <= result[-1][0]:
                raise self.error(
                    point_key,
                    f"times must strictly increase: {_fmt(t)} s is not after "
                    f"the previous point's {_fmt(result[-1][0])} s",
                )
            if v < 0.0:
                raise self.error(point_key, f"speed must not be negative, got {_fmt(v)} m/s")
            result.append((t, v))
        return tuple(result)

    def number_in(self, value: Any, key: str, what: str) -> float:
        """A number inside a [time, speed] pair; the message names which one is wrong."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"{what} must be a number, got {_describe(value)}")
        if not math.isfinite(value):
            raise self.error(key, f"{what} must be a finite number, got {value!r}")
        return float(value)

    def lane_changes(self, value: Any, key: str) -> tuple[LaneChange, ...]:
        spec = {
            "at_s": _Field(self.non_negative, required=True),
            "to_lane": _Field(self.lane, required=True),
            "duration_s": _Field(self.positive, required=True),
        }
        result: list[LaneChange] = []
        for i, item in enumerate(self.array(value, key)):
            item_key = f"{key}[{i}]"
            change = LaneChange(**self.fields(self.table(item, item_key), item_key, spec))
            if result and change.at_s <= result[-1].at_s:
                raise self.error(
                    f"{item_key}.at_s",
                    f"lane changes must be in time order: {_fmt(change.at_s)} s is not after "
                    f"the previous lane change at {_fmt(result[-1].at_s)} s",
                )
            result.append(change)
        return tuple(result)

    def check_lane_sequence(self, vehicle: VehicleSpec, key: str) -> None:
        lane = vehicle.lane
        for i, change in enumerate(vehicle.lane_changes):
            if change.to_lane == lane:
                raise self.error(
                    f"{key}.lane_changes[{i}].to_lane",
                    f"the vehicle is already in lane {lane} at {_fmt(change.at_s)} s; "
                    "to_lane must be a different lane",
                )
            lane = change.to_lane

    # -- whole-scenario checks -------------------------------------------------------------

    def check_start_positions(self, sc: Scenario) -> None:
        """Every body starts on the road, and no two bodies in one lane overlap at t = 0."""
        last_m = sc.road.length_m - ROAD_END_MARGIN_M
        ego_front = sc.ego_start_m
        if ego_front > last_m:
            raise self.error(
                "road.length_m",
                f"the road is too short: the ego vehicle starts with its front bumper at "
                f"{_fmt(ego_front)} m (room for the vehicles behind it), but the road is "
                f"{_fmt(sc.road.length_m)} m long (fronts must start by {_fmt(last_m)} m)",
            )
        ego_body = (ego_front - sc.ego.length_m, ego_front)
        placed: list[tuple[int, VehicleSpec, tuple[float, float]]] = []
        for i, v in enumerate(sc.vehicles):
            key = f"vehicles[{i}].gap_m"
            front = sc.vehicle_start_front_m(v)
            body = (front - v.length_m, front)
            if front > last_m:
                raise self.error(
                    key,
                    f"the vehicle starts beyond the road end: its front bumper would be at "
                    f"{_fmt(front)} m, but the road is {_fmt(sc.road.length_m)} m long "
                    f"(fronts must start by {_fmt(last_m)} m)",
                )
            if v.lane == sc.ego.lane and _overlap(body, ego_body):
                raise self.error(
                    key,
                    f"overlaps the ego vehicle in lane {v.lane} at t = 0: the ego occupies "
                    f"{_span(ego_body)} along the road, this vehicle {_span(body)}",
                )
            for j, other, other_body in placed:
                if v.lane == other.lane and _overlap(body, other_body):
                    raise self.error(
                        key,
                        f"overlaps vehicles[{j}] ('{other.id}') in lane {v.lane} at t = 0: "
                        f"it occupies {_span(other_body)} along the road, "
                        f"this vehicle {_span(body)}",
                    )
            placed.append((i, v, body))


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """True if two (rear, front) extents share more than a point."""
    return a[0] < b[1] and b[0] < a[1]


def _span(body: tuple[float, float]) -> str:
    return f"{_fmt(body[0])}..{_fmt(body[1])} m"
