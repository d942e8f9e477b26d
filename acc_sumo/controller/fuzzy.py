"""Fuzzy weight scheduler, Eq. (25)-(26) and Table 1.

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
``Q = (2.5, 3.3, 3.3)`` with ``theta = 5`` in steady following (see docs/decisions.md,
"Evenly spread membership shapes").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from acc_sumo.checks import require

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

FITTED_OUTPUT_SHAPE: tuple[float, float] = (0.8618, 0.9948)
"""``(crossover, edge membership)`` of the output sigmoids ``T`` and ``L``, fitted by
:func:`fit_output_shapes` to :data:`PRINTED_WEIGHTS` (provenance in :func:`fit_output_shapes`)."""

Variable = Literal["dd", "dv", "w_d", "w_v", "w_a"]
Shape = tuple[str, str, tuple[float, ...]]
"""``(set label, kind, parameters)``: kind ``"tri"`` with ``(a, b, c)`` (feet ``a``, ``c``, peak
``b``) or ``"sig"`` with ``(centre, slope)``, ``mu = 1 / (1 + exp(-slope (x - centre)))``."""


@dataclass(frozen=True)
class PrintedWeight:
    """A weight factor value the paper prints, with the inputs at the instant it refers to."""

    where: str
    """Where it is printed."""
    weight: Literal["Q_d", "Q_v", "Q_a"]
    """Which weight factor."""
    value: float
    """The printed value."""
    theta: float
    """The correction coefficient of Eq. (25) in that case (``Q = theta w``)."""
    inputs: tuple[tuple[float, float], ...]
    """``(dd, dv)`` at the instants the value refers to: our run of that case (open in the
    paper, which does not plot its inputs), sampled at 1 s."""


PRINTED_WEIGHTS: tuple[PrintedWeight, ...] = (
    PrintedWeight(
        where="Sec. 5.2 on Fig. 8(e): 'Q_d stays at 0.22 before 7.5 s due to the large "
        "inter-distance'",
        weight="Q_d",
        value=0.22,
        theta=5.0,
        # Fig. 8 dynamic MPC, ideal sensing, t = 0..7 s: dd 61 -> 17 m (saturated at 30 m
        # until ~4.8 s), dv -5 -> -6 m/s.
        inputs=(
            (61.0, -5.0),
            (55.0, -5.3),
            (48.0, -5.8),
            (42.0, -5.9),
            (36.0, -6.0),
            (30.0, -6.0),
            (24.0, -6.0),
            (19.0, -6.0),
        ),
    ),
)
"""Every weight value the paper prints as a number. The rest of its weight statements are
orderings or trends, which the fit does not target but which hold with the fitted shapes
(``tests/controller/test_fuzzy.py``): Sec. 5.2 on Fig. 8(e), 'Q_a and Q_v are greater than
Q_d' before 7.5 s; Sec. 5.1 on Fig. 7(e), at the cut-in 'Q_d increases sharply', 'Q_v
increases slightly', 'Q_a decreases', and after 10 s Q_d, Q_v fall and Q_a rises; Sec. 6.2 on
Fig. 13(e), a large Q_a while the gap is large, Q_d up and Q_a down as it closes; Sec. 4.2,
the ranges Q_d in [0, 7.5], Q_v, Q_a in [0, 5] with theta = 5. Fig. 7(e), 8(e) and 13(e) print
no other number, and Fig. 3 (the shapes) no value."""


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
    """Universes, discretisation and membership shapes of the scheduler (shapes open, Fig. 3)."""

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
    output_sigmoid_crossover: float | None = FITTED_OUTPUT_SHAPE[0]
    """``sigmoid_crossover`` of the outputs' outer sets ``T`` and ``L`` (the same for ``w_d``,
    ``w_v``, ``w_a``); ``None``: the inputs' value (evenly spread). Default: fitted to the
    weights the paper prints (:data:`FITTED_OUTPUT_SHAPE`)."""
    output_sigmoid_edge_membership: float | None = FITTED_OUTPUT_SHAPE[1]
    """``sigmoid_edge_membership`` of ``T`` and ``L``; ``None``: the inputs' value. Default:
    fitted (:data:`FITTED_OUTPUT_SHAPE`)."""

    def __post_init__(self) -> None:
        for name in ("dd_range_m", "dv_range_mps", "w_d_range", "w_v_range", "w_a_range"):
            lo, hi = getattr(self, name)
            ok = math.isfinite(lo) and math.isfinite(hi) and lo < hi
            require(ok, self, name, "a finite (low, high) pair with low < high")
        require(self.output_points >= 11, self, "output_points", ">= 11")
        for name in ("sigmoid_crossover", "output_sigmoid_crossover"):
            value = getattr(self, name)
            require(value is None or 0.0 < value < 1.0, self, name, "in (0, 1)")
        for name in ("sigmoid_edge_membership", "output_sigmoid_edge_membership"):
            value = getattr(self, name)
            require(value is None or 0.5 < value < 1.0, self, name, "in (0.5, 1)")

    def sigmoid_shape(self, variable: Variable) -> tuple[float, float]:
        """``(crossover, edge membership)`` of ``variable``'s outer sigmoid sets."""
        if variable in OUTPUTS:
            crossover = self.output_sigmoid_crossover
            edge = self.output_sigmoid_edge_membership
            return (
                self.sigmoid_crossover if crossover is None else crossover,
                self.sigmoid_edge_membership if edge is None else edge,
            )
        return self.sigmoid_crossover, self.sigmoid_edge_membership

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
    crossover, edge = params.sigmoid_shape(variable)
    offset = crossover * step
    slope = math.log(edge / (1.0 - edge)) / (step - offset)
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
    """Mamdani scheduler ``(dd, dv) -> (w_d, w_v, w_a)`` of Table 1.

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


EVEN_OUTPUT_SHAPE: tuple[float, float] = (0.5, 0.95)
"""``(crossover, edge membership)`` of evenly spread output sigmoids (the inputs' values)."""
_WEIGHT_INDEX = {"Q_d": 0, "Q_v": 1, "Q_a": 2}


def printed_weight_errors(params: FuzzyParams, printed=PRINTED_WEIGHTS) -> np.ndarray:
    """``ln(ours / printed)`` at every input sample of every printed weight."""
    scheduler = FuzzyWeightScheduler(params)
    errors = []
    for record in printed:
        j = _WEIGHT_INDEX[record.weight]
        for dd, dv in record.inputs:
            ours = record.theta * scheduler.weights(dd, dv)[j]
            errors.append(math.log(max(ours, 1e-9) / record.value))
    return np.array(errors)


def fit_output_shapes(
    printed=PRINTED_WEIGHTS, base: FuzzyParams | None = None, regularisation: float = 0.05
) -> tuple[float, float]:
    """Fit ``(crossover, edge membership)`` of the output sigmoids to the printed weights.

    Least squares (``scipy.optimize.least_squares``) over ``(crossover, logit(edge))`` of the
    log errors :func:`printed_weight_errors` plus ``regularisation`` times the distance to the
    evenly spread shapes (:data:`EVEN_OUTPUT_SHAPE`): one printed number cannot fix two
    parameters, so of the shapes that meet it the fit takes the one nearest the even spread.
    The inputs' shapes stay evenly spread (no printed value depends on them alone).

    Provenance of :data:`FITTED_OUTPUT_SHAPE`: this function with its defaults. The
    evenly spread shapes give ``Q_d`` 0.94-0.99 at the Fig. 8 samples (printed: 0.22).
    """
    from scipy.optimize import least_squares

    base = base or FuzzyParams()
    even = np.array([EVEN_OUTPUT_SHAPE[0], _logit(EVEN_OUTPUT_SHAPE[1])])

    def residuals(x: np.ndarray) -> np.ndarray:
        params = _with_output_shape(base, float(x[0]), _expit(float(x[1])))
        return np.append(printed_weight_errors(params, printed), regularisation * (x - even))

    lower, upper = [0.05, _logit(0.6)], [0.98, _logit(0.999)]
    fit = least_squares(residuals, even, bounds=(lower, upper), diff_step=1e-3)
    return round(float(fit.x[0]), 4), round(_expit(float(fit.x[1])), 4)


def _with_output_shape(base: FuzzyParams, crossover: float, edge: float) -> FuzzyParams:
    from dataclasses import replace

    return replace(base, output_sigmoid_crossover=crossover, output_sigmoid_edge_membership=edge)


def _logit(p: float) -> float:
    return math.log(p / (1.0 - p))


def _expit(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))
