"""Candidate configurations of an RRRRS at given theta_1, before verification.

Two generators, both vectorized over theta_1 (up to four candidates per input angle):

- `theta2_from_quartic`: every real (and nearly real) root of the QME in
  T = tan(theta_2 / 2), as flat arrays of the candidates that exist (about half of the
  four roots are complex), with theta_4 from the reduced forms K1, K2
  (`theta4_from_forms`);
- `theta2_theta4_planar`: the degenerate cases sin(alpha_3) = 0 (joints 3 and 4
  parallel: K1 = 0 gives theta_2, two elbows of cos theta_4 = K2 / (a_3 a_4)) and a_3 = 0
  (K2 = 0 gives theta_2, two elbows of sin theta_4 = K1 / (a_4 q_3)). Exact in those
  cases; near them (sin alpha_3 or a_3 small but not 0) the same formulas give seeds
  within O(sin alpha_3) or O(a_3) of the true configurations, where the quartic is
  ill-conditioned (its roots come in pairs that merge as the degeneracy is approached).
  Arrays of shape (4, n) with a validity mask.

theta_3 follows by rotation (`theta3_rotation`). Candidates are polished and verified by
the caller (`solver`).
"""

from __future__ import annotations

import numpy as np

from loopmodes.families.rrrrs.qme import ChainValues, ReducedForms
from loopmodes.families.rrrrs.quartic import quartic_roots_monic
from loopmodes.tolerance import DIVISOR_FLOOR, ZERO_LENGTH

_MERGE_MAX = 1e-2  # largest spread (in T) ever merged into one multiple root
_NEAR_REAL = 1e-3  # rad: imaginary part up to which a root is tried as real
_SEED_SLACK = 0.2  # seeds: how far beyond +-1 a cosine may be before it is dropped

_SOLVABLE_LEAD = 1e-14
"""Leading coefficient (relative to the scale) above which the quartic is solved as one."""
_MERGE_MIN = 1e-10
"""Roots closer than this (relative, in T) are always merged into one multiple root."""
_REACH_SLACK = 1e-12
"""Slack by which |cos| of a theta_2 candidate may exceed 1 and still be reached."""
_FIT_SLACK = 1e-9
"""Slack by which |cos| of a theta_4 candidate may exceed 1 and still fit."""
_TANGENT_SPREAD = 1e-7
"""Radians: two theta_2 candidates this close coincide (a tangency)."""
_STRAIGHT_ELBOW = 1e-7
"""|sin| of the elbow at most this: its two candidates coincide (keep one)."""


def theta2_from_quartic(trig, phi, phi_scale: float, scale=None):
    """Candidate theta_2 from the QME: its distinct real and nearly real roots.

    Roots are sorted; roots that the rounding of the coefficients cannot tell apart (a
    multiple root, spread by rounding) are replaced by their mean and kept once. Roots
    farther apart stay apart, even near a fold, so that the branches keep their count up
    to where the roots turn complex. Nearly real roots (imaginary part up to about 1e-3)
    are candidates too: polishing decides whether a real configuration lies there.

    Parameters
    ----------
    trig : sequence of 6 arrays, shape (n,)
        ``(zeta, beta_0, ..., beta_4)`` of Equation (9) (`qme.trig_coefficients`).
    phi : sequence of 5 arrays, shape (n,)
        phi_0..phi_4 (`qme.quartic_from_trig`).
    phi_scale : float
        Largest |phi_i| over the theta_1 circle (sets the rounding error of the roots).
    scale : numpy.ndarray, shape (n,), optional
        Largest |phi_i| at each input angle (computed if not given).

    Returns
    -------
    kind : numpy.ndarray of int, shape (m,)
        Rank k (0..3) of each candidate among the sorted roots at its input angle; the
        candidates are listed by kind, then by input angle.
    row : numpy.ndarray of int, shape (m,)
        The input angle of each candidate (an index into the n input angles).
    c2, s2 : numpy.ndarray, shape (m,)
        cos and sin of theta_2.
    """
    if scale is None:
        scale = largest_magnitude(phi)
    lead = phi[4]
    # Where the leading coefficient g(pi) is small (a root near theta_2 = pi, or T = oo),
    # rotate theta_2 = theta' + delta so that it is not.
    idx = np.flatnonzero(np.abs(lead) < 0.1 * scale)
    if len(idx):
        h = _harmonics(*(x[idx] for x in trig))
        k = _best_rotation(h)
        cd, sd = _ROTATIONS[0][k], _ROTATIONS[1][k]
        rotated = quartic_from_harmonics(*_rotate(h, *(table[k] for table in _ROTATIONS)))
        lead = np.array(lead)
        lead[idx] = rotated[4]
    solvable = np.abs(lead) > _SOLVABLE_LEAD * scale
    inv = 1.0 / np.where(solvable, lead, 1.0)
    # e, d, c, b of the monic quartic x^4 + b x^3 + c x^2 + d x + e
    monic = [phi[k] * inv for k in range(4)]
    if len(idx):
        for column, values in zip(monic, rotated[:4], strict=True):
            column[idx] = values * inv[idx]
    re, im = quartic_roots_monic(monic[3], monic[2], monic[1], monic[0])
    # Roots that are far from real are moved out of the way (distinct large sentinels),
    # then the four values are sorted by a sorting network.
    r = [
        np.where(2 * im[k] <= _NEAR_REAL * (1 + re[k] * re[k]), re[k], (k + 1) * 1e20)
        for k in range(4)
    ]
    for i, j in ((0, 1), (2, 3), (0, 2), (1, 3), (1, 2)):
        r[i], r[j] = np.minimum(r[i], r[j]), np.maximum(r[i], r[j])
    noise = np.finfo(float).eps * phi_scale * np.abs(inv)  # absolute error of monic coeffs
    total, count, keep = _merge_sorted(r, monic, noise)
    rows = [np.flatnonzero(keep[k] & solvable) for k in range(4)]
    row = np.concatenate(rows)
    kind = np.repeat(np.arange(4), [len(x) for x in rows])
    t = np.concatenate([total[k][x] for k, x in enumerate(rows)])
    t /= np.concatenate([count[k][x] for k, x in enumerate(rows)])
    c2, s2 = _half_angle(t)
    if len(idx):  # theta_2 = theta' + delta where the variable was rotated
        c_delta, s_delta = np.ones(len(lead)), np.zeros(len(lead))
        c_delta[idx], s_delta[idx] = cd, sd
        c_delta, s_delta = c_delta[row], s_delta[row]
        c2, s2 = c2 * c_delta - s2 * s_delta, s2 * c_delta + c2 * s_delta
    return kind, row, c2, s2


