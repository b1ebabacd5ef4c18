"""The closure of an RRRRS piece over a base point: its lift, and limits where it folds.

Over a real base point b = (theta_1, theta_2) a curve or fibre piece lifts to theta_4
(from K1 and K2) and theta_3 (by rotation); where the sub-chain is folded (theta_3 = 0/0)
the closure holds the limit of theta_3 along each local branch of the piece, computed at
`DPS` digits a real step 1e-20 from b (only real approaches count: limits along complex
directions, with c3^2 + s3^2 far from 1, are no configurations). Used by the transitions
(`transitions`) and the real samples (`sampling`), which both need it and neither owns it.
"""

from __future__ import annotations

import mpmath
import numpy as np

from loopmodes.families.rrrrs.pieces import (
    FOLDED_KINDS,
    LIFTED_KINDS,
    MPMATH,
    Piece,
    sheet_value,
)
from loopmodes.families.rrrrs.subchain import frame2_point, k_forms, subchain_point

DPS = 60
"""Decimal digits for the limits."""
_EPS = "1e-20"  # distance from b at which limits are evaluated (well above rounding)
_ON_CIRCLE = 1e-8  # largest |cos^2 + sin^2 - 1| of a theta_3 limit
_NEAR = 1e-6  # largest distance (in T or theta) of a root near b counted as through b

_REAL_LIMIT = "1e-6"
"""Imaginary part of a nearby base point, relative to `_EPS`, up to which its branch is real."""
_SAME_LIMIT = 1e-8
"""Limits this close in every coordinate are one."""
_IMAGINARY = 1e-7
"""Largest imaginary part of a cosine or sine of a real limit configuration."""


def mp_angle(angle) -> mpmath.mpf:
    """A real fixed angle at high precision, from its high-precision cosine and sine."""
    c, s = angle.mp
    return mpmath.atan2(mpmath.re(s), mpmath.re(c))


def closure(decomposition, piece: Piece, theta1, theta2, *, folded: float | None = None) -> list:
    """Configurations in the closure of a curve or fibre piece over a real base point.

    Parameters
    ----------
    theta1, theta2 : mpmath.mpf
        The base point (radians), at `DPS` digits.
    folded : float, optional
        |w_xy|^2 below which the sub-chain counts as folded there (default 1e-30, for base
        points known to `DPS` digits; about 1e-14 for points known in double precision).

    Returns
    -------
    list of 4-tuples of float
        The lift; where the sub-chain is folded, one configuration per limit of theta_3
        along the local branches of the piece.
    """
    if piece.kind not in LIFTED_KINDS:
        raise ValueError("closure is defined for curve, fibre and torus pieces")
    return piece_closure(decomposition, piece, theta1, theta2, folded)


def piece_closure(decomposition, piece: Piece, theta1, theta2, folded=None) -> list:
    """Configurations of the piece's closure over (theta1, theta2): list of 4-tuples, or
    [("free", theta4)] for a theta_3-free piece."""
    if piece.kind in FOLDED_KINDS:
        return [("free", mp_angle(piece.theta4))]
    vm, case = decomposition.values_mp, decomposition.case
    signs = (1, -1) if piece.sheet is not None and piece.sheet.kind == "both" else (1,)
    out = []
    for sign in signs:
        c3, s3, c4, s4, is_folded = _lift(vm, case, piece, theta1, theta2, sign, folded)
        if not is_folded:
            out.append(_config(theta1, theta2, c3, s3, c4, s4))
            continue
        for c3, s3, c4, s4 in _limits(vm, case, piece, theta1, theta2, sign):
            out.append(_config(theta1, theta2, c3, s3, c4, s4))
    return [c for c in out if c is not None]


def _lift(vm, case, piece: Piece, theta1, theta2, sign, folded=None):
    """(c3, s3, c4, s4, folded) over a base point; c3, s3 are None where folded."""
    c4, s4 = _theta4(vm, case, piece, theta1, theta2, sign)
    rotation = _rotation(vm, theta1, theta2, c4, s4, tiny=folded)
    if rotation is None:
        return None, None, c4, s4, True
    return (*rotation, c4, s4, False)


def _theta4(vm, case, piece: Piece, theta1, theta2, sign):
    c1, s1 = mpmath.cos(theta1), mpmath.sin(theta1)
    c2, s2 = mpmath.cos(theta2), mpmath.sin(theta2)
    k1, k2 = k_forms(vm, c1, s1, c2, s2)
    a3, a4, q3 = vm.a[2], vm.a[3], vm.q[2]
    if case == "quartic":
        return k2 / (a3 * a4), k1 / (q3 * a4)
    if case == "parallel34":
        c4 = k2 / (a3 * a4)
        return c4, sign * sheet_value(piece.sheet, 1 - c4 * c4, theta1, theta2, MPMATH)
    s4 = k1 / (q3 * a4)
    return sign * sheet_value(piece.sheet, 1 - s4 * s4, theta1, theta2, MPMATH), s4


