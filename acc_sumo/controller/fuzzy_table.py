"""The fuzzy weight surfaces tabulated on a fine grid and interpolated.

The Mamdani evaluation of :class:`~acc_sumo.controller.fuzzy.FuzzyWeightScheduler` costs about
20 microseconds per call (memberships, 25 rules, aggregation and centroid on 201 samples of each
output), most of the dynamic MPC's step. Its inputs saturate at their universes, so the three
surfaces ``(dd, dv) -> (w_d, w_v, w_a)`` live on a rectangle: :class:`FuzzyWeightTable` samples
them there once, exactly, and answers each call by bilinear interpolation (about 2 us).

Accuracy: the surfaces are continuous but have kinks (the rules' ``min``/``max`` switch along
curves in the input plane), so the interpolation error shrinks only linearly with the grid
step. ``GRID_POINTS`` = 1201 x 801 (steps of 0.05 m and 0.05 m/s on the paper's universes) keeps
it below 0.06 % of each output's range over random inputs, against the 0.1 % the tests ask
(``tests/controller/test_fuzzy_table.py``).

The table is built from whatever :class:`FuzzyParams` (and membership shapes, rules) are in
force: it is cached per process by the scheduler's fingerprint (the parameters and the exact
surfaces at a few probe points, so a change of shapes or rules in the code is a new table too)
and on disk as ``<cache>/fuzzy/table-<key>.npy`` (``$ACC_SUMO_CACHE`` or ``~/.cache/acc-sumo``,
as the road networks), since building it costs 10-20 s. Writes are atomic (a temporary file,
then a rename), so parallel runs may share the cache; an unwritable cache only costs the build.
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from acc_sumo.controller.fuzzy import OUTPUTS, FuzzyParams, FuzzyWeightScheduler

GRID_POINTS: tuple[int, int] = (1201, 801)
"""Samples of ``dd`` and ``dv`` over their universes (ends included)."""
TABLE_FORMAT_VERSION = "1"
"""Bump when the stored table changes meaning, to invalidate old cache files."""
_PROBES = np.array(
    [(-30.0, -20.0), (-17.3, 4.1), (-4.9, -11.7), (0.0, 0.0), (2.2, 7.7), (13.1, -2.6), (30, 20)]
)
"""Inputs at which the exact surfaces enter the cache key (the fingerprint)."""


def cache_dir() -> Path:
    """``$ACC_SUMO_CACHE/fuzzy`` or ``~/.cache/acc-sumo/fuzzy``."""
    root = os.environ.get("ACC_SUMO_CACHE") or Path.home() / ".cache" / "acc-sumo"
    return Path(root) / "fuzzy"


def fingerprint(scheduler: FuzzyWeightScheduler) -> str:
    """Cache key of ``scheduler``'s surfaces: its parameters, the grid and its exact output at
    :data:`_PROBES` (so a new membership shape or rule in the code is a new key)."""
    probes = np.array(scheduler.weights_grid(_PROBES[:, 0], _PROBES[:, 1]))
    text = "\n".join(
        [TABLE_FORMAT_VERSION, repr(scheduler.params), repr(GRID_POINTS), probes.tobytes().hex()]
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def build_table(scheduler: FuzzyWeightScheduler) -> np.ndarray:
    """The exact surfaces on the grid (float32): shape ``(n_dd, n_dv, 3)``, ``[i, j]`` is
    ``(w_d, w_v, w_a)`` at the ``i``-th ``dd`` and ``j``-th ``dv`` sample."""
    dd = np.linspace(*scheduler.params.universe("dd"), GRID_POINTS[0])
    dv = np.linspace(*scheduler.params.universe("dv"), GRID_POINTS[1])
    grid_dd, grid_dv = np.meshgrid(dd, dv, indexing="ij")
    surfaces = scheduler.weights_grid(grid_dd, grid_dv, chunk=4096)
    # float32 halves the file (11.5 MB); its rounding, ~1e-7, is far below the 0.1 % asked
    return np.ascontiguousarray(np.stack(surfaces, axis=-1), dtype=np.float32)


def load_or_build(scheduler: FuzzyWeightScheduler, folder: Path | None = None) -> np.ndarray:
    """The table of ``scheduler`` from the disk cache, or built (and stored) if missing."""
    folder = folder or cache_dir()
    path = folder / f"table-{fingerprint(scheduler)}.npy"
    try:
        table = np.load(path)
        if table.shape == (*GRID_POINTS, len(OUTPUTS)):
            return table
    except (OSError, ValueError):
        pass
    table = build_table(scheduler)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, suffix=".npy", delete=False) as tmp:
            np.save(tmp, table)
        Path(tmp.name).replace(path)
    except OSError:
        pass  # an unwritable cache costs the build next time, nothing else
    return table


@functools.cache
def _table_for(params: FuzzyParams) -> np.ndarray:
    """One table per process and parameters."""
    return load_or_build(FuzzyWeightScheduler(params))


class FuzzyWeightTable:
    """``(dd, dv) -> (w_d, w_v, w_a)`` by bilinear interpolation of the tabulated Mamdani
    surfaces of ``params`` (the :class:`FuzzyWeightScheduler` interface for the closed loop)."""

    def __init__(self, params: FuzzyParams | None = None) -> None:
        self.params = params or FuzzyParams()
        self.table = _table_for(self.params)
        self._exact = FuzzyWeightScheduler(self.params)
        (self._dd_low, self._dd_high) = self.params.universe("dd")
        (self._dv_low, self._dv_high) = self.params.universe("dv")
        self._dd_scale = (GRID_POINTS[0] - 1) / (self._dd_high - self._dd_low)
        self._dv_scale = (GRID_POINTS[1] - 1) / (self._dv_high - self._dv_low)

    def weights(self, dd_m: float, dv_mps: float) -> tuple[float, float, float]:
        """``(w_d, w_v, w_a)`` for distance error ``dd_m`` and relative speed ``dv_mps``;
        inputs outside their universes saturate at the edge, as in the exact evaluation
        (which answers a NaN input, having no grid cell for it)."""
        if math.isnan(dd_m) or math.isnan(dv_mps):
            return self._exact.weights(dd_m, dv_mps)
        fi = (min(max(float(dd_m), self._dd_low), self._dd_high) - self._dd_low) * self._dd_scale
        fj = (min(max(float(dv_mps), self._dv_low), self._dv_high) - self._dv_low) * self._dv_scale
        i = min(int(fi), GRID_POINTS[0] - 2)
        j = min(int(fj), GRID_POINTS[1] - 2)
        u, w = fi - i, fj - j
        table = self.table
        c00, c01 = table[i, j].tolist(), table[i, j + 1].tolist()
        c10, c11 = table[i + 1, j].tolist(), table[i + 1, j + 1].tolist()
        out = [
            (1.0 - u) * ((1.0 - w) * a + w * b) + u * ((1.0 - w) * c + w * d)
            for a, b, c, d in zip(c00, c01, c10, c11, strict=True)
        ]
        return out[0], out[1], out[2]
