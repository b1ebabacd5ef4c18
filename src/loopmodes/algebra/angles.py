"""Angles as readable exact text, and wrapping."""

from __future__ import annotations

from fractions import Fraction

import mpmath
import numpy as np
import sympy as sp

PI_MULTIPLE_TOLERANCE = 1e-11
"""Radians: default distance within which `pi_multiple` names a value as p*pi/q."""
_EXACT_AGREEMENT = 1e-40
"""Cosine and sine of a candidate multiple of pi this close (at high precision) are exact."""


def pi_multiple(
    value: float, *, max_denominator: int = 48, tolerance: float = PI_MULTIPLE_TOLERANCE
) -> str | None:
    """Text ``"p*pi/q"`` if ``value`` (radians) is within ``tolerance`` of a rational
    multiple of pi with denominator at most ``max_denominator``, else None."""
    ratio = Fraction(value / np.pi).limit_denominator(max_denominator)
    if abs(float(ratio) * np.pi - value) > tolerance:
        return None
    expr = sp.Rational(ratio.numerator, ratio.denominator) * sp.pi
    return "0" if expr == 0 else str(expr)


def exact_angle_text(cos_value, sin_value, value: float, exact=None) -> str:
    """Readable text of the angle with the given cosine and sine.

    Parameters
    ----------
    cos_value, sin_value : mpmath or SymPy numbers
        The cosine and sine, to high precision.
    value : float
        The angle, radians.
    exact : tuple of 2 sympy.Expr, optional
        Exact cosine and sine, used when the angle is no rational multiple of pi.

    Returns
    -------
    str
        ``"pi/4"`` when cosine and sine agree with a rational multiple of pi (denominator
        up to 48) to 40 digits; else ``"atan2(sin, cos)"`` with the exact values, or the
        decimal value.
    """
    text = pi_multiple(value)
    if text is not None:
        with mpmath.workdps(60):
            candidate = mpmath.mpf(sp.N(sp.sympify(text) / sp.pi, 70)) * mpmath.pi
            c = mpmath.mpmathify(_number(cos_value))
            s = mpmath.mpmathify(_number(sin_value))
            if (
                abs(mpmath.cos(candidate) - c) < _EXACT_AGREEMENT
                and abs(mpmath.sin(candidate) - s) < _EXACT_AGREEMENT
            ):
                return text
    if exact is not None:
        return f"atan2({sp.nsimplify(exact[1])}, {sp.nsimplify(exact[0])})"
    return f"{value:.12g}"


def _number(x):
    return sp.N(x, 70) if isinstance(x, sp.Basic) else x
