"""Fuzzy weight scheduler, Eq. (25)-(26) and Table 1 (SPEC section 6).

Two inputs, the distance error ``dd = d - d_safe`` and the relative speed ``dv = v_f - v_h``,
are mapped to three weight factors ``(w_d, w_v, w_a)``; the dynamic MPC uses
``Q_d = theta_d w_d``, ``Q_v = theta_v w_v``, ``Q_a = theta_a w_a`` (Eq. 25).

Inference is Mamdani: rule firing = ``min(mu_dd, mu_dv)``, implication = ``min(firing, output
set)`` (clipping), aggregation = ``max`` over the rules, centroid defuzzification on the
discretised output universe (trapezoidal weights, i.e. the centroid of the piecewise-linear
aggregated curve through the samples).

Membership shapes are open in the paper (its Fig. 3 only shows them). The paper's text fixes the
types: sigmoid for the outer sets ``SN``, ``SP``, ``T``, ``L`` and triangles for the inner sets
``MN``, ``ZO``, ``MP``, ``S``, ``M``. Our choice (see ``FuzzyParams``) spreads the sets evenly:
a variable with ``n`` sets gets ``n`` evenly spaced anchor points ``p_0 .. p_{n-1}`` from the lower
to the upper end of its universe. Inner set ``k`` is the triangle ``(p_{k-1}, p_k, p_{k+1})``
(peak at its anchor, feet at its neighbours' anchors); the first and last sets are sigmoids
crossing 0.5 halfway between the universe end and the adjacent triangle's peak, with membership
0.95 at the universe end. For the inputs that puts MN/ZO/MP at -1/2, 0, +1/2 of the half-range
(-15, 0, 15 m and -10, 0, 10 m/s) and the SN/SP crossovers at -/+3/4 of it (-/+22.5 m,
-/+15 m/s); for the outputs S and M peak at 1/3 and 2/3 of the range and T/L cross 0.5 at 1/6
and 5/6 of it. With these shapes ``ZO/ZO`` gives ``(w_d, w_v, w_a) = (0.5, 2/3, 2/3)``, i.e.
``Q = (2.5, 3.3, 3.3)`` with ``theta = 5``, the values the reference study in SPEC section 12
reports before a cut-in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

INPUT_SETS: tuple[str, ...] = ("SN", "MN", "ZO", "MP", "SP")
"""Linguistic values of ``dd`` and ``dv`` (Eq. 26): significantly/modestly negative, zero,
modestly/significantly positive."""
OUTPUT_SETS: tuple[str, ...] = ("T", "S", "M", "L")
"""Linguistic values of ``w_d``, ``w_v``, ``w_a`` (Eq. 26): tiny, small, moderate, large."""
INPUTS: tuple[str, ...] = ("dd", "dv")
"""Input variable names: distance error [m], relative speed [m/s]."""
OUTPUTS: tuple[str, ...] = ("w_d", "w_v", "w_a")
"""Output variable names (dimensionless weight factors of ``Q_d``, ``Q_v``, ``Q_a``)."""
VARIABLES: tuple[str, ...] = INPUTS + OUTPUTS
"""All fuzzy variables, in the order of the paper's Fig. 3."""

TABLE_1: tuple[str, ...] = (
    # dv:  SN     MN     ZO     MP     SP
    "L,L,T  L,L,T  L,M,S  L,S,M  L,S,L",  # dd = SN
    "M,L,T  M,M,S  M,M,M  M,S,M  M,S,L",  # dd = MN
    "M,M,S  S,M,S  S,M,M  S,S,M  S,T,L",  # dd = ZO
    "S,M,S  T,M,S  T,S,M  T,S,M  T,S,L",  # dd = MP
    "T,M,M  T,M,M  T,S,L  T,T,M  T,T,L",  # dd = SP
)
"""Table 1 of the paper as printed: rows ``dd``, columns ``dv`` (both SN..SP), each cell the
output sets ``{w_d, w_v, w_a}``."""

Variable = Literal["dd", "dv", "w_d", "w_v", "w_a"]
Shape = tuple[str, str, tuple[float, ...]]
"""``(set label, kind, parameters)``: kind ``"tri"`` with ``(a, b, c)`` (feet ``a``, ``c``, peak
``b``) or ``"sig"`` with ``(centre, slope)``, ``mu = 1 / (1 + exp(-slope (x - centre)))``."""


