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

X, Y, U = sp.symbols("x y u")
"""The half-angle variables of two joints and the family coordinate."""


class NotTreated(AnalysisError):
    """The family is not one the exact special values are computed for (the message says
    which ones are)."""


class ParameterUnused(NotTreated):
    """The free parameter does not enter the loop's D-H table."""


@dataclass(frozen=True)
class FamilyData:
    """The D-H values of a family in the coordinate u.

    Attributes
    ----------
    parameter : str
    kind : {"length", "twist"}
    scale : sympy.Expr
        For a twist family: radians of twist per unit of the parameter; 1 for lengths.
    cos_sin : tuple of (sympy.Expr, sympy.Expr)
        cos(alpha_i), sin(alpha_i) per joint (rational functions of u, or numbers).
    lengths : tuple of (sympy.Expr, sympy.Expr)
        (a_i, d_i) per joint.
    center : tuple of sympy.Expr or None
        The spherical joint's centre, or None for a rigid closure.
    denominators : tuple of sympy.Expr
        Polynomials in u that the twists' cosines and sines divide by (``1 + u^2``).
    """

    parameter: str
    kind: str
    scale: sp.Expr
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


def family_data(mechanism: Mechanism, parameter: str) -> FamilyData:
    """The mechanism's D-H values with ``parameter`` as the family coordinate.

    Raises
    ------
    ParameterUnused
        If the parameter enters no D-H value.
    NotTreated
        If it enters both a twist and a length, or a twist not of the form
        ``+-scale * parameter``, or a revolute joint is not the only kind of joint.
    """
    if not all(j.revolute for j in mechanism.joints):
        raise NotTreated("the exact special values are computed for revolute joints only")
    p = sp.Symbol(parameter, real=True)
    fixed = {k: v for k, v in mechanism.parameters.items() if k != parameter}
    rows = [
        tuple(sp.simplify(substitute(getattr(j, key), fixed)) for key in ("alpha", "a", "d"))
        for j in mechanism.joints
    ]
    center = None
    if mechanism.closure.type == "spherical":
        center = tuple(sp.simplify(substitute(c, fixed)) for c in mechanism.closure.center)
    in_twist = any(alpha.has(p) for alpha, _, _ in rows)
    in_length = any(a.has(p) or d.has(p) for _, a, d in rows) or any(c.has(p) for c in center or ())
    if not in_twist and not in_length:
        raise ParameterUnused(
            f"the parameter {parameter!r} does not enter the loop's D-H table (the family "
            f"would not change)"
        )
    if in_twist and in_length:
        raise NotTreated(
            f"the parameter {parameter!r} enters both a twist and a length; the exact special "
            f"values need one kind"
        )
    if in_twist:
        scale, cos_sin = _twists(rows, p)
        denominators: tuple[sp.Expr, ...] = (1 + U**2,)
    else:
        scale, cos_sin, denominators = sp.Integer(1), [exact_cos_sin(a) for a, _, _ in rows], ()
    lengths = tuple((a.subs(p, U), d.subs(p, U)) for _, a, d in rows)
    if center is not None:
        center = tuple(c.subs(p, U) for c in center)
    return FamilyData(
        parameter=parameter,
        kind="twist" if in_twist else "length",
        scale=scale,
        cos_sin=tuple(cos_sin),
        lengths=lengths,
        center=center,
        denominators=denominators,
    )


def _twists(rows, p: sp.Symbol):
    scales = set()
    for alpha, _, _ in rows:
        if alpha.has(p):
            ratio = sp.simplify(alpha / p)
            if ratio.has(p):
                raise NotTreated(
                    f"the twist {alpha} is not a multiple of {p}; the exact special values "
                    f"need twists equal to +-c * {p}"
                )
            scales.add(sp.Abs(ratio))
    if len(scales) != 1:
        raise NotTreated(f"the twists that depend on {p} must all be +-c * {p}, one c")
    scale = scales.pop()
    cos_u, sin_u = (1 - U**2) / (1 + U**2), 2 * U / (1 + U**2)
    pairs = []
    for alpha, _, _ in rows:
        if alpha.has(p):
            pairs.append((cos_u, sp.sign(sp.simplify(alpha / p)) * sin_u))
        else:
            pairs.append(exact_cos_sin(alpha))
    return scale, pairs
