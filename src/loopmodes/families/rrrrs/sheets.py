"""The sheets of a 2:1 projection (sin alpha_3 = 0 or a_3 = 0): the missing coordinate of
theta_4 over a base, as a square root that splits into two sheets exactly when its
radicand is a square on the base.

Over the whole torus (`torus_sheets`), over a rational base (`rational_sheets`: a fixed
angle or a base of degree 1, parameterised by a half-angle tangent x), over any base as
factors of the lift's projection (`implicit_sheets`), and over conjugate fixed angles
outside the field (`conjugate_sheets`: computed once over the extended field and read in
each embedding).
"""

from __future__ import annotations

import mpmath
import numpy as np
import sympy as sp

from loopmodes.algebra.fields import MAX_FIELD_DEGREE
from loopmodes.errors import AnalysisError
from loopmodes.families.rrrrs.base_text import poly_text, sheet_text
from loopmodes.families.rrrrs.exact import ExactChain, halfangle, power, univariate_into
from loopmodes.families.rrrrs.factoring import is_square, square_root
from loopmodes.families.rrrrs.pieces import BOTH_ANGLES, Angle, Sheet
from loopmodes.families.rrrrs.qme import ChainValues
from loopmodes.families.rrrrs.setting import PRECISION, ExactSetting, exact_setting, value_at