def rule_table() -> dict[tuple[str, str], tuple[str, str, str]]:
    """Parse ``TABLE_1`` into ``{(dd set, dv set): (w_d set, w_v set, w_a set)}`` (25 rules)."""
    if len(TABLE_1) != len(INPUT_SETS):
        raise ValueError("Table 1 must have one row per dd set")
    rules: dict[tuple[str, str], tuple[str, str, str]] = {}
    for dd_set, row in zip(INPUT_SETS, TABLE_1, strict=True):
        cells = row.split()
        if len(cells) != len(INPUT_SETS):
            raise ValueError(f"Table 1 row {dd_set} must have one cell per dv set: {row!r}")
        for dv_set, cell in zip(INPUT_SETS, cells, strict=True):
            out = tuple(cell.split(","))
            if len(out) != len(OUTPUTS) or any(s not in OUTPUT_SETS for s in out):
                raise ValueError(f"bad Table 1 cell ({dd_set}, {dv_set}): {cell!r}")
            rules[(dd_set, dv_set)] = (out[0], out[1], out[2])
    return rules


@dataclass(frozen=True)
class FuzzyParams:
    """Universes, discretisation and membership shapes of the scheduler (SPEC 6, open shapes)."""

    dd_range_m: tuple[float, float] = (-30.0, 30.0)
    """Universe of the distance error ``dd`` (paper Sec. 4.2: [-30, 30] m); inputs saturate."""
    dv_range_mps: tuple[float, float] = (-20.0, 20.0)
    """Universe of the relative speed ``dv = v_f - v_h`` (paper: [-20, 20] m/s); saturates."""
    w_d_range: tuple[float, float] = (0.0, 1.5)
    """Universe of ``w_d`` (paper: [0, 1.5]), ``Q_d = theta_d w_d``."""
    w_v_range: tuple[float, float] = (0.0, 1.0)
    """Universe of ``w_v`` (paper: [0, 1]), ``Q_v = theta_v w_v``."""
    w_a_range: tuple[float, float] = (0.0, 1.0)
    """Universe of ``w_a`` (paper: [0, 1]), ``Q_a = theta_a w_a``."""
    output_points: int = 201
    """Samples of each output universe for the centroid (open; 201 gives a step of 1/200 of the
    range, far below the 1 % agreement the test asks of scikit-fuzzy)."""
    sigmoid_crossover: float = 0.5
    """Where the outer sigmoids (SN, SP, T, L) cross 0.5, as a fraction of the way from the
    adjacent triangle's peak to the universe end (open; 0.5 = halfway: -/+22.5 m for ``dd``,
    -/+15 m/s for ``dv``, 1/6 and 5/6 of the output ranges)."""
    sigmoid_edge_membership: float = 0.95
    """Membership of the outer sigmoids at their universe end; sets the slope (open; 0.95 makes
    them smooth, as the paper asks, while SN is still 0.05 at MN's peak)."""

    def __post_init__(self) -> None:
        for name in ("dd_range_m", "dv_range_mps", "w_d_range", "w_v_range", "w_a_range"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"{name} must be a finite (low, high) with low < high: {(lo, hi)}")
        if self.output_points < 11:
            raise ValueError(f"output_points must be >= 11: {self.output_points}")
        if not 0.0 < self.sigmoid_crossover < 1.0:
            raise ValueError(f"sigmoid_crossover must be in (0, 1): {self.sigmoid_crossover}")
        if not 0.5 < self.sigmoid_edge_membership < 1.0:
            raise ValueError(
                f"sigmoid_edge_membership must be in (0.5, 1): {self.sigmoid_edge_membership}"
            )

    def universe(self, variable: Variable) -> tuple[float, float]:
        """``(low, high)`` of ``variable`` (one of ``VARIABLES``)."""
        ranges = {
            "dd": self.dd_range_m,
            "dv": self.dv_range_mps,
            "w_d": self.w_d_range,
            "w_v": self.w_v_range,
            "w_a": self.w_a_range,
        }
        if variable not in ranges:
            raise KeyError(f"unknown fuzzy variable {variable!r}; choose one of {VARIABLES}")
        lo, hi = ranges[variable]
        return float(lo), float(hi)

    def output_universe(self, variable: Variable) -> np.ndarray:
        """The ``output_points`` samples of an output universe used for the centroid."""
        if variable not in OUTPUTS:
            raise KeyError(f"{variable!r} is not an output; choose one of {OUTPUTS}")
        lo, hi = self.universe(variable)
        return np.linspace(lo, hi, self.output_points)


