"""The configuration curve of a one-parameter family of planar or spherical 4R loops.

A four-joint revolute loop closed rigidly is cut at two neighbouring joints k, k + 1
(as `loopmodes.algebra.projection` does for one loop): with ``E = A^-1 M_{k+1}^-1``,
``A`` the product over the kept joints i = k + 2, j = k + 3, the loop closes iff

    Rz(theta_k) M_k Rz(theta_{k+1}) = E.

For a *spherical* loop (every a and d zero) this holds iff ``E_zz = cos(alpha_k)``
(the *twist* lift, needing ``sin(alpha_k) != 0``); for a *planar* loop (every twist 0 or
pi) iff ``E_x^2 + E_y^2 = a_k^2`` (the *length* lift, needing ``a_k != 0``), and the
other conditions hold identically (checked here). Joints k and k + 1 then follow
polynomially, so each member's configuration set is isomorphic to the curve
``F = 0`` on the torus of joints i, j.

Here the family's free parameter stays a variable ``u``: a length itself, or
``tan(alpha / 2)`` for a twist. With ``x = tan(theta_i / 2)``, ``y = tan(theta_j / 2)``
and every rotation scaled by ``1 + t^2``, F becomes a polynomial in x, y, u with
rational coefficients; divided by its factors ``1 + x^2``, ``1 + y^2`` and by its
content (a polynomial in u alone), it is the *family polynomial* G. For each value of
u, G is a bihomogeneous form of bidegree ``bidegree`` on P^1 x P^1 (``x = oo`` is
theta_i = pi), whose zero set, minus the lines ``x = +-i``, ``y = +-i``, is the
member's configuration set (complex points), and whose real points are exactly the
member's real configurations.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.fields import exact_cos_sin
from loopmodes.errors import AnalysisError
from loopmodes.model.expressions import substitute
from loopmodes.model.mechanism import Mechanism

X, Y, U = sp.symbols("x y u")
"""The half-angle variables of the kept joints and the family coordinate."""
GEOMETRIES = ("planar", "spherical")


class NotTreated(AnalysisError):
    """The family is not one of planar or spherical four-joint revolute loops with a
    length or a twist as its free parameter."""


class ParameterUnused(NotTreated):
    """The free parameter does not enter the loop's D-H table."""


@dataclass(frozen=True)
class FamilyCurve:
    """The configuration curves of a one-parameter family, as one polynomial.

    Attributes
    ----------
    parameter : str
        The free parameter's name.
    kind : {"length", "twist"}
        ``"length"``: u is the parameter; ``"twist"``: u = tan(alpha / 2) with every twist
        that depends on the parameter equal to ``+-scale * parameter`` (radians).
    scale : sympy.Expr
        For a twist family: twist (radians) per unit of the parameter (``pi/180`` for a
        parameter in degrees); 1 for a length family.
    geometry : {"planar", "spherical"}
    kept : (int, int)
        Joints i, j (1-based) whose half-angles are x and y.
    eliminated : (int, int)
        The joints k, k + 1 lifted.
    polynomial : sympy.Poly
        G in x, y, u over QQ: primitive in x, y (no factor depending on u alone).
    bidegree : (int, int)
        Degrees of G as a form on P^1 x P^1, in x and in y.
    exceptional : tuple of sympy.Poly
        Polynomials in u whose zeros are values where the construction itself changes:
        the content of G (there the member's torus polynomial vanishes identically), the
        lift's quantity (sin(alpha_k) or a_k) and the denominators cleared.
    """

    parameter: str
    kind: str
    scale: sp.Expr
    geometry: str
    kept: tuple[int, int]
    eliminated: tuple[int, int]
    polynomial: sp.Poly
    bidegree: tuple[int, int]
    exceptional: tuple[sp.Poly, ...]

    def parameter_value(self, u: sp.Expr) -> sp.Expr:
        """The parameter's exact value at family coordinate ``u``."""
        if self.kind == "length":
            return sp.nsimplify(u) if isinstance(u, float) else u
        return 2 * sp.atan(u) / self.scale

    def coordinate(self, value: sp.Expr) -> sp.Expr:
        """The family coordinate u of a parameter value (exact)."""
        if self.kind == "length":
            return sp.sympify(value)
        return sp.tan(sp.sympify(value) * self.scale / 2)

    def describe(self) -> str:
        """One sentence for the proof: the coordinates and the cut."""
        half = self.scale * sp.Symbol(self.parameter) / 2
        u = self.parameter if self.kind == "length" else f"tan({half})"
        i, j = self.kept
        k, k1 = self.eliminated
        lift = f"E_zz = cos(alpha_{k})" if self.geometry == "spherical" else f"|E_xy| = a_{k}"
        return (
            f"{self.geometry} 4R loop; x = tan(theta{i}/2), y = tan(theta{j}/2) and u = {u}; "
            f"joints {k} and {k1} lifted ({lift}); G of bidegree "
            f"{self.bidegree} on P1 x P1"
        )


