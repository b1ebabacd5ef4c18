"""Distances and lengths in joint space, along sequences of configurations.

Distances weigh revolute joints by 1 and prismatic joints by ``1 / length_scale``
(`joint_weights`, "joint units"); `joint_distance` and `nearest_configuration` ignore
whole turns of revolute joints.
"""

from __future__ import annotations

import numpy as np

from loopmodes.kinematics.joint_space import wrap_angle
from loopmodes.model.mechanism import Mechanism


def joint_weights(mechanism: Mechanism) -> np.ndarray:
    """Weight of each joint in joint-space distances: 1 (revolute), 1/length_scale
    (prismatic); shape (n,)."""
    return np.where(mechanism.dh.revolute, 1.0, 1.0 / mechanism.length_scale)


def joint_index(mechanism: Mechanism, name: str) -> int:
    """0-based index of a joint variable by name (``"theta2"``, ``"d3"``)."""
    return mechanism.variable_names.index(name)


def nearest_configuration(
    theta: np.ndarray, point: np.ndarray, mechanism, weights
) -> tuple[int, float]:
    """Index of the configuration of ``theta`` nearest ``point`` (whole turns ignored),
    and its distance."""
    gap = joint_distance(theta - point, mechanism, weights)
    k = int(np.argmin(gap))
    return k, float(gap[k])


def joint_distance(delta: np.ndarray, mechanism, weights) -> np.ndarray:
    """Joint-space length of differences of configurations ``delta`` (shape (..., n)),
    whole turns of revolute joints ignored; shape (...)."""
    delta = np.array(delta, dtype=float)
    revolute = mechanism.dh.revolute
    delta[..., revolute] = wrap_angle(delta[..., revolute])
    return np.linalg.norm(delta * weights, axis=-1)


def arc_length(theta: np.ndarray, weights) -> np.ndarray:
    """Cumulative joint-space length, from 0."""
    if len(theta) < 2:
        return np.zeros(len(theta))
    step = np.linalg.norm(np.diff(theta, axis=0) * weights, axis=1)
    return np.concatenate([[0.0], np.cumsum(step)])


def interpolate_along(theta, s, targets, weights) -> tuple[np.ndarray, np.ndarray]:
    """Linear interpolation at arc lengths ``targets``, and at each the joint that moves
    most there (to hold while projecting)."""
    keep = np.concatenate([[True], np.diff(s) > 0])
    s, theta = s[keep], theta[keep]
    if len(s) == 1:
        return np.repeat(theta, len(targets), axis=0), np.zeros(len(targets), dtype=int)
    out = np.column_stack([np.interp(targets, s, theta[:, j]) for j in range(theta.shape[1])])
    seg = np.clip(np.searchsorted(s, targets, side="right") - 1, 0, len(s) - 2)
    motion = np.abs(theta[seg + 1] - theta[seg]) * weights
    return out, np.argmax(motion, axis=1)
