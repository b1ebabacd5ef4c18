"""Projection onto the loop: move configurations the least until the loop closes.

Minimum-norm Gauss-Newton on the closure residual (`loopmodes.kinematics.jacobian`):
each step is the least-norm change of the free joints that cancels the linearised
residual, so a configuration near the configuration set lands near its closest point,
also at singular configurations and on non-reduced components where the Jacobian is
rank deficient.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loopmodes.errors import InputError
from loopmodes.kinematics.forward import closure_residual, loop_residual
from loopmodes.kinematics.jacobian import loop_jacobian
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, POLISH_GOAL, PROJECTION_LIMIT

_PSEUDO_INVERSE_CUTOFF = 1e-10
"""Singular values below this times the largest are dropped from the Newton step."""


@dataclass(frozen=True)
class Projection:
    """Configurations moved onto the loop.

    Attributes
    ----------
    theta : numpy.ndarray, shape (N, n)
        The projected configurations.
    moved : numpy.ndarray, shape (N,)
        Euclidean distance from the given configurations (radians; prismatic joints
        count in units of the length scale).
    residual : numpy.ndarray, shape (N,)
        Loop residual after projection, length units.
    closed : numpy.ndarray of bool, shape (N,)
        residual <= CLOSURE_TOLERANCE * length_scale.
    """

    theta: np.ndarray
    moved: np.ndarray
    residual: np.ndarray
    closed: np.ndarray


def project_to_loop(
    mechanism: Mechanism,
    theta,
    *,
    fixed=None,
    iterations: int = 40,
    goal: float = POLISH_GOAL * CLOSURE_TOLERANCE,
) -> Projection:
    """Move configurations the least onto the loop by minimum-norm Gauss-Newton steps.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (N, n) or (n,)
        Configurations near the loop (joint variables).
    fixed : array_like of bool, shape (N, n) or (n,), optional
        Joints that must not move (e.g. an input joint held at its value).
    iterations : int
        Gauss-Newton steps at most.
    goal : float
        Residual (relative to the length scale) at which a configuration is done.

    Returns
    -------
    Projection
        A configuration that does not converge is returned as far as it got, with
        ``closed`` False.
    """
    start = np.atleast_2d(np.array(theta, dtype=float))
    n = mechanism.n_joints
    if start.ndim != 2 or start.shape[1] != n:
        raise ValueError(f"expected configurations of shape (N, {n}), got shape {start.shape}")
    free = np.ones(start.shape, dtype=bool)
    if fixed is not None:
        free = ~np.broadcast_to(np.asarray(fixed, dtype=bool), start.shape)
    scale = mechanism.length_scale
    goal = goal * scale
    x = start.copy()
    error = closure_residual(mechanism, x)
    norm = np.linalg.norm(error, axis=-1)
    active = norm > goal
    for _ in range(iterations):
        idx = np.flatnonzero(active)
        if not len(idx):
            break
        jac = loop_jacobian(mechanism, x[idx]) * free[idx][:, None, :]
        step = (np.linalg.pinv(jac, rcond=_PSEUDO_INVERSE_CUTOFF) @ error[idx][:, :, None])[
            ..., 0
        ] * free[idx]
        improved = np.zeros(len(idx), dtype=bool)
        for t in (1.0, 0.5, 0.25, 0.125):  # backtracking: never move away from the loop
            todo = np.flatnonzero(~improved)
            if not len(todo):
                break
            trial = x[idx[todo]] - t * step[todo]
            trial_error = closure_residual(mechanism, trial)
            trial_norm = np.linalg.norm(trial_error, axis=-1)
            ok = trial_norm < norm[idx[todo]]
            take = idx[todo[ok]]
            x[take], error[take], norm[take] = trial[ok], trial_error[ok], trial_norm[ok]
            improved[todo[ok]] = True
        active[idx] = improved & (norm[idx] > goal)
    closed = norm <= CLOSURE_TOLERANCE * scale
    for array in (x, norm, closed):
        array.setflags(write=False)
    weight = np.where(mechanism.dh.revolute, 1.0, 1.0 / scale)
    moved = np.linalg.norm((x - start) * weight, axis=-1)
    moved.setflags(write=False)
    return Projection(theta=x, moved=moved, residual=norm, closed=closed)


def polish(mechanism: Mechanism, theta) -> np.ndarray:
    """Configurations that nearly close, projected onto the loop to rounding error.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (N, n)

    Returns
    -------
    numpy.ndarray, shape (N, n)
        Each row the projection where it closes better than the given row, else the row
        unchanged (never worse).
    """
    theta = np.atleast_2d(np.asarray(theta, dtype=float))
    result = project_to_loop(mechanism, theta, goal=4.0 * np.finfo(float).eps)
    before = np.linalg.norm(closure_residual(mechanism, theta), axis=-1)
    better = result.residual <= before
    return np.where(better[:, None], result.theta, theta)


def onto_loop(mechanism: Mechanism, theta, *, source: str = "theta") -> Projection:
    """A configuration given by a user, projected onto the loop, or refused if far off.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint variables (radians; length units at prismatic joints).
    source : str
        Where the configuration came from, for the message (the CLI gives its flag).

    Returns
    -------
    Projection
        One configuration; ``moved`` says by how much it was moved.

    Raises
    ------
    InputError
        If theta has the wrong shape or is not finite, or if the nearest closing
        configuration found is more than `PROJECTION_LIMIT` away (see
        `loopmodes.tolerance`).
    """
    theta = np.asarray(theta, dtype=float)
    n = mechanism.n_joints
    if theta.shape != (n,) or not np.all(np.isfinite(theta)):
        raise InputError(
            f"expected {n} finite joint values ({', '.join(mechanism.variable_names)}), "
            f"got {theta.size}",
            source=source,
        )
    result = project_to_loop(mechanism, theta)
    if not result.closed[0]:
        raise InputError(
            "this configuration does not close the loop (residual "
            f"{float(loop_residual(mechanism, theta)):.3g}), and no closing "
            f"configuration was found within {PROJECTION_LIMIT:g} of it; expected a "
            "configuration of the mechanism, e.g. from 'loopmodes solve'",
            source=source,
        )
    if result.moved[0] > PROJECTION_LIMIT:
        raise InputError(
            "this configuration does not close the loop: the nearest closing configuration "
            f"found is {result.moved[0]:.3g} away (at most {PROJECTION_LIMIT:g} is accepted "
            f"and projected; residual there {result.residual[0]:.3g}); expected a "
            "configuration of the mechanism, e.g. from 'loopmodes solve'",
            source=source,
        )
    return result
