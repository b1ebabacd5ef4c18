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
Over a number field Q(w) (fixed values such as sqrt(2)) Singular works in Q(w)[x, y, u];
each polynomial in u it returns is replaced by its norm to Q[u] (the resultant with the
minimal polynomial of w), whose roots contain the original ones: the exceptional set
only grows, and the analysis at each value decides whether anything changes there.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import sympy as sp

from loopmodes.algebra.parametric import U, X, Y
from loopmodes.algebra.parse import parse_polynomial
from loopmodes.algebra.singular import BEGIN, END, SingularFailed, between_markers, run_singular
from loopmodes.algebra.terms import terms_text
from loopmodes.errors import AnalysisError
from loopmodes.special.family_curve import FamilyCurve, W

CHARTS = ("(x, y)", "(1/x, y)", "(x, 1/y)", "(1/x, 1/y)")
FLIPS = ((False, False), (True, False), (False, True), (True, True))
"""For each chart of `CHARTS`: whether x and y are replaced by their inverses."""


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
    eliminants = singular_eliminants(curve, timeout=timeout, cancel=cancel)
    minpoly = curve.minpoly
    if any(e.is_zero for e in eliminants):
        raise EverySingular(
            "every member's curve is singular (for instance a family in which a "
            "parallelogram or a folded link persists), so the smoothness argument for the "
            "exact special values does not apply"
        )
    pieces = [*eliminants, *(_norm(_in_w(e), minpoly, (U,)) for e in curve.exceptional)]
    return Exceptional(factors=irreducible_factors(pieces), singular=tuple(eliminants))


def irreducible_factors(pieces, symbols=(U,)) -> tuple[sp.Poly, ...]:
    """The distinct irreducible factors over Q (monic, in u, or in ``symbols``) of
    polynomials, ordered by degree; constants are left out."""
    factors: dict[sp.Expr, sp.Poly] = {}
    for piece in pieces:
        expr = piece.as_expr() if isinstance(piece, sp.Poly) else sp.expand(piece)
        for factor, _ in sp.factor_list(expr, *symbols)[1]:
            f = sp.Poly(factor, *symbols, domain=sp.QQ)
            if f.total_degree() > 0:
                f = f.monic()
                factors.setdefault(f.as_expr(), f)
    return tuple(sorted(factors.values(), key=lambda f: (f.total_degree(), str(f.as_expr()))))


def singular_eliminants(curve: FamilyCurve, *, timeout: float, cancel=None) -> list[sp.Poly]:
    """The eliminants ``(G, G_x, G_y) ∩ Q[coordinates]`` on the four charts (`CHARTS`),
    normed to Q; over one coordinate the gcd of each elimination ideal, over two its
    generators' gcd (see `loopmodes.special.plane`)."""
    symbols = curve.symbols
    systems = [[chart_text(curve.polynomial, curve.bidegree, flip, symbols), "diff(g,x)",
                "diff(g,y)"] for flip in FLIPS]  # fmt: skip
    names = [str(s) for s in symbols]
    run = run_singular(_script(systems, curve.minpoly, names), timeout=timeout, cancel=cancel)
    return [_norm(e, curve.minpoly, symbols) for e in _read(run.output, len(systems), symbols)]


def chart_text(poly: sp.Poly, bidegree: tuple[int, int], flip: tuple[bool, bool],
           symbols=(U,)) -> str:  # fmt: skip
    """A polynomial on one affine chart (``x^d1 f(1/x, y)`` for a flipped x, ...), as
    Singular text over (x, y, u) and w."""
    expr = _in_w(poly).as_expr()
    d1, d2 = bidegree
    if flip[0]:
        expr = sp.expand(expr.subs(X, 1 / X) * X**d1)
    if flip[1]:
        expr = sp.expand(expr.subs(Y, 1 / Y) * Y**d2)
    terms = {m: Fraction(int(c.p), int(c.q)) for m, c in
             sp.Poly(expr, X, Y, *symbols, W, domain=sp.QQ).terms()}  # fmt: skip
    return terms_text(terms, ["x", "y", *(str(s) for s in symbols), "w"])


def _in_w(poly: sp.Poly) -> sp.Poly:
    """A polynomial over QQ or QQ<w> as one over QQ in its variables and the symbol w."""
    gens = (*poly.gens, W)
    if poly.domain == sp.QQ:
        return sp.Poly(poly.as_expr(), *gens, domain=sp.QQ)
    out: dict = {}
    for monomial, c in poly.rep.to_dict().items():
        coefficients = c.to_list()
        top = len(coefficients) - 1
        for k, q in enumerate(coefficients):
            if q:
                key = (*monomial, top - k)
                out[key] = out.get(key, 0) + sp.Rational(int(q.numerator), int(q.denominator))
    return sp.Poly.from_dict(out, *gens, domain=sp.QQ) if out else sp.Poly(0, *gens)


def _norm(poly: sp.Poly, minpoly: sp.Poly | None, symbols) -> sp.Poly:
    """A polynomial in the coordinates (and w) as one over Q: itself, or its norm
    ``res_w(f, minpoly)`` (zero only when f is)."""
    expr = poly.as_expr()
    if minpoly is None or not expr.has(W):
        return sp.Poly(expr, *symbols, domain=sp.QQ)
    return sp.Poly(sp.resultant(expr, minpoly.as_expr(), W), *symbols, domain=sp.QQ)


def _script(systems, minpoly: sp.Poly | None, names) -> str:
    variables = ",".join(["x", "y", *names])
    if minpoly is None:
        ring = f"ring R=0,({variables}),dp;"
    else:
        text = terms_text({(e,): Fraction(int(c.p), int(c.q)) for (e,), c in minpoly.terms()},
                          ["w"])  # fmt: skip
        ring = f"ring R=(0,w),({variables}),dp; minpoly={text};"
    lines = [ring, "short=0;", "poly g; ideal E; int j;", f'print("{BEGIN}");']
    for first, *others in systems:
        lines.append(f"g={first};")
        lines.append(f"E=eliminate(ideal(g,{','.join(others)}),x*y);")
        lines.append('print("@@CHART");')
        lines.append('for (j=1; j<=ncols(E); j++) { print("@@E "+string(E[j])); }')
    lines.append(f'print("{END}");')
    return "\n".join(lines)


def _read(output: str, count: int, symbols) -> list[sp.Poly]:
    body = between_markers(output, "special values")
    names = {str(s): s for s in symbols} | {"w": W}
    out: list[list[sp.Expr]] = []
    for line in body:
        if line == "@@CHART":
            out.append([])
        elif line.startswith("@@E ") and out:
            out[-1].append(parse_polynomial(line[4:], names))
    if len(out) != count:
        raise SingularFailed("special values: unreadable Singular output", output=output)
    eliminants = []
    for generators in out:
        nonzero = [g for g in generators if g != 0]
        if any(g.has(W) for g in nonzero):  # over Q(w): one generator (its roots contain
            g = min(nonzero, key=lambda f: sp.Poly(f, *symbols).total_degree())
        else:
            g = sp.Integer(0)
            for generator in nonzero:
                g = sp.gcd(g, generator)
        eliminants.append(sp.Poly(g, *symbols, W, domain=sp.QQ))
    return eliminants
