"""The files of a user's own SUMO set-up (``[sumo]`` of a scenario file), read without SUMO.

A ``.sumocfg`` names its network and route files relative to itself (SUMO's rule); ``[sumo]``
names its files relative to the scenario file. :func:`resolve_files` turns either into absolute
paths, :func:`network_facts` reads what the scenario's checks need from the ``.net.xml``: the
edges (their lane count and length) and which edge may follow which. Only the Python standard
library is used, so the scenario package stays free of SUMO (``tests/test_architecture.py``).
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

__all__ = ["NetworkFacts", "SetupProblem", "SumoFiles", "network_facts", "resolve_files"]


class SetupProblem(ValueError):
    """A file of the set-up that cannot be used: ``key`` is the ``[sumo]`` key that names it."""

    def __init__(self, key: tuple[str | int, ...], message: str) -> None:
        super().__init__(message)
        self.key = key
        """Where below ``[sumo]``: ``("config",)``, ``("routes", 1)``, ..."""


@dataclass(frozen=True)
class SumoFiles:
    """The absolute paths of a set-up."""

    config: Path | None
    """The ``.sumocfg``, or None when ``net`` and ``routes`` are given."""
    net: Path
    """The network (the config's ``net-file``, or ``[sumo] net``)."""
    routes: tuple[Path, ...]
    """Route files: the config's ``route-files``, then ``[sumo] routes``."""


def _config_values(config: Path, option: str) -> list[str]:
    """The values of ``option`` (``net-file``, ``route-files``) in a ``.sumocfg``, split at
    commas and spaces as SUMO does."""
    try:
        root = ET.parse(config).getroot()
    except (ET.ParseError, OSError) as error:
        raise SetupProblem(("config",), f"cannot read {config.name}: {error}") from None
    values: list[str] = []
    for element in root.iter(option):
        text = element.get("value", "")
        values += [v for v in text.replace(",", " ").split() if v]
    return values


def _existing(path: Path, key: tuple[str | int, ...], what: str) -> Path:
    if not path.is_file():
        raise SetupProblem(key, f"{what} not found: {path}")
    return path


def resolve_files(
    base: Path, config: str | None, net: str | None, routes: tuple[str, ...]
) -> SumoFiles:
    """Absolute, existing paths of a set-up; ``base`` is the scenario file's folder.

    Raises :class:`SetupProblem` naming the key of a missing or unreadable file."""
    extra = tuple(
        _existing((base / r).resolve(), ("routes", i), "route file") for i, r in enumerate(routes)
    )
    if config is not None:
        cfg = _existing((base / config).resolve(), ("config",), "SUMO configuration")
        nets = _config_values(cfg, "net-file")
        if len(nets) != 1:
            raise SetupProblem(("config",), f"{cfg.name} must name exactly one net-file")
        net_path = _existing((cfg.parent / nets[0]).resolve(), ("config",), "its net-file")
        cfg_routes = tuple(
            _existing((cfg.parent / r).resolve(), ("config",), "its route file")
            for r in _config_values(cfg, "route-files")
        )
        return SumoFiles(cfg, net_path, cfg_routes + extra)
    if net is None:
        raise SetupProblem(("net",), "give config (a .sumocfg) or net (a .net.xml)")
    return SumoFiles(None, _existing((base / net).resolve(), ("net",), "network"), extra)


@dataclass(frozen=True)
class NetworkFacts:
    """What a network says about its edges (internal junction edges left out)."""

    lanes: dict[str, int]
    """Edge id -> number of lanes."""
    length_m: dict[str, float]
    """Edge id -> length of its lanes (SUMO gives all lanes of an edge one length)."""
    successors: dict[str, frozenset[str]]
    """Edge id -> edges a connection leads to."""


def network_facts(net: Path) -> NetworkFacts:
    """The edges of ``net`` (read once per file version)."""
    stat = net.stat()
    return _read_network(net, stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=8)
def _read_network(net: Path, _mtime_ns: int, _size: int) -> NetworkFacts:
    lanes: dict[str, int] = {}
    length: dict[str, float] = {}
    successors: dict[str, set[str]] = {}
    try:
        for _event, element in ET.iterparse(net):
            if element.tag == "edge" and element.get("function") != "internal":
                edge_lanes = element.findall("lane")
                lanes[element.get("id", "")] = len(edge_lanes)
                if edge_lanes:
                    length[element.get("id", "")] = float(edge_lanes[0].get("length", "0"))
                element.clear()
            elif element.tag == "connection":
                source, target = element.get("from", ""), element.get("to", "")
                if not source.startswith(":"):
                    successors.setdefault(source, set()).add(target)
    except ET.ParseError as error:
        raise SetupProblem(("net",), f"cannot read {net.name}: {error}") from None
    return NetworkFacts(
        lanes, length, {edge: frozenset(targets) for edge, targets in successors.items()}
    )
