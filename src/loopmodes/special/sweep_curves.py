"""The exact special values of a family as curves on a sweep's signature map.

When every varied parameter of a sweep's family is one of the map's axes and the family
is one `loopmodes.special.family_curve` treats, the exceptional set (without analysing
any member: the chart eliminants only, `candidates`, `plane`) is drawn on the map; for
other loops, the values where a member has a configuration that is not regular
(`loopmodes.special.critical_values`):
vertical lines on a strip, curves on a two-parameter map. Each is a function of the
plotted coordinates (degrees for twists, as the map draws them).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import sympy as sp

from loopmodes.algebra.parametric import NotTreated, U, V
from loopmodes.algebra.singular import SingularError
from loopmodes.limits import Deadline
from loopmodes.special.candidates import EverySingular, exceptional_set, irreducible_factors
from loopmodes.special.family_curve import family_curve

TIMEOUT = 30.0
"""Seconds for the eliminations (they take well under one for a four-bar)."""


def sweep_curves(family, x: str, y: str | None) -> tuple[list, str]:
    """The special curves of a sweep's map, and a note saying what was drawn or why not.

    Parameters
    ----------
    family : loopmodes.sweep.family.Family
    x, y : str
        The map's axes (``y`` None for a strip).

    Returns
    -------
    (list of callable, str)
        Functions ``f(X, Y)`` of the plotted coordinates whose zero sets are the special
        values; empty when the family is not treated.
    """
    names = (x,) if y is None else (x, y)
    if set(family.parameters) != set(names):
        return [], "special values not drawn: the family varies parameters off the map"
    values = {axis.name: axis.start for axis in family.axes}
    mechanism = replace(family.mechanism, parameters={**family.mechanism.parameters, **values})
    try:
        polynomials, coordinates = _special_polynomials(mechanism, names)
    except (NotTreated, EverySingular, SingularError) as exc:
        return [], f"special values not drawn: {exc}"
    degrees = dict(family.angle_parameters)
    cu = coordinates[0]
    cv = coordinates[1] if y is not None else None

    def to_u(value):  # plotted values are degrees for twists
        return cu.numeric(np.asarray(value) / degrees.get(cu.parameter, 1.0))

    def to_v(value):
        return cv.numeric(np.asarray(value) / degrees.get(cv.parameter, 1.0))

    functions = []
    for f in polynomials:
        numeric = sp.lambdify((U, V), f.as_expr(), "numpy")
        if cv is None:
            functions.append(lambda gx, gy, g=numeric: g(to_u(gx), 0.0) + 0 * gy)
        else:
            functions.append(lambda gx, gy, g=numeric: g(to_u(gx), to_v(gy)))
    return functions, f"exact special values drawn on the map ({len(functions)} polynomials)"


def _special_polynomials(mechanism, names: tuple[str, ...]) -> tuple[list, tuple]:
    """The special values' irreducible polynomials in u (and v) and the family
    coordinates: a four-bar's exceptional set (`candidates`, `plane`), else where a
    member has a configuration that is not regular (`critical_values`)."""
    if mechanism.n_joints == 4 and mechanism.closure.type == "rigid":
        curve = family_curve(mechanism, names)
        if len(names) == 1:
            return list(exceptional_set(curve, timeout=TIMEOUT).factors), curve.coordinates
        from loopmodes.special.plane import exceptional_curves

        return exceptional_curves(curve, Deadline.after(TIMEOUT)), curve.coordinates
    from loopmodes.special.critical_values import critical_values
    from loopmodes.special.mobility_values import family_ideal

    ideal = family_ideal(mechanism, names if len(names) == 2 else names[0])
    found = critical_values(mechanism, ideal, deadline=Deadline.after(TIMEOUT))
    symbols = (U, V) if len(names) == 2 else (U,)
    return list(irreducible_factors([*found.factors, *ideal.exceptional], symbols)), (
        ideal.coordinates
    )
