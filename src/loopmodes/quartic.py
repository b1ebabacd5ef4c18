"""Batched closed-form roots of real quartic polynomials (Ferrari's method).

Vectorized over the leading axes with real arithmetic only (no Python loop per
polynomial, no complex arrays). Each quartic is split into two real quadratics through
the largest real root of its resolvent cubic; every root is returned as a real part and
an imaginary magnitude. Roots are accurate to a few ulps when well separated and to
about sqrt(eps) at double roots: callers polish them against the equation they came from.
"""

from __future__ import annotations

import numpy as np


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
    q = 2 * a2 * a2 * a2 / 27 - a2 * a1 / 3 + a0
    disc = (q / 2) ** 2 + (p / 3) ** 3
    with np.errstate(invalid="ignore", divide="ignore"):
        # Three real roots (disc <= 0, so p <= 0): trigonometric form, largest branch.
        rad = np.sqrt(np.maximum(-p / 3, 0.0))
        cos_arg = np.where(rad > 0, -q / (2 * rad**3), 0.0)
        t_trig = 2 * rad * np.cos(np.arccos(np.clip(cos_arg, -1.0, 1.0)) / 3)
        # One real root: Cardano in the form that avoids cancellation.
        big_a = -np.sign(q) * np.cbrt(np.abs(q) / 2 + np.sqrt(np.maximum(disc, 0.0)))
        big_a = np.where(q == 0, np.cbrt(np.sqrt(np.maximum(disc, 0.0))), big_a)
        t_card = np.where(big_a != 0, big_a - p / (3 * np.where(big_a != 0, big_a, 1)), 0.0)
    t = np.where(disc <= 0, t_trig, t_card)
    m = t - a2 / 3
    for _ in range(2):  # Newton polish; the largest root is simple or a local extremum.
        f = ((m + a2) * m + a1) * m + a0
        df = (3 * m + 2 * a2) * m + a1
        ok = np.abs(df) > 1e-300
        step = np.where(ok, f / np.where(ok, df, 1), 0.0)
        m = np.where(np.isfinite(step), m - step, m)
    return m


def quadratic_roots(b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Roots of ``x^2 + b x + c = 0`` as real parts and imaginary magnitudes.

    Returns
    -------
    re, im : numpy.ndarray, shape (..., 2)
    """
    disc = b * b - 4 * c
    real = disc >= 0
    sq = np.sqrt(np.abs(disc))
    big = -(b + np.copysign(sq, b)) / 2  # stable larger root when real
    with np.errstate(invalid="ignore", divide="ignore"):
        small = np.where(big != 0, c / np.where(big != 0, big, 1), 0.0)
    re1 = np.where(real, big, -b / 2)
    re2 = np.where(real, small, -b / 2)
    im = np.where(real, 0.0, sq / 2)
    return np.stack([re1, re2], axis=-1), np.stack([im, im], axis=-1)


def quartic_roots_monic(b, c, d, e) -> tuple[np.ndarray, np.ndarray]:
    """Roots of ``x^4 + b x^3 + c x^2 + d x + e = 0``.

    Parameters
    ----------
    b, c, d, e : array_like, shape (...), real

    Returns
    -------
    re, im : numpy.ndarray, shape (..., 4)
        Real parts and imaginary magnitudes (complex roots come in conjugate pairs,
        both members carry the same magnitude).
    """
    b, c, d, e = (np.asarray(v, dtype=float) for v in (b, c, d, e))
    shift = b / 4
    bb = b * b
    big_p = c - 3 * bb / 8
    big_q = d - b * c / 2 + bb * b / 8
    big_r = e - b * d / 4 + bb * c / 16 - 3 * bb * bb / 256
    # (y^2 + m)^2 = (2m - P) y^2 - Q y + (m^2 - R) is a square when
    # m^3 - (P/2) m^2 - R m + (4 P R - Q^2)/8 = 0; its largest root has 2m - P >= 0.
    m = largest_cubic_root(-big_p / 2, -big_r, (4 * big_p * big_r - big_q * big_q) / 8)
    s2 = np.maximum(2 * m - big_p, 0.0)
    s = np.sqrt(s2)
    scale = np.sqrt(np.abs(big_p) + np.sqrt(np.abs(big_r))) + 1e-300
    with np.errstate(invalid="ignore", divide="ignore"):
        t_div = big_q / (2 * np.where(s > 0, s, 1))
    t_sqrt = np.copysign(np.sqrt(np.maximum(m * m - big_r, 0.0)), big_q)
    t = np.where(s > 1e-3 * scale, t_div, t_sqrt)
    # y^2 + m = +-(s y - t): y^2 - s y + (m + t) = 0 and y^2 + s y + (m - t) = 0.
    re1, im1 = quadratic_roots(-s, m + t)
    re2, im2 = quadratic_roots(s, m - t)
    re = np.concatenate([re1, re2], axis=-1) - shift[..., None]
    im = np.concatenate([im1, im2], axis=-1)
    return re, im
