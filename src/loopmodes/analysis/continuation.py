"""Batched continuation along curves of configurations that close the loop.

The free joint that moves most (locally) is stepped, the locked joints are held at their
values and the other joints are projected onto the loop
(`loopmodes.kinematics.projection.project_to_loop`); a step is kept only if it closes
the loop and continues the curve (small correction, no turn back), else it is halved;
a trace stops where it returns to its start (a closed circuit), at a range end (the step
cannot be continued) or after a bounded length. Lengths are in joint units
(`loopmodes.analysis.path_metric`).
"""

from __future__ import annotations

import numpy as np

from loopmodes.analysis.mode_tangents import tangent_dims
from loopmodes.kinematics.joint_space import wrap_angle
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.tolerance import DIVISOR_FLOOR

STEP = 0.08
"""Largest continuation step along a mode, joint units (weighted, see the module)."""

NEAR = 2.5 * STEP
"""Joint units: a configuration this close to a traced path lies on it."""

_MIN_STEP = STEP / 256
_MAX_LENGTH = 16 * np.pi  # joint-space length of a trace, at most


def continue_curves(mechanism, x0, t0, locked, weights, deadline) -> list[tuple[np.ndarray, bool]]:
    """Batched continuation along curves of configurations.

    The predictor extrapolates the last three configurations (quadratic in joint-space
    length), so that a curve is followed through a point where it touches another mode
    tangentially; a step is refused if it lands where the loop has more tangent
    directions (with the locked joints held) than at the start: there the trace would
    leave its mode for a larger one.

    Parameters
    ----------
    x0 : numpy.ndarray, shape (B, n)
        Closing start configurations.
    t0 : numpy.ndarray, shape (B, n)
        Unit start directions in weighted coordinates (zero at locked joints).
    locked : numpy.ndarray of bool, shape (B, n)

    Returns
    -------
    list of (numpy.ndarray of shape (M, n), bool)
        Each trace from its start, and whether it closed on itself.
    """
    count = len(x0)
    x, t = x0.copy(), t0.copy()
    h = np.full(count, STEP)
    length = np.zeros(count)
    active = np.linalg.norm(t, axis=1) > 0.5
    closed = np.zeros(count, dtype=bool)
    traces = [[x0[b].copy()] for b in range(count)]
    arcs = [[0.0] for _ in range(count)]
    baseline = tangent_dims(mechanism, x0, locked, weights)
    revolute = mechanism.dh.revolute
    rows = np.arange(count)
    while active.any() and not deadline.expired():
        idx = rows[active]
        drive = np.argmax(np.abs(t[idx]) * ~locked[idx], axis=1)
        guess = _predictions(idx, x, t, h, traces, arcs, x0, locked, weights)
        fixed = locked[idx].copy()
        fixed[np.arange(len(idx)), drive] = True
        proj = project_to_loop(mechanism, guess, fixed=fixed)
        y = np.array(proj.theta)
        step = (y - x[idx]) * weights
        move = np.linalg.norm(step, axis=1)
        correction = np.linalg.norm((y - guess) * weights, axis=1)
        along = np.einsum("ij,ij->i", step, t[idx]) / np.maximum(move, DIVISOR_FLOOR)
        ok = proj.closed & (correction <= 0.3 * h[idx]) & (along >= 0.9) & (move >= 0.5 * h[idx])
        if ok.any():
            check = np.flatnonzero(ok)
            dims = tangent_dims(mechanism, y[check], locked[idx[check]], weights)
            ok[check] = dims <= baseline[idx[check]]
        for k, b in enumerate(idx):
            if not ok[k]:
                h[b] *= 0.5
                if h[b] < _MIN_STEP:
                    active[b] = False
                continue
            x[b] = y[k]
            t[b] = step[k] / move[k]
            length[b] += move[k]
            traces[b].append(y[k].copy())
            arcs[b].append(length[b])
            if correction[k] < 0.05 * h[b]:
                h[b] = min(STEP, 1.5 * h[b])
            back = x0[b] - x[b]
            back[revolute] = wrap_angle(back[revolute])
            gap = np.linalg.norm(back * weights)
            if length[b] > 4 * STEP and gap < 0.75 * STEP and np.dot(t[b], t0[b]) > 0.5:
                traces[b].append(x[b] + back)  # the start, continued by whole turns
                closed[b] = True
                active[b] = False
            elif length[b] > _MAX_LENGTH:
                active[b] = False
    return [(np.array(traces[b]), bool(closed[b])) for b in range(count)]


def _predictions(idx, x, t, h, traces, arcs, x0, locked, weights) -> np.ndarray:
    """The predicted next configurations of the traces ``idx``, shape (len(idx), n): a
    step of ``h`` along the tangent ``t`` from ``x``, or, once a trace has three
    configurations, the quadratic extrapolation of its last three at its arc length plus
    ``h`` (its locked joints held exactly at their start values ``x0``)."""
    guess = x[idx] + h[idx, None] * t[idx] / weights
    for k, b in enumerate(idx):
        if len(traces[b]) >= 3:
            guess[k] = _extrapolate(traces[b][-3:], arcs[b][-3:], arcs[b][-1] + h[b])
            guess[k, locked[b]] = x0[b, locked[b]]  # held exactly, no rounding drift
    return guess


def _extrapolate(points, arcs, at: float) -> np.ndarray:
    """Quadratic (Lagrange) extrapolation of three configurations at arc positions."""
    (p0, p1, p2), (s0, s1, s2) = points, arcs
    l0 = (at - s1) * (at - s2) / ((s0 - s1) * (s0 - s2))
    l1 = (at - s0) * (at - s2) / ((s1 - s0) * (s1 - s2))
    l2 = (at - s0) * (at - s1) / ((s2 - s0) * (s2 - s1))
    return l0 * p0 + l1 * p1 + l2 * p2
