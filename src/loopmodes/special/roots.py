"""Real algebraic numbers, exactly: the real roots of polynomials over Q in an interval.

A number is an irreducible polynomial over Q with one of its real roots, held by an
isolating interval with rational ends (SymPy's ``Poly.intervals``), refined on demand.
Two numbers are equal only when they are the same root of the same irreducible
polynomial; otherwise their intervals are refined until they are disjoint, so every
comparison is decided exactly, never by floating point.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.parametric import U


@dataclass(frozen=True)
class RealRoot:
    """One real root of an irreducible polynomial over Q.

    Attributes
    ----------
    polynomial : sympy.Poly
        Monic irreducible polynomial in u over QQ.
    interval : (sympy.Rational, sympy.Rational)
        Isolating interval (closed; a single point for a rational root).
    """

    polynomial: sp.Poly
    interval: tuple[sp.Rational, sp.Rational]

    @property
    def rational(self) -> bool:
        """True for a root of a linear polynomial."""
        return self.polynomial.degree() == 1

    def expr(self) -> sp.Expr:
        """The root as an exact SymPy number (a rational, radicals for a quadratic, else a
        ``CRootOf``)."""
        if self.rational:
            return self.interval[0]
        if self.polynomial.degree() == 2:
            return _quadratic(self)
        lo, hi = self.interval
        for candidate in sp.Poly(self.polynomial.as_expr(), U).real_roots():
            if bool(lo <= candidate) and bool(candidate <= hi):  # exact: CRootOf refines
                return candidate
        raise ValueError("no root in the isolating interval")  # cannot happen

    def refined(self, width: sp.Rational) -> RealRoot:
        """The same root with an isolating interval narrower than ``width``."""
        lo, hi = self.interval
        if self.rational or hi - lo < width:
            return self
        lo, hi = self.polynomial.refine_root(lo, hi, eps=width)
        return RealRoot(self.polynomial, (sp.Rational(lo), sp.Rational(hi)))

    def decimal(self, digits: int = 10) -> float:
        """A float within the interval's width of the root."""
        lo, hi = self.refined(sp.Rational(1, 10**digits)).interval
        return float((lo + hi) / 2)


def _quadratic(root: RealRoot) -> sp.Expr:
    """A root of a quadratic in radicals: the one inside the isolating interval."""
    a, b, c = (sp.Rational(x) for x in root.polynomial.all_coeffs())
    for sign in (1, -1):
        value = sp.radsimp((-b + sign * sp.sqrt(b * b - 4 * a * c)) / (2 * a))
        lo, hi = root.interval
        if sp.Rational(lo) <= value <= sp.Rational(hi):
            return value
    raise ValueError("no root in the isolating interval")  # cannot happen


def real_roots(polynomial: sp.Poly) -> list[RealRoot]:
    """The real roots of an irreducible polynomial over Q, in increasing order."""
    poly = sp.Poly(polynomial, U, domain=sp.QQ).monic()
    if poly.degree() == 1:
        r = -poly.all_coeffs()[1]
        return [RealRoot(poly, (sp.Rational(r), sp.Rational(r)))]
    return [RealRoot(poly, (sp.Rational(lo), sp.Rational(hi))) for (lo, hi), _ in
            poly.intervals()]  # fmt: skip


def number(value: sp.Expr) -> RealRoot:
    """An exact real algebraic number (rational, radicals, tan of a rational multiple of
    pi) as a `RealRoot`."""
    value = sp.nsimplify(value) if isinstance(value, float) else sp.sympify(value)
    if value.is_Rational:
        return RealRoot(sp.Poly(U - value, U, domain=sp.QQ), (value, value))
    minimal = sp.Poly(sp.minimal_polynomial(value, U), U, domain=sp.QQ).monic()
    approx = sp.Rational(sp.N(value, 40))
    for root in real_roots(minimal):
        root = root.refined(sp.Rational(1, 10**30))
        lo, hi = root.interval
        if lo - sp.Rational(1, 10**25) <= approx <= hi + sp.Rational(1, 10**25):
            return root
    raise ValueError(f"{value} is not a real algebraic number")


