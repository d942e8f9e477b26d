"""Quadratic-programme back-ends for the MPC of Eq. (24).

Both back-ends solve the same problem

    minimise 0.5 x' P x + q' x   subject to   l <= A x <= u,

set up once and then updated each control step (new ``q``, ``l``, ``u`` and, when the weights
change, new values of ``P``; ``A`` never changes). ``P`` is passed as a dense symmetric array: the
MPC's QP is tiny (8 variables), and each back-end converts it to the layout it needs.

- :class:`OsqpBackend`: OSQP 1.x (ADMM, the solver the paper names), sparse. Its sparsity pattern
  is the full upper triangle of ``P``, fixed at setup, so no entry can appear or vanish between
  updates whatever the weights; warm-started; tolerances tightened and solution polishing enabled
  so that the first move agrees with the exact optimum to better than 1e-4.
- :class:`DaqpBackend`: DAQP (dual active-set, dense). Rows of ``A`` that are a single unit entry
  become DAQP's simple variable bounds (cheaper for an active-set method); the other rows stay
  general constraints. The working set of the last solve warm-starts the next.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

import daqp
import numpy as np
import osqp
import scipy.sparse as sp


@dataclass(frozen=True)
class QpSolution:
    """Outcome of one QP solve."""

    x: np.ndarray
    """Primal solution (NaN-filled when the solve failed)."""
    status: str
    """Solver status in the back-end's own words (e.g. ``solved``, ``daqp:1``)."""
    ok: bool
    """``True`` when ``x`` is an optimal solution with finite entries."""


class QpBackend(Protocol):
    """A QP solver set up once and updated each step."""

    name: str

    def setup(
        self,
        P: np.ndarray,
        q: np.ndarray,
        A: np.ndarray,
        l: np.ndarray,  # noqa: E741 (OSQP's name)
        u: np.ndarray,
    ) -> None:
        """Build the solver workspace; ``P`` dense symmetric (n, n), ``A`` dense (m, n)."""

    def update(
        self,
        P: np.ndarray | None = None,
        q: np.ndarray | None = None,
        l: np.ndarray | None = None,  # noqa: E741 (OSQP's name)
        u: np.ndarray | None = None,
    ) -> None:
        """Replace the data given (same shapes as at setup); ``A`` is fixed."""

    def solve(self) -> QpSolution:
        """Solve the current problem (warm-started from the last solution)."""


def _dense(matrix: np.ndarray | sp.spmatrix) -> np.ndarray:
    return matrix.toarray() if sp.issparse(matrix) else np.asarray(matrix, dtype=float)


class OsqpBackend:
    """OSQP 1.x with a fixed upper-triangular pattern of ``P`` and warm starting."""

    name = "osqp"

    SETTINGS: ClassVar[dict[str, float | bool]] = {
        "eps_abs": 1e-7,
        "eps_rel": 1e-7,
        "eps_prim_inf": 1e-9,
        "eps_dual_inf": 1e-9,
        "max_iter": 100000,
        "adaptive_rho_interval": 25,
        "adaptive_rho_tolerance": 2.0,
        "polishing": True,
        "polish_refine_iter": 5,
        "warm_starting": True,
        "verbose": False,
    }
    """Default settings: tight enough for a first move within 1e-4 of the exact optimum; ADMM
    needs hundreds of iterations on this QP, hence the raised ``max_iter`` and the eager
    adaptation of ``rho`` (see docs/decisions.md, "OSQP settings")."""

    def __init__(self, **settings: float | bool) -> None:
        self.settings = {**self.SETTINGS, **settings}
        self._solver: osqp.OSQP | None = None
        self._rows: np.ndarray = np.empty(0, dtype=int)
        self._cols: np.ndarray = np.empty(0, dtype=int)
        self._n = 0

    def setup(
        self,
        P: np.ndarray,
        q: np.ndarray,
        A: np.ndarray,
        l: np.ndarray,  # noqa: E741 (OSQP's name)
        u: np.ndarray,
    ) -> None:
        """Set up OSQP; the pattern of ``P`` is its full upper triangle, column by column."""
        p = _dense(P)
        n = p.shape[0]
        # CSC order of the upper triangle: column j holds rows 0..j.
        cols = np.concatenate([np.full(j + 1, j) for j in range(n)])
        rows = np.concatenate([np.arange(j + 1) for j in range(n)])
        indptr = np.concatenate([[0], np.cumsum(np.arange(1, n + 1))])
        p_csc = sp.csc_matrix((p[rows, cols], rows, indptr), shape=(n, n))
        self._rows, self._cols, self._n = rows, cols, n
        self._solver = osqp.OSQP()
        self._solver.setup(
            p_csc,
            np.asarray(q, dtype=float),
            sp.csc_matrix(_dense(A)),
            np.asarray(l, dtype=float),
            np.asarray(u, dtype=float),
            **self.settings,
        )

    def update(
        self,
        P: np.ndarray | None = None,
        q: np.ndarray | None = None,
        l: np.ndarray | None = None,  # noqa: E741 (OSQP's name)
        u: np.ndarray | None = None,
    ) -> None:
        """Update vectors and, if given, the values of ``P`` (``update(Px=...)``)."""
        if self._solver is None:
            raise RuntimeError("OsqpBackend.update before setup")
        kwargs: dict[str, np.ndarray] = {}
        if q is not None:
            kwargs["q"] = np.asarray(q, dtype=float)
        if l is not None:
            kwargs["l"] = np.asarray(l, dtype=float)
        if u is not None:
            kwargs["u"] = np.asarray(u, dtype=float)
        if P is not None:
            kwargs["Px"] = _dense(P)[self._rows, self._cols]
        self._solver.update(**kwargs)

    def solve(self) -> QpSolution:
        """Solve; ``ok`` only for status ``solved`` (``solved inaccurate`` is a failure)."""
        if self._solver is None:
            raise RuntimeError("OsqpBackend.solve before setup")
        result = self._solver.solve(raise_error=False)
        x = np.array(result.x, dtype=float)
        ok = result.info.status_val == osqp.SolverStatus.OSQP_SOLVED and bool(
            np.all(np.isfinite(x))
        )
        return QpSolution(x=x if ok else np.full(self._n, np.nan), status=result.info.status, ok=ok)


