"""Road networks built with SUMO's own ``netconvert``, cached by content hash.

The default road is a straight highway along +x from (0, 0): one edge ``road`` with ``lanes``
lanes (index 0 = rightmost, SUMO's convention). A lane position therefore equals the x
coordinate, and +y points to the left of the driving direction.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from acc_sumo.scenario import RoadSpec
from acc_sumo.scenario.limits import MAX_SPEED_MPS

EDGE_ID = "road"
"""SUMO id of the single edge of the straight road."""
LANE_SPEED_LIMIT_MPS = MAX_SPEED_MPS
"""Lane speed limit: high enough never to bind (the paper's Fig. 8 host reaches 38 m/s);
speeds come from the ego plant and the traffic vehicles' profiles."""
NETWORK_FORMAT_VERSION = "1"
"""Bump when the generated XML changes meaning, to invalidate old cache entries."""


class NetworkBuildError(RuntimeError):
    """``netconvert`` is missing or failed."""


def default_cache_dir() -> Path:
    """``$ACC_SUMO_CACHE`` or ``~/.cache/acc-sumo``; built networks live in ``networks/``."""
    root = os.environ.get("ACC_SUMO_CACHE") or Path.home() / ".cache" / "acc-sumo"
    return Path(root) / "networks"


def wheel_binary(name: str) -> Path | None:
    """``name`` (``netconvert``, ``sumo-gui``, ...) as the ``eclipse-sumo`` wheel ships it, or
    None without the wheel (the file need not exist)."""
    try:
        import sumo  # the eclipse-sumo wheel
    except ImportError:
        return None
    return Path(sumo.SUMO_HOME) / "bin" / name


def netconvert_binary() -> str:
    """Path of ``netconvert``: the one shipped by the ``eclipse-sumo`` wheel, else ``PATH``."""
    candidate = wheel_binary("netconvert")
    if candidate is not None and candidate.exists():
        return str(candidate)
    found = shutil.which("netconvert")
    if found is None:
        raise NetworkBuildError("netconvert not found: install the 'eclipse-sumo' package")
    return found


def plain_xml(road: RoadSpec) -> tuple[str, str]:
    """Node and edge files (SUMO plain XML) of the straight highway."""
    nodes = (
        "<nodes>\n"
        '  <node id="start" x="0.0" y="0.0"/>\n'
        f'  <node id="end" x="{road.length_m!r}" y="0.0"/>\n'
        "</nodes>\n"
    )
    edges = (
        "<edges>\n"
        f'  <edge id="{EDGE_ID}" from="start" to="end" numLanes="{road.lanes}" '
        f'speed="{LANE_SPEED_LIMIT_MPS!r}" width="{road.lane_width_m!r}"/>\n'
        "</edges>\n"
    )
    return nodes, edges


def build_network(road: RoadSpec, cache_dir: Path | None = None) -> Path:
    """Return the path of a ``.net.xml`` for ``road``, building it only if not cached.

    The cache key hashes the plain XML, the netconvert options and netconvert's version
    line, so any change to the road or the tool rebuilds. Writes are atomic (build in a
    temporary folder, then rename), so parallel runs may share one cache.
    """
    cache_dir = cache_dir or default_cache_dir()
    nodes, edges = plain_xml(road)
    binary = netconvert_binary()
    options = ["--no-turnarounds", "true", "--offset.disable-normalization", "true"]
    key_text = "\n".join([NETWORK_FORMAT_VERSION, *_tool_version(binary), nodes, edges, *options])
    key = hashlib.sha256(key_text.encode()).hexdigest()[:16]
    target = cache_dir / f"highway-{key}.net.xml"
    if is_complete_network(target):
        return target
    try:
        cache_dir.mkdir(parents=True, exist_ok=True)
        _netconvert(binary, nodes, edges, options, cache_dir, target)
    except OSError as error:
        raise NetworkBuildError(
            f"cannot use the network cache {cache_dir} ({error.strerror or error}); "
            "set $ACC_SUMO_CACHE to a writable folder"
        ) from None
    return target


@functools.cache
def _tool_version(binary: str) -> tuple[str, ...]:
    """netconvert's version line (part of the cache key), once per process.

    The ``eclipse-sumo`` wheel's netconvert prints ``Eclipse SUMO netconvert <version>`` with
    the wheel's own version, so that line is made from the installed package's metadata, sparing
    a subprocess at every run's start-up (see docs/decisions.md, "Network cache key from the
    wheel's metadata"). Any other netconvert (``PATH``, a source build) is asked.
    """
    packaged = _packaged_version(binary)
    if packaged is not None:
        return (f"Eclipse SUMO netconvert {packaged}",)
    result = subprocess.run([binary, "--version"], capture_output=True, text=True, check=False)
    return tuple(result.stdout.splitlines()[:1])


def _packaged_version(binary: str) -> str | None:
    """The ``eclipse-sumo`` wheel's version if ``binary`` is that wheel's netconvert."""
    packaged = wheel_binary("netconvert")
    if packaged is None or Path(binary) != packaged:
        return None
    try:
        return importlib.metadata.version("eclipse-sumo")
    except importlib.metadata.PackageNotFoundError:
        return None


def is_complete_network(path: Path) -> bool:
    """A cached ``.net.xml`` is used only if it is whole: it ends with ``</net>`` (a build killed
    half-way, or a truncated copy, is rebuilt)."""
    try:
        with path.open("rb") as file:
            file.seek(max(0, path.stat().st_size - 64))
            return file.read().rstrip().endswith(b"</net>")
    except OSError:
        return False


def _netconvert(
    binary: str, nodes: str, edges: str, options: list[str], cache_dir: Path, target: Path
) -> None:
    """Build ``target`` with netconvert in a temporary folder, then rename (atomic)."""
    with tempfile.TemporaryDirectory(dir=cache_dir) as tmp:
        tmp_path = Path(tmp)
        (tmp_path / "road.nod.xml").write_text(nodes)
        (tmp_path / "road.edg.xml").write_text(edges)
        out = tmp_path / "road.net.xml"
        result = subprocess.run(
            [
                binary,
                "--node-files",
                str(tmp_path / "road.nod.xml"),
                "--edge-files",
                str(tmp_path / "road.edg.xml"),
                "--output-file",
                str(out),
                "--no-warnings",
                "true",
                *options,
            ],
            capture_output=True,
            text=True,
            check=False,
        )
        if result.returncode != 0 or not is_complete_network(out):
            raise NetworkBuildError(f"netconvert failed: {result.stderr.strip()[:500]}")
        os.replace(out, target)
