"""The loop Jacobian: derivative of the closure residual with respect to the joints.

Joint i acts along the axis Z_{i-1} through O_{i-1} (base frame). Its twist moves the
last frame by dT/dq_i = S_i T, with ``S_i = [[skew(z), -z x o], [0, 0]]`` for a revolute
joint (rotation about the axis) and ``S_i = [[0, z], [0, 0]]`` for a prismatic one
(translation along it). The closure (`loopmodes.model.closures`) maps dT/dq_i to the
derivative of its residual, so one function serves every closure.
"""

from __future__ import annotations

import numpy as np

from loopmodes.kinematics.forward import frames
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import RANK_TOLERANCE


def loop_jacobian(mechanism: Mechanism, theta) -> np.ndarray:
    """Jacobian of the closure residual.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (..., n)
        Joint variables.

    Returns
    -------
    numpy.ndarray, shape (..., m, n)
        m = 3 (spherical: column i is z_{i-1} x (O_n - O_{i-1}) for a revolute joint,
        z_{i-1} for a prismatic one) or 12 (rigid); length units per joint unit.
    """
    dh = mechanism.dh
    f = frames(dh, np.asarray(theta, dtype=float))
    z = f[..., :-1, :3, 2]  # (..., n, 3): axes z_0 .. z_{n-1}
    o = f[..., :-1, :3, 3]
    end = f[..., -1:, :, :]  # (..., 1, 4, 4)
    twist = np.zeros((*z.shape[:-1], 4, 4))
    rev = dh.revolute[:, None]
    twist[..., 0, 1], twist[..., 0, 2] = -z[..., 2], z[..., 1]
    twist[..., 1, 0], twist[..., 1, 2] = z[..., 2], -z[..., 0]
    twist[..., 2, 0], twist[..., 2, 1] = -z[..., 1], z[..., 0]
    twist[..., :3, :3] *= rev[..., None]
    twist[..., :3, 3] = np.where(rev, -np.cross(z, o), z)
    derivative = twist @ end  # (..., n, 4, 4): dT/dq_i
    columns = dh.closure.residual_derivative(derivative, mechanism.length_scale)
    return np.swapaxes(columns, -1, -2)


def jacobian_rank(mechanism: Mechanism, theta) -> np.ndarray:
    """Numerical rank of the loop Jacobian at each configuration, shape (...)."""
    sv = np.linalg.svd(loop_jacobian(mechanism, theta), compute_uv=False)
    return (sv > RANK_TOLERANCE * mechanism.length_scale).sum(axis=-1)


def first_order_dof(mechanism: Mechanism, theta) -> np.ndarray:
    """n - rank of the loop Jacobian (the instantaneous DOF), shape (...)."""
    return mechanism.n_joints - jacobian_rank(mechanism, theta)
