"""Input angles theta_1 at which every QME coefficient vanishes (theta_2 is then free).

Found exactly: the coefficients times (1 + u^2)^4 are polynomials in u = tan(theta_1/2)
(`loopmodes.qme.exact_qme_polynomials`); their gcd, factored over Q or the number
field of the mechanism's values, gives the common roots. theta_1 = pi (u = infinity) is
checked separately. When the values are not algebraic numbers SymPy can compute with,
the common roots are found numerically instead and the result says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy as sp

from loopmodes.mechanism import Mechanism
from loopmodes.qme import chain_values, coefficients_at, exact_qme_polynomials

NUMERIC_TOLERANCE = 1e-9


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
    """

    theta1: float
    exact: str | None
    u_exact: str | None
    multiplicity: int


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
    """

    points: tuple[VanishingPoint, ...]
    everywhere: bool
    method: str
    gcd: str | None = None

    @property
    def theta1(self) -> np.ndarray:
        """Vanishing input angles, radians, shape (k,)."""
        return np.array([p.theta1 for p in self.points], dtype=float)

    def contains(self, theta1: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
        """Boolean mask of the input angles within ``tolerance`` rad of a vanishing angle."""
        theta1 = np.asarray(theta1, dtype=float)
        if self.everywhere:
            return np.ones(theta1.shape, dtype=bool)
        mask = np.zeros(theta1.shape, dtype=bool)
        for value in self.theta1:
            mask |= np.abs(wrap_angle(theta1 - value)) <= tolerance
        return mask


def wrap_angle(theta: np.ndarray) -> np.ndarray:
    """Wrap angles into (-pi, pi]."""
    theta = np.asarray(theta, dtype=float)
    return np.pi - np.mod(np.pi - theta, 2 * np.pi)


def find_vanishing(mechanism: Mechanism) -> VanishingSet:
    """Every theta_1 at which all QME coefficients vanish.

    Parameters
    ----------
    mechanism : Mechanism
        An RRRRS loop.

    Returns
    -------
    VanishingSet
    """
    polys, algebraic = exact_qme_polynomials(mechanism)
    if algebraic:
        return _exact(mechanism, polys)
    return _numeric(mechanism, polys)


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
                points.append(_point_from_u(root, power))
    # theta_1 = pi corresponds to u = infinity: every polynomial loses degree 8.
    if all(p.degree() < 8 for p in nonzero):
        order = min(8 - p.degree() for p in nonzero)
        points.append(VanishingPoint(float(np.pi), "pi", "oo", order))
    points.sort(key=lambda p: p.theta1)
    return VanishingSet(
        points=tuple(points), everywhere=False, method="exact", gcd=str(gcd.as_expr())
    )


def _real_roots(factor: sp.Poly) -> list[sp.Expr]:
    if factor.degree() <= 2:
        roots = sp.roots(factor, multiple=True)
        return [r for r in roots if r.is_real]
    return [r for r in sp.real_roots(factor)]


def _point_from_u(u_root: sp.Expr, multiplicity: int) -> VanishingPoint:
    theta = 2 * sp.atan(u_root)
    value = float(sp.N(theta, 30))
    exact = _as_pi_multiple(u_root, value) or str(sp.simplify(theta))
    return VanishingPoint(float(wrap_angle(value)), exact, str(u_root), multiplicity)


def _as_pi_multiple(u_root: sp.Expr, value: float) -> str | None:
    """Return ``"p*pi/q"`` if theta_1 = 2 atan(u) is a rational multiple of pi, exactly."""
    ratio = Fraction(value / np.pi).limit_denominator(360)
    if abs(float(ratio) * np.pi - value) > 1e-12:
        return None
    candidate = sp.Rational(ratio.numerator, ratio.denominator) * sp.pi
    difference = sp.tan(candidate / 2) - u_root
    try:
        is_zero = sp.simplify(difference) == 0 or difference.equals(0)
    except (TypeError, ValueError):
        is_zero = False
    return str(candidate) if is_zero else None


def _numeric(mechanism: Mechanism, polys: list[sp.Poly]) -> VanishingSet:
    """Common real roots found numerically, checked on the float coefficients."""
    values = chain_values(mechanism)
    grid = np.linspace(-np.pi, np.pi, 721)
    scale = np.abs(coefficients_at(values, np.cos(grid), np.sin(grid))).max()
    if scale == 0:
        return VanishingSet(points=(), everywhere=True, method="numeric")
    candidates = []
    for poly in polys:
        coeffs = [complex(sp.N(c)) for c in poly.all_coeffs()]
        if len(coeffs) > 1:
            candidates.extend(r.real for r in np.roots(coeffs) if abs(r.imag) < 1e-6)
    points = []
    for u in candidates:
        theta = float(wrap_angle(2 * np.arctan(u)))
        phi = coefficients_at(values, np.cos(theta), np.sin(theta))
        if np.abs(phi).max() <= NUMERIC_TOLERANCE * scale and all(
            abs(wrap_angle(theta - p.theta1)) > 1e-6 for p in points
        ):
            points.append(VanishingPoint(theta, None, None, 0))
    phi_pi = coefficients_at(values, -1.0, 0.0)
    if np.abs(phi_pi).max() <= NUMERIC_TOLERANCE * scale:
        points.append(VanishingPoint(float(np.pi), None, None, 0))
    points.sort(key=lambda p: p.theta1)
    return VanishingSet(points=tuple(points), everywhere=False, method="numeric")
