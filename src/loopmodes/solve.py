"""Solve the RRRRS loop for given theta_1: every real configuration, verified.

For each input angle the QME gives theta_2 (every real root, the root T = infinity, i.e.
theta_2 = pi, included: the half-angle variable is rotated when the leading coefficient
is small). Each theta_2 is completed in closed form: sin and cos of theta_4 from the
reduced forms K1, K2 (`loopmodes.qme`), theta_3 from the planar rotation that carries
the sub-chain onto S. When a_3 = 0 or sin(alpha_3) = 0 the quartic is the square of a
lower-degree equation and the completion of the 2R sub-chain has two elbow solutions;
both cases are solved from the reduced forms directly. Every candidate is checked by
forward kinematics (`loopmodes.kinematics`) and kept only if the loop closes to the
tolerance; coinciding candidates (double roots) are listed once.

Everything is vectorized over theta_1 and processed in chunks, so that memory stays
bounded and both cores are used.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from loopmodes.kinematics import end_position_cs
from loopmodes.mechanism import DHTable, Mechanism
from loopmodes.qme import (
    ChainValues,
    ReducedForms,
    chain_values,
    quartic_from_trig,
    reduced_forms,
    s_in_frame1,
    trig_coefficients,
)
from loopmodes.quartic import quartic_roots_monic
from loopmodes.vanishing import VanishingSet, find_vanishing, wrap_angle

TOLERANCE = 1e-9
"""Default closure tolerance, relative to the mechanism's length scale."""

MAX_SOLUTIONS = 4
CHUNK = 16384
_MERGE = 1e-3  # rad: roots closer than this are tried as one (multiple root)
_NEAR_REAL = 1e-3  # rad: imaginary part up to which a root is tried as real


@dataclass(frozen=True)
class Solutions:
    """Configurations of an RRRRS loop for a batch of input angles.

    Attributes
    ----------
    theta1 : numpy.ndarray, shape (N,)
        Input angles, radians.
    theta : numpy.ndarray, shape (N, 4, 4)
        ``theta[n, k]`` is the k-th configuration (theta_1..theta_4, radians in (-pi, pi])
        at ``theta1[n]``; rows beyond ``count[n]`` are NaN.
    residual : numpy.ndarray, shape (N, 4)
        Loop residual |O_4 - S| of each configuration, length units; NaN for padding.
    count : numpy.ndarray of int, shape (N,)
        Number of configurations found.
    theta2_free : numpy.ndarray of bool, shape (N,)
        All QME coefficients vanish: every theta_2 closes the loop, no roots are listed.
    theta3_free : numpy.ndarray of bool, shape (N, 4)
        The sub-chain beyond joint 2 is folded onto S: theta_3 is arbitrary (0 is given).
    coefficients : numpy.ndarray, shape (N, 5)
        phi_0..phi_4 at each input angle.
    tolerance : float
        A configuration is kept if ``residual <= tolerance * length_scale``.
    length_scale : float
        The mechanism's largest length.
    """

    theta1: np.ndarray
    theta: np.ndarray
    residual: np.ndarray
    count: np.ndarray
    theta2_free: np.ndarray
    theta3_free: np.ndarray
    coefficients: np.ndarray
    tolerance: float
    length_scale: float

    def __len__(self) -> int:
        return len(self.theta1)

    def configurations(self, n: int) -> np.ndarray:
        """The configurations found at sample ``n``, shape (count[n], 4)."""
        return self.theta[n, : self.count[n]]

    def all_configurations(self) -> np.ndarray:
        """Every configuration of every sample, shape (sum(count), 4)."""
        valid = np.arange(MAX_SOLUTIONS)[None, :] < self.count[:, None]
        return self.theta[valid]

    def __repr__(self) -> str:
        return (
            f"Solutions({len(self)} samples, {int(self.count.sum())} configurations, "
            f"{int(self.theta2_free.sum())} with theta2 free, "
            f"max residual {np.nanmax(self.residual, initial=0.0):.1e}, "
            f"tolerance {self.tolerance:g} x {self.length_scale:g})"
        )


