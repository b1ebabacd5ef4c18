"""A loop's D-H values with one parameter left free, for constructions over a family.

The family coordinate u is the free parameter itself when it is a length (it may enter
any a, d or closure value, as a polynomial or rational function), or ``tan(alpha / 2)``
when it is a twist: every twist that depends on it must be ``+-scale * parameter``, so
that its cosine and sine are ``(1 - u^2) / (1 + u^2)`` and ``+-2 u / (1 + u^2)``. The other
parameters are fixed at their values (exact numbers, possibly irrational).

A construction (a four-bar's cut) returns its `CurveParts`: a polynomial in the
half-angles x, y of two joints and u, and what it needs to be valid.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.fields import exact_cos_sin
from loopmodes.errors import AnalysisError
from loopmodes.model.expressions import substitute
from loopmodes.model.mechanism import Mechanism

X, Y, U, V = sp.symbols("x y u v")
"""The half-angle variables of two joints and the family coordinates (one or two)."""
SYMBOLS = (U, V)


class NotTreated(AnalysisError):
    """The family is not one the exact special values are computed for (the message says
    which ones are)."""


class SpatialLoop(NotTreated):
    """A spatial four-joint loop: neither planar nor spherical (its members are treated as
    rigid loops, `loopmodes.special.rigid_family`)."""


class OneParameter:
    """What every one-parameter construction of `loopmodes.special` offers: its free
    parameter and the map between its values and the family coordinate u (the
    subclass has the attribute ``coordinates``, a tuple of `Coordinate`)."""

    coordinates: tuple

    @property
    def parameter(self) -> str:
        """The free parameter's name."""
        return self.coordinates[0].parameter

    def parameter_value(self, u: sp.Expr) -> sp.Expr:
        """The parameter's exact value at family coordinate ``u``."""
        return self.coordinates[0].value(u)

    def coordinate(self, value: sp.Expr) -> sp.Expr:
        """The family coordinate u of a parameter value (exact)."""
        return self.coordinates[0].of(value)


def u_numerators(quantities) -> list[sp.Poly]:
    """The numerators, as polynomials in u over Q, of the quantities that depend on u
    (their zeros are values where a construction divides by zero or lifts with zero)."""
    out = []
    for quantity in quantities:
        numerator = sp.fraction(sp.together(sp.sympify(quantity)))[0]
        if numerator.has(U):
            out.append(sp.Poly(numerator, U, domain=sp.QQ))
    return out


class ParameterUnused(NotTreated):
    """The free parameter does not enter the loop's D-H table."""


@dataclass(frozen=True)
class Coordinate:
    """One free parameter and its family coordinate.

    Attributes
    ----------
    parameter : str
    kind : {"length", "twist"}
        ``"length"``: the coordinate is the parameter; ``"twist"``: it is
        ``tan(scale * parameter / 2)``.
    scale : sympy.Expr
        Radians of twist per unit of the parameter; 1 for a length.
    symbol : sympy.Symbol
        ``u`` (first parameter) or ``v`` (second).
    """

    parameter: str
    kind: str
    scale: sp.Expr
    symbol: sp.Symbol

    def value(self, t: sp.Expr) -> sp.Expr:
        """The parameter's exact value at coordinate ``t``."""
        return t if self.kind == "length" else 2 * sp.atan(t) / self.scale

    def of(self, value: sp.Expr) -> sp.Expr:
        """The coordinate of a parameter value (exact)."""
        value = sp.sympify(value)
        return value if self.kind == "length" else sp.tan(value * self.scale / 2)

    def numeric(self, value):
        """`of` for floats or arrays of parameter values (numpy)."""
        import numpy as np

        value = np.asarray(value, dtype=float)
        return value if self.kind == "length" else np.tan(float(self.scale) * value / 2)

    def text(self) -> str:
        """``u = a4`` or ``u = tan(pi*b/360)``."""
        half = self.scale * sp.Symbol(self.parameter) / 2
        return f"{self.symbol} = " + (self.parameter if self.kind == "length" else f"tan({half})")


@dataclass(frozen=True)
class FamilyData:
    """The D-H values of a family in its coordinates.

    Attributes
    ----------
    coordinates : tuple of Coordinate
        One per free parameter.
    cos_sin : tuple of (sympy.Expr, sympy.Expr)
        cos(alpha_i), sin(alpha_i) per joint (rational functions of u, or numbers).
    lengths : tuple of (sympy.Expr, sympy.Expr)
        (a_i, d_i) per joint.
    center : tuple of sympy.Expr or None
        The spherical joint's centre, or None for a rigid closure.
    denominators : tuple of sympy.Expr
        Polynomials in the coordinates that the twists' cosines and sines divide by
        (``1 + u^2``).
    """

    coordinates: tuple[Coordinate, ...]
    cos_sin: tuple[tuple[sp.Expr, sp.Expr], ...]
    lengths: tuple[tuple[sp.Expr, sp.Expr], ...]
    center: tuple[sp.Expr, ...] | None
    denominators: tuple[sp.Expr, ...]


