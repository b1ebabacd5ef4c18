"""theta_3-free components of an RRRRS: where the sub-chain beyond joint 2 folds onto the
axis of joint 3 (w_x = w_y = 0), theta_3 is free.

Then cos theta_4 = -a_3/a_4, and S = O_2 + h Z_2 gives one condition of degree 1 and one
of degree 2 in theta_1 (`fold_conditions`), solved exactly; theta_2 follows (a *point*
component, theta_3 free), or is free as well (a 2-DOF *surface*) where O_2 lies at S.
Where both conditions vanish identically S stays on the folded axis for every theta_1 (a
2-DOF *sweep*: theta_1, theta_3 free). Where sin theta_4 lies outside the field the
conditions are eliminated exactly over it (`folded_outside_field`).
"""

from __future__ import annotations

import mpmath
import numpy as np
import sympy as sp

from loopmodes.families.rrrrs.base_text import poly_text
from loopmodes.families.rrrrs.decomposition import Component, StructuredUnsupported
from loopmodes.families.rrrrs.exact import halfangle, univariate, values_in
from loopmodes.families.rrrrs.factoring import content_in_u, is_circle, square_root
from loopmodes.families.rrrrs.fixed_angles import (
    U_INFINITY,
    angle_from_field,
    angle_from_u,
    factor_roots,
    numeric_angle,
    same_angle,
)
from loopmodes.families.rrrrs.pieces import MPMATH, Angle, Piece, lift_cs
from loopmodes.families.rrrrs.qme import ChainValues, s_in_frame1
from loopmodes.families.rrrrs.setting import PRECISION, ExactSetting
from loopmodes.families.rrrrs.subchain import (
    folded_theta2,
    folded_theta2_numerators,
    frame2_point,
    subchain_point,
    theta3_from,
)

_SAME_LIMIT = 1e-6
"""Limits (unit complex numbers) this close are one."""


def folded_components(
    setting: ExactSetting,
) -> tuple[list[Component], list[Component], list[Component]]:
    """Surfaces, point components and sweeps (theta_3 free).

    The sub-chain folds onto the axis of joint 3 (w_x = w_y = 0) at cos theta_4 =
    -a_3 / a_4 with p_3 a_4 sin theta_4 = q_3 d_4; S must then lie on that axis at the
    height h = w_z: E1 = m_z - d_2 - p_2 h = 0 and E2 = |m_xy|^2 - a_2^2 - q_2^2 h^2 = 0
    (m = S relative to O_1 in frame 1), trigonometric polynomials in theta_1. Their
    common roots give points (theta_2 follows) or surfaces (theta_2 free too, where S
    is at O_2); where both vanish identically S stays on the axis for every theta_1: a
    sweep.
    """
    K, v = setting.field, setting.values
    a3, a4, d4, p3, q3 = v.a[2], v.a[3], v.d[3], v.p[2], v.q[2]
    c4 = -a3 / a4
    if p3 != K.zero:
        s4 = q3 * d4 / (p3 * a4)
        if c4 * c4 + s4 * s4 != K.one:
            return [], [], []
        candidates = [s4]
    else:
        if d4 != K.zero:
            return [], [], []
        rest = K.one - c4 * c4
        if rest == K.zero:
            candidates = [K.zero]
        else:
            root = square_root(rest, setting.ring_x)
            if root is None:
                return folded_outside_field(setting, c4, rest)
            candidates = [root, -root]
    surfaces: list[Component] = []
    points: list[Component] = []
    sweeps: list[Component] = []
    for s4 in candidates:
        theta4 = angle_from_field(setting.field, c4, s4)
        h = v.d[2] + q3 * a4 * s4 + p3 * d4
        polys = fold_conditions(setting, h)
        if not polys:
            sweeps.append(folded_sweep(setting, theta4, h))
            continue
        for text, roots in common_roots(setting, polys):
            entries = [(angle_from_u(setting.field, root), theta4, h, None) for root in roots]
            new_surfaces, new_points = folded_group(setting, text, entries)
            surfaces += new_surfaces
            points += new_points
    points = [p for p in points if not inside_surface(p, surfaces)]
    return surfaces, points, sweeps


