"""Sweep files: one base scenario, many runs (a grid of values, random draws, controllers).

A sweep is data, like a scenario. It names a base scenario and says which of its keys to vary
and how; :func:`load_sweep` expands it into one :class:`RunSpec` per run and validates every
expanded scenario before anything is simulated, so a bad value is reported up front with the
sweep file, the varied key and the sample. Format::

    title = "Cut-in gap and lateral duration"     # required
    scenario = "../cut_in/paper_fig7.toml"        # required, relative to the sweep file
    controllers = ["lqr", "constant", "dynamic"]  # required, keys of FOLLOW_LAWS
    sensors = "fusion"                            # optional, one of SENSORS
    samples = 10                                  # optional, random draws per grid point
    seed = 7                                      # optional, seeds the random draws
    timeout_s = 120.0                             # optional, wall-clock limit of one run
    [grid]                                        # optional: every combination of these
    "vehicles[0].gap_m" = [45.0, 53.0, 60.0]
    [random]                                      # optional: drawn once per sample
    "vehicles[0].speed_mps" = { uniform = [13.0, 17.0] }   # low, high
    "sensors.radar.range_sigma_m" = { normal = [0.25, 0.05] }   # mean, std
    "sensors.weather" = { choice = ["clear", "rain"] }
    "seed" = { integers = [1, 1000] }             # low inclusive, high exclusive

Keys of ``[grid]`` and ``[random]`` are paths into the base scenario's TOML data
(:func:`apply_override`). Runs are ordered grid point (cartesian product, keys in file
order) x sample x controller.

Random draws depend only on ``(seed, sample)``: sample ``i`` draws its values, keys in file
order, from ``numpy.random.default_rng([seed, i])``. So every controller and every grid point
sees the same values in sample ``i`` (common random numbers: differences between controllers
or grid points are not noise), and raising ``samples`` keeps the earlier samples' values.

Runs are deterministic (the scenario's ``seed`` drives the sensor noise and SUMO), so two runs
of the same scenario with the same controller would repeat each other and share a
:attr:`RunSpec.key`; such a sweep is rejected (draw ``seed`` too, or widen the choices).
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import itertools
import json
import os
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from acc_sumo.controller import FOLLOW_LAWS
from acc_sumo.scenario.spec import ScenarioError, _describe, _Parser, load_scenario, parse_scenario
from acc_sumo.simulation import SENSORS

__all__ = ["DISTRIBUTIONS", "RunSpec", "Sweep", "apply_override", "load_sweep"]

DISTRIBUTIONS: tuple[str, ...] = ("uniform", "normal", "choice", "integers")
"""Distributions of ``[random]``: ``uniform = [low, high]``, ``normal = [mean, std]``,
``choice = [v1, v2, ...]``, ``integers = [low, high]`` (high exclusive)."""

KEY_LENGTH = 16
"""Hex characters of the sha256 kept in :attr:`RunSpec.key`."""

_SWEEP_KEYS = (
    "title",
    "scenario",
    "controllers",
    "sensors",
    "samples",
    "seed",
    "timeout_s",
    "grid",
    "random",
)
_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")
_INDEX = re.compile(r"\[(\d+)\]")


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: a complete scenario, a controller and the perception."""

    key: str
    """First 16 hex digits of the sha256 of the canonical JSON of ``(scenario_data, controller,
    sensors, timeout_s)``; identifies the run across invocations (``--resume``)."""
    scenario_data: dict[str, Any]
    """The base scenario's TOML data with this run's overrides applied (JSON-serialisable)."""
    scenario_path: str
    """The base scenario file, for error messages and relative references."""
    controller: str
    """Follow law, a key of ``acc_sumo.controller.FOLLOW_LAWS``."""
    sensors: str
    """Perception, one of ``acc_sumo.simulation.SENSORS``."""
    timeout_s: float | None
    """Wall-clock limit of the run (s); None: no limit."""
    params: dict[str, Any]
    """What this run varies, for the results table: ``sample``, ``grid_index`` and each
    varied dotted key with its value (grid keys first, then random keys, in file order)."""