@dataclass(frozen=True)
class CurveParts:
    """What a construction gives: the family's curve and the conditions of its validity.

    Attributes
    ----------
    main : sympy.Expr
        Polynomial in x, y (coefficients rational functions of u and exact numbers) whose
        zero set, for each u where the construction is valid, is the curve the member's
        configuration set is isomorphic to on its real points (x, y real, infinity
        included).
    formal : (int, int)
        Degrees of ``main`` as a form on P^1 x P^1 (x = oo is theta = pi).
    nonzero : tuple of sympy.Expr
        Quantities (in u) the construction divides by or lifts with: each value where one
        of them vanishes is exceptional.
    kept : (int, int)
        The joints whose half-angles are x and y.
    construction : str
        How the other joints follow (for the proof).
    geometry : str
        A name for the kind of loop (``"planar 4R"``, ``"spherical 4R"``).
    """

    main: sp.Expr
    formal: tuple[int, int]
    nonzero: tuple[sp.Expr, ...]
    kept: tuple[int, int]
    construction: str
    geometry: str


def family_data(mechanism: Mechanism, parameters) -> FamilyData:
    """The mechanism's D-H values with ``parameters`` (one or two names) as coordinates.

    Raises
    ------
    ParameterUnused
        If a parameter enters no D-H value.
    NotTreated
        If a parameter enters both a twist and a length, a twist is not of the form
        ``+-scale * parameter``, a twist depends on both parameters, or a joint is not
        revolute.
    """
    if not all(j.revolute for j in mechanism.joints):
        raise NotTreated("the exact special values are computed for revolute joints only")
    if isinstance(parameters, str):
        parameters = (parameters,)
    names = tuple(parameters)
    fixed = {k: v for k, v in mechanism.parameters.items() if k not in names}
    rows = [
        tuple(sp.simplify(substitute(getattr(j, key), fixed)) for key in ("alpha", "a", "d"))
        for j in mechanism.joints
    ]
    center = None
    if mechanism.closure.type == "spherical":
        center = tuple(sp.simplify(substitute(c, fixed)) for c in mechanism.closure.center)
    cos_sin = [exact_cos_sin(alpha) if not alpha.free_symbols else None
               for alpha, _, _ in rows]  # fmt: skip
    coordinates, denominators, replace = [], [], {}
    for name, symbol in zip(names, SYMBOLS, strict=False):
        p = sp.Symbol(name, real=True)
        in_twist = any(alpha.has(p) for alpha, _, _ in rows)
        in_length = any(a.has(p) or d.has(p) for _, a, d in rows) or any(
            c.has(p) for c in center or ()
        )
        if not in_twist and not in_length:
            raise ParameterUnused(
                f"the parameter {name!r} does not enter the loop's D-H table (the family "
                f"would not change)"
            )
        if in_twist and in_length:
            raise NotTreated(
                f"the parameter {name!r} enters both a twist and a length; the exact "
                f"special values need one kind"
            )
        if in_twist:
            scale = _twists(rows, p, symbol, cos_sin)
            denominators.append(1 + symbol**2)
        else:
            scale = sp.Integer(1)
            replace[p] = symbol
        coordinates.append(Coordinate(name, "twist" if in_twist else "length", scale, symbol))
    if any(pair is None for pair in cos_sin):
        raise NotTreated("a twist depends on more than one free parameter")
    lengths = tuple((a.xreplace(replace), d.xreplace(replace)) for _, a, d in rows)
    if center is not None:
        center = tuple(c.xreplace(replace) for c in center)
    return FamilyData(
        coordinates=tuple(coordinates),
        cos_sin=tuple(cos_sin),
        lengths=lengths,
        center=center,
        denominators=tuple(denominators),
    )


def _twists(rows, p: sp.Symbol, symbol: sp.Symbol, cos_sin: list) -> sp.Expr:
    """Fill ``cos_sin`` for the twists that depend on p (in the coordinate ``symbol``);
    return the scale."""
    scales = set()
    for alpha, _, _ in rows:
        if alpha.has(p):
            ratio = sp.simplify(alpha / p)
            if ratio.free_symbols:
                raise NotTreated(
                    f"the twist {alpha} is not a multiple of {p}; the exact special values "
                    f"need twists equal to +-c * {p}"
                )
            scales.add(sp.Abs(ratio))
    if len(scales) != 1:
        raise NotTreated(f"the twists that depend on {p} must all be +-c * {p}, one c")
    cos_t, sin_t = (1 - symbol**2) / (1 + symbol**2), 2 * symbol / (1 + symbol**2)
    for k, (alpha, _, _) in enumerate(rows):
        if alpha.has(p):
            cos_sin[k] = (cos_t, sp.sign(sp.simplify(alpha / p)) * sin_t)
    return scales.pop()
