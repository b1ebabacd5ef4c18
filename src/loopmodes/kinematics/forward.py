"""Batched forward kinematics of a D-H chain and the loop residual.

Standard D-H: ``T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` (`loopmodes.kinematics.chain`).
All functions take joint variables q of shape ``(..., n)`` (theta_i in radians for revolute
joints, d_i in length units for prismatic joints) and broadcast over the leading axes.
The loop residual is the closure's (`loopmodes.model.closures`): O_n - S for a spherical
closure, the pose error of T_1 ... T_n against I for a rigid one.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from loopmodes.kinematics.chain import dh_matrix
from loopmodes.model.mechanism import DHTable, Mechanism


def joint_parameters(dh: DHTable, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """cos(theta_i), sin(theta_i) and d_i of every joint at joint variables q.

    Parameters
    ----------
    dh : DHTable
    q : array_like, shape (..., n)
        Joint variables (radians for revolute, length units for prismatic joints).

    Returns
    -------
    cos_theta, sin_theta, d : numpy.ndarray, each shape (..., n)
    """
    q = _check_theta(dh, q)
    if dh.all_revolute:
        return np.cos(q), np.sin(q), np.broadcast_to(dh.d, q.shape)
    rev = dh.revolute
    c = np.where(rev, np.cos(q), dh.cos_theta)
    s = np.where(rev, np.sin(q), dh.sin_theta)
    d = np.where(rev, dh.d, q)
    return c, s, d


def dh_transforms(dh: DHTable, theta: np.ndarray) -> np.ndarray:
    """Homogeneous transforms of every joint.

    Parameters
    ----------
    dh : DHTable
        The chain's D-H table (n joints).
    theta : array_like, shape (..., n)
        Joint variables (radians; length units at prismatic joints).

    Returns
    -------
    numpy.ndarray, shape (..., n, 4, 4)
        ``T_i``, the pose of frame i in frame i-1 (`loopmodes.kinematics.chain.dh_matrix`).
    """
    c, s, d = joint_parameters(dh, theta)
    matrix = dh_matrix(c, s, dh.cos_alpha, dh.sin_alpha, dh.a, d)
    out = np.zeros((*c.shape, 4, 4))
    for r in range(3):
        for k in range(4):
            out[..., r, k] = matrix[r][k]
    out[..., 3, 3] = 1.0
    return out


def frames(dh: DHTable, theta: np.ndarray) -> np.ndarray:
    """Pose of every frame in the base frame.

    Parameters
    ----------
    dh : DHTable
    theta : array_like, shape (..., n)
        Joint angles, radians.

    Returns
    -------
    numpy.ndarray, shape (..., n + 1, 4, 4)
        Frame 0 (identity) to frame n.
    """
    local = dh_transforms(dh, theta)
    out = np.empty((*local.shape[:-3], dh.n + 1, 4, 4))
    out[..., 0, :, :] = np.eye(4)
    for i in range(dh.n):
        out[..., i + 1, :, :] = out[..., i, :, :] @ local[..., i, :, :]
    return out


def joint_origins(dh: DHTable, theta: np.ndarray) -> np.ndarray:
    """Origins O_0 .. O_n of the D-H frames in the base frame.

    Returns
    -------
    numpy.ndarray, shape (..., n + 1, 3)
    """
    return frames(dh, theta)[..., :3, 3]


def end_pose(dh: DHTable, theta: np.ndarray) -> np.ndarray:
    """Pose T_1 ... T_n of the last frame in the base frame, shape (..., 4, 4)."""
    local = dh_transforms(dh, theta)
    out = local[..., 0, :, :]
    for i in range(1, dh.n):
        out = out @ local[..., i, :, :]
    return out


def end_position(dh: DHTable, theta: np.ndarray) -> np.ndarray:
    """Origin O_n of the last frame in the base frame, computed without 4x4 products.

    Parameters
    ----------
    dh : DHTable
    theta : array_like, shape (..., n)
        Joint angles, radians.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
    """
    if not dh.all_revolute:
        return end_pose(dh, theta)[..., :3, 3]
    theta = _check_theta(dh, theta)
    return end_position_cs(dh, np.cos(theta), np.sin(theta))


def end_position_cs(dh: DHTable, cos_theta: np.ndarray, sin_theta: np.ndarray) -> np.ndarray:
    """`end_position` of an all-revolute chain from the cosines and sines of its angles.

    Parameters
    ----------
    dh : DHTable
    cos_theta, sin_theta : numpy.ndarray, shape (..., n)

    Returns
    -------
    numpy.ndarray, shape (..., 3)
    """
    joints = range(dh.n)
    x, y, z = end_position_joints(
        dh, [cos_theta[..., i] for i in joints], [sin_theta[..., i] for i in joints]
    )
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def end_position_joints(dh: DHTable, cosines, sines) -> tuple:
    """`end_position` of an all-revolute chain from per-joint cosines and sines.

    The position-only recursion from the last joint inward (no 4 x 4 products), the hot
    path of the RRRRS solver's verification.

    Parameters
    ----------
    dh : DHTable
    cosines, sines : sequence of n arrays, mutually broadcastable

    Returns
    -------
    x, y, z : numpy.ndarray
        Coordinates of O_n in the base frame, with the broadcast shape.
    """
    x = y = z = 0.0
    for i in range(dh.n - 1, -1, -1):
        p, q = dh.cos_alpha[i], dh.sin_alpha[i]
        # Rx(alpha) then translate by (a, 0, d), then Rz(theta); twists of 0 and +-pi/2
        # (exact zeros in the D-H view) skip their multiplications.
        if p == 0.0:
            y, z = -q * z, q * y + dh.d[i]
        elif q == 0.0:
            y, z = p * y, p * z + dh.d[i]
        else:
            y, z = p * y - q * z, q * y + p * z + dh.d[i]
        x = x + dh.a[i]
        c, s = cosines[i], sines[i]
        x, y = c * x - s * y, s * x + c * y
    return x, y, z


def closure_residual(mechanism: Mechanism, theta: np.ndarray) -> np.ndarray:
    """The closure's residual vector (zero exactly where the loop closes).

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (..., n)
        Joint variables.

    Returns
    -------
    numpy.ndarray, shape (..., m)
        Length units; m = 3 (spherical: O_n - S) or 12 (rigid: position and
        ``length_scale * (R_n - I)``).
    """
    dh = mechanism.dh
    if dh.closure.type == "spherical":
        return end_position(dh, theta) - dh.center
    return dh.closure.residual(end_pose(dh, theta), mechanism.length_scale)


def loop_residual(mechanism: Mechanism, theta: ArrayLike) -> np.ndarray:
    """Norm of the closure residual: by how much the loop fails to close.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (..., n)
        Joint variables.

    Returns
    -------
    numpy.ndarray, shape (...)
        Length units (|O_n - S| for a spherical closure).
    """
    theta = np.asarray(theta, dtype=float)
    return np.linalg.norm(closure_residual(mechanism, theta), axis=-1)


def _check_theta(dh: DHTable, theta) -> np.ndarray:
    theta = np.asarray(theta, dtype=float)
    if theta.ndim == 0 or theta.shape[-1] != dh.n:
        raise ValueError(
            f"expected joint variables of shape (..., {dh.n}), got shape {theta.shape}"
        )
    return theta