@dataclass(frozen=True)
class _Setup:
    """What the chunk solver needs, computed once per call."""

    values: ChainValues
    dh: DHTable
    case: str  # "quartic", "parallel34" (q3 = 0) or "a3zero"
    vanishing: VanishingSet
    tolerance: float
    length_scale: float


def solve(
    mechanism: Mechanism,
    theta1,
    *,
    tolerance: float = TOLERANCE,
    vanishing: VanishingSet | None = None,
    workers: int | None = None,
) -> Solutions:
    """Every real configuration of an RRRRS loop at each input angle.

    Parameters
    ----------
    mechanism : Mechanism
        An RRRRS loop (4 revolute joints, spherical closure).
    theta1 : array_like, shape (N,) or scalar
        Input angles, radians.
    tolerance : float, optional
        Closure tolerance relative to the mechanism's length scale.
    vanishing : VanishingSet, optional
        Precomputed `loopmodes.vanishing.find_vanishing` result (computed if omitted).
    workers : int, optional
        Threads; default: the number of CPUs.

    Returns
    -------
    Solutions
    """
    theta1 = np.atleast_1d(np.asarray(theta1, dtype=float)).ravel()
    chunks = list(
        solve_chunks(mechanism, theta1, tolerance=tolerance, vanishing=vanishing, workers=workers)
    )
    return _concatenate(chunks, theta1, tolerance, mechanism.length_scale)


def solve_chunks(
    mechanism: Mechanism,
    theta1,
    *,
    tolerance: float = TOLERANCE,
    vanishing: VanishingSet | None = None,
    workers: int | None = None,
    chunk: int = CHUNK,
) -> Iterator[Solutions]:
    """Like `solve`, but yields one `Solutions` per chunk of input angles, in order.

    Memory stays bounded by the chunk size whatever the number of samples.
    """
    setup = _setup(mechanism, tolerance, vanishing)
    theta1 = np.atleast_1d(np.asarray(theta1, dtype=float)).ravel()
    starts = range(0, len(theta1), chunk)
    workers = workers or os.cpu_count() or 1
    if workers == 1 or len(theta1) <= chunk:
        for start in starts:
            yield _solve_chunk(setup, theta1[start : start + chunk])
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending = []
        for start in starts:
            pending.append(pool.submit(_solve_chunk, setup, theta1[start : start + chunk]))
            if len(pending) > 2 * workers:
                yield pending.pop(0).result()
        for future in pending:
            yield future.result()


def _setup(mechanism: Mechanism, tolerance: float, vanishing: VanishingSet | None) -> _Setup:
    values = chain_values(mechanism)  # validates the RRRRS shape
    dh = mechanism.dh
    if dh.sin_alpha[2] == 0:
        case = "parallel34"
    elif dh.a[2] == 0:
        case = "a3zero"
    else:
        case = "quartic"
    return _Setup(
        values=values,
        dh=dh,
        case=case,
        vanishing=vanishing if vanishing is not None else find_vanishing(mechanism),
        tolerance=float(tolerance),
        length_scale=mechanism.length_scale,
    )


def _concatenate(chunks, theta1, tolerance, length_scale) -> Solutions:
    if not chunks:
        empty = np.zeros((0,))
        return Solutions(
            theta1=empty,
            theta=np.zeros((0, MAX_SOLUTIONS, 4)),
            residual=np.zeros((0, MAX_SOLUTIONS)),
            count=np.zeros(0, dtype=int),
            theta2_free=np.zeros(0, dtype=bool),
            theta3_free=np.zeros((0, MAX_SOLUTIONS), dtype=bool),
            coefficients=np.zeros((0, 5)),
            tolerance=tolerance,
            length_scale=length_scale,
        )
    if len(chunks) == 1:
        return chunks[0]
    return Solutions(
        theta1=theta1,
        theta=np.concatenate([c.theta for c in chunks]),
        residual=np.concatenate([c.residual for c in chunks]),
        count=np.concatenate([c.count for c in chunks]),
        theta2_free=np.concatenate([c.theta2_free for c in chunks]),
        theta3_free=np.concatenate([c.theta3_free for c in chunks]),
        coefficients=np.concatenate([c.coefficients for c in chunks]),
        tolerance=tolerance,
        length_scale=length_scale,
    )