def set_shapes(variable: Variable, params: FuzzyParams | None = None) -> tuple[Shape, ...]:
    """Membership shapes of ``variable``'s sets, evenly spread over its universe (module doc)."""
    params = params or FuzzyParams()
    lo, hi = params.universe(variable)
    labels = INPUT_SETS if variable in INPUTS else OUTPUT_SETS
    n = len(labels)
    step = (hi - lo) / (n - 1)
    anchors = [lo + k * step for k in range(n)]
    # Sigmoid: centre a fraction of the way from the neighbour's peak to the end; the slope makes
    # mu(end) = sigmoid_edge_membership.
    offset = params.sigmoid_crossover * step
    slope = math.log(params.sigmoid_edge_membership / (1.0 - params.sigmoid_edge_membership)) / (
        step - offset
    )
    shapes: list[Shape] = [(labels[0], "sig", (anchors[1] - offset, -slope))]
    for k in range(1, n - 1):
        shapes.append((labels[k], "tri", (anchors[k - 1], anchors[k], anchors[k + 1])))
    shapes.append((labels[-1], "sig", (anchors[-2] + offset, slope)))
    return tuple(shapes)


def _shape_membership(kind: str, p: tuple[float, ...], x: np.ndarray) -> np.ndarray:
    if kind == "tri":
        a, b, c = p
        return np.clip(np.minimum((x - a) / (b - a), (c - x) / (c - b)), 0.0, 1.0)
    centre, slope = p
    return 1.0 / (1.0 + np.exp(-slope * (x - centre)))


def membership(
    variable: Variable, x: float | np.ndarray, params: FuzzyParams | None = None
) -> dict[str, np.ndarray]:
    """Membership of ``x`` in each set of ``variable``: ``{set label: mu(x)}`` (no saturation)."""
    x = np.asarray(x, dtype=float)
    return {label: _shape_membership(kind, p, x) for label, kind, p in set_shapes(variable, params)}


