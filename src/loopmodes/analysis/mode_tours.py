"""Paths along modes of 2 or more DOF: the mode's driving joints (the free joints that
parametrise it best at its start sample) are turned in turn, the others fixed, each
through its range (a whole turn where free) and back.
"""

from __future__ import annotations

import numpy as np

from loopmodes.analysis.continuation import STEP
from loopmodes.analysis.joint_text import joint_symbol
from loopmodes.analysis.mode_tangents import driving_joints
from loopmodes.analysis.path_metric import joint_weights
from loopmodes.analysis.paths import ConfigurationPath, Segment, readonly
from loopmodes.kinematics.joint_space import wrap_angle
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.tolerance import SAME_ANGLE, WHOLE_CIRCLE_SWEEP

_BACK_AT_START = 1e-6
"""Weighted joint units: a tour ending this close to its start is closed."""


def tour_path(mechanism, mode, start) -> ConfigurationPath:
    """The tour path of a mode of 2+ DOF: each driving joint turned in turn.

    Parameters
    ----------
    mechanism : Mechanism
    mode : loopmodes.analysis.result.Mode
    start : tuple
        The mode's start sample (`loopmodes.analysis.mode_tangents.start_sample`).
    """
    theta, basis, locked = start
    weights = joint_weights(mechanism)
    drive = driving_joints(basis, mode.dof, locked)
    names = mechanism.variable_names
    pieces, segments, at = [], [], 0
    fixed = tuple(int(i) for i in np.flatnonzero(locked))
    current = theta.copy()
    for j in drive:
        span = sweep_span(mechanism, mode, j, theta[j])
        line = _tour_line(mechanism, current, locked, drive, j, span, weights)
        others = ", ".join(joint_symbol(names[i]) for i in drive if i != j)
        label = f"mode {mode.id} ({mode.dof}-DOF): {joint_symbol(names[j])} turning, {others} fixed"
        piece = line if not pieces else line[1:]
        pieces.append(piece)
        segments.append(
            Segment(at, at + len(piece), "mode", label, mode.id, tuple(sorted({*fixed, *drive})))
        )
        at += len(piece)
        current = line[-1]
    path_theta = np.vstack(pieces)
    back = path_theta[0] - path_theta[-1]
    back[mechanism.dh.revolute] = wrap_angle(back[mechanism.dh.revolute])
    closed = bool(np.linalg.norm(back * weights) < _BACK_AT_START)
    free = ", ".join(joint_symbol(names[i]) for i in drive)
    return ConfigurationPath(
        name=f"mode-{mode.id}",
        title=f"mode {mode.id}: {mode.dof}-DOF motion, driven by {free}",
        theta=readonly(path_theta),
        segments=tuple(segments),
        closed=closed,
        drive=tuple(int(i) for i in drive),
        modes=(mode.id,),
    )


def sweep_span(mechanism, mode, j: int, value: float) -> tuple[float, float]:
    """The interval of joint j around ``value`` to sweep (a whole turn where free)."""
    name = mechanism.variable_names[j]
    arcs = mode.ranges.get(name, ())
    revolute = bool(mechanism.dh.revolute[j])
    for lo, hi in arcs:
        if revolute and hi - lo >= 2 * np.pi - WHOLE_CIRCLE_SWEEP:
            return value - np.pi, value + np.pi
        shift = 2 * np.pi * np.round((value - 0.5 * (lo + hi)) / (2 * np.pi)) if revolute else 0.0
        if lo + shift - SAME_ANGLE <= value <= hi + shift + SAME_ANGLE:
            return lo + shift, hi + shift
    if revolute:
        return value - np.pi, value + np.pi
    return value - mechanism.length_scale, value + mechanism.length_scale


def _tour_line(mechanism, start, locked, drive, j, span, weights) -> np.ndarray:
    """Turn joint j from ``start`` through its span and back to its start value (a whole
    turn where the span is the circle), the other driving joints fixed."""
    lo, hi = span
    value = start[j]
    fixed = locked.copy()
    fixed[list(drive)] = True
    step = STEP / weights[j]
    if bool(mechanism.dh.revolute[j]) and hi - lo >= 2 * np.pi - WHOLE_CIRCLE_SWEEP:
        targets = value + np.linspace(0.0, 2 * np.pi, int(np.ceil(2 * np.pi / step)) + 1)
        line = drive_joint(mechanism, start, fixed, j, targets[1:], weights)
        if len(line) == len(targets):
            return line
        up = line
    else:
        up = drive_joint(mechanism, start, fixed, j, np.arange(value + step, hi, step), weights)
    down = drive_joint(mechanism, start, fixed, j, np.arange(value - step, lo, -step), weights)
    return np.vstack([up, up[::-1][1:], down[1:], down[::-1][1:]])


def drive_joint(mechanism, start, fixed, j, targets, weights) -> np.ndarray:
    """Set joint j to each target in turn, the fixed joints held, the others projected
    (secant predictor); stops before the first step that does not close or jumps.

    Returns
    -------
    numpy.ndarray, shape (M, n)
        ``start`` and the configurations reached.
    """
    out = [np.asarray(start, dtype=float)]
    for value in targets:
        guess = out[-1].copy()
        if len(out) > 1:
            guess += out[-1] - out[-2]
        guess[fixed] = start[fixed]
        guess[j] = value
        proj = project_to_loop(mechanism, guess[None], fixed=fixed)
        y = np.array(proj.theta[0])
        if not proj.closed[0] or np.linalg.norm((y - guess) * weights) > 3 * STEP:
            break
        out.append(y)
    return np.array(out)