# ----- one chunk ----------------------------------------------------------------------
def _solve_chunk(setup: _Setup, theta1: np.ndarray) -> Solutions:
    v = setup.values
    c1, s1 = np.cos(theta1), np.sin(theta1)
    forms = ReducedForms(*np.broadcast_arrays(*vars(reduced_forms(v, c1, s1)).values(), c1)[:-1])
    trig = trig_coefficients(v, forms)
    phi = np.stack(np.broadcast_arrays(*quartic_from_trig(*trig)), axis=-1)
    free = setup.vanishing.contains(theta1)

    if setup.case == "quartic":
        c2, s2, valid = _theta2_from_quartic(trig, len(theta1))
        c4, s4 = _theta4_from_forms(v, forms, c2, s2)
    else:
        c2, s2, c4, s4, valid = _theta2_theta4_planar(v, forms, setup.case, len(theta1))
    valid &= ~free[:, None]

    xt, yt, zt = s_in_frame1(v, c1, s1)
    c3, s3, folded = _theta3(
        v, xt[:, None], yt[:, None], zt[:, None], c2, s2, c4, s4, setup.length_scale
    )

    cos_all = np.stack([np.broadcast_to(c1[:, None], c2.shape), c2, c3, c4], axis=-1)
    sin_all = np.stack([np.broadcast_to(s1[:, None], s2.shape), s2, s3, s4], axis=-1)
    position = end_position_cs(setup.dh, cos_all, sin_all)
    residual = np.sqrt(((position - setup.dh.center) ** 2).sum(axis=-1))
    valid &= residual <= setup.tolerance * setup.length_scale

    theta = wrap_angle(np.arctan2(sin_all, cos_all))
    valid = _drop_duplicates(theta, valid)
    return _pack(theta1, theta, residual, valid, free, folded, phi, setup)


def _theta2_from_quartic(trig, n: int):
    """Candidate (cos, sin) of theta_2 from the QME, shape (n, 4) each, and validity."""
    zeta, b0, b1, b2, b3, b4 = np.broadcast_arrays(*trig)
    # Harmonic form g = h0 + h1c cos + h1s sin + h2c cos 2t + h2s sin 2t.
    h0 = zeta + (b0 + b1) / 2
    h1c, h1s = b4, b3
    h2c, h2s = (b1 - b0) / 2, b2 / 2
    # Rotate theta_2 = theta' + delta so that the leading coefficient g(pi + delta) of the
    # quartic in T' = tan(theta'/2) is the largest of five equispaced candidates.
    deltas = 2 * np.pi * np.arange(5) / 5
    lead = (
        h0[:, None]
        - h1c[:, None] * np.cos(deltas)
        - h1s[:, None] * np.sin(deltas)
        + h2c[:, None] * np.cos(2 * deltas)
        + h2s[:, None] * np.sin(2 * deltas)
    )
    lead0_ok = np.abs(lead[:, 0]) >= 0.25 * np.abs(lead).max(axis=1)
    pick = np.where(lead0_ok, 0, np.argmax(np.abs(lead), axis=1))
    delta = deltas[pick]
    cd, sd = np.cos(delta), np.sin(delta)
    c2d, s2d = np.cos(2 * delta), np.sin(2 * delta)
    g1c, g1s = h1c * cd + h1s * sd, h1s * cd - h1c * sd
    g2c, g2s = h2c * c2d + h2s * s2d, h2s * c2d - h2c * s2d
    phi = quartic_from_harmonics(h0, g1c, g1s, g2c, g2s)
    lead4 = phi[4]
    scale = np.maximum.reduce([np.abs(p) for p in phi])
    solvable = np.abs(lead4) > 1e-14 * scale
    safe = np.where(solvable, lead4, 1.0)
    re, im = quartic_roots_monic(phi[3] / safe, phi[2] / safe, phi[1] / safe, phi[0] / safe)
    near_real = 2 * im / (1 + re * re) <= _NEAR_REAL
    re = _merge_clusters(re, near_real)
    # theta' = 2 atan(T'): cos and sin by the half-angle formulas, then rotate by delta.
    t2 = re * re
    cp, sp_ = (1 - t2) / (1 + t2), 2 * re / (1 + t2)
    c2 = cp * cd[:, None] - sp_ * sd[:, None]
    s2 = sp_ * cd[:, None] + cp * sd[:, None]
    return c2, s2, near_real & solvable[:, None]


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