def fold_conditions(setting: ExactSetting, h) -> list[tuple[object, int]]:
    """E1, E2 (see `folded_components`) at a height h in the field, as polynomials in
    u with their formal degrees; the identically zero ones are left out."""
    K, v = setting.field, setting.values
    ring = sp.ring("c1,s1", K)[0]
    c1, s1 = ring.gens
    mx, my, mz = s_in_frame1(values_in(v, ring), c1, s1)
    one = ring.one
    a2, d2, p2, q2 = v.a[1], v.d[1], v.p[1], v.q[1]
    e1 = mz - one * (d2 + p2 * h)
    e2 = mx * mx + my * my - one * (a2 * a2 + q2 * q2 * h * h)
    return in_u(setting, [(e1, 1), (e2, 2)])


def in_u(setting: ExactSetting, trig: list) -> list[tuple[object, int]]:
    """Trigonometric polynomials in theta_1 (with their degrees k) as polynomials in u
    of formal degree 2 k; zero ones dropped."""
    out = []
    for expr, k in trig:
        if not expr.is_zero:
            out.append((univariate(halfangle(expr, [(0, 1, 0, k)], setting.chain.half),
                                   setting.ring_u, 0), 2 * k))  # fmt: skip
    return out


def common_roots(setting: ExactSetting, polys: list[tuple[object, int]]) -> list[tuple[str, list]]:
    """Common roots of polynomials in u, grouped by irreducible factor of their gcd
    (with theta_1 = pi where every one loses degree): (text, roots) pairs."""
    common = polys[0][0]
    for pol, _ in polys[1:]:
        common = common.gcd(pol)
    groups = []
    if common.degree() > 0:
        for factor, _ in common.factor_list()[1]:
            if not is_circle(factor):  # 1 + u^2: from the denominators
                groups.append(
                    (f"{setting.poly_text(factor)} = 0", factor_roots(setting.field, factor))
                )
    if all(pol.degree() < deg for pol, deg in polys):
        groups.append(("theta1 = pi", [U_INFINITY]))
    return groups


def folded_group(setting: ExactSetting, text: str, entries: list) -> tuple[list, list]:
    """Surface and point components of one group of conjugate folded base points.

    ``entries``: (theta1, theta4, h in the field or None, h as mpmath number or None).
    Returns the surface components and the point components (lists of `Component`).
    """
    found: dict[str, list[Piece]] = {"point": [], "surface": []}
    for theta1, theta4, h, h_mp in entries:
        piece = folded_piece(setting, theta1, theta4, h, text, h_mp)
        if piece is not None:
            found[piece.kind].append(piece)
    out: dict[str, list[Component]] = {"point": [], "surface": []}
    for kind, pieces in found.items():
        if pieces:
            dimension = 2 if kind == "surface" else 1
            equations = _folded_equations(kind, pieces, text)
            out[kind].append(Component(-1, dimension, kind, tuple(pieces), equations, 0))
    return out["surface"], out["point"]


def _folded_equations(kind: str, pieces: list[Piece], text: str) -> tuple[str, ...]:
    """The equations of a folded point or surface component (theta_3 free)."""
    first = pieces[0]
    if len(pieces) == 1:
        eq = [f"theta1 = {first.theta1.text}"]
        if kind == "point":
            eq.append(f"theta2 = {first.theta2.text}")
    else:
        eq = [text]
    fourth = {p.theta4.text for p in pieces}
    eq += [f"theta4 = {fourth.pop()}" if len(fourth) == 1 else
           f"cos(theta4) = {first.theta4.cos}", "theta3 free"]  # fmt: skip
    if kind == "surface":
        eq.insert(-1, "theta2 free")
    return tuple(eq)


def folded_sweep(setting: ExactSetting, theta4: Angle, h) -> Component:
    """The 2-DOF component where S stays on the folded axis of joint 3 for every
    theta_1: theta_4 fixed, theta_2 = g(theta_1) (`subchain.folded_theta2`), theta_1
    and theta_3 free. Its base curve is T (N + N cos theta_2) - N sin theta_2 = 0 with
    N = a_2^2 + q_2^2 h^2."""
    K, v = setting.field, setting.values
    a2, q2 = v.a[1], v.q[1]
    norm = a2 * a2 + q2 * q2 * h * h
    if norm == K.zero:
        raise StructuredUnsupported(
            "S stays at O_2 with the sub-chain folded for every theta1 and theta2 (a "
            "3-DOF component); the structured route does not treat this architecture"
        )
    ring = sp.ring("c1,s1", K)[0]
    c1, s1 = ring.gens
    ground = ring.ground_new
    c2n, s2n, _ = folded_theta2_numerators(values_in(v, ring), c1, s1, ground(h))
    half = setting.chain.half
    t = half.gens[1]
    in_u = [halfangle(x, [(0, 1, 0, 1)], half) for x in (ground(norm) + c2n, s2n)]
    poly = in_u[0] * t - in_u[1]
    theta2 = None
    if all(m == (0, 0) for x in (c2n, s2n) for m in x.monoms()):
        c2 = dict(c2n.terms()).get((0, 0), K.zero) / norm
        s2 = dict(s2n.terms()).get((0, 0), K.zero) / norm
        theta2 = angle_from_field(setting.field, c2, s2)
        text = f"theta2 = {theta2.text}"
    else:
        _, primitive = content_in_u(setting, poly)
        text = f"{poly_text(primitive)} = 0"
    base = setting.curve_base(poly, 2, 1, text)
    piece = Piece(kind="sweep", dimension=2, component=-1, curve=base, theta2=theta2,
                  theta4=theta4, description="S on the folded axis of joint 3 for every "
                  "theta1")  # fmt: skip
    equations = (f"theta4 = {theta4.text}", text, "theta1 free", "theta3 free")
    return Component(-1, 2, "sweep", (piece,), equations, 0)


