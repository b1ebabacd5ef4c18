"""Fixed angles of the structured route: the roots of an irreducible factor over the
field (exact where linear or quadratic, high-precision numbers otherwise) and the angles
2 atan(u) they give, with their exact cosine and sine where known.
"""

from __future__ import annotations

import mpmath
import numpy as np
import sympy as sp

from loopmodes.algebra.angles import exact_angle_text
from loopmodes.families.rrrrs.pieces import Angle
from loopmodes.families.rrrrs.setting import PRECISION
from loopmodes.tolerance import EXACTLY_REAL, SAME_ANGLE

U_INFINITY = "oo"
"""The root u = oo of a degree drop (theta = pi)."""

_AT_MINUS_PI = 1e-15
"""Radians: an angle this close above -pi is written as pi."""


def factor_roots(field, factor) -> list:
    """Roots of an irreducible univariate factor: field elements if linear, SymPy
    numbers if quadratic, else complex numbers."""
    coeffs = [field.zero] * (factor.degree() + 1)
    for (j,), c in factor.terms():
        coeffs[j] = c
    if factor.degree() == 1:
        return [("field", -coeffs[0] / coeffs[1])]
    sym = [field.to_sympy(c) for c in coeffs]
    if factor.degree() == 2:
        a, b, c = sym[2], sym[1], sym[0]
        disc = sp.sqrtdenest(sp.sqrt(tidy(b * b - 4 * a * c)))
        return [("exact", tidy((-b + sign * disc) / (2 * a))) for sign in (1, -1)]
    with mpmath.workdps(PRECISION):
        numeric = mpmath.polyroots(
            [mpmath.mpc(sp.N(c, PRECISION + 10)) for c in reversed(sym)],
            maxsteps=200,
            extraprec=200,
        )
    return [("numeric", mpmath.mpc(r)) for r in numeric]


def angle_from_u(field, root) -> Angle:
    """The angle 2 atan(u) of a root of a factor (``"oo"``: pi)."""
    if isinstance(root, str):
        return angle_from_field(field, -field.one, field.zero)
    kind, value = root
    if kind == "field":
        d = field.one + value * value
        return angle_from_field(field, (field.one - value * value) / d, 2 * value / d)
    if kind == "exact":
        c = tidy((1 - value**2) / (1 + value**2))
        s = tidy(2 * value / (1 + value**2))
        with mpmath.workdps(PRECISION):
            cm, sm = mpmath.mpc(sp.N(c, PRECISION + 10)), mpmath.mpc(sp.N(s, PRECISION + 10))
            return numeric_angle(cm, sm, exact=(c, s))
    with mpmath.workdps(PRECISION):
        u = value
        return numeric_angle((1 - u * u) / (1 + u * u), 2 * u / (1 + u * u))


def angle_from_field(field, c, s) -> Angle:
    """The angle with cosine c and sine s, elements of the field."""
    cs, ss = field.to_sympy(c), field.to_sympy(s)
    with mpmath.workdps(PRECISION):
        cm, sm = mpmath.mpc(sp.N(cs, PRECISION + 10)), mpmath.mpc(sp.N(ss, PRECISION + 10))
        angle = numeric_angle(cm, sm, exact=(cs, ss))
    return Angle(value=angle.value, cos=cs, sin=ss, text=angle.text, mp=angle.mp,
                 field=(c, s))  # fmt: skip


def numeric_angle(cm, sm, exact=None) -> Angle:
    """The angle with cosine ``cm`` and sine ``sm`` (mpmath numbers, complex allowed),
    with its exact cosine and sine ``exact`` (SymPy numbers) if given."""
    value = complex(-1j * mpmath.log(cm + 1j * sm))
    if abs(value.imag) < EXACTLY_REAL:
        real = value.real
        if real <= -np.pi + _AT_MINUS_PI:
            real = float(np.pi)
        value = complex(real)
        text = exact_angle_text(cm.real, sm.real, real, exact)
    else:
        text = f"{value.real:.12g}{value.imag:+.12g}j"
    return Angle(value=value, cos=exact[0] if exact else None,
                 sin=exact[1] if exact else None, text=text, mp=(cm, sm))  # fmt: skip


def tidy(value: sp.Expr) -> sp.Expr:
    """An exact algebraic number with rational denominators, expanded. (Not nsimplify:
    with large integers under a square root it can return a different number, even 0.)"""
    numerator, denominator = sp.fraction(sp.together(value))
    return sp.expand(sp.radsimp(sp.expand(numerator) / sp.expand(denominator)))


def same_angle(a: Angle, b: Angle) -> bool:
    """True if two angles agree modulo 2 pi (to 1e-9)."""
    return abs(np.exp(1j * complex(a.value)) - np.exp(1j * complex(b.value))) < SAME_ANGLE