def _merge_clusters(re: np.ndarray, near_real: np.ndarray) -> np.ndarray:
    """Replace roots that lie close together by their mean (multiple roots).

    Ferrari's formulas give an m-fold root as m roots spread by about eps^(1/m); their
    mean is accurate. Complex pairs already share their real part.
    """
    order = np.argsort(re, axis=1)
    sorted_re = np.take_along_axis(re, order, axis=1)
    sorted_ok = np.take_along_axis(near_real, order, axis=1)
    width = _MERGE * (1 + sorted_re * sorted_re) / 2
    close = (np.diff(sorted_re, axis=1) <= width[:, 1:]) & sorted_ok[:, 1:] & sorted_ok[:, :-1]
    if not close.any():
        return re
    label = np.concatenate([np.zeros((len(re), 1), dtype=int), np.cumsum(~close, axis=1)], axis=1)
    merged = sorted_re.copy()
    for k in range(4):
        members = label == label[:, k : k + 1]
        merged[:, k] = (sorted_re * members).sum(axis=1) / members.sum(axis=1)
    out = np.empty_like(re)
    np.put_along_axis(out, order, merged, axis=1)
    return out


def _theta4_from_forms(v: ChainValues, forms: ReducedForms, c2, s2):
    """cos and sin of theta_4 from K1 = a4 q3 s4 and K2 = a3 a4 c4 (generic case)."""
    a3, a4, q3 = v.a[2], v.a[3], v.q[2]
    k1 = forms.k1_0[:, None] + forms.k1_c[:, None] * c2 + forms.k1_s[:, None] * s2
    k2 = forms.k2_0[:, None] + forms.k2_c[:, None] * c2 + forms.k2_s[:, None] * s2
    s4 = k1 / (q3 * a4)
    c4 = k2 / (a3 * a4)
    norm = np.sqrt(s4 * s4 + c4 * c4)
    norm = np.where(norm > 0, norm, 1.0)
    return c4 / norm, s4 / norm


