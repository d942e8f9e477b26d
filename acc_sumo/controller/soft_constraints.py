"""The MPC's soft-constraint families, Eq. (18)-(22): one table every user reads.

The MPC (slack order of ``eps``, the QP's rows), the metrics (``slack_<name>`` trace columns,
``soft_<name>_*`` and ``exceed_<name>_*`` keys) and the report all iterate
:data:`SOFT_CONSTRAINTS`; nothing else lists the families.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # only for the annotation: mpc imports this module
    from acc_sumo.controller.mpc import MpcParams


@dataclass(frozen=True)
class SoftConstraint:
    """One family of softened bounds of Eq. (22), relaxed by one slack ``eps_i``."""

    name: str
    """Short name in code, trace columns and metric keys (``slack_dd``, ``soft_dd_*``)."""
    quantity: str
    """What the family bounds, in words."""
    bound: str
    """The hard bound it relaxes, in the paper's symbols (Eq. 18-21)."""
    unit: str
    """Unit of the bound, of its relaxation ``|r| eps`` and of any excess over it."""
    equation: str
    """The paper's equation stating the hard bound (all are softened in Eq. 22)."""
    slack: str
    """The paper's relaxation factor of the family, ``eps_1`` .. ``eps_5`` (Eq. 22)."""
    relaxation: str
    """The paper's relaxation coefficients of the family, ``r_min^.``/``r_max^.`` (Eq. 22)."""
    params_field: str
    """The :class:`~acc_sumo.controller.mpc.MpcParams` field holding ``(low, high)``."""
    bounds_input: bool
    """``True`` for the families bounding the manipulated variable ``a_des`` and its move
    (Eq. 20), ``False`` for those bounding predicted outputs of Eq. (10) (Eq. 18, 19)."""

    def bounds(self, mpc: MpcParams) -> tuple[float, float]:
        """``(low, high)`` of this family in ``mpc``."""
        return getattr(mpc, self.params_field)


SOFT_CONSTRAINTS: tuple[SoftConstraint, ...] = (
    SoftConstraint(
        name="dd",
        quantity="distance error",
        bound="dd_min <= dd(k+i|k) <= dd_max",
        unit="m",
        equation="Eq. (18)",
        slack="eps_1",
        relaxation="r^dd",
        params_field="dd_bounds_m",
        bounds_input=False,
    ),
    SoftConstraint(
        name="dv",
        quantity="relative speed",
        bound="dv_min <= dv(k+i|k) <= dv_max",
        unit="m/s",
        equation="Eq. (18)",
        slack="eps_2",
        relaxation="r^dv",
        params_field="dv_bounds_mps",
        bounds_input=False,
    ),
    SoftConstraint(
        name="du",
        quantity="move of the input per control step",
        bound="du_min <= du(k+i|k) <= du_max",
        unit="m/s^2",
        equation="Eq. (20)",
        slack="eps_3",
        relaxation="r^du",
        params_field="du_bounds_mps2",
        bounds_input=True,
    ),
    SoftConstraint(
        name="u",
        quantity="input a_des",
        bound="a_min <= u(k+i|k) <= a_max",
        unit="m/s^2",
        equation="Eq. (20)",
        slack="eps_4",
        relaxation="r^a",
        params_field="u_bounds_mps2",
        bounds_input=True,
    ),
    SoftConstraint(
        name="v",
        quantity="host speed",
        bound="v_min <= v(k+i|k) <= v_max",
        unit="m/s",
        equation="Eq. (19)",
        slack="eps_5",
        relaxation="r^v",
        params_field="v_bounds_mps",
        bounds_input=False,
    ),
)
"""The five families in the order of the slack vector ``eps = [eps_1 .. eps_5]`` (Eq. 22)."""

_BY_NAME = {constraint.name: constraint for constraint in SOFT_CONSTRAINTS}


def family_names() -> tuple[str, ...]:
    """Names of the families in slack order: ``("dd", "dv", "du", "u", "v")``."""
    return tuple(constraint.name for constraint in SOFT_CONSTRAINTS)


def input_family_names() -> tuple[str, ...]:
    """Families bounding the input and its move (Eq. 20), in slack order."""
    return tuple(c.name for c in SOFT_CONSTRAINTS if c.bounds_input)


def output_family_names() -> tuple[str, ...]:
    """Families bounding predicted outputs (Eq. 18, 19), in slack order."""
    return tuple(c.name for c in SOFT_CONSTRAINTS if not c.bounds_input)


def soft_constraint(name: str) -> SoftConstraint:
    """The family called ``name``."""
    try:
        return _BY_NAME[name]
    except KeyError:
        known = family_names()
        raise KeyError(f"unknown soft-constraint family {name!r}; one of {known}") from None


def family_index(name: str) -> int:
    """Position of family ``name`` in the slack vector ``eps``."""
    return family_names().index(soft_constraint(name).name)