def _rotation(vm, theta1, theta2, c4, s4, tiny=None):
    c1, s1 = mpmath.cos(theta1), mpmath.sin(theta1)
    c2, s2 = mpmath.cos(theta2), mpmath.sin(theta2)
    target = frame2_point(vm, c1, s1, c2, s2)
    w = subchain_point(vm, c4, s4)
    norm = w[0] * w[0] + w[1] * w[1]
    tiny = mpmath.mpf(10) ** (-DPS // 2) if tiny is None else tiny
    if abs(norm) <= tiny:
        return None
    return (
        (target[0] * w[0] + target[1] * w[1]) / norm,
        (target[1] * w[0] - target[0] * w[1]) / norm,
    )


def _limits(vm, case, piece: Piece, theta1, theta2, sign) -> list:
    """Limits of the lift along the real local branches of the piece at a folded base
    point.

    Only real approaches count: a transition is where real motions of two modes meet, and
    at an isolated real point of a base curve the branches through it are complex (their
    limits would be complex angles, not configurations). Branches are followed a real
    step `_EPS` in theta_1 and in theta_2 (for branches along which theta_1 hardly
    moves); a limit is kept only if cos^2 + sin^2 of theta_3 is 1 there (a point of the
    lift, not rounding noise at the singular base point).
    """
    eps = mpmath.mpf(_EPS)
    real = eps * mpmath.mpf(_REAL_LIMIT)
    out = []
    for t1, t2 in _nearby(piece, theta1, theta2, eps):
        if abs(mpmath.im(t1)) > real or abs(mpmath.im(t2)) > real:
            continue  # a complex branch
        value = _lift_on_circle(vm, case, piece, mpmath.re(t1), mpmath.re(t2), sign)
        if value is None:
            continue
        if not any(
            max(abs(x - y) for x, y in zip(value, o, strict=True)) < _SAME_LIMIT for o in out
        ):
            out.append(value)
    return out


def _nearby(piece: Piece, theta1, theta2, eps) -> list:
    """Base points a step ``eps`` from (theta1, theta2) along the piece's local branches
    (a fibre: in theta_2; a torus: in eight directions; a curve: in theta_1, and in
    theta_2 where theta_2 is not fixed)."""
    nearby = []
    if piece.kind == "fibre":
        for direction in (1, -1):
            nearby.append((theta1, theta2 + eps * direction))
    elif piece.kind == "torus":
        for d1, d2 in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
            nearby.append((theta1 + eps * d1, theta2 + eps * d2))
    else:
        for direction in (1, -1):
            t1 = theta1 + eps * direction
            nearby += [(t1, t2) for t2 in near_theta2(piece, t1, theta2)]
            if piece.theta2 is None:
                t2 = theta2 + eps * direction
                nearby += [(t1, t2) for t1 in _near_theta1(piece, t2, theta1)]
    return nearby


def _lift_on_circle(vm, case, piece: Piece, t1, t2, sign):
    """(c3, s3, c4, s4) of the lift over a real base point, or None where theta_3 is
    undetermined or off the unit circle (rounding noise, not a point of the lift)."""
    c4, s4 = _theta4(vm, case, piece, t1, t2, sign)
    rotation = _rotation(vm, t1, t2, c4, s4, tiny=0)
    if rotation is None:
        return None
    c3, s3 = rotation
    if abs(c3 * c3 + s3 * s3 - 1) > _ON_CIRCLE:
        return None
    return (c3, s3, c4, s4)


def near_theta2(piece: Piece, theta1, theta2) -> list:
    """theta_2 of a curve piece's base near ``theta2`` at a (complex) ``theta1``."""
    if piece.theta2 is not None:
        return [theta2]
    return _near(piece.curve.theta2_polynomial(theta1, MPMATH), theta2)


def _near_theta1(piece: Piece, theta2, theta1) -> list:
    """theta_1 of a curve piece's base near ``theta1`` at a given ``theta2``."""
    return _near(piece.curve.theta1_polynomial(theta2, MPMATH), theta1)


def _near(coeffs: list, center) -> list:
    """Angles near ``center`` at which the form sum_k b_k sin(phi/2)^k cos(phi/2)^(d-k)
    (coefficients b_0..b_d) vanishes."""
    # rotate so that center corresponds to x = 0: (T0, T1) = R(center/2) (1, x)
    c, s = mpmath.cos(center / 2), mpmath.sin(center / 2)
    d = len(coeffs) - 1
    poly = [mpmath.mpc(0)] * (d + 1)  # coefficients of x^0..x^d
    for k, b in enumerate(coeffs):
        # T1^k T0^(d-k) with T0 = c - x s, T1 = s + x c
        term = [mpmath.mpc(1)]
        for _ in range(k):
            term = _polymul(term, [s, c])
        for _ in range(d - k):
            term = _polymul(term, [c, -s])
        for i, t in enumerate(term):
            poly[i] += b * t
    top = max((i for i, x in enumerate(poly) if abs(x) > 0), default=0)
    if top == 0:
        return []
    roots = mpmath.polyroots(list(reversed(poly[: top + 1])), maxsteps=400, extraprec=400)
    return [center + 2 * mpmath.atan(r) for r in roots if abs(r) < _NEAR]


def _polymul(a: list, b: list) -> list:
    out = [mpmath.mpc(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def _config(theta1, theta2, c3, s3, c4, s4):
    values = [c3, s3, c4, s4]
    if any(abs(mpmath.im(mpmath.mpc(v))) > _IMAGINARY for v in values):
        return None
    c3, s3, c4, s4 = (float(mpmath.re(mpmath.mpc(v))) for v in values)
    return (
        float(mpmath.re(theta1)),
        float(mpmath.re(theta2)),
        float(np.arctan2(s3, c3)),
        float(np.arctan2(s4, c4)),
    )