def folded_outside_field(setting: ExactSetting, c4, rest) -> tuple[list, list, list]:
    """Folded components when sin theta_4 = +-sqrt(rest) lies outside the field.

    With s the square root, h = h0 + h1 s, so E1 = A1 + B1 s and E2 = A2 + B2 s
    (s^2 = rest), B1, B2 constants. Their common zeros satisfy A1^2 - rest B1^2 =
    A2^2 - rest B2^2 = A1 B2 - A2 B1 = 0, polynomials over the field; at each common
    root the signs of s for which E1 = E2 = 0 are kept (checked at high precision).
    The conjugates of one factor form one component.
    """
    K, v = setting.field, setting.values
    a2, d2, p2, q2 = v.a[1], v.d[1], v.p[1], v.q[1]
    h0 = v.d[2] + v.p[2] * v.d[3]
    h1 = v.q[2] * v.a[3]
    ring = sp.ring("c1,s1", K)[0]
    c1, s1 = ring.gens
    one = ring.one
    mx, my, mz = s_in_frame1(values_in(v, ring), c1, s1)
    a1_ = mz - one * (d2 + p2 * h0)
    b1_ = -(p2 * h1)
    a2_ = mx * mx + my * my - one * (a2 * a2 + q2 * q2 * (h0 * h0 + h1 * h1 * rest))
    b2_ = -(2 * q2 * q2 * h0 * h1)
    polys = in_u(setting, [(a1_ * a1_ - one * (rest * b1_ * b1_), 2),
                       (a2_ * a2_ - one * (rest * b2_ * b2_), 4),
                       (a1_ * b2_ - a2_ * b1_, 2)])  # fmt: skip
    if not polys:
        raise StructuredUnsupported(
            "S stays on the folded axis of joint 3 for every theta1 with sin(theta4) "
            "outside the coefficient field; the structured route does not treat this case"
        )
    surfaces: list[Component] = []
    points: list[Component] = []
    root_rest = sp.sqrtdenest(sp.sqrt(K.to_sympy(rest)))
    cos4 = K.to_sympy(c4)
    with mpmath.workdps(PRECISION):
        vm = setting.values_mp
        s_mp = mpmath.sqrt(mpmath.mpf(sp.N(K.to_sympy(rest), PRECISION + 10)))
        scale = 1 + sum(abs(x) for x in (*vm.a, *vm.d, *vm.center))
        for text, roots in common_roots(setting, polys):
            entries = []
            for root in roots:
                theta1 = angle_from_u(setting.field, root)
                for sign in (1, -1):
                    h_mp = vm.d[2] + vm.p[2] * vm.d[3] + vm.q[2] * vm.a[3] * sign * s_mp
                    defect = _folded_defect(vm, theta1, h_mp)
                    if defect > mpmath.mpf(10) ** (-PRECISION // 2) * scale**2:
                        continue
                    cm = mpmath.mpf(sp.N(cos4, PRECISION + 10))
                    theta4 = numeric_angle(mpmath.mpc(cm), mpmath.mpc(sign * s_mp),
                                            exact=(cos4, sign * root_rest))  # fmt: skip
                    entries.append((theta1, theta4, None, h_mp))
            new_surfaces, new_points = folded_group(setting, text, entries)
            surfaces += new_surfaces
            points += new_points
    points = [p for p in points if not inside_surface(p, surfaces)]
    return surfaces, points, []


def _folded_defect(vm: ChainValues, theta1: Angle, h):
    """|E1| + |E2| at a (possibly complex) input angle, high precision."""
    mx, my, mz = s_in_frame1(vm, *theta1.mp)
    e1 = mz - vm.d[1] - vm.p[1] * h
    e2 = mx * mx + my * my - vm.a[1] ** 2 - vm.q[1] ** 2 * h * h
    return abs(e1) + abs(e2)


def folded_piece(
    setting: ExactSetting, theta1: Angle, theta4: Angle, h, text: str, h_mp=None
) -> Piece | None:
    """The theta_3-free piece over a folded base point: a point (theta_2 follows) or a
    surface (S at O_2: theta_2 free), or None where the lift is empty."""
    K, v = setting.field, setting.values
    a2, q2 = v.a[1], v.q[1]
    if theta1.field is not None and h is not None:
        mx, my, _ = s_in_frame1(v, *theta1.field)
        if mx * mx + my * my == K.zero:
            if a2 == K.zero and q2 * h == K.zero:
                return Piece(kind="surface", dimension=2, component=-1, theta1=theta1,
                             theta4=theta4, description=text)  # fmt: skip
            return None
        norm = a2 * a2 + q2 * q2 * h * h
        c2 = (mx * a2 - my * q2 * h) / norm
        s2 = (my * a2 + mx * q2 * h) / norm
        theta2 = angle_from_field(setting.field, c2, s2)
    else:
        with mpmath.workdps(PRECISION):
            vm = setting.values_mp
            hm = h_mp if h is None else mpmath.mpf(sp.N(setting.field.to_sympy(h), PRECISION + 10))
            mx, my, _ = s_in_frame1(vm, *theta1.mp)
            tiny = mpmath.mpf(10) ** (-PRECISION // 2)
            if abs(mx * mx + my * my) < tiny:
                # S on the axis of joint 2 at an input angle outside the field: a
                # surface if S is at O_2 (a_2 = 0, q_2 h = 0), else nothing lies over it
                if a2 == K.zero and abs(vm.q[1] * hm) < tiny:
                    return Piece(kind="surface", dimension=2, component=-1,
                                 theta1=theta1, theta4=theta4, description=text)  # fmt: skip
                return None
            c2, s2 = folded_theta2(vm, *theta1.mp, hm)
            theta2 = numeric_angle(c2, s2)
    return Piece(kind="point", dimension=1, component=-1, theta1=theta1, theta2=theta2,
                 theta4=theta4, description=text)  # fmt: skip


def inside_surface(points: Component, surfaces: list[Component]) -> bool:
    for surface in surfaces:
        for s in surface.pieces:
            for p in points.pieces:
                if same_angle(p.theta1, s.theta1) and same_angle(p.theta4, s.theta4):
                    return True
    return False


def in_torus_closure(setting: ExactSetting, point: Component, torus: Component) -> bool:
    """True if the theta_3 circle of a folded point lies in the closure of a torus:
    the limits of theta_3 along random complex directions of approach differ."""
    rng = np.random.default_rng(7)
    with mpmath.workdps(PRECISION):
        eps = mpmath.mpf(10) ** (-PRECISION // 3)
        for p in point.pieces:
            t1, t2 = (mpmath.mpc(complex(a.value)) for a in (p.theta1, p.theta2))
            z4 = mpmath.exp(1j * mpmath.mpc(complex(p.theta4.value)))
            for piece in torus.pieces:
                limits = []
                for d1, d2 in rng.normal(size=(3, 2)) + 1j * rng.normal(size=(3, 2)):
                    a, b = t1 + eps * mpmath.mpc(d1), t2 + eps * mpmath.mpc(d2)
                    for sign in (1, -1) if piece.sheet is not None else (1,):
                        c3, s3, c4, s4 = lift_cs(setting.values_mp, setting.case, piece.sheet,
                                                 a, b, MPMATH)  # fmt: skip
                        if sign < 0:
                            if piece.sheet.coordinate == "s4":
                                s4 = -s4
                            else:
                                c4 = -c4
                            w = subchain_point(setting.values_mp, c4, s4)
                            target = frame2_point(setting.values_mp, mpmath.cos(a),
                                                  mpmath.sin(a), mpmath.cos(b),
                                                  mpmath.sin(b))  # fmt: skip
                            c3, s3 = theta3_from(target, w)
                        if abs(c4 + 1j * s4 - z4) < _SAME_LIMIT:
                            limits.append(complex(c3 + 1j * s3))
                if len(limits) >= 2 and max(abs(x - limits[0]) for x in limits) > _SAME_LIMIT:
                    return True
    return False
