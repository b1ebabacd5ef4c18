"""Continuous branches of a one-dimensional configuration set, by predictor-corrector.

The curve is the zero set of equations F(q) = 0 in joint space (e.g. the generators of one
component, `loopmodes.algebra.evaluate.JointEquations`), smooth at all but finitely many
points. From a start point the tracer steps along the tangent (the null direction of the
Jacobian, oriented like the previous one), then corrects back onto the curve by
minimum-norm Gauss-Newton steps within the hyperplane normal to the tangent
(pseudo-arclength continuation). The step shrinks when the corrector fails or the
direction turns by more than a few degrees and grows when it converges at once, so the
trace passes through crossings of other modes (which are smooth points of the
component's own equations) and never jumps: consecutive points are at most
``max_step`` apart in joint space (checked, and stored as `TracedBranch.max_step`).

A branch ends when it closes onto its start (a circuit; angles compared modulo 2 pi),
when the step falls below ``min_step`` (a singular point of the curve), when a prismatic
joint leaves the given bound, or after ``max_points``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from loopmodes.limits import Deadline

Equations = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
"""F(q) for q of shape (B, n): values (B, m) and Jacobian (B, m, n)."""

STEP = 0.04
"""Initial and largest step, joint units (radians)."""
MIN_STEP = 1e-5
"""Smallest step before a branch is ended at a singular point."""
MAX_POINTS = 3000
"""Points per branch at most."""
SOLVED = 1e-11
"""Largest relative residual of the equations at a traced point."""
_TURN = math.radians(12)  # largest change of direction per step


@dataclass(frozen=True)
class TracedBranch:
    """One continuous branch of a curve in joint space.

    Attributes
    ----------
    points : numpy.ndarray, shape (N, n)
        Consecutive points, angles unwrapped (continuous), radians / length units.
    closed : bool
        True if the branch is a circuit (its last point joins its first, modulo 2 pi).
    input : int
        0-based index of the joint chosen as the branch's input (for figures).
    max_step : float
        Largest distance between consecutive points (joint units).
    ends : tuple of str
        Why each end stopped (``"closed"``, ``"singular point"``, ``"bound"``,
        ``"points"``, ``"time"``), first end then last end.
    """

    points: np.ndarray
    closed: bool
    input: int
    max_step: float
    ends: tuple[str, str]


def tangent(jacobian: np.ndarray) -> np.ndarray:
    """Unit null direction of each Jacobian (the right singular vector of the smallest
    singular value), shape (B, n) for Jacobians (B, m, n)."""
    _, _, vt = np.linalg.svd(jacobian)
    return vt[..., -1, :]


def correct(
    equations: Equations, x: np.ndarray, normal: np.ndarray, iterations: int = 8
) -> tuple[np.ndarray, float, bool]:
    """Gauss-Newton onto the curve within the hyperplane through x normal to ``normal``.

    Returns
    -------
    point : numpy.ndarray, shape (n,)
    residual : float
        Norm of F there.
    converged : bool
    """
    y = x.copy()
    for _ in range(iterations):
        values, jac = equations(y[None, :])
        if not (np.isfinite(values).all() and np.isfinite(jac).all()):
            return y, math.inf, False  # the equations overflow here: no step to take
        residual = float(np.linalg.norm(values[0]))
        if residual <= SOLVED:
            return y, residual, True
        system = np.vstack([jac[0], normal[None, :]])
        rhs = np.concatenate([values[0], [normal @ (y - x)]])
        y = y - np.linalg.lstsq(system, rhs, rcond=None)[0]
    values, _ = equations(y[None, :])
    residual = float(np.linalg.norm(values[0]))
    return y, residual, residual <= SOLVED


def follow(
    equations: Equations,
    start: np.ndarray,
    direction: np.ndarray,
    *,
    revolute: np.ndarray,
    deadline: Deadline,
    step: float = STEP,
    bound: float = math.inf,
    max_points: int = MAX_POINTS,
) -> tuple[np.ndarray, str]:
    """Points along the curve from ``start`` in ``direction`` until an end.

    Parameters
    ----------
    start : numpy.ndarray, shape (n,)
        A point of the curve.
    direction : numpy.ndarray, shape (n,)
        Unit tangent to leave along.
    revolute : numpy.ndarray of bool, shape (n,)
        Which joints are angles (compared modulo 2 pi to detect a closed circuit).
    bound : float
        Largest absolute value of a prismatic joint before the branch is ended.

    Returns
    -------
    points : numpy.ndarray, shape (N, n)
        Starting with ``start``.
    end : str
        Why it stopped (see `TracedBranch.ends`).
    """
    points = [start.copy()]
    x, t = start.copy(), direction / np.linalg.norm(direction)
    h = step
    travelled = 0.0
    while True:
        if len(points) >= max_points:
            return np.array(points), "points"
        if deadline.expired():
            return np.array(points), "time"
        moved = _step(equations, x, t, h)
        if moved is None:
            h /= 2
            if h < MIN_STEP:
                return np.array(points), "singular point"
            continue
        x, t, distance = moved
        travelled += distance
        points.append(x.copy())
        if travelled > 4 * step and _closes(x, start, revolute, h):
            gap = start - x
            gap[revolute] = np.angle(np.exp(1j * gap[revolute]))
            points.append(x + gap)  # the start again, continuing the unwrapped path
            return np.array(points), "closed"
        if np.any(np.abs(x[~revolute]) > bound):
            return np.array(points), "bound"
        if distance > 0.8 * h:
            h = min(step, 1.5 * h)


def _step(
    equations: Equations, x: np.ndarray, t: np.ndarray, h: float
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """One predictor-corrector step of length ``h`` from ``x`` along the unit tangent
    ``t``: the corrected point, its unit tangent (oriented like ``t``) and the distance
    moved; None when the corrector fails, jumps farther than ``2 h``, or the direction
    turns by more than `_TURN` (unless the step is already within four `MIN_STEP`)."""
    y, _, ok = correct(equations, x + h * t, t)
    distance = float(np.linalg.norm(y - x))
    if not (ok and distance <= 2 * h):
        return None
    _, jac = equations(y[None, :])
    t_new = tangent(jac)[0]
    if t_new @ t < 0:
        t_new = -t_new
    if not (math.acos(min(1.0, float(t_new @ t))) <= _TURN or h <= 4 * MIN_STEP):
        return None
    return y, t_new, distance


def _closes(x: np.ndarray, start: np.ndarray, revolute: np.ndarray, h: float) -> bool:
    difference = x - start
    difference[revolute] = np.angle(np.exp(1j * difference[revolute]))
    return float(np.linalg.norm(difference)) < 1.5 * h


def trace_branch(
    equations: Equations,
    start: np.ndarray,
    *,
    revolute: np.ndarray,
    deadline: Deadline,
    input_joint: int = 0,
    step: float = STEP,
    bound: float = math.inf,
    max_points: int = MAX_POINTS,
) -> TracedBranch:
    """The whole branch through ``start``: both directions, joined, unless it closes.

    Parameters
    ----------
    equations : Equations
    start : numpy.ndarray, shape (n,)
        A point of the curve (a smooth one).
    revolute : numpy.ndarray of bool, shape (n,)
    deadline : Deadline
    input_joint : int
        0-based joint recorded as the branch's input.

    Returns
    -------
    TracedBranch
    """
    start = np.asarray(start, dtype=float)
    start, _, _ = correct(equations, start, np.zeros_like(start))
    _, jac = equations(start[None, :])
    direction = tangent(jac)[0]
    forward, end_forward = follow(
        equations, start, direction, revolute=revolute, deadline=deadline, step=step,
        bound=bound, max_points=max_points,
    )  # fmt: skip
    if end_forward == "closed":
        points, ends = forward, ("closed", "closed")
    else:
        backward, end_backward = follow(
            equations, start, -direction, revolute=revolute, deadline=deadline, step=step,
            bound=bound, max_points=max_points,
        )  # fmt: skip
        points = np.concatenate([backward[::-1], forward[1:]])
        ends = (end_backward, end_forward)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=-1) if len(points) > 1 else np.zeros(1)
    points.setflags(write=False)
    return TracedBranch(
        points=points,
        closed=ends[0] == "closed",
        input=input_joint,
        max_step=float(steps.max()),
        ends=ends,
    )


def on_branches(branches, theta: np.ndarray, revolute: np.ndarray, distance: float) -> np.ndarray:
    """Which configurations lie within ``distance`` of a traced point (angles modulo 2 pi).

    Parameters
    ----------
    branches : sequence of TracedBranch
    theta : numpy.ndarray, shape (N, n)

    Returns
    -------
    numpy.ndarray of bool, shape (N,)
    """
    theta = np.atleast_2d(theta)
    near = np.zeros(len(theta), dtype=bool)
    for branch in branches:
        difference = theta[:, None, :] - branch.points[None, :, :]
        difference[..., revolute] = np.angle(np.exp(1j * difference[..., revolute]))
        near |= np.linalg.norm(difference, axis=-1).min(axis=-1) < distance
    return near


def splice_onto(branches: list, theta: np.ndarray, revolute: np.ndarray, distance: float) -> bool:
    """Splice a configuration into the first of ``branches`` it lies within ``distance``
    of (`on_branches`, `spliced`; the list is changed in place).

    Returns
    -------
    bool
        False when it lies on none of them (nothing changed).
    """
    for k, branch in enumerate(branches):
        if on_branches([branch], theta[None, :], revolute, distance)[0]:
            branches[k] = spliced(branch, theta, revolute)
            return True
    return False


def spliced(branch: TracedBranch, theta: np.ndarray, revolute: np.ndarray) -> TracedBranch:
    """The branch with one configuration on it inserted beside its nearest point (on the
    side of the nearer neighbour), its angles shifted by whole turns to run on continuously:
    e.g. an exact limit position, so that the branch's ranges reach it.

    Parameters
    ----------
    branch : TracedBranch
    theta : numpy.ndarray, shape (n,)
        A configuration near the branch (`on_branches`).
    revolute : numpy.ndarray of bool, shape (n,)
    """
    points = branch.points
    difference = theta[None, :] - points
    difference[:, revolute] = np.angle(np.exp(1j * difference[:, revolute]))
    distance = np.linalg.norm(difference, axis=-1)
    i = int(np.argmin(distance))
    point = points[i] + difference[i]
    if i == 0:
        at = 0 if len(points) == 1 or distance[1] > np.linalg.norm(points[1] - points[0]) else 1
    elif i == len(points) - 1:
        at = i if distance[i - 1] < np.linalg.norm(points[i] - points[i - 1]) else i + 1
    else:
        at = i if distance[i - 1] < distance[i + 1] else i + 1
    return replace(branch, points=np.insert(points, at, point, axis=0))
