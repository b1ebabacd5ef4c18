"""The grid of a 2-DOF mode: configurations over a grid of its two driving joints (the
viewer's two sliders), by continuation from the mode's start sample.
"""

from __future__ import annotations

import numpy as np

from loopmodes.analysis.mode_tours import drive_joint, sweep_span
from loopmodes.analysis.path_metric import joint_weights
from loopmodes.analysis.paths import ModeGrid, readonly
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.tolerance import WHOLE_CIRCLE_SWEEP

GRID_NODES = 49
"""Nodes of a 2-DOF mode's grid along each driving joint (odd: the sample is the middle)."""

_GRID_JUMP = 1.0  # joint units: a grid node this far from its prediction is on another sheet


def mode_grid(mechanism, mode, start, drive: tuple[int, ...]) -> ModeGrid:
    """Configurations over a grid of the two driving joints, by continuation from the
    sample: along the second driving joint first, then along the first from each node.

    Parameters
    ----------
    mechanism : Mechanism
    mode : loopmodes.analysis.result.Mode
        A 2-DOF mode.
    start : tuple
        The mode's start sample (`loopmodes.analysis.mode_tangents.start_sample`).
    drive : tuple of 2 int
        The driving joints (0-based), those of the mode's tour path.
    """
    theta, _, locked = start
    weights = joint_weights(mechanism)
    i, j = drive
    values = []
    for k in (i, j):
        lo, hi = sweep_span(mechanism, mode, k, theta[k])
        if bool(mechanism.dh.revolute[k]) and hi - lo >= 2 * np.pi - WHOLE_CIRCLE_SWEEP:
            values.append(theta[k] + np.linspace(-np.pi, np.pi, GRID_NODES))
        else:
            values.append(np.linspace(lo, hi, GRID_NODES))
    vi, vj = values
    ci = int(np.argmin(np.abs(vi - theta[i])))
    cj = int(np.argmin(np.abs(vj - theta[j])))
    fixed = locked.copy()
    fixed[[i, j]] = True
    out = np.full((GRID_NODES, GRID_NODES, len(theta)), np.nan)
    first = theta.copy()
    first[i], first[j] = vi[ci], vj[cj]
    proj = project_to_loop(mechanism, first[None], fixed=fixed)
    if not proj.closed[0]:
        return ModeGrid(mode.id, (int(i), int(j)), (readonly(vi), readonly(vj)), readonly(out))
    out[ci, cj] = proj.theta[0]
    for direction in (1, -1):  # the sample's row, along joint j
        nodes = np.arange(cj + direction, GRID_NODES if direction > 0 else -1, direction)
        line = drive_joint(mechanism, out[ci, cj], fixed, j, vj[nodes], weights)
        for node, config in zip(nodes, line[1:], strict=False):
            out[ci, node] = config
    row = np.flatnonzero(np.isfinite(out[ci]).all(axis=1))
    for direction in (1, -1):  # every column from that row, along joint i, all at once
        prev = out[ci, row].copy()
        before = prev.copy()
        alive = np.ones(len(row), dtype=bool)
        for k in range(1, GRID_NODES):
            r = ci + direction * k
            if not 0 <= r < GRID_NODES or not alive.any():
                break
            guess = prev + (prev - before)
            guess[:, j] = vj[row]
            guess[:, i] = vi[r]
            guess[:, locked] = theta[locked]
            proj = project_to_loop(mechanism, guess, fixed=np.broadcast_to(fixed, guess.shape))
            y = np.array(proj.theta)
            jump = np.linalg.norm((y - guess) * weights, axis=1)
            good = alive & proj.closed & (jump < _GRID_JUMP)
            out[r, row[good]] = y[good]
            alive &= good
            before, prev = prev, np.where(good[:, None], y, prev)
    return ModeGrid(mode.id, (int(i), int(j)), (readonly(vi), readonly(vj)), readonly(out))
