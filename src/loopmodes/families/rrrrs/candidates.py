"""Candidate configurations of an RRRRS at given theta_1, before verification.

Two generators, both vectorized over theta_1 (arrays of shape (4, n): four candidates
per input angle):

- `theta2_from_quartic`: every real (and nearly real) root of the QME in
  T = tan(theta_2 / 2), with theta_4 from the reduced forms K1, K2 (`theta4_from_forms`);
- `theta2_theta4_planar`: the degenerate cases sin(alpha_3) = 0 (joints 3 and 4
  parallel: K1 = 0 gives theta_2, two elbows of cos theta_4 = K2 / (a_3 a_4)) and a_3 = 0
  (K2 = 0 gives theta_2, two elbows of sin theta_4 = K1 / (a_4 q_3)). Exact in those
  cases; near them (sin alpha_3 or a_3 small but not 0) the same formulas give seeds
  within O(sin alpha_3) or O(a_3) of the true configurations, where the quartic is
  ill-conditioned (its roots come in pairs that merge as the degeneracy is approached).

theta_3 follows by rotation (`theta3_rotation`). Candidates are polished and verified by
the caller (`solver`).
"""

from __future__ import annotations

import numpy as np

from loopmodes.families.rrrrs.qme import ChainValues, ReducedForms
from loopmodes.families.rrrrs.quartic import quartic_roots_monic

_MERGE_MAX = 1e-2  # largest spread (in T) ever merged into one multiple root
_NEAR_REAL = 1e-3  # rad: imaginary part up to which a root is tried as real
_SEED_SLACK = 0.2  # seeds: how far beyond +-1 a cosine may be before it is dropped


def theta2_from_quartic(trig, phi, phi_scale: float, scale=None):
    """Candidate (cos, sin) of theta_2 from the QME, shape (4, n) each, and validity.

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
    c2, s2 : numpy.ndarray, shape (4, n)
    keep : numpy.ndarray of bool, shape (4, n)
    """
    lead = phi[4]
    if scale is None:
        scale = np.maximum.reduce([np.abs(x) for x in phi])
    coeffs = phi
    # Where the leading coefficient g(pi) is small (a root near theta_2 = pi, or T = oo),
    # rotate theta_2 = theta' + delta so that it is not.
    weak = np.abs(lead) < 0.1 * scale
    idx = np.flatnonzero(weak)
    if len(idx):
        h = _harmonics(*(x[idx] for x in trig))
        k = _best_rotation(h)
        cd, sd = _ROTATIONS[0][k], _ROTATIONS[1][k]
        coeffs = [x.copy() for x in phi]
        rotated = quartic_from_harmonics(*_rotate(h, *(table[k] for table in _ROTATIONS)))
        for column, values in zip(coeffs, rotated, strict=True):
            column[idx] = values
        lead = coeffs[4]
    solvable = np.abs(lead) > 1e-14 * scale
    inv = 1.0 / np.where(solvable, lead, 1.0)
    re, im = quartic_roots_monic(coeffs[3] * inv, coeffs[2] * inv, coeffs[1] * inv, coeffs[0] * inv)
    # Roots that are far from real are moved out of the way (distinct large sentinels),
    # then the four values are sorted by a sorting network.
    r = [
        np.where(2 * im[k] <= _NEAR_REAL * (1 + re[k] * re[k]), re[k], (k + 1) * 1e20)
        for k in range(4)
    ]
    for i, j in ((0, 1), (2, 3), (0, 2), (1, 3), (1, 2)):
        r[i], r[j] = np.minimum(r[i], r[j]), np.maximum(r[i], r[j])
    monic = [coeffs[k] * inv for k in range(4)]
    noise = np.finfo(float).eps * phi_scale * np.abs(inv)  # absolute error of monic coeffs
    merged, keep = _merge_sorted(r, monic, noise)
    c2, s2 = _half_angle(np.stack(merged) * keep)  # sentinels * 0 = 0
    if len(idx):  # theta_2 = theta' + delta where the variable was rotated
        cp, sp_ = c2[:, idx], s2[:, idx]
        c2[:, idx], s2[:, idx] = cp * cd - sp_ * sd, sp_ * cd + cp * sd
    return c2, s2, keep & solvable


def _half_angle(t):
    """cos and sin of 2 atan(t)."""
    t2 = t * t
    denom = 1.0 / (1 + t2)
    return (1 - t2) * denom, 2 * t * denom