@dataclass(frozen=True)
class Sweep:
    """A validated sweep file and its expanded runs."""

    title: str
    """Human-readable title."""
    path: Path
    """The sweep file."""
    base_path: Path
    """The base scenario file (resolved against the sweep file's folder)."""
    controllers: tuple[str, ...]
    """Follow laws to run each sample with, in file order."""
    sensors: str
    """Perception of every run."""
    samples: int
    """Random draws per grid point (>= 1)."""
    seed: int
    """Seed of the random draws (>= 0)."""
    timeout_s: float | None
    """Wall-clock limit of one run (s); None: no limit."""
    grid: dict[str, tuple[Any, ...]]
    """``[grid]``: dotted key -> the values to combine, in file order."""
    random: dict[str, dict[str, Any]]
    """``[random]``: dotted key -> ``{distribution: parameters}``, in file order."""
    runs: tuple[RunSpec, ...]
    """Every run: grid point x sample x controller."""


# --------------------------------------------------------------------------------------------
# Overrides


def _parse_path(dotted: str) -> tuple[str | int, ...]:
    """``"vehicles[0].lane_changes[1].at_s"`` -> ``("vehicles", 0, "lane_changes", 1, "at_s")``.

    Raises ValueError on anything else.
    """
    tokens: list[str | int] = []
    for segment in dotted.split("."):
        match = _SEGMENT.fullmatch(segment)
        if match is None:
            raise ValueError(
                f"'{dotted}' is not a key path: write names joined by dots, with [i] for "
                "list items, e.g. vehicles[0].lane_changes[0].duration_s"
            )
        tokens.append(match.group(1))
        tokens.extend(int(i) for i in _INDEX.findall(match.group(2)))
    return tuple(tokens)


def _path_text(tokens: tuple[str | int, ...]) -> str:
    text = ""
    for token in tokens:
        if isinstance(token, int):
            text += f"[{token}]"
        else:
            text += f".{token}" if text else token
    return text


def apply_override(data: dict[str, Any], dotted: str, value: Any) -> dict[str, Any]:
    """Return a deep copy of ``data`` with the value at ``dotted`` set to ``value``.

    ``dotted`` is ``name(.name)*`` where each name may be followed by list indices,
    e.g. ``vehicles[0].lane_changes[0].duration_s``. Missing tables on the way are created
    (``sensors.radar.range_sigma_m`` in a file without ``[sensors]``); a list index must name
    an existing item. Raises :class:`ScenarioError` (no path, key ``dotted``) when the path
    is malformed or cannot be followed.
    """
    try:
        tokens = _parse_path(dotted)
    except ValueError as error:
        raise ScenarioError(None, dotted, str(error)) from None
    out = copy.deepcopy(data)
    node: Any = out
    for depth, token in enumerate(tokens):
        last = depth == len(tokens) - 1
        here = _path_text(tokens[:depth]) or "the top level"
        where = _path_text(tokens[: depth + 1])
        if isinstance(token, int):
            if not isinstance(node, list):
                raise ScenarioError(
                    None, dotted, f"cannot take item [{token}] of {here}: it is not a list"
                )
            if token >= len(node):
                count = f"{len(node)} item{'' if len(node) == 1 else 's'}"
                raise ScenarioError(
                    None,
                    dotted,
                    f"{where} does not exist: {here} has {count} in the base scenario "
                    "(a sweep can change list items, not add them)",
                )
        else:
            if not isinstance(node, dict):
                raise ScenarioError(
                    None, dotted, f"cannot set '{token}' inside {here}: it is not a table"
                )
            if token not in node and not last:
                if isinstance(tokens[depth + 1], int):
                    raise ScenarioError(
                        None,
                        dotted,
                        f"{where} does not exist in the base scenario, so its items cannot "
                        "be set (add the list to the base scenario)",
                    )
                node[token] = {}
        if last:
            node[token] = copy.deepcopy(value)
        else:
            node = node[token]
    return out


# --------------------------------------------------------------------------------------------
# Loading


def load_sweep(path: str | os.PathLike[str]) -> Sweep:
    """Read a sweep file, expand it into runs and validate every expanded scenario.

    Raises :class:`ScenarioError` naming the sweep file and the offending key on any problem.
    """
    p = Path(path)
    if not p.exists():
        raise ScenarioError(p, "", "sweep file not found")
    try:
        text = p.read_bytes().decode("utf-8")
    except OSError as e:
        raise ScenarioError(p, "", f"cannot read sweep file: {e.strerror or e}") from e
    except UnicodeDecodeError as e:
        raise ScenarioError(p, "", f"not valid TOML: the file is not UTF-8 text ({e})") from e
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(p, "", f"not valid TOML: {e}") from e
    return _SweepReader(p).sweep(data)


