"""The configuration curves of a one-parameter family of loops, as one polynomial G.

One construction gives the curve (`loopmodes.algebra.parametric.CurveParts`) today:
planar and spherical four-bars. (An RRRRS family's quartic motion equation is not one:
its curve on P^1 x P^1 is singular for every member, at points off the torus, so the
smoothness argument of `loopmodes.special.candidates` does not apply to it.)

Four-bars. A four-joint revolute loop closed rigidly is cut at two neighbouring joints
k, k + 1 (as `loopmodes.algebra.projection` does for one loop): with
``E = A^-1 M_{k+1}^-1``, ``A`` the product over the kept joints i = k + 2, j = k + 3, the
loop closes iff ``Rz(theta_k) M_k Rz(theta_{k+1}) = E``. For a *spherical* loop (every a
and d zero) this holds iff ``E_zz = cos(alpha_k)`` (the *twist* lift, needing
``sin(alpha_k) != 0``); for a *planar* loop (every twist 0 or pi) iff
``E_x^2 + E_y^2 = a_k^2`` (the *length* lift, needing ``a_k != 0``), the other conditions
holding identically (checked). Joints k and k + 1 then follow polynomially.

For every construction, with x, y the half-angles of the kept joints and every rotation
scaled by ``1 + t^2``, the curve's equation is a polynomial in x, y, u over the field of
the fixed values (Q or a number field Q(w)); divided by its factors ``1 + x^2``,
``1 + y^2`` and by its content (a polynomial in u alone), it is G, a bihomogeneous form of
bidegree ``bidegree`` on P^1 x P^1 for each u. Its real points are the member's real
configurations (through the construction's lift).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.parametric import (
    Coordinate,
    CurveParts,
    FamilyData,
    NotTreated,
    SpatialLoop,
    X,
    Y,
    family_data,
)
from loopmodes.model.mechanism import Mechanism

W = sp.Symbol("w")
"""The primitive element of the number field of the fixed values (Singular's ``w``)."""


@dataclass(frozen=True)
class FamilyCurve:
    """The configuration curves of a one-parameter family, as one polynomial.

    Attributes
    ----------
    coordinates : tuple of Coordinate
        The free parameters and their coordinates u (and v).
    polynomial : sympy.Poly
        G in x, y and the coordinates, over QQ or an algebraic field QQ<w>; primitive in
        x, y.
    bidegree : (int, int)
        Degrees of G as a form on P^1 x P^1, in x and in y.
    exceptional : tuple of sympy.Poly
        Polynomials in the coordinates (same domain) whose zeros are values where the
        construction itself changes: the content of G, the quantities it divides by, its
        denominators.
    parts : CurveParts
        The construction (joints, description).
    """

    coordinates: tuple[Coordinate, ...]
    polynomial: sp.Poly
    bidegree: tuple[int, int]
    exceptional: tuple[sp.Poly, ...]
    parts: CurveParts

    @property
    def parameter(self) -> str:
        """The (first) free parameter's name."""
        return self.coordinates[0].parameter

    @property
    def symbols(self) -> tuple[sp.Symbol, ...]:
        """The coordinates' symbols (u, or u and v)."""
        return tuple(c.symbol for c in self.coordinates)

    @property
    def minpoly(self) -> sp.Poly | None:
        """Minimal polynomial of w over Q (in the symbol w), or None over Q."""
        domain = self.polynomial.domain
        if domain == sp.QQ:
            return None
        return sp.Poly(domain.mod.to_list(), W, domain=sp.QQ)

    def parameter_value(self, u: sp.Expr) -> sp.Expr:
        """The (first) parameter's exact value at family coordinate ``u``."""
        return self.coordinates[0].value(u)

    def coordinate(self, value: sp.Expr) -> sp.Expr:
        """The family coordinate u of a (first) parameter value (exact)."""
        return self.coordinates[0].of(value)

    def describe(self) -> str:
        """One sentence for the proof: the coordinates and the construction."""
        i, j = self.parts.kept
        coordinates = " and ".join(c.text() for c in self.coordinates)
        return (
            f"{self.parts.geometry} loop; x = tan(theta{i}/2), y = tan(theta{j}/2), "
            f"{coordinates}; {self.parts.construction}; G of bidegree {self.bidegree} "
            f"on P1 x P1"
        )


def family_curve(mechanism: Mechanism, parameter) -> FamilyCurve:
    """The family polynomial G of a one-parameter family.

    Parameters
    ----------
    mechanism : Mechanism
        Any member of the family (its other parameters fixed at their values).
    parameter : str or tuple of str
        The free parameter (or two).

    Raises
    ------
    loopmodes.algebra.parametric.NotTreated
        For loops other than four-joint loops with a rigid closure (`SpatialLoop` for a
        spatial one: `loopmodes.special.rigid_family` treats it), for a
        parameter entering both twists and lengths or twists other than
        ``+-scale * parameter``, and when the curve degenerates (G of bidegree (d, 0) or
        (0, d) for every value).
    loopmodes.algebra.parametric.ParameterUnused
        If the parameter enters no D-H value.
    """
    data = family_data(mechanism, parameter)
    if mechanism.n_joints == 4 and mechanism.closure.type == "rigid":
        parts = four_bar_parts(data)
    else:
        raise NotTreated(
            "the exact special values are computed for four-joint loops with a rigid "
            f"closure (planar, spherical, spatial); this is a {mechanism.n_joints}-joint "
            f"loop with a {mechanism.closure.type} closure"
        )
    symbols = tuple(c.symbol for c in data.coordinates)
    domain = _domain(parts, symbols)
    polynomial, bidegree, content, cleared = _polynomial(parts, domain, symbols)
    if 0 in bidegree:
        raise NotTreated(
            "the family's curve is a set of circles of one joint for every value (a joint "
            "locked or free); its special values are not computed"
        )
    exceptional = [content, *cleared]
    exceptional += [_numerator(q, domain, symbols) for q in (*parts.nonzero, *data.denominators)]
    return FamilyCurve(
        coordinates=data.coordinates,
        polynomial=polynomial,
        bidegree=bidegree,
        exceptional=tuple(e for e in exceptional if e.total_degree() > 0),
        parts=parts,
    )


# ----- planar and spherical four-bars --------------------------------------------------
def four_bar_parts(data: FamilyData) -> CurveParts:
    """The cut construction of a planar or spherical four-bar (module docstring)."""
    cos_sin, lengths = data.cos_sin, data.lengths
    if all(sp.simplify(s) == 0 for _, s in cos_sin):
        geometry = "planar"
    elif all(sp.simplify(a) == 0 and sp.simplify(d) == 0 for a, d in lengths):
        geometry = "spherical"
    else:
        raise SpatialLoop(
            "the exact special values of a one-parameter family are computed for planar "
            "four-bars (every twist 0 or pi), spherical four-bars (every a and d zero) and "
            "spatial four-joint loops that are rigid for all but finitely many values; "
            "this loop is a spatial 4R"
        )
    k = cut_joint(cos_sin, lengths, geometry, {c.symbol for c in data.coordinates})
    e, (i, j) = cut_matrix(cos_sin, lengths, k)
    k1 = k % 4 + 1
    scale = (1 + X**2) * (1 + Y**2)
    if geometry == "spherical":
        main = e[2, 2] - cos_sin[k - 1][0] * scale
        formal, lift = (2, 2), cos_sin[k - 1][1]
        how = f"joints {k} and {k1} lifted (E_zz = cos(alpha_{k}))"
    else:
        _check_planar(e, _transform(cos_sin, lengths, k - 1), scale)
        main = e[0, 3] ** 2 + e[1, 3] ** 2 - lengths[k - 1][0] ** 2 * scale**2
        formal, lift = (4, 4), lengths[k - 1][0]
        how = f"joints {k} and {k1} lifted (|E_xy| = a_{k})"
    return CurveParts(main=sp.expand(main), formal=formal, nonzero=(lift,),
                      kept=(i, j), construction=how, geometry=f"{geometry} 4R")  # fmt: skip


def cut_matrix(cos_sin, lengths, k: int) -> tuple[sp.Matrix, tuple[int, int]]:
    """``E = A^-1 M_{k+1}^-1`` of a four-joint loop cut at joints k, k + 1 (module
    docstring), ``A = Rz(theta_i) M_i Rz(theta_j) M_j`` over the kept joints i, j, every
    rotation scaled by ``1 + t^2`` (entries polynomial in x, y of degree <= 2 in each).

    Returns
    -------
    e : sympy.Matrix, shape (4, 4)
    kept : (int, int)
        The joints i, j (x = tan(theta_i / 2), y = tan(theta_j / 2)).
    """
    k1 = k % 4 + 1
    i, j = k1 % 4 + 1, (k1 + 1) % 4 + 1
    m = [_transform(cos_sin, lengths, q) for q in range(4)]
    e = _inverse(m[j - 1]) * _rz_inverse_half(Y) * _inverse(m[i - 1]) * _rz_inverse_half(X)
    return e * _inverse(m[k1 - 1]), (i, j)


def cut_joint(cos_sin, lengths, geometry: str, symbols) -> int:
    """The joint k lifted with k + 1: its lift quantity free of u if possible."""
    pairs = zip(cos_sin, lengths, strict=True)
    quantities = [s if geometry == "spherical" else a for (_, s), (a, _) in pairs]
    for k in (3, 4, 1, 2):
        q = sp.simplify(quantities[k - 1])
        if q != 0 and not q.free_symbols & symbols:
            return k
    for k in (3, 4, 1, 2):
        if sp.simplify(quantities[k - 1]) != 0:
            return k
    raise NotTreated("every link is coaxial with the next: no joint pair can be lifted")


def _transform(cos_sin, lengths, index: int) -> sp.Matrix:
    """``M_i = Tz(d_i) Tx(a_i) Rx(alpha_i)``."""
    c, s = cos_sin[index]
    a, d = lengths[index]
    return sp.Matrix([[1, 0, 0, a], [0, c, -s, 0], [0, s, c, d], [0, 0, 0, 1]])


def _inverse(m: sp.Matrix) -> sp.Matrix:
    """Inverse of a rigid transform (times the scale of its last entry):
    ``[R^T, -R^T p; 0, m_44]``."""
    r, t = m[:3, :3], m[:3, 3]
    out = sp.zeros(4, 4)
    out[:3, :3] = r.T
    out[:3, 3] = -r.T * t
    out[3, 3] = m[3, 3]
    return out


def _rz_inverse_half(t: sp.Symbol) -> sp.Matrix:
    """``Rz(theta)^T`` scaled by ``1 + t^2``, t = tan(theta / 2)."""
    o = 1 + t**2
    return sp.Matrix(
        [[1 - t**2, 2 * t, 0, 0], [-2 * t, 1 - t**2, 0, 0], [0, 0, o, 0], [0, 0, 0, o]]
    )


def _check_planar(e: sp.Matrix, m_k: sp.Matrix, scale: sp.Expr) -> None:
    """The conditions of a planar loop besides the main one hold identically."""
    extra = [sp.expand(e[2, 3] - m_k[2, 3] * scale), sp.expand(e[2, 2] - m_k[2, 2] * scale)]
    if any(sp.simplify(c) != 0 for c in extra):
        raise NotTreated(
            "the planar loop's offsets d or its axis directions do not close for every "
            "value (the axial closure condition depends on the joints or the parameter)"
        )


# ----- the polynomial over the field of the fixed values -------------------------------
def _domain(parts: CurveParts, symbols):
    """QQ, or QQ<w> generated by the irrational numbers the curve's equation uses."""
    numbers = set()
    for expr in (parts.main, *parts.nonzero):
        for coefficient in sp.Poly(sp.fraction(sp.together(expr))[0], X, Y, *symbols).coeffs():
            if not coefficient.is_Rational:
                numbers.add(coefficient)
    if not numbers:
        return sp.QQ
    generators = set()
    for number in numbers:
        generators |= {a for a in sp.sympify(number).atoms(sp.Pow, sp.CRootOf)
                       if not a.is_Rational and a.is_algebraic}  # fmt: skip
    return sp.QQ.algebraic_field(*sorted(generators, key=str))


def _poly(expr: sp.Expr, domain, symbols) -> sp.Poly:
    return sp.Poly(sp.expand(expr), X, Y, *symbols, domain=domain)


def _polynomial(parts: CurveParts, domain, symbols):
    """G, its bidegree, its content and the denominators cleared (polynomials in the
    coordinates)."""
    numerator, denominator = sp.fraction(sp.together(parts.main))
    cleared = []
    if denominator.free_symbols & set(symbols):
        for factor, _ in sp.factor_list(denominator, *symbols)[1]:
            if factor.free_symbols & set(symbols):
                cleared.append(sp.Poly(factor, *symbols, domain=domain))
    poly = _poly(numerator, domain, symbols)
    dx, dy = parts.formal
    for var, index in ((X, 0), (Y, 1)):
        unit = _poly(1 + var**2, domain, symbols)
        while not poly.is_zero:
            quotient, remainder = sp.div(poly, unit)
            if not remainder.is_zero:
                break
            poly = quotient
            if index == 0:
                dx -= 2
            else:
                dy -= 2
    if poly.is_zero:
        raise NotTreated("the loop closes for every value of the joints (a 2-DOF family)")
    content = _content(poly, domain, symbols)
    poly = _poly(sp.quo(poly.as_expr(), content.as_expr()), domain, symbols)
    return poly, (dx, dy), content, cleared


def _content(poly: sp.Poly, domain, symbols) -> sp.Poly:
    """The gcd over K[coordinates] of G's coefficients in x, y (monic)."""
    by_xy: dict = {}
    for (i, j, *rest), c in poly.terms():
        term = c * sp.Mul(*(s**e for s, e in zip(symbols, rest, strict=True)))
        by_xy[(i, j)] = by_xy.get((i, j), 0) + term
    g = sp.Poly(0, *symbols, domain=domain)
    for coefficient in by_xy.values():
        g = sp.gcd(g, sp.Poly(coefficient, *symbols, domain=domain))
    if g.total_degree() > 0:
        return sp.Poly(g.as_expr() / g.LC(), *symbols, domain=domain)
    return sp.Poly(1, *symbols, domain=domain)


def _numerator(value: sp.Expr, domain, symbols) -> sp.Poly:
    numerator, _ = sp.fraction(sp.together(sp.sympify(value)))
    if not numerator.free_symbols & set(symbols):
        return sp.Poly(1, *symbols, domain=domain)
    return sp.Poly(numerator, *symbols, domain=domain)
