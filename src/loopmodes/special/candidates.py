"""The finitely many values where a family's curve can change, exactly.

For a value u of the family coordinate, let C_u be the zero set of the family polynomial
G (`loopmodes.special.family_curve`) on P^1 x P^1, of bidegree (d1, d2) with d1, d2 >= 1.
If C_u is *smooth*:

- it is irreducible over C: two components of a curve on P^1 x P^1 of bidegrees (a, b)
  and (c, e) meet in ``a e + b c`` points, which is 0 only when both are unions of lines
  of one ruling, and then G would have bidegree (d1, 0) or (0, d2);
- it has no singular points, so the member has no transitions, no singular
  configurations and no isolated real configurations;
- over an interval of values where every C_u is smooth, the real curves form a smooth
  proper family, so they are isotopic (Ehresmann): the number of real circuits, and
  whether there is any real point at all, is the same across the interval.

So the member's signature is constant on every interval of values free of the
*exceptional set*: the values where C_u is singular somewhere on P^1 x P^1 (complex
points and points at theta = pi included) together with the values where the
construction changes (`FamilyCurve.exceptional`). The singular values are the zeros of
the eliminants ``(G, G_x, G_y) ∩ Q[u]`` on the four affine charts of P^1 x P^1 (x or
1/x, y or 1/y), computed by Singular (``eliminate``), exactly. The exceptional set is
the zero set of their product with the construction's polynomials, factored over Q.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import sympy as sp

from loopmodes.algebra.parse import parse_polynomial
from loopmodes.algebra.singular import SingularFailed, run_singular
from loopmodes.algebra.terms import terms_text
from loopmodes.errors import AnalysisError
from loopmodes.special.family_curve import FamilyCurve, U, X, Y

_BEGIN, _END = "@@BEGIN", "@@END"
CHARTS = ("(x, y)", "(1/x, y)", "(x, 1/y)", "(1/x, 1/y)")


class EverySingular(AnalysisError):
    """Every member's curve is singular: the smoothness argument does not apply."""


@dataclass(frozen=True)
class Exceptional:
    """The exceptional set of a family, as irreducible polynomials in u.

    Attributes
    ----------
    factors : tuple of sympy.Poly
        Distinct irreducible factors over Q (monic, in u) of the singular eliminants and
        of the construction's polynomials.
    singular : tuple of sympy.Poly
        The eliminant of each chart (`CHARTS`), monic; 1 where the chart has no singular
        point for any value.
    """

    factors: tuple[sp.Poly, ...]
    singular: tuple[sp.Poly, ...]


def exceptional_set(curve: FamilyCurve, *, timeout: float, cancel=None) -> Exceptional:
    """The exceptional set of a family (see the module docstring).

    Parameters
    ----------
    curve : FamilyCurve
    timeout : float
        Seconds for Singular.
    cancel : threading.Event, optional

    Raises
    ------
    EverySingular
        If some chart's eliminant is 0: every member's curve is singular.
    SingularError
        From the Singular run (a time-out included).
    """
    charts = [_chart(curve.polynomial, curve.bidegree, flip) for flip in
              ((False, False), (True, False), (False, True), (True, True))]  # fmt: skip
    run = run_singular(_script(charts), timeout=timeout, cancel=cancel)
    eliminants = _read(run.output)
    if any(e.is_zero for e in eliminants):
        raise EverySingular(
            "every member's curve is singular (for instance a family in which a "
            "parallelogram or a folded link persists), so the smoothness argument for the "
            "exact special values does not apply"
        )
    pieces = [*eliminants, *curve.exceptional]
    factors: dict[sp.Expr, sp.Poly] = {}
    for piece in pieces:
        if piece.degree() <= 0:
            continue
        for factor, _ in sp.factor_list(piece.as_expr(), U)[1]:
            f = sp.Poly(factor, U, domain=sp.QQ).monic()
            factors.setdefault(f.as_expr(), f)
    ordered = sorted(factors.values(), key=lambda f: (f.degree(), str(f.as_expr())))
    return Exceptional(factors=tuple(ordered), singular=tuple(eliminants))


def _chart(poly: sp.Poly, bidegree: tuple[int, int], flip: tuple[bool, bool]) -> sp.Poly:
    """G on one affine chart: ``x^d1 G(1/x, y)`` for a flipped x, and so on."""
    expr = poly.as_expr()
    d1, d2 = bidegree
    if flip[0]:
        expr = sp.expand(expr.subs(X, 1 / X) * X**d1)
    if flip[1]:
        expr = sp.expand(expr.subs(Y, 1 / Y) * Y**d2)
    return sp.Poly(expr, X, Y, U, domain=sp.QQ)


def _script(charts) -> str:
    lines = ["ring R=0,(x,y,u),dp;", "short=0;", "poly g; ideal E; int j;", f'print("{_BEGIN}");']
    for chart in charts:
        terms = {m: Fraction(int(c.p), int(c.q)) for m, c in chart.terms()}
        lines.append(f"g={terms_text(terms, ['x', 'y', 'u'])};")
        lines.append("E=eliminate(ideal(g,diff(g,x),diff(g,y)),x*y);")
        lines.append('print("@@CHART");')
        lines.append('for (j=1; j<=ncols(E); j++) { print("@@E "+string(E[j])); }')
    lines.append(f'print("{_END}");')
    return "\n".join(lines)


def _read(output: str) -> list[sp.Poly]:
    lines = [line.strip() for line in output.splitlines()]
    try:
        body = lines[lines.index(_BEGIN) + 1 : lines.index(_END)]
    except ValueError:
        raise SingularFailed("special values: incomplete Singular output", output=output) from None
    names = {"u": U}
    out: list[list[sp.Expr]] = []
    for line in body:
        if line == "@@CHART":
            out.append([])
        elif line.startswith("@@E ") and out:
            out[-1].append(parse_polynomial(line[4:], names))
    if len(out) != len(CHARTS):
        raise SingularFailed("special values: unreadable Singular output", output=output)
    eliminants = []
    for generators in out:
        g = sp.Integer(0)
        for generator in generators:
            g = sp.gcd(g, generator)
        poly = sp.Poly(g, U, domain=sp.QQ)
        eliminants.append(poly.monic() if not poly.is_zero and poly.degree() > 0 else poly)
    return eliminants