def _theta2_theta4_planar(v: ChainValues, forms: ReducedForms, case: str, n: int):
    """Degenerate cases: the QME is the square of a linear trigonometric equation.

    ``parallel34`` (sin alpha_3 = 0): K1(theta_2) = 0 gives theta_2; cos theta_4 = K2/(a3 a4)
    with two elbow signs of sin theta_4. ``a3zero``: K2(theta_2) = 0 gives theta_2;
    sin theta_4 = K1/(a4 q3) with two signs of cos theta_4.
    """
    a3, a4, q3 = v.a[2], v.a[3], v.q[2]
    if case == "parallel34":
        k0, kc, ks = forms.k1_0, forms.k1_c, forms.k1_s
        other = (forms.k2_0, forms.k2_c, forms.k2_s, a3 * a4)
    else:
        k0, kc, ks = forms.k2_0, forms.k2_c, forms.k2_s
        other = (forms.k1_0, forms.k1_c, forms.k1_s, q3 * a4)
    radius = np.hypot(kc, ks)
    ratio = np.where(radius > 0, -k0 / np.where(radius > 0, radius, 1.0), np.inf)
    reachable = np.abs(ratio) <= 1 + 1e-12
    spread = np.arccos(np.clip(ratio, -1.0, 1.0))
    base = np.arctan2(ks, kc)
    t2 = np.stack([base + spread, base - spread], axis=1)  # (n, 2)
    c2 = np.repeat(np.cos(t2), 2, axis=1)
    s2 = np.repeat(np.sin(t2), 2, axis=1)
    o0, oc, os_, divisor = other
    known = (o0[:, None] + oc[:, None] * c2 + os_[:, None] * s2) / divisor
    fits = np.abs(known) <= 1 + 1e-9
    known = np.clip(known, -1.0, 1.0)
    elbow = np.sqrt(1 - known * known) * np.array([1.0, -1.0, 1.0, -1.0])
    valid = np.repeat(reachable[:, None], 4, axis=1) & fits
    if case == "parallel34":
        return c2, s2, known, elbow, valid
    return c2, s2, elbow, known, valid


def _theta3(v: ChainValues, xt, yt, zt, c2, s2, c4, s4, length_scale: float):
    """cos and sin of theta_3 rotating w (sub-chain in frame 3 terms) onto l (S from O_2)."""
    a2, d2, p2, q2 = v.a[1], v.d[1], v.p[1], v.q[1]
    a3, a4, d4, p3, q3 = v.a[2], v.a[3], v.d[3], v.p[2], v.q[2]
    l1 = c2 * xt + s2 * yt - a2
    l2 = p2 * (c2 * yt - s2 * xt) + q2 * (zt - d2)
    w1 = a3 + a4 * c4
    w2 = p3 * a4 * s4 - q3 * d4
    cross = w1 * l2 - w2 * l1
    dot = w1 * l1 + w2 * l2
    norm = np.hypot(cross, dot)
    folded = norm <= (1e-9 * length_scale) ** 2
    safe = np.where(folded, 1.0, norm)
    return np.where(folded, 1.0, dot / safe), np.where(folded, 0.0, cross / safe), folded


def _drop_duplicates(theta: np.ndarray, valid: np.ndarray, tol: float = 1e-7) -> np.ndarray:
    """Keep the first of candidates that give the same configuration (within ``tol`` rad)."""
    valid = valid.copy()
    k = theta.shape[1]
    for i in range(k):
        for j in range(i + 1, k):
            diff = np.abs(wrap_angle(theta[:, i] - theta[:, j])).max(axis=-1)
            valid[:, j] &= ~(valid[:, i] & (diff <= tol))
    return valid


def _pack(theta1, theta, residual, valid, free, folded, phi, setup: _Setup) -> Solutions:
    # Order: valid first, then by theta_2.
    key = np.where(valid, theta[..., 1], np.inf)
    order = np.argsort(key, axis=1, kind="stable")
    theta = np.take_along_axis(theta, order[..., None], axis=1)
    residual = np.take_along_axis(residual, order, axis=1)
    valid = np.take_along_axis(valid, order, axis=1)
    folded = np.take_along_axis(folded, order, axis=1)
    theta[..., 0] = wrap_angle(theta1)[:, None]
    theta = np.where(valid[..., None], theta, np.nan)
    return Solutions(
        theta1=theta1,
        theta=theta,
        residual=np.where(valid, residual, np.nan),
        count=valid.sum(axis=1),
        theta2_free=free,
        theta3_free=folded & valid,
        coefficients=phi,
        tolerance=setup.tolerance,
        length_scale=setup.length_scale,
    )