def family_curve(mechanism: Mechanism, parameter: str) -> FamilyCurve:
    """The family polynomial G of a planar or spherical 4R loop with one free parameter.

    Parameters
    ----------
    mechanism : Mechanism
        Any member of the family (its other parameters fixed at their values).
    parameter : str
        The free parameter.

    Raises
    ------
    NotTreated
        For loops other than 4 revolute joints closed rigidly that are planar or
        spherical for every value, for a parameter entering both twists and lengths or
        twists other than ``+-scale * parameter``, and when the curve degenerates (G of
        bidegree (d, 0) or (0, d) for every value).
    """
    if mechanism.n_joints != 4 or not all(j.revolute for j in mechanism.joints):
        raise NotTreated("the exact special values are computed for four revolute joints")
    if mechanism.closure.type != "rigid":
        raise NotTreated("the exact special values need a rigid closure (four revolute joints)")
    p = sp.Symbol(parameter, real=True)
    fixed = {k: v for k, v in mechanism.parameters.items() if k != parameter}
    rows = [
        tuple(sp.simplify(substitute(getattr(j, key), fixed)) for key in ("alpha", "a", "d"))
        for j in mechanism.joints
    ]
    in_twist = [alpha.has(p) for alpha, _, _ in rows]
    in_length = [a.has(p) or d.has(p) for _, a, d in rows]
    if not any(in_twist) and not any(in_length):
        raise ParameterUnused(
            f"the parameter {parameter!r} does not enter the loop's D-H table (the family "
            f"would not change)"
        )
    if any(in_twist) and any(in_length):
        raise NotTreated(
            f"the parameter {parameter!r} enters both a twist and a length; the exact special "
            f"values need one kind"
        )
    kind = "twist" if any(in_twist) else "length"
    scale, cos_sin, denominators = _twists(rows, p, kind)
    lengths = [(_in_u(a, p, kind), _in_u(d, p, kind)) for _, a, d in rows]
    geometry = _geometry(cos_sin, lengths)
    k = _cut(cos_sin, lengths, geometry)
    polynomial, bidegree, content, cleared = _polynomial(cos_sin, lengths, geometry, k)
    if 0 in bidegree:
        raise NotTreated(
            "the family's curve is a set of circles of one joint for every value (a joint "
            "locked or free); its special values are not computed"
        )
    lift = cos_sin[k - 1][1] if geometry == "spherical" else lengths[k - 1][0]
    exceptional = [content, _numerator(lift), *denominators, *cleared]
    n = 4
    kept = ((k + 1) % n + 1, (k + 2) % n + 1)
    return FamilyCurve(
        parameter=parameter,
        kind=kind,
        scale=scale,
        geometry=geometry,
        kept=kept,
        eliminated=(k, k % n + 1),
        polynomial=polynomial,
        bidegree=bidegree,
        exceptional=tuple(e for e in exceptional if e.degree() > 0),
    )


def _twists(rows, p: sp.Symbol, kind: str):
    """cos and sin of every twist as rational functions of u, the twist scale and the
    denominators (polynomials in u) they bring."""
    if kind == "length":
        return sp.Integer(1), [exact_cos_sin(alpha) for alpha, _, _ in rows], []
    scales = set()
    for alpha, _, _ in rows:
        if alpha.has(p):
            ratio = sp.simplify(alpha / p)
            if ratio.has(p):
                raise NotTreated(
                    f"the twist {alpha} is not a multiple of {p}; the exact special values "
                    f"need twists equal to +-c * {p}"
                )
            scales.add(sp.Abs(ratio))
    if len(scales) != 1:
        raise NotTreated(f"the twists that depend on {p} must all be +-c * {p}, one c")
    scale = scales.pop()
    cos_u = (1 - U**2) / (1 + U**2)
    sin_u = 2 * U / (1 + U**2)
    pairs = []
    for alpha, _, _ in rows:
        if alpha.has(p):
            sign = sp.sign(sp.simplify(alpha / p))
            pairs.append((cos_u, sign * sin_u))
        else:
            pairs.append(exact_cos_sin(alpha))
    return scale, pairs, [sp.Poly(1 + U**2, U)]