def end_number(value: sp.Expr, roots) -> RealRoot:
    """An end of a family's interval as a `RealRoot`: the number itself if it is
    algebraic; otherwise (tan(1/20) for a twist of 1/10 rad, say) a rational within
    1e-50 of it such that none of ``roots`` lies between the two, so that the interval
    holds the same roots (an algebraic root never equals a transcendental end; SymPy's
    evalf gives the end to the digits asked for).

    Parameters
    ----------
    value : sympy.Expr
        Real.
    roots : sequence of RealRoot
    """
    try:
        return number(value)
    except sp.polys.polyerrors.NotAlgebraic:
        pass
    for digits in (60, 120, 240):
        near = sp.Rational(sp.N(value, digits))
        margin = sp.Rational(1, 10 ** (digits - 10))
        low, high = near - margin, near + margin
        clear = True
        for root in roots:
            refined = root.refined(margin)
            if refined.interval[0] <= high and low <= refined.interval[1]:
                clear = False
                break
        if clear:
            return RealRoot(sp.Poly(U - near, U, domain=sp.QQ), (near, near))
    raise ValueError(f"the interval's end {value} could not be told apart from a root")


def compare(a: RealRoot, b: RealRoot) -> int:
    """-1, 0 or 1 as a < b, a == b, a > b, exactly."""
    if a.polynomial == b.polynomial:
        if a.rational:
            x, y = a.interval[0], b.interval[0]
            return int(bool(x > y)) - int(bool(x < y))
        # distinct roots of one polynomial have disjoint isolating intervals
        if a.interval[1] >= b.interval[0] and b.interval[1] >= a.interval[0]:
            return 0 if _same(a, b) else _separate(a, b)
        return -1 if a.interval[1] < b.interval[0] else 1
    return _separate(a, b)


def _same(a: RealRoot, b: RealRoot) -> bool:
    width = sp.Rational(1, 10**6)
    while True:
        a, b = a.refined(width), b.refined(width)
        if a.interval[1] < b.interval[0] or b.interval[1] < a.interval[0]:
            return False
        count = a.polynomial.count_roots(min(a.interval[0], b.interval[0]),
                                         max(a.interval[1], b.interval[1]))  # fmt: skip
        if count == 1:
            return True
        width /= 1000


def _separate(a: RealRoot, b: RealRoot) -> int:
    """Different numbers: refine until their intervals are disjoint."""
    width = sp.Rational(1, 10**6)
    for _ in range(60):
        a, b = a.refined(width), b.refined(width)
        if a.interval[1] < b.interval[0]:
            return -1
        if b.interval[1] < a.interval[0]:
            return 1
        width /= 1000
    raise ValueError("two algebraic numbers could not be separated")  # different: cannot happen


def rational_between(a: RealRoot, b: RealRoot) -> sp.Rational:
    """A short rational strictly between a < b: the one of smallest denominator in a gap
    between their isolating intervals.

    Raises
    ------
    ValueError
        Unless a < b.
    """
    if compare(a, b) >= 0:
        raise ValueError("rational_between needs a < b")
    width = sp.Rational(1, 10)
    while True:
        a, b = a.refined(width), b.refined(width)
        lo, hi = a.interval[1], b.interval[0]
        if lo < hi:
            return _simplest(lo, hi)
        width /= 100


def _simplest(lo: sp.Rational, hi: sp.Rational) -> sp.Rational:
    """The rational of smallest denominator (then of smallest size) in (lo, hi)."""
    if lo < 0 < hi:
        return sp.Integer(0)
    if hi <= 0:
        return -_simplest(-hi, -lo)
    q = 1
    while True:
        k = sp.floor(lo * q) + 1
        if sp.Rational(k, q) < hi:
            return sp.Rational(k, q)
        q += 1