def torus_sheets(setting: ExactSetting) -> list[tuple[Sheet, ...]]:
    """Sheets of the 2:1 projection over the whole torus, grouped by component.

    The known coordinate of theta_4 is P / D (D = (1 + u^2)^e1 (1 + T^2)^e2); the other
    is sqrt(D^2 - P^2) / D, which splits into two sheets exactly when D^2 - P^2 is a
    constant lambda times a square G^2 in K[u, T] (two components if sqrt(lambda) is
    in K, else one of two conjugate pieces).
    """
    K = setting.field
    known, coordinate, e1, e2 = setting.known_theta4()
    half = setting.chain.half
    u, t = half.gens
    numerator = halfangle(known, [(0, 1, 0, e1), (2, 3, 1, e2)], half)
    denominator = power(half.one + u * u, e1) * power(half.one + t * t, e2)
    radicand = denominator * denominator - numerator * numerator
    if radicand.is_zero:
        return [(Sheet(coordinate=coordinate, kind="zero", text=f"{coordinate} = 0"),)]
    lead, factors = radicand.sqf_list()
    if any(k % 2 and (f.degree(0) > 0 or f.degree(1) > 0) for f, k in factors):
        return [(Sheet(coordinate=coordinate, kind="both"),)]
    root = half.one
    for f, k in factors:
        root = root * f ** (k // 2)
    mu = sp.sqrtdenest(sp.sqrt(K.to_sympy(lead)))
    num_form = setting.curve_base(root, e1, e2, "")
    den_form = setting.curve_base(denominator, e1, e2, "")
    sheets = []
    for sign in (1, -1):
        scale = sign * mu
        text = (f"{coordinate} = {scale}*({poly_text(root)})/((1 + u^2)^{e1}*(1 + T^2)^{e2})"
                f" (u = tan(theta1/2), T = tan(theta2/2))")  # fmt: skip
        sheets.append(
            Sheet(coordinate=coordinate, kind="split", parameter=BOTH_ANGLES,
                  numerator=num_form, denominator=den_form,
                  scale=complex(sp.N(scale, 20)),
                  scale_mp=mpmath.mpc(sp.N(scale, PRECISION + 10)), text=text)
        )  # fmt: skip
    if is_square(lead, setting.ring_x):
        return [(sheets[0],), (sheets[1],)]
    return [tuple(sheets)]


def rational_sheets(setting: ExactSetting, parameter: str, other: tuple) -> list[tuple[Sheet, ...]]:
    """Sheets over a rational base, grouped: one group per component over the field.

    ``parameter`` is the angle that moves along the base (its half-angle tangent is x);
    ``other`` = (P, Q, D) gives the other angle's cosine P/D and sine Q/D as
    polynomials in x.
    """
    known, coordinate, _, _ = setting.known_theta4()
    numerator, denominator = on_base(setting, known, parameter, other)
    radicand = denominator * denominator - numerator * numerator
    if radicand.is_zero:
        return [(Sheet(coordinate=coordinate, kind="zero", text=f"{coordinate} = 0"),)]
    lead, factors = radicand.sqf_list()
    if any(k % 2 and f.degree() > 0 for f, k in factors):
        return [(Sheet(coordinate=coordinate, kind="both"),)]
    root = setting.ring_x.one
    for f, k in factors:
        root = root * f ** (k // 2)
    sqrt_lead = square_root(lead, setting.ring_x)
    if setting.embedding is None:
        mu = (sp.sqrtdenest(sp.sqrt(setting.field.to_sympy(lead))) if sqrt_lead is None
              else setting.field.to_sympy(sqrt_lead))  # fmt: skip
        mu_mp = mpmath.mpc(sp.N(mu, PRECISION + 10))
    else:  # a conjugate embedding: the same element, evaluated there
        mu = None
        with mpmath.workdps(PRECISION):
            mu_mp = (mpmath.sqrt(setting.number(lead)) if sqrt_lead is None
                     else setting.number(sqrt_lead))  # fmt: skip
    degree = max(root.degree(), denominator.degree(), 0)
    numerator_form = setting.form(root, degree)
    denominator_form = setting.form(denominator, degree)
    sheets = []
    for sign in (1, -1):
        if mu is None:
            text = f"{coordinate} = {complex(sign * mu_mp):.12g} * G/E (conjugate piece)"
        else:
            text = sheet_text(
                setting.ring_x, coordinate, sign * mu, root, denominator, parameter, other
            )
        sheets.append(
            Sheet(
                coordinate=coordinate,
                kind="split",
                parameter=parameter,
                numerator=numerator_form,
                denominator=denominator_form,
                scale=complex(sign * mu_mp),
                scale_mp=sign * mu_mp,
                text=text,
            )
        )
    if sqrt_lead is not None:
        return [(sheets[0],), (sheets[1],)]
    return [tuple(sheets)]


def implicit_sheets(setting: ExactSetting, factor, kind: str) -> list[tuple[Sheet, ...]]:
    """Sheets over any base, as factors of the projection of the lift.

    The lift over the base {F = 0} is {F = 0, Q^2 Y^2 = Q^2 - P^2}, where
    Y is the square-root coordinate of theta_4 and P / Q the known one. Eliminating the
    dependent base variable (T on a curve, u on a fibre) by a resultant gives its
    image in (parameter, Y); the image of each component of the lift is one
    irreducible factor involving Y, so the factors over the field are the sheets.
    """
    K = setting.field
    known, coordinate, e1, e2 = setting.known_theta4()
    p_ut = halfangle(known, [(0, 1, 0, e1), (2, 3, 1, e2)], setting.chain.half)
    eliminate = "T" if kind == "curve" else "u"
    keep = "u" if kind == "curve" else "T"
    ring, z, x, y = sp.ring(f"{eliminate},{keep},Y", K)
    u, t = (x, z) if kind == "curve" else (z, x)

    def lift(poly):
        out = ring.zero
        for (j, k), c in poly.terms():
            out += ring.ground_new(c) * u**j * t**k
        return out

    p = lift(p_ut)
    q = power(1 + u * u, e1) * power(1 + t * t, e2)
    phi = q * q * y * y - (q * q - p * p)
    base = lift(factor) if kind == "curve" else univariate_into(factor, ring, z)
    image = base.resultant(phi)
    factors = [f for f, _ in image.factor_list()[1] if f.degree(f.ring.gens[1]) > 0]
    parameter = "theta1" if kind == "curve" else "theta2"
    if not factors:
        return [(Sheet(coordinate=coordinate, kind="zero", text=f"{coordinate} = 0"),)]
    if len(factors) == 1:
        return [(Sheet(coordinate=coordinate, kind="both"),)]
    out = []
    name = "u" if kind == "curve" else "T"
    for f in factors:
        dx, dy = f.degree(f.ring.gens[0]), f.degree(f.ring.gens[1])
        coeffs = np.zeros((dx + 1, dy + 1), dtype=complex)
        mp = [[mpmath.mpc(0)] * (dy + 1) for _ in range(dx + 1)]
        for (j, k), c in f.terms():
            value = K.to_sympy(c)
            coeffs[j, k] = complex(sp.N(value, 20))
            mp[j][k] = mpmath.mpc(sp.N(value, PRECISION + 10))
        coeffs.setflags(write=False)
        expr = f.as_expr()
        text = (
            f"{coordinate} with {str(expr).replace('**', '^').replace('Y', coordinate)} "
            f"= 0 ({name} = tan({parameter}/2))"
        )
        out.append(
            (
                Sheet(
                    coordinate=coordinate,
                    kind="implicit",
                    parameter=parameter,
                    implicit=coeffs,
                    implicit_mp=tuple(tuple(r) for r in mp),
                    text=text,
                ),
            )
        )
    return out


def on_base(setting: ExactSetting, known, parameter: str, other: tuple):
    """A polynomial in (c1, s1, c2, s2) on a rational base, as numerator / denominator
    polynomials in x (the parameter's half-angle tangent)."""
    p_other, q_other, d_other = other
    i_param = (0, 1) if parameter == "theta1" else (2, 3)
    i_other = (2, 3) if parameter == "theta1" else (0, 1)
    e_param = max((m[i_param[0]] + m[i_param[1]] for m in known.monoms()), default=0)
    e_other = max((m[i_other[0]] + m[i_other[1]] for m in known.monoms()), default=0)
    x = setting.ring_x.gens[0]
    one = setting.ring_x.one
    cos_x, sin_x, den_x = one - x * x, 2 * x, one + x * x
    total = setting.ring_x.zero
    for m, coeff in known.terms():
        i, j = m[i_other[0]], m[i_other[1]]
        a, b = m[i_param[0]], m[i_param[1]]
        total += (
            setting.ring_x.ground_new(coeff)
            * power(p_other, i)
            * power(q_other, j)
            * power(d_other, e_other - i - j)
            * power(cos_x, a)
            * power(sin_x, b)
            * power(den_x, e_param - a - b)
        )
    return total, power(d_other, e_other) * power(den_x, e_param)


def conjugate_sheets(setting: ExactSetting, angles: list[Angle], parameter: str):
    """Sheets over the conjugate fixed angles of an irreducible quadratic factor.

    The sheets over one fixed angle r are computed exactly over L = K(cos r, sin r)
    (`rational_sheets`, with the other angle moving); those over the conjugate angle are the
    same elements of L read in the embedding of L that maps r to it. Group j of each
    embedding forms one component over K (the Galois conjugation maps one onto the
    other). Returns a list of groups of (angle, sheet) pairs, or None if L is too
    large (the caller falls back to `implicit_sheets`).
    """
    first = angles[0]
    gens = [] if setting.field.is_QQ else [setting.field.ext.as_expr()]
    gens += [first.cos, first.sin]
    field = sp.QQ.algebraic_field(*gens)
    if len(field.mod.to_list()) - 1 > 2 * MAX_FIELD_DEGREE:
        return None
    values = convert_values(setting.values, setting.field, field)
    chain = ExactChain(exact=setting.chain.exact, domain=field, values=values,
                       trig=sp.ring("c1,s1,c2,s2", field)[0],
                       half=sp.ring("u,T", field)[0])  # fmt: skip
    c, s = field.from_sympy(first.cos), field.from_sympy(first.sin)
    embedded = embeddings(field, setting.field, setting.values_mp, angles, first)
    out: list[list] = []
    for angle, embedding in zip(angles, embedded, strict=True):
        conjugate = exact_setting(
            chain, setting.case, setting.values_mp, embedding=embedding, describe=setting.describe
        )
        ground = conjugate.ring_x.ground_new
        groups = rational_sheets(conjugate, parameter, (ground(c), ground(s), conjugate.ring_x.one))
        for j, sheets in enumerate(groups):
            if len(out) <= j:
                out.append([])
            out[j] += [(angle, sh) for sh in sheets]
    return out


def pair_sheets(angles: list, groups: list) -> list[list]:
    """Sheet groups over the field as groups of (fixed angle, sheet) pairs: every sheet of
    a group over every conjugate angle."""
    return [[(a, sh) for a in angles for sh in sheets] for sheets in groups]


def conjugate_quadratic(angles: list) -> bool:
    """Two conjugate fixed angles known exactly (roots of an irreducible quadratic)."""
    return len(angles) == 2 and all(a.cos is not None and a.field is None for a in angles)


def sheet_texts(group: list, angles: int) -> list[str]:
    """The sheet of a component as text, when it has one sheet per fixed angle."""
    sheet = group[0][1]
    if len(group) != angles or sheet is None or not sheet.text:
        return []
    return [sheet.text]


def convert_values(values: ChainValues, source, target) -> ChainValues:
    """Chain values of one field as elements of a larger one."""

    def conv(items):
        return tuple(target.from_sympy(source.to_sympy(x)) for x in items)

    return ChainValues(a=conv(values.a), d=conv(values.d), p=conv(values.p), q=conv(values.q),
                       center=conv(values.center))  # fmt: skip


def embeddings(field, base, values_mp: ChainValues, angles: list[Angle], first: Angle) -> list:
    """For each angle, the value of the primitive element of ``field`` in the embedding
    that keeps the base field real as given and maps (cos, sin) of ``first`` to those
    of the angle (high precision)."""
    with mpmath.workdps(PRECISION):
        coeffs = [mpmath.mpf(sp.Rational(c).p) / sp.Rational(c).q for c in field.mod.to_list()]
        roots = mpmath.polyroots(coeffs, maxsteps=400, extraprec=400)
        checks = []  # (element of field, its value in base's embedding or None for angle)
        if not base.is_QQ:
            w = base.ext.as_expr()
            checks.append((field.from_sympy(w), mpmath.mpc(sp.N(w, PRECISION + 10))))
        c_el, s_el = field.from_sympy(first.cos), field.from_sympy(first.sin)
        out = []
        for angle in angles:
            wanted = [*checks, (c_el, angle.mp[0]), (s_el, angle.mp[1])]
            best, error = None, None
            for root in roots:
                e = max(abs(value_at(el, root) - value) for el, value in wanted)
                if error is None or e < error:
                    best, error = root, e
            if error > mpmath.mpf(10) ** (-PRECISION // 3):
                raise AnalysisError("internal error: no embedding maps the fixed angle")
            out.append(best)
        return out