class DaqpBackend:
    """DAQP (dense dual active-set) with unit rows of ``A`` as simple bounds."""

    name = "daqp"

    SETTINGS: ClassVar[dict[str, float]] = {"primal_tol": 1e-9, "iter_limit": 1000}
    """Default settings (DAQP's are already tight; the primal tolerance is tightened further)."""

    def __init__(self, **settings: float) -> None:
        self.settings = {**self.SETTINGS, **settings}
        self._model: daqp.Model | None = None
        self._n = 0
        self._bound_rows = np.empty(0, dtype=int)
        self._general_rows = np.empty(0, dtype=int)
        self._bound_vars = np.empty(0, dtype=int)
        self._upper = np.empty(0)
        self._lower = np.empty(0)
        self._h = self._f = self._a = np.empty(0)
        self._sense = np.empty(0, dtype=np.int32)

    def _split(self, a: np.ndarray) -> None:
        """Find rows ``e_j' x`` (one entry equal to 1): at most one per variable ``j``."""
        n = a.shape[1]
        bound_rows, bound_vars = [], []
        for i, row in enumerate(a):
            nz = np.flatnonzero(row)
            if nz.size == 1 and row[nz[0]] == 1.0 and nz[0] not in bound_vars:
                bound_rows.append(i)
                bound_vars.append(int(nz[0]))
        self._bound_rows = np.array(bound_rows, dtype=int)
        self._bound_vars = np.array(bound_vars, dtype=int)
        self._general_rows = np.setdiff1d(np.arange(a.shape[0]), self._bound_rows)
        self._n = n

    def _write_bounds(self, lower: np.ndarray | None, upper: np.ndarray | None) -> None:
        """Bounds in DAQP's layout: ``n`` simple bounds (+-inf when free), then general rows."""
        simple, general = slice(0, self._n), slice(self._n, None)
        if upper is not None:
            upper = np.asarray(upper, dtype=float)
            self._upper[simple] = np.inf
            self._upper[self._bound_vars] = upper[self._bound_rows]
            self._upper[general] = upper[self._general_rows]
        if lower is not None:
            lower = np.asarray(lower, dtype=float)
            self._lower[simple] = -np.inf
            self._lower[self._bound_vars] = lower[self._bound_rows]
            self._lower[general] = lower[self._general_rows]

    def setup(
        self,
        P: np.ndarray,
        q: np.ndarray,
        A: np.ndarray,
        l: np.ndarray,  # noqa: E741 (OSQP's name)
        u: np.ndarray,
    ) -> None:
        """Set up a DAQP workspace (the layout is decided here once)."""
        a = _dense(A)
        self._split(a)
        m = self._n + self._general_rows.size
        self._upper = np.empty(m)
        self._lower = np.empty(m)
        self._write_bounds(l, u)
        # Keep references to every array handed to DAQP: it may read them in place.
        self._h = np.ascontiguousarray(_dense(P))
        self._f = np.array(q, dtype=float)
        self._a = np.ascontiguousarray(a[self._general_rows])
        self._sense = np.zeros(m, dtype=np.int32)
        self._model = daqp.Model()
        self._model.settings = self.settings
        exitflag, _setup_time = self._model.setup(
            self._h, self._f, self._a, self._upper, self._lower, self._sense
        )
        if exitflag < 0:
            raise RuntimeError(f"DAQP setup failed with exit flag {exitflag}")

    def update(
        self,
        P: np.ndarray | None = None,
        q: np.ndarray | None = None,
        l: np.ndarray | None = None,  # noqa: E741 (OSQP's name)
        u: np.ndarray | None = None,
    ) -> None:
        """Update the data given; the working set of the last solve is kept (warm start)."""
        if self._model is None:
            raise RuntimeError("DaqpBackend.update before setup")
        self._write_bounds(l, u)
        if P is not None:
            self._h = np.ascontiguousarray(_dense(P))
        if q is not None:
            self._f = np.array(q, dtype=float)
        exitflag = self._model.update(
            H=None if P is None else self._h,
            f=None if q is None else self._f,
            bupper=None if u is None else self._upper,
            blower=None if l is None else self._lower,
        )
        if exitflag is not None and exitflag < 0:
            raise RuntimeError(f"DAQP update failed with exit flag {exitflag}")

    def solve(self) -> QpSolution:
        """Solve; ``ok`` for exit flag 1 (optimal) with a finite solution."""
        if self._model is None:
            raise RuntimeError("DaqpBackend.solve before setup")
        x, _fval, exitflag, _info = self._model.solve()
        x = np.array(x, dtype=float)
        ok = exitflag == 1 and bool(np.all(np.isfinite(x)))
        return QpSolution(x=x if ok else np.full(self._n, np.nan), status=f"daqp:{exitflag}", ok=ok)


BACKENDS: dict[str, type[OsqpBackend] | type[DaqpBackend]] = {
    "osqp": OsqpBackend,
    "daqp": DaqpBackend,
}
"""QP back-ends by name."""