class FuzzyWeightScheduler:
    """Mamdani scheduler ``(dd, dv) -> (w_d, w_v, w_a)`` of Table 1 (SPEC 6).

    Everything that does not depend on the inputs is precomputed: the output-set curves on the
    discretised universes, the centroid weights and, per output and output set, a mask of the
    rules pointing to it. A call then costs 10 scalar memberships, the 25 firing strengths (outer
    minimum), the level of each output set (maximum firing among its rules), the aggregated curve
    ``max_s min(level_s, curve_s)`` and the centroid, with no Python loop over rules.
    """

    def __init__(self, params: FuzzyParams | None = None) -> None:
        self.params = params or FuzzyParams()
        self.rules = rule_table()
        self._input_shapes = {v: set_shapes(v, self.params) for v in INPUTS}
        self._limits = {v: self.params.universe(v) for v in INPUTS}
        universes = np.stack([self.params.output_universe(v) for v in OUTPUTS])  # (3, P)
        self._curves = np.stack(  # (3 outputs, 4 sets, P)
            [
                np.stack([membership(v, universes[j], self.params)[s] for s in OUTPUT_SETS])
                for j, v in enumerate(OUTPUTS)
            ]
        )
        # Trapezoidal quadrature weights: centroid of the piecewise-linear aggregated curve.
        quad = np.ones(self.params.output_points)
        quad[[0, -1]] = 0.5
        self._den_weights = np.broadcast_to(quad, universes.shape).copy()  # (3, P)
        self._num_weights = self._den_weights * universes  # (3, P)
        self._midpoints = universes.mean(axis=1)
        # mask[j, s, r]: rule r (row-major over (dd set, dv set)) gives output j the set s.
        mask = np.zeros((len(OUTPUTS), len(OUTPUT_SETS), len(INPUT_SETS) ** 2))
        for r, key in enumerate((a, b) for a in INPUT_SETS for b in INPUT_SETS):
            for j, out_set in enumerate(self.rules[key]):
                mask[j, OUTPUT_SETS.index(out_set), r] = 1.0
        self._mask = mask
        self._mask_t = mask.reshape(-1, mask.shape[-1]).T.copy()  # (25, 12) for the grid path

    def _scalar_memberships(self, variable: str, x: float) -> list[float]:
        lo, hi = self._limits[variable]
        x = min(max(x, lo), hi)  # saturation
        mu = []
        for _label, kind, p in self._input_shapes[variable]:
            if kind == "tri":
                a, b, c = p
                mu.append(max(0.0, min((x - a) / (b - a), (c - x) / (c - b), 1.0)))
            else:
                z = -p[1] * (x - p[0])
                mu.append(1.0 / (1.0 + math.exp(z)) if z < 700.0 else 0.0)
        return mu

    def weights(self, dd_m: float, dv_mps: float) -> tuple[float, float, float]:
        """``(w_d, w_v, w_a)`` for distance error ``dd_m`` and relative speed ``dv_mps``.

        Inputs outside their universes saturate at the universe edge.
        """
        mu_dd = np.array(self._scalar_memberships("dd", float(dd_m)))
        mu_dv = np.array(self._scalar_memberships("dv", float(dv_mps)))
        firing = np.minimum.outer(mu_dd, mu_dv).ravel()  # (25,), row-major (dd, dv)
        levels = (self._mask * firing).max(axis=2)  # (3, 4)
        aggregated = np.minimum(levels[:, :, None], self._curves).max(axis=1)  # (3, P)
        num = (aggregated * self._num_weights).sum(axis=1)
        den = (aggregated * self._den_weights).sum(axis=1)
        out = np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), self._midpoints)
        return float(out[0]), float(out[1]), float(out[2])

    def weights_grid(
        self, dd_m: np.ndarray, dv_mps: np.ndarray, chunk: int = 1024
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised ``weights``: ``dd_m`` and ``dv_mps`` broadcast against each other (pass
        ``np.meshgrid`` output for a surface); returns ``(w_d, w_v, w_a)`` arrays of that shape.

        ``chunk`` bounds the memory of the intermediate ``(chunk, 3, 4, P)`` array.
        """
        dd, dv = np.broadcast_arrays(np.asarray(dd_m, float), np.asarray(dv_mps, float))
        shape = dd.shape
        dd = np.clip(dd.ravel(), *self._limits["dd"])
        dv = np.clip(dv.ravel(), *self._limits["dv"])
        mu_dd = np.stack(list(membership("dd", dd, self.params).values()), axis=1)  # (N, 5)
        mu_dv = np.stack(list(membership("dv", dv, self.params).values()), axis=1)
        firing = np.minimum(mu_dd[:, :, None], mu_dv[:, None, :]).reshape(dd.size, -1)  # (N, 25)
        out = np.empty((dd.size, len(OUTPUTS)))
        for start in range(0, dd.size, chunk):
            f = firing[start : start + chunk]
            levels = (f[:, :, None] * self._mask_t[None]).max(axis=1)  # (n, 12)
            levels = levels.reshape(-1, len(OUTPUTS), len(OUTPUT_SETS))  # (n, 3, 4)
            agg = np.minimum(levels[..., None], self._curves[None]).max(axis=2)  # (n, 3, P)
            num = (agg * self._num_weights).sum(axis=2)
            den = (agg * self._den_weights).sum(axis=2)
            safe = np.where(den > 0.0, den, 1.0)
            out[start : start + chunk] = np.where(den > 0.0, num / safe, self._midpoints)
        return tuple(out[:, j].reshape(shape) for j in range(len(OUTPUTS)))  # type: ignore[return-value]

    def membership(self, variable: Variable, x: float | np.ndarray) -> dict[str, np.ndarray]:
        """Membership of ``x`` in each set of ``variable`` under this scheduler's parameters."""
        return membership(variable, x, self.params)