def largest_magnitude(arrays) -> np.ndarray:
    """Elementwise largest |x| over a sequence of arrays of one shape."""
    out = np.abs(arrays[0])
    for x in arrays[1:]:
        np.maximum(out, np.abs(x), out=out)
    return out


def _half_angle(t):
    """cos and sin of 2 atan(t)."""
    t2 = t * t
    denom = 1.0 / (1 + t2)
    return (1 - t2) * denom, (t + t) * denom


def _merge_sorted(r: list[np.ndarray], monic: list[np.ndarray], noise: np.ndarray):
    """Clusters of sorted roots that rounding cannot separate, to be kept once each.

    Two neighbouring roots belong to one multiple root when their distance is within
    what the coefficients' rounding error moves a multiple root: at their midpoint x,
    with E = noise * sum |x|^k, the smallest of sqrt(2E/|Q2|), cbrt(6E/|Q3|) and E^(1/4)
    where Qm is the m-th derivative (times 10 for safety, at least 1e-10 relative).
    Ferrari's formulas give an m-fold root as m roots spread about it; their mean is
    accurate (for m = 4, -b/4 exactly).

    Parameters
    ----------
    r : list of 4 arrays, shape (n,), sorted (non-real roots replaced by sentinels >= 1e20)
    monic : list of 4 arrays, shape (n,)
        Coefficients e, d, c, b of ``x^4 + b x^3 + c x^2 + d x + e``.
    noise : numpy.ndarray, shape (n,)
        Absolute rounding error of those coefficients.

    Returns
    -------
    total, count : list of 4 arrays, shape (n,)
        Sum and number of the roots from k to the end of k's cluster: where ``keep[k]``,
        ``total[k] / count[k]`` is the mean of the cluster that starts at root k.
    keep : list of 4 boolean arrays, shape (n,)
        Root k is real (not a sentinel) and the first member of its cluster.
    """
    c, b = monic[2], monic[3]
    close = []
    for k in range(3):
        gap = r[k + 1] - r[k]
        near = np.flatnonzero(gap <= _MERGE_MAX * (1 + np.minimum(r[k] * r[k], 1e12)))
        flag = np.zeros(len(gap))
        if len(near):
            x = 0.5 * (r[k][near] + r[k + 1][near])
            flag[near] = _within_rounding(gap[near], x, noise[near], b[near], c[near])
        close.append(flag)
    # sums over the rest of each cluster, from the last root back (blends rather than
    # np.where, which is slow on unpredictable masks)
    total, count = [r[0], r[1], r[2], r[3]], [1.0, 1.0, 1.0, 1.0]
    for k in range(2, -1, -1):
        total[k] = r[k] + close[k] * total[k + 1]
        count[k] = 1.0 + close[k] * count[k + 1]
    keep = [r[0] < 1e19] + [(r[k] < 1e19) & (close[k - 1] == 0) for k in range(1, 4)]
    return total, [np.broadcast_to(x, r[0].shape) for x in count], keep


