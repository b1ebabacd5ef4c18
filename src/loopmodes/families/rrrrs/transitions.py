"""Where pieces meet: transition configurations of a structured decomposition.

Two pieces can only meet over a point b = (theta_1, theta_2) that both project to. Those
points are finitely many and computed from the exact data:

- two base curves: the roots of their resultant in T (formal degrees, so that common
  points at theta_2 = pi count; a degree drop in u is theta_1 = pi), then the common
  roots in T;
- a base curve and a fibre or surface at theta_1*: the roots of f(theta_1*, T);
- a theta_3-free point: its own (theta_1*, theta_2*);
- two sheets of a 2:1 projection: the zeros of the square root that separates them.

Over each such b every piece through b contributes the points of its closure: for a
curve or fibre the lift of b (theta_4 from K1 and K2, theta_3 by rotation); where the
sub-chain is folded there (theta_3 = 0/0) the limit of theta_3 along each local branch
of the piece, computed at 60 digits a real step 1e-20 from b; a theta_3-free piece
contributes every theta_3 at its theta_4. Configurations shared by two or more pieces
are the transitions. Only real approaches count (`_limits`): at an isolated real point of
a base curve the curve's real motion never reaches the other mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import mpmath
import numpy as np
import sympy as sp

from loopmodes.families.rrrrs.decomposition import StructuredDecomposition
from loopmodes.families.rrrrs.lift import DPS, mp_angle, piece_closure
from loopmodes.families.rrrrs.pieces import (
    BOTH_ANGLES,
    MPMATH,
    Piece,
)
from loopmodes.families.rrrrs.sampling import piece_keys, piece_residual
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.joint_space import wrap_angle
from loopmodes.tolerance import MEMBERSHIP, SAME_ANGLE

_SAME_ANGLE_DOUBLE = 1e-8  # |e^(i a) - e^(i b)| below which two angles (double precision) are one

_ON_CURVE = "1e-15"
"""Value of the curve, relative to the sum of its coefficients, at most which a point is on it."""


@dataclass(frozen=True)
class Meeting:
    """A configuration where two or more pieces meet.

    Attributes
    ----------
    theta : numpy.ndarray, shape (4,)
        Radians in (-pi, pi].
    keys : tuple of (int, int)
        The pieces that meet (component index, piece index), sorted.
    residual : float
        Loop residual |O_4 - S| (length units), by forward kinematics.
    """

    theta: np.ndarray
    keys: tuple[tuple[int, int], ...]
    residual: float


def find_meetings(
    decomposition: StructuredDecomposition, keys: list[tuple[int, int]]
) -> list[Meeting]:
    """Every real configuration where two or more of the given pieces meet.

    Parameters
    ----------
    decomposition : StructuredDecomposition
    keys : list of (int, int)
        The pieces to consider (e.g. those with real points).

    Returns
    -------
    list of Meeting
        Sorted by theta.
    """
    pieces = {key: piece for key, piece in piece_keys(decomposition) if key in set(keys)}
    with mpmath.workdps(DPS):
        bases = _candidate_bases(decomposition, pieces)
        found: list[tuple[np.ndarray, set]] = []
        for theta1, theta2 in bases:
            through = [
                key for key, p in pieces.items() if _through(decomposition, p, theta1, theta2)
            ]
            if len(through) < 2:
                continue
            closures = {
                key: piece_closure(decomposition, pieces[key], theta1, theta2) for key in through
            }
            for config, members in _shared(closures):
                _add(found, config, members)
    out = []
    mechanism = decomposition.mechanism
    for theta, members in found:
        theta = wrap_angle(theta)
        residual = float(loop_residual(mechanism, theta))
        on = [
            key
            for key in members
            if piece_residual(decomposition, pieces[key], theta) <= MEMBERSHIP
        ]
        if len(on) >= 2:
            out.append(Meeting(theta=theta, keys=tuple(sorted(on)), residual=residual))
    return sorted(out, key=lambda m: tuple(m.theta))


# ----- candidate base points ------------------------------------------------------------
def _candidate_bases(decomposition, pieces: dict) -> list[tuple]:
    """Base points (theta_1, theta_2) where pieces may meet, each once: crossings of base
    curves, curves over fixed input angles, theta_3-free points, zeros of split sheets."""
    curves = {}
    for p in pieces.values():
        if p.curve is not None:  # curves and sweeps
            curves.setdefault(id(p.curve), p)
    curve_list = list(curves.values())
    out = _curve_crossings(decomposition, curve_list)
    out += _curves_over_fixed_inputs(curve_list, pieces)
    out += [(mp_angle(p.theta1), mp_angle(p.theta2)) for p in pieces.values() if p.kind == "point"]
    for p in pieces.values():
        out += _sheet_zeros(p)
    return _unique_bases(out)


def _curve_crossings(decomposition, curve_list: list[Piece]) -> list[tuple]:
    """Real common points of every pair of base curves."""
    out: list[tuple] = []
    for i in range(len(curve_list)):
        for j in range(i + 1, len(curve_list)):
            out += _curve_intersections(decomposition, curve_list[i], curve_list[j])
    return out


def _curves_over_fixed_inputs(curve_list: list[Piece], pieces: dict) -> list[tuple]:
    """Points of the base curves over the real fixed input angles of fibres, points and
    surfaces."""
    fixed1 = [p.theta1 for p in pieces.values() if p.theta1 is not None and p.theta1.is_real]
    out = []
    for p in curve_list:
        for angle in fixed1:
            t1 = mp_angle(angle)
            out += [(t1, t2) for t2 in _curve_theta2(p, t1)]
    return out


def _unique_bases(points) -> list[tuple]:
    out = []
    for t1, t2 in points:
        if any(_same(t1, a) and _same(t2, b) for a, b in out):
            continue
        out.append((t1, t2))
    return out


def _same(a, b) -> bool:
    return abs(complex(mpmath.exp(1j * a) - mpmath.exp(1j * b))) < SAME_ANGLE


def _form_roots(coeffs) -> list:
    """Real angles phi (radians) of the zeros of sum_k b_k sin(phi/2)^k cos(phi/2)^(d-k)."""
    coeffs = [mpmath.mpc(c) for c in coeffs]
    scale = max((abs(c) for c in coeffs), default=0)
    if scale == 0:
        return []
    tiny = scale * mpmath.mpf(10) ** (-DPS // 2)
    top = max(k for k, c in enumerate(coeffs) if abs(c) > tiny)
    out = []
    if top < len(coeffs) - 1:
        out.append(mpmath.pi)  # zero at T = infinity (phi = pi)
    if top > 0:
        roots = mpmath.polyroots(list(reversed(coeffs[: top + 1])), maxsteps=400, extraprec=400)
        for r in roots:
            if abs(mpmath.im(r)) < mpmath.mpf(10) ** (-DPS // 3) * (1 + abs(r)):
                out.append(2 * mpmath.atan(mpmath.re(r)))
    return out


def _curve_theta2(piece: Piece, theta1) -> list:
    if piece.theta2 is not None:
        return [mp_angle(piece.theta2)] if piece.theta2.is_real else []
    return _form_roots(piece.curve.theta2_polynomial(theta1, MPMATH))


def _curve_intersections(decomposition, a: Piece, b: Piece) -> list[tuple]:
    """Real common points of two base curves (formal resultant in T, exact)."""
    fa, fb = a.curve, b.curve
    ring_u = sp.ring("u", fa.poly.ring.domain)[0]
    columns_a = _columns(fa, ring_u)
    columns_b = _columns(fb, ring_u)
    result = _sylvester(columns_a, columns_b, ring_u)
    formal = fa.degree_u * fb.degree_t + fb.degree_u * fa.degree_t
    theta1s = []
    if result.is_zero:
        return []  # a common factor cannot occur between distinct irreducible factors
    domain = ring_u.domain
    for factor, _ in result.factor_list()[1]:
        coeffs = [domain.zero] * (factor.degree() + 1)
        for (j,), c in factor.terms():
            coeffs[j] = c
        mp = [mpmath.mpc(sp.N(domain.to_sympy(c), DPS + 10)) for c in coeffs]
        for phi in _form_roots(mp):
            if phi != mpmath.pi or factor.degree() == 0:
                theta1s.append(phi)
    if result.degree() < formal:
        theta1s.append(mpmath.pi)
    out = []
    for t1 in theta1s:
        for t2 in _curve_theta2(a, t1):
            value = fb.value(t1, t2, MPMATH)
            size = sum(abs(x) for row in fb.mp for x in row)
            if abs(value) <= mpmath.mpf(10) ** (-DPS // 3) * size:
                out.append((t1, t2))
    return out


def _columns(curve, ring_u) -> list:
    """Coefficients of T^0..T^dT (formal) as polynomials in u."""
    out = [ring_u.zero for _ in range(curve.degree_t + 1)]
    u = ring_u.gens[0]
    for (j, k), c in curve.poly.terms():
        out[k] += ring_u.ground_new(c) * (u**j if j else ring_u.one)
    return out


def _sylvester(pa: list, pb: list, ring_u):
    """Resultant of sum pa[k] T^k and sum pb[k] T^k with formal degrees (Bareiss)."""
    m, n = len(pa) - 1, len(pb) - 1
    size = m + n
    if size == 0:
        return ring_u.one
    rows = []
    for i in range(n):
        row = [ring_u.zero] * size
        for k in range(m + 1):
            row[i + k] = pa[m - k]
        rows.append(row)
    for i in range(m):
        row = [ring_u.zero] * size
        for k in range(n + 1):
            row[i + k] = pb[n - k]
        rows.append(row)
    return _bareiss(rows, ring_u)


def _bareiss(matrix: list[list], ring) -> object:
    a = [row[:] for row in matrix]
    n = len(a)
    sign = 1
    previous = ring.one
    for k in range(n - 1):
        if a[k][k].is_zero:
            for r in range(k + 1, n):
                if not a[r][k].is_zero:
                    a[k], a[r] = a[r], a[k]
                    sign = -sign
                    break
            else:
                return ring.zero
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                a[i][j] = (a[i][j] * a[k][k] - a[i][k] * a[k][j]).exquo(previous)
        previous = a[k][k]
    return a[n - 1][n - 1] * sign


def _sheet_zeros(piece: Piece) -> list[tuple]:
    sheet = piece.sheet
    if sheet is None or sheet.kind != "split" or sheet.parameter == BOTH_ANGLES:
        return []  # (two sheets over a torus meet along a curve: not isolated points)
    out = []
    for phi in _form_roots(sheet.numerator.mp):
        if sheet.parameter == "theta2":
            if piece.kind == "fibre":
                out.append((mp_angle(piece.theta1), phi))
            else:
                for t1 in _form_roots(piece.curve.theta1_polynomial(phi, MPMATH)):
                    out.append((t1, phi))
        else:
            for t2 in _curve_theta2(piece, phi):
                out.append((phi, t2))
    return out


# ----- pieces through a base point and their closure -------------------------------------
def _through(decomposition, piece: Piece, theta1, theta2) -> bool:
    if piece.kind == "torus":
        return True
    if piece.kind in ("fibre", "surface"):
        return _same(mp_angle(piece.theta1), theta1)
    if piece.kind == "point":
        return _same(mp_angle(piece.theta1), theta1) and _same(mp_angle(piece.theta2), theta2)
    if piece.theta2 is not None and not _same(mp_angle(piece.theta2), theta2):
        return False
    size = sum(abs(x) for row in piece.curve.mp for x in row)
    return abs(piece.curve.value(theta1, theta2, MPMATH)) <= mpmath.mpf(_ON_CURVE) * size


def _shared(closures: dict) -> list[tuple[np.ndarray, set]]:
    """Configurations that lie in the closures of two or more pieces."""
    concrete = []  # (config, key)
    free = []  # (theta4, key)
    for key, items in closures.items():
        for item in items:
            if item[0] == "free":
                free.append((item[1], key))
            else:
                concrete.append((np.array(item), key))
    out: list[tuple[np.ndarray, set]] = []
    for config, key in concrete:
        members = {key}
        for other, other_key in concrete:
            if other_key != key and _same_config(config, other):
                members.add(other_key)
        for theta4, free_key in free:
            if abs(np.exp(1j * config[3]) - np.exp(1j * float(theta4))) < _SAME_ANGLE_DOUBLE:
                members.add(free_key)
        if len(members) >= 2:
            out.append((config, members))
    return out


def _same_config(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all(np.abs(np.exp(1j * a) - np.exp(1j * b)) < _SAME_ANGLE_DOUBLE))


def _add(found: list, config: np.ndarray, members: set) -> None:
    for theta, existing in found:
        if _same_config(theta, config):
            existing |= members
            return
    found.append((config, set(members)))
