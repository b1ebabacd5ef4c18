"""Batched closed-form roots of real quartic polynomials (Ferrari's method).

Vectorized over the leading axes with real arithmetic only (no Python loop per
polynomial, no complex arrays). Each quartic is split into two real quadratics through
the largest real root of its resolvent cubic; every root is returned as a real part and
an imaginary magnitude. Roots are accurate to a few ulps when well separated and to
about sqrt(eps) at double roots: callers polish them against the equation they came from.
"""

from __future__ import annotations

import numpy as np

from loopmodes.tolerance import DIVISOR_FLOOR

_MAX_NEWTON_STEP = 1e-3
"""Largest relative Newton step taken on the resolvent's root."""
_NOISE = 1e-7
"""s at most this times the scale is rounding noise, snapped to 0."""
_DIVIDE_ABOVE = 1e-3
"""From this s (relative to the scale) on, t is computed by division."""


def largest_cubic_root(a2: np.ndarray, a1: np.ndarray, a0: np.ndarray) -> np.ndarray:
    """Largest real root of ``m^3 + a2 m^2 + a1 m + a0 = 0``.

    Parameters
    ----------
    a2, a1, a0 : numpy.ndarray, shape (...), real

    Returns
    -------
    numpy.ndarray, shape (...)
    """
    p = a1 - a2 * a2 / 3
    q = (2 * a2 * a2 / 27 - a1 / 3) * a2 + a0
    disc = 0.25 * q * q + p * p * p / 27
    # Each root by the one formula that fits it (their transcendental functions are the
    # costly part, so each is evaluated only where it is used).
    shape = np.shape(disc)
    p, q, disc = np.ravel(p), np.ravel(q), np.ravel(disc)
    m = np.empty(disc.shape)
    three = np.flatnonzero(disc <= 0)
    one = np.flatnonzero(~(disc <= 0))  # NaN too: it propagates
    # Three real roots (disc <= 0, so p <= 0): trigonometric form, largest branch.
    pt, qt = p[three], q[three]
    rad = np.sqrt(np.maximum(-pt / 3, 0.0))
    cos_arg = np.minimum(np.maximum(-qt / (2 * rad * rad * rad + DIVISOR_FLOOR), -1.0), 1.0)
    m[three] = 2 * rad * np.cos(np.arccos(cos_arg) / 3)
    # One real root: Cardano in the form that avoids cancellation.
    po, qo = p[one], q[one]
    big_a = -np.copysign(np.cbrt(np.abs(qo) / 2 + np.sqrt(disc[one])), qo)
    # big_a != 0 where disc > 0; the guard only keeps a zero from dividing by zero.
    m[one] = big_a - po / (3 * big_a + (big_a == 0))
    m = m.reshape(shape)
    m -= a2 / 3
    # One Newton step; the largest root is simple or a double root where f' = 0.
    f = ((m + a2) * m + a1) * m + a0
    df = (3 * m + 2 * a2) * m + a1
    usable = np.abs(df) > DIVISOR_FLOOR
    step = f * usable / np.where(usable, df, 1.0)
    return m - step * (np.abs(step) <= _MAX_NEWTON_STEP * (1 + np.abs(m)))


def quadratic_roots(b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roots of ``x^2 + b x + c = 0``.

    Returns
    -------
    re1, re2, im : numpy.ndarray, shape (...)
        Real parts of the two roots and their imaginary magnitude (0 when real).
    """
    disc = b * b - 4 * c
    # The root larger in magnitude (or the common real part of a complex pair) ...
    big = -0.5 * (b + np.copysign(np.sqrt(np.maximum(disc, 0.0)), b))
    # ... and the other one from the product of the roots, when they are real (big = 0
    # with real roots only where c = 0: both roots are 0).
    small = np.where(disc >= 0, c / (big + (big == 0)), big)
    return big, small, 0.5 * np.sqrt(np.maximum(-disc, 0.0))


def quartic_roots_monic(b, c, d, e) -> tuple[np.ndarray, np.ndarray]:
    """Roots of ``x^4 + b x^3 + c x^2 + d x + e = 0``.

    Parameters
    ----------
    b, c, d, e : array_like, shape (...), real

    Returns
    -------
    re, im : tuple of 4 numpy.ndarray, each of shape (...)
        Real parts and imaginary magnitudes of the four roots (complex roots come in
        conjugate pairs; both members carry the same magnitude).
    """
    b, c, d, e = (np.asarray(v, dtype=float) for v in (b, c, d, e))
    shift = 0.25 * b
    bb = b * b
    big_p = c - 0.375 * bb
    big_q = d - 0.5 * b * c + 0.125 * bb * b
    big_r = e - 0.25 * b * d + bb * c / 16 - 3 * bb * bb / 256
    # (y^2 + m)^2 = (2m - P) y^2 - Q y + (m^2 - R) is a square when
    # m^3 - (P/2) m^2 - R m + (4 P R - Q^2)/8 = 0; its largest root has 2m - P >= 0.
    m = largest_cubic_root(-0.5 * big_p, -big_r, 0.5 * big_p * big_r - 0.125 * big_q * big_q)
    scale = np.sqrt(np.abs(big_p) + np.sqrt(np.abs(big_r)))
    s = np.sqrt(np.maximum(2 * m - big_p, 0.0))
    # 2m - P is known to about eps * scale^2, so s only to sqrt(eps) * scale: snap the
    # noise to zero (exact for biquadratics whose roots are all complex).
    s = s * (s > _NOISE * scale)
    t_div = big_q / (2 * s + (s == 0))  # used only where s > _DIVIDE_ABOVE x scale
    t_sqrt = np.copysign(np.sqrt(np.maximum(m * m - big_r, 0.0)), big_q)
    t = t_sqrt + (t_div - t_sqrt) * (s > _DIVIDE_ABOVE * scale)
    # y^2 + m = +-(s y - t): y^2 - s y + (m + t) = 0 and y^2 + s y + (m - t) = 0.
    r1, r2, im12 = quadratic_roots(-s, m + t)
    r3, r4, im34 = quadratic_roots(s, m - t)
    return (r1 - shift, r2 - shift, r3 - shift, r4 - shift), (im12, im12, im34, im34)