def _in_u(value: sp.Expr, p: sp.Symbol, kind: str) -> sp.Expr:
    return value.subs(p, U) if kind == "length" else value


def _geometry(cos_sin, lengths) -> str:
    if all(sp.simplify(s) == 0 for _, s in cos_sin):
        return "planar"
    if all(sp.simplify(a) == 0 and sp.simplify(d) == 0 for a, d in lengths):
        return "spherical"
    raise NotTreated(
        "the exact special values are computed for planar four-bars (every twist 0 or pi) "
        "and spherical four-bars (every a and d zero); this loop is spatial"
    )


def _cut(cos_sin, lengths, geometry: str) -> int:
    """The joint k lifted with k + 1: its lift quantity free of u if possible."""
    pairs = zip(cos_sin, lengths, strict=True)
    quantities = [s if geometry == "spherical" else a for (_, s), (a, _) in pairs]
    for k in (3, 4, 1, 2):
        q = sp.simplify(quantities[k - 1])
        if q != 0 and not q.has(U):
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
    """Inverse of a rigid transform scaled by a positive number: ``[R^T, -R^T p]`` with
    the same scale (R^T R = scale^2 I is not needed: the rotation part is transposed)."""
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


def _polynomial(cos_sin, lengths, geometry: str, k: int):
    """G, its bidegree, its content and the denominators cleared (polynomials in u)."""
    n = 4
    k1 = k % n + 1
    i, j = k1 % n + 1, (k1 + 1) % n + 1
    m = [_transform(cos_sin, lengths, q) for q in range(n)]
    # E = A^-1 M_{k+1}^-1, A = Rz(theta_i) M_i Rz(theta_j) M_j
    e = _inverse(m[j - 1]) * _rz_inverse_half(Y) * _inverse(m[i - 1]) * _rz_inverse_half(X)
    e = e * _inverse(m[k1 - 1])
    scale = (1 + X**2) * (1 + Y**2)
    if geometry == "spherical":
        main = e[2, 2] - cos_sin[k - 1][0] * scale
        formal = (2, 2)
    else:
        _check_planar(e, m[k - 1], scale)
        main = e[0, 3] ** 2 + e[1, 3] ** 2 - lengths[k - 1][0] ** 2 * scale**2
        formal = (4, 4)
    numerator, denominator = sp.fraction(sp.together(sp.expand(main)))
    cleared = [sp.Poly(f[0], U) for f in sp.factor_list(denominator)[1] if f[0].has(U)]
    poly = sp.Poly(sp.expand(numerator), X, Y, U, domain=sp.QQ)
    dx, dy = formal
    for var, index in ((X, 0), (Y, 1)):
        unit = sp.Poly(1 + var**2, X, Y, U, domain=sp.QQ)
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
    content = _content(poly)
    poly = sp.Poly(sp.quo(poly.as_expr(), content.as_expr()), X, Y, U, domain=sp.QQ)
    return poly, (dx, dy), content, cleared


def _check_planar(e: sp.Matrix, m_k: sp.Matrix, scale: sp.Expr) -> None:
    """The conditions of a planar loop besides the main one hold identically."""
    extra = [sp.expand(e[2, 3] - m_k[2, 3] * scale), sp.expand(e[2, 2] - m_k[2, 2] * scale)]
    if any(sp.simplify(c) != 0 for c in extra):
        raise NotTreated(
            "the planar loop's offsets d or its axis directions do not close for every "
            "value (the axial closure condition depends on the joints or the parameter)"
        )


def _content(poly: sp.Poly) -> sp.Poly:
    """The gcd over Q[u] of G's coefficients in x, y."""
    as_xy = sp.Poly(poly.as_expr(), X, Y, domain=sp.QQ[U])
    g = sp.Integer(0)
    for coefficient in as_xy.coeffs():
        g = sp.gcd(g, coefficient.as_expr() if hasattr(coefficient, "as_expr") else
                   sp.sympify(coefficient))  # fmt: skip
    g = sp.Poly(g, U, domain=sp.QQ)
    return sp.Poly(g.monic().as_expr(), U, domain=sp.QQ) if g.degree() > 0 else sp.Poly(1, U)


def _numerator(value: sp.Expr) -> sp.Poly:
    numerator, _ = sp.fraction(sp.together(sp.sympify(value)))
    return sp.Poly(numerator, U, domain=sp.QQ) if numerator.has(U) else sp.Poly(1, U)