def _within_rounding(gap, x, noise, b, c):
    """Whether two roots ``gap`` apart about ``x`` may be one multiple root (`_merge_sorted`).

    The test ``gap <= max(min(10 bound, _MERGE_MAX (1 + x^2)), 1e-10 (1 + |x|))`` with
    ``bound = min(sqrt(2E/|Q2|), cbrt(6E/|Q3|), E^(1/4))``, written with powers of
    ``gap / 10`` instead of roots of E (no sqrt or cbrt, and no division where Q2 or Q3
    vanishes: this runs for most input angles on mechanisms with a double root).

    Parameters
    ----------
    gap, x, noise, b, c : numpy.ndarray, shape (m,)
        Distance of the roots, their midpoint, the coefficients' rounding error and the
        coefficients b, c of the monic quartic.

    Returns
    -------
    numpy.ndarray of bool, shape (m,)
    """
    ax = np.abs(x)
    error = noise * ((((ax + 1) * ax + 1) * ax + 1) * ax + 1)
    b6 = 6 * b
    second = np.abs((12 * x + b6) * x + 2 * c)
    third = np.abs(24 * x + b6)
    g = 0.1 * gap
    g2 = g * g
    rounding = (g2 * second <= 2 * error) & (g2 * g * third <= 6 * error) & (g2 * g2 <= error)
    return (gap <= _MERGE_MIN * (1 + ax)) | (rounding & (gap <= _MERGE_MAX * (1 + ax * ax)))


def _harmonics(zeta, b0, b1, b2, b3, b4):
    """Harmonic form ``(h0, h1c, h1s, h2c, h2s)`` of Equation (9)."""
    return zeta + (b0 + b1) / 2, b4, b3, (b1 - b0) / 2, b2 / 2


_DELTAS = 2 * np.pi * np.arange(5) / 5
_ROTATIONS = (np.cos(_DELTAS), np.sin(_DELTAS), np.cos(2 * _DELTAS), np.sin(2 * _DELTAS))
"""cos delta, sin delta, cos 2 delta, sin 2 delta of the five rotations tried."""


def _best_rotation(h) -> np.ndarray:
    """Among five equispaced delta, the index of the one with the largest |g(pi + delta)|
    (the first of equal ones), shape (m,)."""
    h0, h1c, h1s, h2c, h2s = h
    best = np.abs(h0 - h1c + h2c)  # delta = 0
    index = np.zeros(len(h0), dtype=np.intp)
    for k, (cd, sd, c2d, s2d) in enumerate(zip(*_ROTATIONS, strict=True)):
        if k:
            lead = np.abs(h0 - h1c * cd - h1s * sd + h2c * c2d + h2s * s2d)
            index[lead > best] = k
            best = np.maximum(best, lead)
    return index


def _rotate(h, cd, sd, c2d, s2d):
    """Harmonic coefficients of g(theta' + delta) as a function of theta', given cos and
    sin of delta and of 2 delta."""
    h0, h1c, h1s, h2c, h2s = h
    return (
        h0,
        h1c * cd + h1s * sd,
        h1s * cd - h1c * sd,
        h2c * c2d + h2s * s2d,
        h2s * c2d - h2c * s2d,
    )


def quartic_from_harmonics(h0, h1c, h1s, h2c, h2s):
    """phi_0..phi_4 of the quartic in T = tan(t/2) whose trigonometric form is
    ``h0 + h1c cos t + h1s sin t + h2c cos 2t + h2s sin 2t`` (times (1 + T^2)^2)."""
    return (
        h0 + h1c + h2c,
        2 * h1s + 4 * h2s,
        2 * h0 - 6 * h2c,
        2 * h1s - 4 * h2s,
        h0 - h1c + h2c,
    )


def theta4_from_forms(v: ChainValues, forms: ReducedForms, c2, s2):
    """cos and sin of theta_4 from K1 = a4 q3 s4 and K2 = a3 a4 c4 (generic case).

    Exact where a_3 sin(alpha_3) != 0; near a degenerate case the division amplifies the
    error of theta_2, and the result is a seed for polishing.
    """
    a3, a4, q3 = v.a[2], v.a[3], v.q[2]
    s4 = (forms.k1_0 + forms.k1_c * c2 + forms.k1_s * s2) * (1 / (q3 * a4))
    c4 = (forms.k2_0 + forms.k2_c * c2 + forms.k2_s * s2) * (1 / (a3 * a4))
    inv = 1 / np.sqrt(s4 * s4 + c4 * c4 + DIVISOR_FLOOR)
    return c4 * inv, s4 * inv