def _merge_sorted(r: list[np.ndarray], monic: list[np.ndarray], noise: np.ndarray):
    """Merge clusters of sorted roots that rounding cannot separate; keep one per cluster.

    Two neighbouring roots belong to one multiple root when their distance is within
    what the coefficients' rounding error moves a multiple root: at their midpoint x,
    with E = noise * sum |x|^k, the smallest of sqrt(2E/|Q2|), cbrt(6E/|Q3|) and E^(1/4)
    where Qm is the m-th derivative (times 10 for safety, at least 1e-10 relative).
    Ferrari's formulas give an m-fold root as m roots spread about it; their mean is
    accurate (for m = 4, -b/4 exactly).

    Parameters
    ----------
    r : list of 4 arrays, sorted (non-real roots replaced by sentinels >= 1e20)
    monic : list of 4 arrays
        Coefficients e, d, c, b of ``x^4 + b x^3 + c x^2 + d x + e``.
    noise : numpy.ndarray
        Absolute rounding error of those coefficients.

    Returns
    -------
    merged : list of 4 arrays
    keep : numpy.ndarray of bool, shape (4, n)
        First member of each cluster of real roots.
    """
    c, b = monic[2], monic[3]
    close = []
    for k in range(3):
        gap = r[k + 1] - r[k]
        near = np.flatnonzero(gap <= _MERGE_MAX * (1 + np.minimum(r[k] * r[k], 1e12)))
        flag = np.zeros(len(gap))
        if len(near):
            x = 0.5 * (r[k][near] + r[k + 1][near])
            ax = np.abs(x)
            error = noise[near] * (1 + ax + ax * ax + ax * ax * ax + ax * ax * ax * ax)
            # an m-fold root is spread by (m! error / |Q^(m)|)^(1/m): the smallest bound
            second = np.abs(12 * x * x + 6 * b[near] * x + 2 * c[near])
            third = np.abs(24 * x + 6 * b[near])
            bound = np.minimum(
                np.sqrt(2 * error / np.maximum(second, 1e-300)),
                np.cbrt(6 * error / np.maximum(third, 1e-300)),
            )
            bound = np.minimum(bound, np.sqrt(np.sqrt(error)))
            width = np.maximum(np.minimum(10 * bound, _MERGE_MAX * (1 + ax * ax)), 1e-10 * (1 + ax))
            flag[near] = gap[near] <= width
        close.append(flag)
    # prefix sums within clusters, then totals propagated back from each cluster's end
    # (blends rather than np.where, which is slow on unpredictable masks)
    total = [r[0]]
    count = [np.ones_like(r[0])]
    for k in range(1, 4):
        total.append(r[k] + close[k - 1] * total[k - 1])
        count.append(1.0 + close[k - 1] * count[k - 1])
    for k in range(2, -1, -1):
        total[k] = total[k] + close[k] * (total[k + 1] - total[k])
        count[k] = count[k] + close[k] * (count[k + 1] - count[k])
    merged = [total[k] / count[k] for k in range(4)]
    keep = np.stack([r[0] < 1e19] + [(r[k] < 1e19) & (close[k - 1] == 0) for k in range(1, 4)])
    return merged, keep


def _harmonics(zeta, b0, b1, b2, b3, b4):
    """Harmonic form ``(h0, h1c, h1s, h2c, h2s)`` of Equation (9)."""
    return zeta + (b0 + b1) / 2, b4, b3, (b1 - b0) / 2, b2 / 2


_DELTAS = 2 * np.pi * np.arange(5) / 5
_ROTATIONS = (np.cos(_DELTAS), np.sin(_DELTAS), np.cos(2 * _DELTAS), np.sin(2 * _DELTAS))
"""cos delta, sin delta, cos 2 delta, sin 2 delta of the five rotations tried."""


def _best_rotation(h) -> np.ndarray:
    """Among five equispaced delta, the index of the one with the largest |g(pi + delta)|."""
    h0, h1c, h1s, h2c, h2s = (x[:, None] for x in h)
    cd, sd, c2d, s2d = _ROTATIONS
    lead = h0 - h1c * cd - h1s * sd + h2c * c2d + h2s * s2d
    return np.argmax(np.abs(lead), axis=1)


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
    inv = 1 / np.sqrt(s4 * s4 + c4 * c4 + 1e-300)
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
    reachable = np.abs(ratio) <= 1 + (_SEED_SLACK if seeds else 1e-12)
    spread = np.arccos(np.clip(ratio, -1.0, 1.0))
    base = np.arctan2(ks, kc)
    t2 = np.stack([base + spread, base + spread, base - spread, base - spread])
    c2, s2 = np.cos(t2), np.sin(t2)
    c4, s4, keep = theta4_planar(v, forms, case, c2, s2, seeds=seeds)
    if not seeds:
        # Keep one of coinciding candidates: equal theta_2 at a tangency.
        tangent = spread <= 1e-7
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
    fits = np.abs(known) <= 1 + (_SEED_SLACK if seeds else 1e-9)
    known = np.clip(known, -1.0, 1.0)
    elbow = np.sqrt(1 - known * known) * np.array([1.0, -1.0, 1.0, -1.0])[:, None]
    keep = fits.copy()
    if not seeds:
        keep[1] &= np.abs(elbow[0]) > 1e-7
        keep[3] &= np.abs(elbow[2]) > 1e-7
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
    folded = norm <= (1e-9 * length_scale) ** 2
    # folded: cross and dot are ~0, so this gives cos = 1, sin = 0 (theta_3 arbitrary)
    inv = 1.0 / (norm + folded)
    return dot * inv + folded, cross * inv, folded
