"""Input angles theta_1 at which every QME coefficient vanishes (theta_2 is then free).

Found exactly: the coefficients times (1 + u^2)^4 are polynomials in u = tan(theta_1/2)
(`exact_qme_polynomials`, computed in the number field of the mechanism's values,
`exact.exact_chain`); their gcd, factored over that field, gives the common roots.
theta_1 = pi (u = infinity) is checked separately. The exact route runs under a time
limit (`loopmodes.limits.run_limited`); when the values are not algebraic numbers given
by radicals, or when the exact route does not finish in time (a field of high degree),
the common roots are found numerically instead (`numeric_vanishing`) and the result
says so (`VanishingSet.method`, `VanishingSet.note`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import sympy as sp

from loopmodes.algebra.fields import MAX_FIELD_DEGREE, degree_bound
from loopmodes.algebra.polynomials import NotAlgebraicError
from loopmodes.families.rrrrs.exact import exact_chain, halfangle, values_in
from loopmodes.families.rrrrs.qme import U, chain_values, coefficients_at, coefficients_symbolic
from loopmodes.kinematics.joint_space import wrap_angle
from loopmodes.limits import Deadline, TimeLimitExceeded, run_limited
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import RATIONAL_PI, SAME_ANGLE

NUMERIC_TOLERANCE = 1e-9
"""Numeric route: all |phi_i| at most this times their largest value over theta_1."""
EXACT_SHARE = 0.5
"""Share of the caller's time left that the exact route may take (a share of the command's
budget, not a fixed cap, so that a busy machine does not turn the answer numeric)."""

_EXACT_ROOT = 1e-30
"""Relative size at 50 digits below which a factor vanishes at a root (a root of it)."""
_ON_UNIT_CIRCLE = 1e-6
"""Roots this close to the unit circle give a real angle."""
_DISTINCT = 1e-6
"""Radians: vanishing angles closer than this are one."""
_BESIDE = 1e-5
"""Radians: how far beside a vanishing angle its coefficients are sampled."""


@dataclass(frozen=True)
class VanishingPoint:
    """One input angle where phi_0 = ... = phi_4 = 0.

    Attributes
    ----------
    theta1 : float
        Radians, in (-pi, pi].
    exact : str or None
        Exact value as text (e.g. ``"pi/4"``, ``"2*atan(sqrt(2) - 1)"``), None if numeric.
    u_exact : str or None
        Exact u = tan(theta_1 / 2) (``"oo"`` for theta_1 = pi), None if numeric.
    multiplicity : int
        Order of the common root (how fast the coefficients vanish); 0 if unknown.
    factor : str or None
        The irreducible factor of the gcd (polynomial in u) that vanishes here.
    """

    theta1: float
    exact: str | None
    u_exact: str | None
    multiplicity: int
    factor: str | None = None


@dataclass(frozen=True)
class VanishingSet:
    """All input angles where the QME vanishes identically.

    Attributes
    ----------
    points : tuple of VanishingPoint
        Sorted by theta1.
    everywhere : bool
        True if the coefficients vanish for every theta_1 (theta_2 always free).
    method : str
        ``"exact"`` (polynomial gcd over a number field) or ``"numeric"``.
    gcd : str or None
        The gcd polynomial in u (exact method), for reports.
    polynomials : tuple of sympy.Poly or None
        The exact QME polynomials the exact method used (None from `find_vanishing`:
        polynomials over a number field do not survive the worker process).
    limits : numpy.ndarray or None, shape (len(points), 5)
        `limit_quartics` computed with the exact result (None on the numeric route).
    note : str
        Why the numeric route answered, when it did (empty otherwise).
    """

    points: tuple[VanishingPoint, ...]
    everywhere: bool
    method: str
    gcd: str | None = None
    polynomials: tuple | None = field(default=None, repr=False, compare=False)
    limits: np.ndarray | None = field(default=None, repr=False, compare=False)
    note: str = ""

    @property
    def theta1(self) -> np.ndarray:
        """Vanishing input angles, radians, shape (k,)."""
        return np.array([p.theta1 for p in self.points], dtype=float)

    def contains(self, theta1: np.ndarray, tolerance: float = SAME_ANGLE) -> np.ndarray:
        """Boolean mask of the input angles within ``tolerance`` rad of a vanishing angle."""
        theta1 = np.asarray(theta1, dtype=float)
        if self.everywhere:
            return np.ones(theta1.shape, dtype=bool)
        mask = np.zeros(theta1.shape, dtype=bool)
        for value in self.theta1:
            mask |= np.abs(np.remainder(theta1 - value + np.pi, 2 * np.pi) - np.pi) <= tolerance
        return mask


def find_vanishing(mechanism: Mechanism, *, deadline: Deadline | None = None) -> VanishingSet:
    """Every theta_1 at which all QME coefficients vanish.

    Parameters
    ----------
    mechanism : Mechanism
        An RRRRS loop.
    deadline : Deadline, optional
        The exact route gets `EXACT_SHARE` of the time left; if it does not finish, the
        numeric route answers and the result says so.

    Returns
    -------
    VanishingSet
    """
    budget = (deadline or Deadline.none()).share(EXACT_SHARE)
    try:
        exact = run_limited(
            _exact_route, mechanism, deadline=budget, stage="exact vanishing angles"
        )
    except TimeLimitExceeded as exc:
        note = (
            f"the exact route (gcd of the QME coefficients over the number field of the "
            f"mechanism's values) did not finish within {exc.seconds:.3g} s; "
            f"found numerically: all |phi_i| <= {NUMERIC_TOLERANCE:g} x their maximum"
        )
        return dataclasses.replace(numeric_vanishing(mechanism), note=note)
    if exact is not None:
        return exact
    note = (
        "the mechanism's values are not all algebraic numbers given by radicals; found "
        f"numerically: all |phi_i| <= {NUMERIC_TOLERANCE:g} x their maximum"
    )
    return dataclasses.replace(numeric_vanishing(mechanism), note=note)


def _exact_route(mechanism: Mechanism) -> VanishingSet | None:
    """The exact result, or None if the values are not radicals SymPy can compute with.

    Runs in a worker process: the limit quartics are computed here, and the polynomials
    (which do not pickle with their number field) are left out.
    """
    if not radical_values(mechanism):
        return None
    polys, algebraic = exact_qme_polynomials(mechanism)
    if not algebraic:
        return None
    result = _exact(mechanism, polys)
    limits = limit_quartics(mechanism, result)
    return dataclasses.replace(result, polynomials=None, limits=limits)


def exact_qme_polynomials(mechanism: Mechanism) -> tuple[list[sp.Poly], bool]:
    """phi_0..phi_4 times (1 + u^2)^4 as exact polynomials in u = tan(theta_1 / 2).

    Computed in polynomial rings over the number field of the mechanism's values
    (`exact.exact_chain`); each monomial ``cos^i sin^j`` of theta_1 becomes
    ``(1 - u^2)^i (2u)^j (1 + u^2)^(4 - i - j)``.

    Returns
    -------
    polys : list of 5 sympy.Poly in `qme.U`, over Q or Q(w)
    algebraic : bool
        False if a value is not algebraic (the polynomials are then empty).
    """
    try:
        chain = exact_chain(mechanism)
    except NotAlgebraicError:
        return [], False
    c1, s1 = chain.trig.gens[:2]
    phis = coefficients_symbolic(values_in(chain.values, chain.trig), c1, s1)
    ring_u = sp.ring("u", chain.domain)[0]
    polys = []
    for phi in phis:
        terms = dict(halfangle(phi, [(0, 1, 0, 4)], ring_u).terms())
        polys.append(sp.Poly.from_dict(terms or {(0,): 0}, U, domain=chain.domain))
    return polys, True


def radical_values(mechanism: Mechanism) -> bool:
    """True if every value the QME uses is a rational or built from rationals by radicals.

    Only then are the exact gcd and factorisation cheap and certain; a value such as
    cos(37 pi / 180) or cos(7/10), or radicals generating a field of degree above
    `loopmodes.algebra.fields.MAX_FIELD_DEGREE` (cos(59 pi/120) written in nested square
    roots), sends the computation to the numeric route.
    """
    values = chain_values(mechanism, exact=True)
    numbers = [*values.a, *values.d, *values.p, *values.q, *values.center]
    transcendental = (sp.sin, sp.cos, sp.tan, sp.asin, sp.acos, sp.atan, sp.exp, sp.log)
    return (
        all(sp.sympify(x).is_algebraic and not sp.sympify(x).has(*transcendental) for x in numbers)
        and degree_bound(numbers) <= MAX_FIELD_DEGREE
    )


def _exact(mechanism: Mechanism, polys: list[sp.Poly]) -> VanishingSet:
    nonzero = [p for p in polys if not p.is_zero]
    if not nonzero:
        return VanishingSet(points=(), everywhere=True, method="exact", gcd="0")
    gcd = nonzero[0]
    for p in nonzero[1:]:
        gcd = sp.gcd(gcd, p)
    points = []
    if gcd.degree() > 0:
        _, factors = sp.factor_list(gcd)
        for factor, power in factors:
            for root in _real_roots(factor):
                points.append(_point_from_u(root, power, factor))
    # theta_1 = pi corresponds to u = infinity: every polynomial loses degree 8.
    if all(p.degree() < 8 for p in nonzero):
        order = min(8 - p.degree() for p in nonzero)
        points.append(VanishingPoint(float(np.pi), "pi", "oo", order, None))
    points.sort(key=lambda p: p.theta1)
    return VanishingSet(
        points=tuple(points),
        everywhere=False,
        method="exact",
        gcd=str(gcd.as_expr()),
        polynomials=tuple(polys),
    )


def _real_roots(factor: sp.Poly) -> list[sp.Expr]:
    if factor.degree() <= 2:
        roots = sp.roots(factor, multiple=True)
        return [r for r in roots if r.is_real]
    if factor.domain.is_QQ or factor.domain.is_ZZ:
        return list(sp.real_roots(factor))
    # Over Q(w): the real roots of the norm (over Q) that are roots of the factor.
    roots = []
    for root in sp.real_roots(factor.norm()):
        value = factor.as_expr().subs(U, root)
        if abs(complex(sp.N(value, 50))) <= _EXACT_ROOT * (1 + abs(complex(sp.N(root, 30)))):
            roots.append(root)
    return roots


def _point_from_u(u_root: sp.Expr, multiplicity: int, factor: sp.Poly) -> VanishingPoint:
    theta = 2 * sp.atan(u_root)
    value = float(sp.N(theta, 30))
    exact = _as_pi_multiple(u_root, value) or str(sp.simplify(theta))
    return VanishingPoint(
        float(wrap_angle(value)), exact, str(u_root), multiplicity, str(factor.as_expr())
    )


def _as_pi_multiple(u_root: sp.Expr, value: float) -> str | None:
    """Return ``"p*pi/q"`` if theta_1 = 2 atan(u) is a rational multiple of pi, exactly."""
    ratio = Fraction(value / np.pi).limit_denominator(360)
    if abs(float(ratio) * np.pi - value) > RATIONAL_PI:
        return None
    candidate = sp.Rational(ratio.numerator, ratio.denominator) * sp.pi
    difference = sp.tan(candidate / 2) - u_root
    try:
        is_zero = sp.simplify(difference) == 0 or difference.equals(0)
    except (TypeError, ValueError):
        is_zero = False
    return str(candidate) if is_zero else None


def numeric_vanishing(mechanism: Mechanism) -> VanishingSet:
    """Common real roots of the QME coefficients, found numerically (milliseconds).

    Each phi_i is a trigonometric polynomial of degree 4 in theta_1: nine equispaced
    samples give its Fourier coefficients exactly, and the roots on the unit circle of
    z^4 phi_i(z) are its real zeros. Candidates from every nonzero phi_i are kept where
    all coefficients vanish to `NUMERIC_TOLERANCE` relative to their largest value.
    """
    values = chain_values(mechanism)
    samples = 2 * np.pi * np.arange(9) / 9
    phi_samples = coefficients_at(values, np.cos(samples), np.sin(samples))  # (9, 5)
    grid = np.linspace(-np.pi, np.pi, 721)
    scale = np.abs(coefficients_at(values, np.cos(grid), np.sin(grid))).max()
    if scale == 0:
        return VanishingSet(points=(), everywhere=True, method="numeric")
    fourier = np.fft.fft(phi_samples, axis=0) / 9  # c_k for k = 0..4, -4..-1
    candidates = []
    for i in range(5):
        coeffs = np.concatenate([fourier[5:, i], fourier[:5, i]])  # c_-4 .. c_4
        if np.abs(coeffs).max() <= NUMERIC_TOLERANCE * scale:
            continue
        roots = np.roots(coeffs[::-1])  # z^4 phi(z), highest power first
        candidates.extend(np.angle(roots[np.abs(np.abs(roots) - 1) < _ON_UNIT_CIRCLE]))
    points: list[VanishingPoint] = []
    for theta in candidates:
        theta = float(wrap_angle(theta))
        phi = coefficients_at(values, np.cos(theta), np.sin(theta))
        if np.abs(phi).max() <= NUMERIC_TOLERANCE * scale and all(
            abs(wrap_angle(theta - p.theta1)) > _DISTINCT for p in points
        ):
            points.append(VanishingPoint(theta, None, None, 0))
    points.sort(key=lambda p: p.theta1)
    return VanishingSet(points=tuple(points), everywhere=False, method="numeric")


_numeric = numeric_vanishing  # former name


def limit_quartics(mechanism: Mechanism, vanishing: VanishingSet) -> np.ndarray:
    """The QME in the limit theta_1 -> theta_1* at each vanishing point.

    With phi_i(u) = f(u)^m psi_i(u), where f is the irreducible factor of the gcd that
    vanishes at u* and m its multiplicity, the roots T of sum psi_i(u) T^i depend
    continuously on u and give, at u*, the limits of the theta_2 branches that reach the
    vanishing point. Exact division on the exact route; on the numeric route the
    normalised coefficients just beside theta_1* (error about 1e-5).

    Returns
    -------
    numpy.ndarray, shape (len(vanishing.points), 5)
        psi_0..psi_4 at each point, scaled to unit maximum; zeros if unknown.
    """
    if vanishing.limits is not None:
        return vanishing.limits
    out = np.zeros((len(vanishing.points), 5))
    if vanishing.method == "exact":
        polys = vanishing.polynomials or exact_qme_polynomials(mechanism)[0]
        for k, point in enumerate(vanishing.points):
            out[k] = _exact_limit(polys, point)
    else:
        values = chain_values(mechanism)
        for k, point in enumerate(vanishing.points):
            for side in (_BESIDE, -_BESIDE):
                t = point.theta1 + side
                phi = coefficients_at(values, np.cos(t), np.sin(t))
                phi = phi / np.abs(phi).max()
                out[k] += phi * np.sign(phi[np.argmax(np.abs(phi))])
            out[k] /= 2
    norms = np.abs(out).max(axis=1, keepdims=True)
    return np.divide(out, norms, out=np.zeros_like(out), where=norms > 0)


def _exact_limit(polys: Sequence[sp.Poly], point: VanishingPoint) -> np.ndarray:
    domain = next((p.domain for p in polys if not p.is_zero), sp.QQ)
    if point.u_exact == "oo":
        # u = oo: use v = 1/u, P~(v) = v^8 P(1/v), and the point v = 0.
        polys = [p if p.is_zero else _reciprocal(p) for p in polys]
        factor, u_star = sp.Poly(U, U, domain=domain), sp.Integer(0)
    else:
        u_star = sp.sympify(point.u_exact)
        factor = sp.Poly(sp.sympify(point.factor, locals={"u": U}), U, domain=domain)
    reduced = list(polys)
    while all(p.is_zero or p.rem(factor).is_zero for p in reduced):
        reduced = [p if p.is_zero else p.quo(factor) for p in reduced]
    values = [0.0 if p.is_zero else float(sp.N(p.as_expr().subs(U, u_star), 30)) for p in reduced]
    return np.array(values)


def _reciprocal(p: sp.Poly) -> sp.Poly:
    """u^8 p(1/u) for a polynomial of degree at most 8."""
    coeffs = p.all_coeffs()
    full = [0] * (9 - len(coeffs)) + coeffs
    return sp.Poly(list(reversed(full)), U, domain=p.domain)
