"""Newton polishing of RRRRS configurations on the full loop equations.

The loop is written in frame 2 (`subchain`): ``F = Rz(theta_3) w(theta_4) - l(theta_1,
theta_2) = 0`` with ``l`` the centre S seen from frame 2 and ``w`` the sub-chain of
joints 3 and 4. ``|F|`` equals the loop residual ``|O_4 - S|`` (a rigid change of frame),
and F is well conditioned wherever the configuration is a regular point of the loop,
whatever the twists and lengths: unlike the QME it is not multiplied by a_3 or
sin(alpha_3), so it stays usable when joints 3 and 4 are (nearly) parallel or a_3 is
(nearly) 0.

Each step is a damped Gauss-Newton (Levenberg-Marquardt) step on the joints marked free,
vectorized over candidates; a step is taken only where it lowers the residual (elsewhere the
damping grows), so polishing never makes a candidate worse. Where the residual falls by
a factor of about 4 per step (linear convergence at a double root, e.g. a folded
sub-chain) the next step is doubled, which restores fast convergence.
"""

from __future__ import annotations

import numpy as np

from loopmodes.families.rrrrs.qme import ChainValues, s_in_frame1
from loopmodes.families.rrrrs.subchain import frame2_point, subchain_point
from loopmodes.tolerance import DIVISOR_FLOOR

ITERATIONS = 30
_DAMPING = 1e-13  # relative to the largest diagonal entry of J^T J
_MAX_STEP = 0.5  # rad: larger Newton steps are shortened to this length
_FAILURES = 5  # a candidate stops after this many rejected steps in a row


def loop_equations(v: ChainValues, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Loop residual vector in frame 2 and its Jacobian.

    Parameters
    ----------
    v : ChainValues
        Float values of the chain (`qme.chain_values`).
    theta : numpy.ndarray, shape (4, m)
        theta_1..theta_4 of m configurations, radians.

    Returns
    -------
    f : numpy.ndarray, shape (m, 3)
        ``Rz(theta_3) w(theta_4) - l(theta_1, theta_2)``, length units.
    jac : numpy.ndarray, shape (m, 3, 4)
        Derivatives of f with respect to theta_1..theta_4, length units per radian.
    """
    c = np.cos(theta)
    s = np.sin(theta)
    c1, c2, c3, c4 = c
    s1, s2, s3, s4 = s
    x, y, _ = v.center
    p1, q1, p2, q2 = v.p[0], v.q[0], v.p[1], v.q[1]
    p3, q3, a4 = v.p[2], v.q[2], v.a[3]
    mx, my, _ = s_in_frame1(v, c1, s1)
    lx, ly, lz = frame2_point(v, c1, s1, c2, s2)
    wx, wy, wz = subchain_point(v, c4, s4)
    rx, ry = c3 * wx - s3 * wy, s3 * wx + c3 * wy
    # d m / d theta_1, then rotated into frame 2 like m itself
    dmx = -x * s1 + y * c1
    dmy = (-x * c1 - y * s1) * p1
    dmz = (x * c1 + y * s1) * q1
    dnx1, dny1 = c2 * dmx + s2 * dmy, -s2 * dmx + c2 * dmy
    dl1 = (dnx1, p2 * dny1 + q2 * dmz, -q2 * dny1 + p2 * dmz)
    nx, ny = c2 * mx + s2 * my, -s2 * mx + c2 * my
    dl2 = (ny, -p2 * nx, q2 * nx)
    dwx, dwy, dwz = -a4 * s4, p3 * a4 * c4, q3 * a4 * c4
    dr4 = (c3 * dwx - s3 * dwy, s3 * dwx + c3 * dwy, dwz)
    f = np.empty((len(rx), 3))
    f[:, 0], f[:, 1], f[:, 2] = rx - lx, ry - ly, wz - lz
    jac = np.zeros((len(rx), 3, 4))
    for k in range(3):
        jac[:, k, 0], jac[:, k, 1], jac[:, k, 3] = -dl1[k], -dl2[k], dr4[k]
    jac[:, 0, 2], jac[:, 1, 2] = -ry, rx
    return f, jac


def newton_polish(
    v: ChainValues,
    theta: np.ndarray,
    free: tuple[bool, bool, bool, bool] = (False, True, True, True),
    iterations: int = ITERATIONS,
    target: float = 0.0,
    good_enough: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Polish configurations towards the loop by damped Gauss-Newton steps.

    Parameters
    ----------
    v : ChainValues
    theta : numpy.ndarray, shape (4, m)
        Starting configurations, radians.
    free : tuple of 4 bool
        Which joints may move (default: theta_1 stays fixed).
    iterations : int
        Largest number of steps.
    target : float
        A candidate stops once its residual is at most this (length units).
    good_enough : float
        A candidate also stops once its residual is at most this and a step reduced it
        by less than half (slow convergence: a singular point of the loop).

    Returns
    -------
    theta : numpy.ndarray, shape (4, m)
        The best point each candidate reached, radians.
    residual : numpy.ndarray, shape (m,)
        Its residual ``|F|``, length units.
    """
    theta = np.array(theta, dtype=float)
    mask = np.asarray(free, dtype=float)
    f, jac = loop_equations(v, theta)
    residual = np.sqrt((f * f).sum(axis=1))
    damping = np.full(residual.shape, _DAMPING)
    failures = np.zeros(residual.shape, dtype=int)
    stretch = np.ones(residual.shape)
    active = np.flatnonzero(residual > target)
    for _ in range(iterations):
        if not len(active):
            break
        jac_a = jac[active] * mask
        jac_t = jac_a.transpose(0, 2, 1)
        normal = jac_t @ jac_a
        scale = normal.diagonal(axis1=1, axis2=2).max(axis=1) + DIVISOR_FLOOR
        normal += (damping[active] * scale)[:, None, None] * np.eye(4)
        rhs = -(jac_t @ f[active][..., None])
        step = np.linalg.solve(normal, rhs)[..., 0] * mask * stretch[active, None]
        length = np.sqrt((step * step).sum(axis=1))
        step *= np.minimum(1.0, _MAX_STEP / np.maximum(length, DIVISOR_FLOOR))[:, None]
        trial = theta[:, active] + step.T
        f_trial, jac_trial = loop_equations(v, trial)
        r_trial = np.sqrt((f_trial * f_trial).sum(axis=1))
        # Levenberg-Marquardt: accept steps that reduce the residual, else damp harder.
        better = r_trial < residual[active]
        ratio = r_trial / np.maximum(residual[active], DIVISOR_FLOOR)
        slow = better & (ratio > 0.5) & (r_trial <= good_enough)
        # Near a double root Newton's error halves and the residual drops by about 4 per
        # step: there the doubled step lands on the root (then back to plain steps).
        stretch[active] = np.where(better & (ratio > 0.15) & (ratio < 0.4), 2.0, 1.0)
        moved = active[better]
        theta[:, moved] = trial[:, better]
        f[moved], jac[moved], residual[moved] = f_trial[better], jac_trial[better], r_trial[better]
        damping[active] = np.where(
            better, np.maximum(damping[active] * 0.1, _DAMPING), damping[active] * 10
        )
        failures[active] = np.where(better, 0, failures[active] + 1)
        # Done: converged, or stuck (at rounding level, or at a singular point).
        active = active[(residual[active] > target) & (failures[active] < _FAILURES) & ~slow]
    return theta, residual
