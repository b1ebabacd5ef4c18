"""Exact signs and real roots over Q or a real number field Q(w).

A mechanism whose twists are whole degrees lives over ``Q(w)``, ``w`` one real root of
its minimal polynomial (`loopmodes.algebra.ring`). Here ``w`` is held as a rational
interval isolating that root (SymPy's real-root isolation), so every step stays exact:

- the sign of a nonzero element ``e(w)`` is read off rational interval arithmetic on
  that interval, refined until the enclosure excludes 0 (it does, since e(w) != 0;
  zero is decided exactly in the field);
- the real roots of a univariate polynomial over the field are isolated by Sturm
  sequences computed in the field (SymPy), signs as above, by bisection between
  rational points; multiplicities come from its square-free factorisation over the field.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import sympy as sp

REFINEMENTS = 60
"""Halvings of w's interval (or of a root's) before giving up (2^-60 relative)."""


class FieldError(ValueError):
    """An element's sign or a root could not be isolated (should not happen)."""


@dataclass(frozen=True)
class RealField:
    """Q, or Q(w) with one real root w of a minimal polynomial.

    Attributes
    ----------
    domain : sympy domain
        ``QQ`` or ``QQ<CRootOf(m, k)>``.
    parameter : str or None
        Name of w in polynomial texts.
    minpoly : sympy.Poly or None
        Minimal polynomial of w over Q.
    interval : (Rational, Rational) or None
        Isolates w among the real roots of ``minpoly``.
    approximate : float or None
        w to double precision (for floats of field elements only).
    """

    domain: object
    parameter: str | None = None
    minpoly: sp.Poly | None = None
    interval: tuple[sp.Rational, sp.Rational] | None = None
    approximate: float | None = None
    _gen: object = field(default=None, repr=False, compare=False)

    @classmethod
    def rational(cls) -> RealField:
        return cls(sp.QQ)

    @classmethod
    def of(cls, minpoly: str | None, parameter: str | None, value: float | None) -> RealField:
        """The field of a ring: Q when ``minpoly`` is None, else Q(w) with w the real root
        of ``minpoly`` (text in ``parameter``) nearest ``value``."""
        if minpoly is None:
            return cls.rational()
        w = sp.Symbol(parameter)
        m = sp.Poly(sp.sympify(minpoly.replace("^", "**"), locals={parameter: w}), w, domain="QQ")
        roots = m.real_roots()
        if not roots:
            raise FieldError(f"{minpoly} has no real root")
        k = min(range(len(roots)), key=lambda i: abs(float(roots[i]) - value))
        root = sp.CRootOf(m, k)
        domain = sp.QQ.algebraic_field(root)
        intervals = [iv for iv, _ in m.intervals()]
        lo, hi = sorted(intervals)[k]
        isolating = (sp.Rational(lo), sp.Rational(hi))
        approximate = float(root.evalf(20))
        return cls(domain, parameter, m, isolating, approximate, domain.from_sympy(root))

    @property
    def is_rational(self) -> bool:
        return self.minpoly is None

    @property
    def text(self) -> str:
        """``"Q"`` or ``"Q(w)"``, for proofs."""
        return "Q" if self.is_rational else f"Q({self.parameter})"

    # ----- polynomials ----------------------------------------------------------------
    def poly(self, expr: sp.Expr, *gens: sp.Symbol) -> sp.Poly:
        """``expr`` (rational coefficients, w as the parameter symbol) over the field."""
        if self.is_rational:
            return sp.Poly(expr, *gens, domain="QQ")
        w = sp.Symbol(self.parameter)
        terms = sp.Poly(expr, *gens, w, domain="QQ").terms()
        out: dict = {}
        for monomial, coefficient in terms:
            *powers, k = monomial
            value = self._rational(coefficient) * self._gen**k
            out[tuple(powers)] = out.get(tuple(powers), self.domain.zero) + value
        return self.from_dict(out, *gens)

    def from_dict(self, terms: dict, *gens: sp.Symbol) -> sp.Poly:
        """A polynomial from ``{exponents: field element}`` (no conversion through SymPy
        expressions, which costs seconds over a number field)."""
        from sympy.polys.polyclasses import DMP

        rep = DMP.from_dict(terms or {(0,) * len(gens): self.domain.zero}, len(gens) - 1,
                            self.domain)  # fmt: skip
        return sp.Poly.new(rep, *gens)

    # ----- signs ---------------------------------------------------------------------
    def sign(self, element) -> int:
        """Sign of a field element (exact)."""
        if self.is_rational:
            return int(sp.sign(sp.Rational(element)))
        if element == self.domain.zero:
            return 0
        coefficients = [sp.Rational(c) for c in element.to_list()]  # highest power first
        lo, hi = self.interval
        for _ in range(REFINEMENTS):
            a, b = _horner_interval(coefficients, lo, hi)
            if a > 0:
                return 1
            if b < 0:
                return -1
            lo, hi = self._halve(lo, hi)
        raise FieldError("the sign of a nonzero element could not be decided")

    def _halve(self, lo, hi):
        mid = (lo + hi) / 2  # not a root: a minimal polynomial of degree > 1 has none in Q
        if self.minpoly.count_roots(lo, mid) > 0:
            return lo, mid
        return mid, hi

    def value(self, element) -> float:
        """A float of a field element."""
        if self.is_rational:
            return float(sp.Rational(element))
        w = self.approximate
        acc = 0.0
        for c in element.to_list():
            acc = acc * w + float(sp.Rational(c))
        return acc

    def at(self, poly: sp.Poly, x0: sp.Rational):
        """The field element ``poly(x0)`` (Horner in the field)."""
        x = self._rational(x0)
        acc = self.domain.zero
        for c in poly.rep.to_list():
            acc = acc * x + c
        return acc

    def _rational(self, q):
        """A rational number as an element of the field."""
        return self.domain.convert_from(sp.QQ.from_sympy(sp.Rational(q)), sp.QQ)

    def coefficients(self, poly: sp.Poly) -> list:
        """The coefficients of a univariate polynomial as field elements, highest first."""
        return poly.rep.to_list()

    # ----- real roots ----------------------------------------------------------------
    def real_roots(self, poly: sp.Poly) -> list[tuple[sp.Rational, sp.Rational, int]]:
        """Real roots of a univariate polynomial over the field, increasing, as disjoint
        rational isolating intervals ``(lo, hi, multiplicity)`` (``lo == hi`` for a root
        found exactly at a rational bisection point)."""
        if poly.degree() <= 0:
            return []
        _, factors = poly.sqf_list()
        found = []
        for factor, multiplicity in factors:
            if factor.degree() <= 0:
                continue
            for lo, hi in self._isolate(factor):
                found.append([lo, hi, multiplicity, factor])
        found.sort(key=lambda r: r[0])
        for _ in range(REFINEMENTS):  # roots of different factors: make intervals disjoint
            clash = [k for k in range(len(found) - 1) if found[k][1] >= found[k + 1][0]]
            if not clash:
                return [(lo, hi, m) for lo, hi, m, _ in found]
            for k in clash:
                for r in (found[k], found[k + 1]):
                    r[0], r[1] = self._narrow(r[3], r[0], r[1])
            found.sort(key=lambda r: r[0])
        raise FieldError("roots of a polynomial could not be separated")

    def _isolate(self, factor: sp.Poly) -> list[tuple[sp.Rational, sp.Rational]]:
        sturm = factor.sturm()
        bound = self._root_bound(factor)

        def changes(x0) -> int:
            signs = [s for s in (self.sign(self.at(p, x0)) for p in sturm) if s]
            return sum(1 for a, b in itertools.pairwise(signs) if a != b)

        out = []
        stack = [(-bound, bound, changes(-bound), changes(bound))]
        while stack:
            lo, hi, c_lo, c_hi = stack.pop()
            count = c_lo - c_hi
            if count == 1:
                out.append((lo, hi))
            elif count > 1:
                # a bisection point that is not a root (a square-free factor has few)
                mid = next(
                    m for m in (lo + (hi - lo) * sp.Rational(k, 2 * k + 1) for k in range(1, 50))
                    if self.sign(self.at(factor, m)) != 0
                )  # fmt: skip
                c_mid = changes(mid)
                stack += [(lo, mid, c_lo, c_mid), (mid, hi, c_mid, c_hi)]
        return sorted(out)

    def _narrow(self, factor: sp.Poly, lo, hi):
        """Halve an isolating interval of a root of a square-free factor."""
        if lo == hi:
            return lo, hi
        mid = (lo + hi) / 2
        s_mid = self.sign(self.at(factor, mid))
        if s_mid == 0:
            return mid, mid
        if self.sign(self.at(factor, lo)) * s_mid < 0:
            return lo, mid
        return mid, hi

    def _root_bound(self, poly: sp.Poly) -> sp.Rational:
        """A rational bound above every |root| (Cauchy: 1 + max |a_i / a_n|), with the
        coefficients' magnitudes bounded on w's interval."""
        lead, *rest = self.coefficients(poly)
        biggest = sp.Integer(0)
        for c in rest:
            ratio = c / lead
            biggest = max(biggest, self._magnitude(ratio))
        return sp.floor(biggest) + 2

    def _magnitude(self, element) -> sp.Rational:
        if self.is_rational:
            return abs(sp.Rational(element))
        coefficients = [sp.Rational(c) for c in element.to_list()]
        a, b = _horner_interval(coefficients, *self.interval)
        return max(abs(a), abs(b))


def _horner_interval(coefficients, lo, hi) -> tuple[sp.Rational, sp.Rational]:
    """An enclosure of ``sum c_k w^k`` (highest power first) for w in ``[lo, hi]``, by
    exact rational interval arithmetic (Horner's scheme)."""
    a = b = sp.Integer(0)
    for c in coefficients:
        products = (a * lo, a * hi, b * lo, b * hi)
        a, b = min(products) + c, max(products) + c
    return a, b
