"""The tangent directions of a mode at a configuration of the loop: the mode's locked
joints, an orthonormal tangent basis, how many tangent directions there are, the sample a
mode's paths start from and the free joints that drive a mode best.

Tangent directions are in weighted joint coordinates (`loopmodes.analysis.path_metric`)
and keep the mode's locked joints (zero there).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from loopmodes.analysis.path_metric import joint_weights
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import loop_jacobian
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import RANK_TOLERANCE, closure_limit

_BETTER = 1e-12
"""A determinant larger by more than this is a better choice of driving joints."""


def start_sample(mechanism: Mechanism, mode):
    """(configuration, tangent basis of the unlocked joints, locked mask) at the best
    sample of a mode: regular, with as many tangent directions as DOF, then the most open
    (its moving revolute joints farthest from 0 and 180 deg, so that the picture of the mode
    does not show links folded onto each other); None without one."""
    if not mode.samples:
        return None
    locked = locked_mask(mechanism, mode)
    weights = joint_weights(mechanism)
    moving = np.flatnonzero(~locked & np.asarray(mechanism.dh.revolute, dtype=bool))
    best = None
    for sample in mode.samples:
        theta = np.array(sample.theta, dtype=float)
        if not loop_residual(mechanism, theta) <= closure_limit(mechanism.length_scale):
            continue
        basis = tangent_basis(mechanism, theta, locked, weights)
        folded = -float(np.abs(np.sin(theta[moving])).min()) if len(moving) else 0.0
        score = (basis.shape[1] != mode.dof, sample.classification != "regular", folded)
        if best is None or score < best[0]:
            best = (score, theta, basis)
    if best is None:
        return None
    return best[1], best[2], locked


def locked_mask(mechanism: Mechanism, mode) -> np.ndarray:
    """Which joints the mode locks, shape (n,) of bool."""
    names = mechanism.variable_names
    return np.array([name in mode.locked for name in names])


def tangent_basis(mechanism, theta, locked, weights) -> np.ndarray:
    """Orthonormal basis (n, k) of the loop's tangent directions that keep the locked
    joints, in weighted coordinates (zero at locked joints)."""
    unlocked = np.flatnonzero(~locked)
    jac = loop_jacobian(mechanism, theta)[:, unlocked] / weights[unlocked]
    _, sv, vt = np.linalg.svd(jac)
    tol = RANK_TOLERANCE * mechanism.length_scale
    rank = int((sv > tol).sum())
    basis = np.zeros((len(theta), len(unlocked) - rank))
    basis[unlocked] = vt[rank:].T
    return basis


def tangent_dims(mechanism, theta, locked, weights) -> np.ndarray:
    """Number of tangent directions of the loop that keep the locked joints, shape (B,)."""
    jac = loop_jacobian(mechanism, theta) / weights
    jac = jac * ~locked[:, None, :]
    sv = np.linalg.svd(jac, compute_uv=False)
    rank = (sv > RANK_TOLERANCE * mechanism.length_scale).sum(axis=1)
    return (~locked).sum(axis=1) - rank


def driving_joints(basis: np.ndarray, dof: int, locked: np.ndarray) -> tuple[int, ...]:
    """The ``dof`` unlocked joints whose tangent rows are best conditioned."""
    unlocked = [int(i) for i in np.flatnonzero(~locked)]
    if basis.shape[1] < dof:
        return tuple(unlocked[:dof])
    best, picked = -1.0, tuple(unlocked[:dof])
    for combo in combinations(unlocked, dof):
        value = abs(float(np.linalg.det(basis[list(combo), :dof])))
        if value > best + _BETTER:
            best, picked = value, combo
    return tuple(picked)