def _canonical_json(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _run_key(data: dict[str, Any], controller: str, sensors: str, timeout_s: float | None) -> str:
    text = _canonical_json([data, controller, sensors, timeout_s])
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:KEY_LENGTH]


def _value_text(value: Any) -> str:
    """A drawn or listed value, short enough for an error message."""
    if isinstance(value, float):
        return f"{value:.6g}"
    text = json.dumps(value, default=str)
    return text if len(text) <= 60 else text[:57] + "..."


def _close(name: str, choices: Any) -> str:
    close = difflib.get_close_matches(name, list(choices), n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


class _SweepReader(_Parser):
    """Reads one sweep file; every error names that file. The scalar readers (``text``,
    ``integer``, ``number``, ``seed``) and their messages are the scenario parser's."""

    def controllers(self, value: Any, key: str) -> tuple[str, ...]:
        if not isinstance(value, list):
            raise self.error(
                key,
                f'expected an array of controller names, e.g. ["lqr"], got {_describe(value)}',
            )
        if not value:
            raise self.error(key, f"must name at least one of: {', '.join(FOLLOW_LAWS)}")
        names: list[str] = []
        for i, item in enumerate(value):
            name = self.text(item, f"{key}[{i}]")
            if name not in FOLLOW_LAWS:
                raise self.error(
                    f"{key}[{i}]",
                    f"unknown controller '{name}'{_close(name, FOLLOW_LAWS)} "
                    f"(choose from: {', '.join(FOLLOW_LAWS)})",
                )
            if name in names:
                raise self.error(f"{key}[{i}]", f"controller '{name}' is listed twice")
            names.append(name)
        return tuple(names)

    def sensors(self, value: Any, key: str) -> str:
        name = self.text(value, key)
        if name not in SENSORS:
            raise self.error(
                key,
                f"unknown sensors '{name}'{_close(name, SENSORS)} "
                f"(choose one of: {', '.join(SENSORS)})",
            )
        return name

    def samples(self, value: Any, key: str) -> int:
        n = self.integer(value, key)
        if n < 1:
            raise self.error(key, f"must be at least 1, got {n}")
        return n

    def timeout(self, value: Any, key: str) -> float:
        t = self.number(value, key)
        if t <= 0.0:
            raise self.error(key, f"must be greater than 0, got {t:g}")
        return t

    # -- tables ----------------------------------------------------------------------------

    def table(self, value: Any, key: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.error(key, f"expected a table ([{key}]), got {_describe(value)}")
        return value

    def dotted(self, name: str, key: str) -> None:
        try:
            _parse_path(name)
        except ValueError as error:
            raise self.error(key, str(error)) from None

    def grid(self, value: Any, key: str) -> dict[str, tuple[Any, ...]]:
        out: dict[str, tuple[Any, ...]] = {}
        for name, values in self.table(value, key).items():
            item_key = f"{key}.{name}"
            self.dotted(name, item_key)
            if not isinstance(values, list):
                raise self.error(
                    item_key,
                    f"expected an array of values to try, got {_describe(values)} "
                    "(write [value], even for a single value)",
                )
            if not values:
                raise self.error(item_key, "needs at least one value")
            seen: list[str] = []
            for i, item in enumerate(values):
                text = json.dumps(item, sort_keys=True, default=str)
                if text in seen:
                    raise self.error(
                        f"{item_key}[{i}]",
                        f"value {_value_text(item)} is listed twice: "
                        "the same runs would be made twice",
                    )
                seen.append(text)
            out[name] = tuple(values)
        return out

    def random(self, value: Any, key: str) -> dict[str, dict[str, Any]]:
        out: dict[str, dict[str, Any]] = {}
        for name, spec in self.table(value, key).items():
            item_key = f"{key}.{name}"
            self.dotted(name, item_key)
            out[name] = self.distribution(spec, item_key)
        return out

    def distribution(self, spec: Any, key: str) -> dict[str, Any]:
        example = "{ uniform = [low, high] }"
        if not isinstance(spec, dict):
            raise self.error(
                key,
                f"expected a distribution such as {example}, got {_describe(spec)} "
                "(a fixed value belongs in the base scenario or in [grid])",
            )
        if len(spec) != 1:
            names = ", ".join(spec) or "none"
            raise self.error(
                key, f"give exactly one distribution ({', '.join(DISTRIBUTIONS)}), got {names}"
            )
        ((name, params),) = spec.items()
        if name not in DISTRIBUTIONS:
            raise self.error(
                key,
                f"unknown distribution '{name}'{_close(name, DISTRIBUTIONS)} "
                f"(choose one of: {', '.join(DISTRIBUTIONS)})",
            )
        dkey = f"{key}.{name}"
        if name == "choice":
            if not isinstance(params, list):
                raise self.error(dkey, f"expected an array of values, got {_describe(params)}")
            if not params:
                raise self.error(dkey, "needs at least one value to choose from")
            return {name: list(params)}
        if not isinstance(params, list) or len(params) != 2:
            what = {"uniform": "[low, high]", "normal": "[mean, std]", "integers": "[low, high]"}
            raise self.error(dkey, f"expected {what[name]}, got {_describe(params)}")
        if name == "integers":
            low, high = (self.integer(x, f"{dkey}[{i}]") for i, x in enumerate(params))
        else:
            low, high = (self.number(x, f"{dkey}[{i}]") for i, x in enumerate(params))
        if name == "normal" and high < 0.0:
            raise self.error(dkey, f"the standard deviation must not be negative, got {high:g}")
        if name in ("uniform", "integers") and not low < high:
            upper = "high (exclusive)" if name == "integers" else "high"
            raise self.error(dkey, f"low must be below {upper}, got [{low:g}, {high:g}]")
        return {name: [low, high]}

    # -- the whole file --------------------------------------------------------------------

    def sweep(self, data: dict[str, Any]) -> Sweep:
        spec = {
            "title": self.text,
            "scenario": self.text,
            "controllers": self.controllers,
            "sensors": self.sensors,
            "samples": self.samples,
            "seed": self.seed,
            "timeout_s": self.timeout,
            "grid": self.grid,
            "random": self.random,
        }
        out: dict[str, Any] = {}
        for name, value in data.items():
            if name not in spec:
                raise self.error(name, f"unknown key '{name}'{_close(name, _SWEEP_KEYS)}")
            out[name] = spec[name](value, name)
        for name in ("title", "scenario", "controllers"):
            if name not in out:
                raise self.error(name, f"missing required key '{name}'")
        grid: dict[str, tuple[Any, ...]] = out.get("grid", {})
        random: dict[str, dict[str, Any]] = out.get("random", {})
        samples: int = out.get("samples", 1)
        for name in random:
            if name in grid:
                raise self.error(
                    f"random.{name}", f"'{name}' is already varied in [grid]; vary it in one table"
                )
        if samples > 1 and not random:
            raise self.error(
                "samples",
                f"samples = {samples} but there is no [random] table: every sample would be "
                "the same run (add [random] draws, or leave samples out)",
            )
        base_path, base_data = self.base(out["scenario"])
        sweep = Sweep(
            title=out["title"],
            path=self.path,
            base_path=base_path,
            controllers=out["controllers"],
            sensors=out.get("sensors", "fusion"),
            samples=samples,
            seed=out.get("seed", 0),
            timeout_s=out.get("timeout_s"),
            grid=grid,
            random=random,
            runs=(),
        )
        return replace(sweep, runs=tuple(self.expand(sweep, base_data)))

    def base(self, name: str) -> tuple[Path, dict[str, Any]]:
        base_path = Path(os.path.normpath(self.path.parent / name))
        if not base_path.is_file():
            raise self.error("scenario", f"base scenario not found: {base_path}")
        try:
            load_scenario(base_path)
        except ScenarioError as error:
            raise self.error("scenario", f"the base scenario is invalid: {error}") from None
        with base_path.open("rb") as f:
            return base_path, tomllib.load(f)

    def expand(self, sweep: Sweep, base_data: dict[str, Any]) -> list[RunSpec]:
        """Every run, each expanded scenario validated; duplicates rejected."""
        for section, names in (("grid", sweep.grid), ("random", sweep.random)):
            for name in names:  # can the path be followed in the base file at all?
                try:
                    apply_override(base_data, name, None)
                except ScenarioError as error:
                    raise self.error(f"{section}.{name}", error.message) from None
        draws = [self.draw(sweep, sample) for sample in range(sweep.samples)]
        combos = list(itertools.product(*sweep.grid.values()))
        seen: dict[str, tuple[int, int]] = {}
        runs: list[RunSpec] = []
        for grid_index, combo in enumerate(combos):
            point = dict(zip(sweep.grid, combo, strict=True))
            for sample, drawn in enumerate(draws):
                varied = {**point, **drawn}
                data = base_data
                for name, value in varied.items():
                    data = apply_override(data, name, value)
                self.validate(sweep, data, sample, grid_index, point, drawn)
                text = _canonical_json(data)
                if text in seen:
                    self.duplicate(sweep, (grid_index, sample), seen[text], varied)
                seen[text] = (grid_index, sample)
                params = {"sample": sample, "grid_index": grid_index, **varied}
                for controller in sweep.controllers:
                    runs.append(
                        RunSpec(
                            key=_run_key(data, controller, sweep.sensors, sweep.timeout_s),
                            scenario_data=copy.deepcopy(data),
                            scenario_path=str(sweep.base_path),
                            controller=controller,
                            sensors=sweep.sensors,
                            timeout_s=sweep.timeout_s,
                            params=copy.deepcopy(params),
                        )
                    )
        return runs

    @staticmethod
    def draw(sweep: Sweep, sample: int) -> dict[str, Any]:
        """The random values of one sample, keys in file order, as plain Python values."""
        rng = np.random.default_rng([sweep.seed, sample])
        drawn: dict[str, Any] = {}
        for name, spec in sweep.random.items():
            ((kind, params),) = spec.items()
            if kind == "uniform":
                drawn[name] = float(rng.uniform(params[0], params[1]))
            elif kind == "normal":
                drawn[name] = float(rng.normal(params[0], params[1]))
            elif kind == "integers":
                drawn[name] = int(rng.integers(params[0], params[1]))
            else:  # choice: pick an index, so tables and arrays come back unchanged
                drawn[name] = copy.deepcopy(params[int(rng.integers(len(params)))])
        return drawn

    def validate(
        self,
        sweep: Sweep,
        data: dict[str, Any],
        sample: int,
        grid_index: int,
        point: Mapping[str, Any],
        drawn: Mapping[str, Any],
    ) -> None:
        try:
            parse_scenario(data, sweep.base_path)
        except ScenarioError as error:
            key = _blame(error.key, point, drawn)
            where = f"sample {sample}" + (f" at grid point {grid_index}" if sweep.grid else "")
            values = ", ".join(f"{k} = {_value_text(v)}" for k, v in {**point, **drawn}.items())
            raise self.error(
                key, f"{where} ({values}) gives an invalid scenario: {error}"
            ) from None

    def duplicate(
        self,
        sweep: Sweep,
        run: tuple[int, int],
        first: tuple[int, int],
        varied: Mapping[str, Any],
    ) -> None:
        def where(grid_index: int, sample: int) -> str:
            return f"sample {sample}" + (f" at grid point {grid_index}" if sweep.grid else "")

        values = ", ".join(f"{k} = {_value_text(v)}" for k, v in varied.items())
        key = "samples" if run[0] == first[0] else "grid"
        raise self.error(
            key,
            f"{where(*run)} ({values}) gives the same scenario as {where(*first)}: runs are "
            'deterministic, so it would repeat that run (draw more keys, e.g. "seed", '
            "widen the choices, or lower samples)",
        )


def _blame(error_key: str, point: Mapping[str, Any], drawn: Mapping[str, Any]) -> str:
    """The sweep key (``random.<path>`` or ``grid.<path>``) behind a scenario error.

    The varied path that contains, or lies inside, the scenario's error key wins (the
    deepest shared path, random keys first on ties); otherwise the first random key, else
    the first grid key.
    """
    candidates = [("random", name) for name in drawn] + [("grid", name) for name in point]
    try:
        target = _parse_path(error_key) if error_key else ()
    except ValueError:
        target = ()
    if not candidates:
        return ""
    best: tuple[int, str] | None = None
    if target:
        for section, name in candidates:
            tokens = _parse_path(name)
            n = min(len(tokens), len(target))
            if tokens[:n] == target[:n] and (best is None or n > best[0]):
                best = (n, f"{section}.{name}")
    if best is not None:
        return best[1]
    section, name = candidates[0]
    return f"{section}.{name}"