def theta2_theta4_planar(v: ChainValues, forms: ReducedForms, case: str, *, seeds: bool = False):
    """Degenerate cases: the QME is the square of a linear trigonometric equation.

    ``parallel34`` (sin alpha_3 = 0): K1(theta_2) = 0 gives theta_2; cos theta_4 = K2/(a3 a4)
    with two elbow signs of sin theta_4. ``a3zero``: K2(theta_2) = 0 gives theta_2;
    sin theta_4 = K1/(a4 q3) with two signs of cos theta_4. Candidates 0, 1 share the first
    theta_2 and candidates 2, 3 the second.

    With ``seeds`` (the mechanism is only near the degenerate case) the formulas give
    starting points for Newton's method: equations that just fail to have a solution
    still give their nearest point, and coinciding candidates are all kept.

    Returns
    -------
    c2, s2, c4, s4 : numpy.ndarray, shape (4, n)
    keep : numpy.ndarray of bool, shape (4, n)
    """
    if case == "parallel34":
        k0, kc, ks = forms.k1_0, forms.k1_c, forms.k1_s
    else:
        k0, kc, ks = forms.k2_0, forms.k2_c, forms.k2_s
    radius = np.hypot(kc, ks)
    ratio = np.divide(-k0, radius, out=np.full_like(radius, np.inf), where=radius > 0)
    reachable = np.abs(ratio) <= 1 + (_SEED_SLACK if seeds else _REACH_SLACK)
    spread = np.arccos(np.clip(ratio, -1.0, 1.0))
    base = np.arctan2(ks, kc)
    t2 = np.stack([base + spread, base + spread, base - spread, base - spread])
    c2, s2 = np.cos(t2), np.sin(t2)
    c4, s4, keep = theta4_planar(v, forms, case, c2, s2, seeds=seeds)
    if not seeds:
        # Keep one of coinciding candidates: equal theta_2 at a tangency.
        tangent = spread <= _TANGENT_SPREAD
        keep[2:] &= ~tangent
    keep &= reachable
    return c2, s2, c4, s4, keep


def theta4_planar(v: ChainValues, forms: ReducedForms, case: str, c2, s2, *, seeds: bool = False):
    """theta_4 for candidate theta_2 in the degenerate cases: two elbows, slots (0, 1) and
    (2, 3) for the theta_2 of slots 0 and 2; a repeated elbow (straight 2R) is kept once,
    unless ``seeds`` (see `theta2_theta4_planar`).

    Returns
    -------
    c4, s4 : numpy.ndarray, shape (4, n)
    keep : numpy.ndarray of bool, shape (4, n)
    """
    a3, a4, q3 = v.a[2], v.a[3], v.q[2]
    if case == "parallel34":
        o0, oc, os_, divisor = forms.k2_0, forms.k2_c, forms.k2_s, a3 * a4
    else:
        o0, oc, os_, divisor = forms.k1_0, forms.k1_c, forms.k1_s, q3 * a4
    known = (o0 + oc * c2 + os_ * s2) / divisor
    fits = np.abs(known) <= 1 + (_SEED_SLACK if seeds else _FIT_SLACK)
    known = np.clip(known, -1.0, 1.0)
    elbow = np.sqrt(1 - known * known) * np.array([1.0, -1.0, 1.0, -1.0])[:, None]
    keep = fits.copy()
    if not seeds:
        keep[1] &= np.abs(elbow[0]) > _STRAIGHT_ELBOW
        keep[3] &= np.abs(elbow[2]) > _STRAIGHT_ELBOW
    if case == "parallel34":
        return known, elbow, keep
    return elbow, known, keep


def theta3_rotation(v: ChainValues, xt, yt, zt, c2, s2, c4, s4, length_scale: float):
    """cos and sin of theta_3 rotating w (sub-chain in frame 3 terms) onto l (S from O_2).

    Returns
    -------
    c3, s3 : numpy.ndarray
    folded : numpy.ndarray of bool
        Both vectors vanish (to 1e-9 length scale): theta_3 is free, 0 is given.
    """
    a2, d2, p2, q2 = v.a[1], v.d[1], v.p[1], v.q[1]
    a3, a4, d4, p3, q3 = v.a[2], v.a[3], v.d[3], v.p[2], v.q[2]
    l1 = c2 * xt + s2 * yt - a2
    l2 = p2 * (c2 * yt - s2 * xt) + q2 * (zt - d2)
    w1 = a3 + a4 * c4
    w2 = p3 * a4 * s4 - q3 * d4
    cross = w1 * l2 - w2 * l1
    dot = w1 * l1 + w2 * l2
    norm = np.sqrt(cross * cross + dot * dot)
    folded = norm <= (ZERO_LENGTH * length_scale) ** 2
    # folded: cross and dot are ~0, so this gives cos = 1, sin = 0 (theta_3 arbitrary)
    inv = 1.0 / (norm + folded)
    return dot * inv + folded, cross * inv, folded
