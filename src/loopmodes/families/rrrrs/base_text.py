"""How the structured route writes its polynomials and sheets as text."""

from __future__ import annotations

import sympy as sp

from loopmodes.families.rrrrs.pieces import Angle

ANGLE_NAMES = {"theta1": ("u", "cos(theta1)", "sin(theta1)"), "theta2": ("T", "cos(theta2)",
               "sin(theta2)")}  # fmt: skip
"""Per input angle: its half-angle tangent's name, and the names of its cosine and sine."""


def poly_text(poly) -> str:
    """A polynomial as text, with common factors pulled out for reading."""
    return str(sp.factor_terms(poly.as_expr())).replace("**", "^")


def raw_text(poly) -> str:
    """A polynomial as text, as it is."""
    return str(poly).replace("**", "^")


def factored_text(fibres, curves, show=poly_text) -> str:
    """The base polynomial as the product of its factors (fibres and curves: pairs of
    factor or None, multiplicity; None stands for a degree drop and is not printed)."""
    parts = []
    for factor, power in fibres + curves:
        if factor is None:
            continue
        text = f"({show(factor)})"
        parts.append(text if power == 1 else f"{text}^{power}")
    return " * ".join(parts) or "1"


def theta2_text(angles: list[Angle], fallback: str) -> str:
    """``theta2 = value`` for a single fixed angle, else the fallback."""
    if len(angles) == 1:
        return f"theta2 = {angles[0].text}"
    return fallback


def sheet_text(ring_x, coordinate, scale, root, denominator, parameter, other) -> str:
    """The rational sheet ``coordinate = scale * root / denominator`` over a base
    parameterised by ``parameter``, as a trigonometric polynomial where the base is a
    constant angle (``other[2]`` is 1 of ``ring_x``), else in the half-angle tangent."""
    name, cos_name, sin_name = ANGLE_NAMES[parameter]
    x = sp.Symbol("x")
    num = as_expression(root, x)
    den = as_expression(denominator, x)
    if other[2] == ring_x.one:
        # constant base: the ratio is a trigonometric polynomial in the parameter
        c, s = sp.Symbol(cos_name), sp.Symbol(sin_name)
        e = denominator.degree() // 2
        value = sp.factor_terms(sp.expand(scale * from_halfangle(sp.Poly(num, x), e, c, s)))
        return f"{coordinate} = {value}".replace("**", "^")
    t = sp.Symbol(name)
    value = sp.factor_terms(scale * num.subs(x, t) / den.subs(x, t))
    return f"{coordinate} = {value}".replace("**", "^")


def as_expression(poly, symbol) -> sp.Expr:
    """A univariate ring element as a SymPy expression in ``symbol``."""
    return sum(
        (poly.ring.domain.to_sympy(c) * symbol**j for (j,), c in poly.terms()), sp.Integer(0)
    )


def from_halfangle(poly: sp.Poly, e: int, c: sp.Symbol, s: sp.Symbol) -> sp.Expr:
    """P(x) / (1 + x^2)^e as a polynomial in cos and sin (x = tan(angle / 2))."""
    total = sp.Integer(0)
    for (j,), coeff in poly.as_dict(native=False).items() if poly.gens else []:
        m = j // 2
        if j % 2 == 0:
            term = (1 - c) ** m * (1 + c) ** (e - m)
        else:
            term = s * (1 - c) ** m * (1 + c) ** (e - m - 1)
        total += coeff * term / 2**e
    return sp.expand(total)
