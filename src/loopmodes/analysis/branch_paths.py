"""Paths along the QME branches of an RRRRS: each branch evenly resampled in joint-space
length and projected onto the loop, and the modes each branch lies on.
"""

from __future__ import annotations

import numpy as np

from loopmodes.analysis.continuation import NEAR
from loopmodes.analysis.path_metric import (
    arc_length,
    interpolate_along,
    joint_weights,
    nearest_configuration,
)
from loopmodes.analysis.paths import ConfigurationPath, Segment, readonly
from loopmodes.kinematics.joint_space import wrap_angle
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.model.mechanism import Mechanism

BRANCH_SAMPLES = 240
"""Configurations of each QME branch path."""

_ON_LOCKED = 1e-6
"""Radians: a pick this close to each locked value of a mode lies on the mode."""


def branch_path(
    mechanism: Mechanism,
    branch,
    frames: int = BRANCH_SAMPLES,
    *,
    name: str = "branch",
    label: str | None = None,
) -> ConfigurationPath:
    """Configurations along a QME branch, evenly spaced in joint-space length.

    Parameters
    ----------
    mechanism : Mechanism
    branch : loopmodes.families.rrrrs.branches.Branch
    frames : int
        Number of configurations.
    name : str
    label : str, optional
        Segment label; default: the branch's theta_1 range.

    Returns
    -------
    ConfigurationPath
    """
    weights = joint_weights(mechanism)
    theta = _continuous(branch.theta)
    s = arc_length(theta, weights)
    guess, drive = interpolate_along(theta, s, np.linspace(0.0, s[-1], frames), weights)
    fixed = np.zeros(guess.shape, dtype=bool)
    fixed[np.arange(frames), drive] = True
    proj = project_to_loop(mechanism, guess, fixed=fixed)
    out = np.array(proj.theta)
    bad = np.flatnonzero(~proj.closed)
    if len(bad):
        out[bad] = theta[
            np.argmin(np.abs(s[None, :] - np.linspace(0.0, s[-1], frames)[bad, None]), axis=1)
        ]
    t1 = np.degrees(branch.theta[[0, -1], 0])
    label = label or f"1-DOF branch, θ1 from {t1[0]:.0f}° to {t1[1]:.0f}°"
    return ConfigurationPath(
        name=name,
        title=label,
        theta=readonly(out),
        segments=(Segment(0, frames, "branch", label),),
        closed=bool(branch.closed),
    )


def modes_of_branch(mechanism, theta, modes, mode_paths) -> tuple[int, ...]:
    """The modes a branch lies on: its locked joints agree with the mode's values and its
    configurations lie on the mode's traced circuit (1-DOF modes)."""
    weights = joint_weights(mechanism)
    picks = theta[np.linspace(0, len(theta) - 1, 5).round().astype(int)]
    found = []
    names = mechanism.variable_names
    for m in modes.modes:
        locked = [(names.index(k), v) for k, v in m.locked.items() if k in names]
        on = True
        for point in picks:
            if any(abs(wrap_angle(point[i] - v)) > _ON_LOCKED for i, v in locked):
                on = False
                break
            if m.dof == 1:
                circuits = [p for p in mode_paths if p.modes == (m.id,)]
                if (
                    not circuits
                    or min(
                        nearest_configuration(p.theta, point, mechanism, weights)[1]
                        for p in circuits
                    )
                    > NEAR
                ):
                    on = False
                    break
        if on:
            found.append(m.id)
    return tuple(found)


def _continuous(theta: np.ndarray) -> np.ndarray:
    """Unwrap the columns of a sample sequence."""
    return np.unwrap(np.array(theta, dtype=float), axis=0)
