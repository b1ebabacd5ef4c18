"""Paths through a transition (from one mode into another) and through a crossing inside
a 1-DOF mode (from one branch onto the other): in along one leg, a rest of `HOLD`
configurations at the point, out along the other leg.
"""

from __future__ import annotations

import numpy as np

from loopmodes.analysis.continuation import NEAR, STEP, continue_curves
from loopmodes.analysis.joint_text import joint_value_text
from loopmodes.analysis.mode_tangents import driving_joints, locked_mask, tangent_basis
from loopmodes.analysis.path_metric import arc_length, joint_weights, nearest_configuration
from loopmodes.analysis.paths import HOLD, ConfigurationPath, Segment, readonly
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.limits import Deadline
from loopmodes.tolerance import DIVISOR_FLOOR, closure_limit

APPROACH = 1.2
"""Joint-space length a transition path travels on each mode (at most), joint units."""

_LINE_STEPS = int(np.ceil(APPROACH / STEP))  # steps of a straight leg, `APPROACH` long


def transition_path(mechanism, transition, by_id, mode_paths, starts):
    """In along the first mode of the transition, rest there, out along the second."""
    if len(transition.modes) < 2:
        return None, "fewer than two modes meet there"
    weights = joint_weights(mechanism)
    point = np.array(transition.theta, dtype=float)
    if not loop_residual(mechanism, point) <= closure_limit(mechanism.length_scale):
        return None, "the transition configuration does not close the loop"
    ids = transition.modes[:2]
    legs = []
    for mode_id in ids:
        mode = by_id.get(mode_id)
        if mode is None:
            return None, f"mode {mode_id} is unknown"
        leg = _leg(mechanism, mode, point, mode_paths, starts.get(mode_id), weights)
        if leg is None:
            return None, f"no path along mode {mode_id} reaches it"
        legs.append(leg)
    arrive, theta = _in_rest_out(mechanism, legs[0], legs[1], point)
    names = mechanism.variable_names
    a, b = (by_id[i] for i in ids)
    fixed_a = tuple(int(i) for i in np.flatnonzero(locked_mask(mechanism, a)))
    fixed_b = tuple(int(i) for i in np.flatnonzero(locked_mask(mechanism, b)))
    n_a, n_h = len(arrive), HOLD
    segments = (
        Segment(
            0,
            n_a,
            "mode",
            f"along mode {a.id} ({a.dof}-DOF) into transition {transition.id}",
            a.id,
            fixed_a,
        ),
        Segment(
            n_a,
            n_a + n_h,
            "hold",
            f"transition {transition.id}: modes {', '.join(map(str, transition.modes))} meet",
        ),
        Segment(
            n_a + n_h, len(theta), "mode", f"out along mode {b.id} ({b.dof}-DOF)", b.id, fixed_b
        ),
    )
    deg = ", ".join(joint_value_text(names[k], v) for k, v in enumerate(point))
    return (
        ConfigurationPath(
            name=f"transition-{transition.id}",
            title=f"transition {transition.id} ({deg}): from mode {a.id} into mode {b.id}",
            theta=readonly(theta),
            segments=segments,
            closed=False,
            modes=(a.id, b.id),
            transitions=(transition.id,),
            transition=readonly(arrive[-1]),
        ),
        "",
    )


def crossing_path(mechanism, crossing, mode):
    """In along one branch of a 1-DOF mode into a crossing, rest, out along another."""
    weights = joint_weights(mechanism)
    point = np.array(crossing.theta, dtype=float)
    if len(crossing.tangents) < 2:
        return None, "the local test does not separate two branches there"
    locked = locked_mask(mechanism, mode)
    legs = []
    for tangent in crossing.tangents[:2]:
        direction = np.asarray(tangent, dtype=float) * weights
        direction[locked] = 0.0
        direction /= max(float(np.linalg.norm(direction)), DIVISOR_FLOOR)
        ((trace, _),) = continue_curves(
            mechanism, point[None], direction[None], locked[None], weights, Deadline.none()
        )
        if len(trace) < 3:
            return None, "the continuation could not leave the crossing"
        legs.append(_cut(trace[::-1], weights))
    arrive, theta = _in_rest_out(mechanism, legs[0], legs[1], point)
    fixed = tuple(int(i) for i in np.flatnonzero(locked))
    n_a = len(arrive)
    label = f"s{crossing.id}"
    segments = (
        Segment(
            0,
            n_a,
            "mode",
            f"along one branch of mode {mode.id} into crossing {label}",
            mode.id,
            fixed,
        ),
        Segment(n_a, n_a + HOLD, "hold", f"crossing {label}: two branches of mode {mode.id} meet"),
        Segment(
            n_a + HOLD,
            len(theta),
            "mode",
            f"out along the other branch of mode {mode.id}",
            mode.id,
            fixed,
        ),
    )
    names = mechanism.variable_names
    deg = ", ".join(joint_value_text(names[k], v) for k, v in enumerate(point))
    return (
        ConfigurationPath(
            name=f"singular-{crossing.id}",
            title=f"crossing {label} of mode {mode.id} ({deg}): switching branch",
            theta=readonly(theta),
            segments=segments,
            closed=False,
            modes=(mode.id,),
            transition=readonly(arrive[-1]),
        ),
        "",
    )


def _in_rest_out(mechanism, first, second, point):
    """One path from two legs that each arrive at ``point`` (last row): in along the
    first, `HOLD` rows at the point, out along the second reversed. Returns the arriving
    part (its last row exactly ``point``) and the whole path, shape (N, n)."""
    arrive = _continue_from(first, point, mechanism)
    leave = _continue_from(second[::-1], arrive[-1], mechanism, first=True)
    hold = np.repeat(arrive[-1:], HOLD, axis=0)
    return arrive, np.vstack([arrive, hold, leave[1:]])


def _leg(mechanism, mode, point, mode_paths, start, weights):
    """Configurations along a mode arriving at ``point`` (last row), about `APPROACH`
    long; None where none reaches it."""
    if mode.dof == 1:
        return _leg_along_curve(mechanism, mode, point, mode_paths, weights)
    if start is None or mode.dof < 1:
        return None
    return _leg_over_driving_joints(mechanism, mode, point, start, weights)


def _leg_along_curve(mechanism, mode, point, mode_paths, weights):
    """The leg along a 1-DOF mode: the stretch of its traced circuit that arrives at
    ``point`` or, where the point lies on no traced circuit, a trace of the mode from the
    point itself."""
    for path in (p for p in mode_paths if p.modes == (mode.id,)):
        k, gap = nearest_configuration(path.theta, point, mechanism, weights)
        if gap > NEAR:
            continue
        return _before(path, k, weights)
    # not on a traced circuit: trace the mode from the transition itself
    locked = locked_mask(mechanism, mode)
    basis = tangent_basis(mechanism, point, locked, weights)
    if basis.shape[1] != 1:
        return None
    ((trace, _),) = continue_curves(
        mechanism, point[None], basis[:, :1].T, locked[None], weights, Deadline.none()
    )
    if len(trace) < 3:
        return None
    return _cut(trace[::-1], weights)


def _leg_over_driving_joints(mechanism, mode, point, start, weights):
    """The leg along a mode of 2+ DOF: a straight line from ``point`` over the mode's
    first two driving joints (at its start sample), in the first of the four diagonal
    directions that stays on the loop for half of `APPROACH` at least; reversed, so that
    it arrives at the point."""
    theta, _, locked = start
    drive = driving_joints(tangent_basis(mechanism, theta, locked, weights), mode.dof, locked)
    fixed = locked.copy()
    fixed[list(drive)] = True
    for signs in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        direction = np.zeros(len(point))
        for s, j in zip(signs, drive[:2], strict=False):
            direction[j] = s / weights[j]
        direction /= np.linalg.norm(direction * weights)
        line = _straight_line(mechanism, point, direction, fixed, weights)
        if len(line) > _LINE_STEPS // 2:
            return np.array(line[::-1])
    return None


def _straight_line(mechanism, point, direction, fixed, weights) -> list[np.ndarray]:
    """Configurations from ``point`` in steps of `STEP` along ``direction`` (a unit vector
    in weighted coordinates), up to `APPROACH` long: the fixed joints set on the line, the
    others projected onto the loop (secant predictor); stops before the first step that
    does not close or jumps. Starts with ``point``."""
    line = [point.copy()]
    for k in range(1, _LINE_STEPS + 1):
        guess = line[-1] + STEP * direction
        if len(line) > 1:
            guess = line[-1] + (line[-1] - line[-2])
        guess[fixed] = (point + k * STEP * direction)[fixed]
        proj = project_to_loop(mechanism, guess[None], fixed=fixed)
        if not proj.closed[0] or np.linalg.norm((proj.theta[0] - guess) * weights) > 3 * STEP:
            break
        line.append(np.array(proj.theta[0]))
    return line


def _before(path: ConfigurationPath, k: int, weights) -> np.ndarray:
    """The stretch of a path that arrives at its configuration k, at most `APPROACH` long
    (going round a closed path; from the other side near the start of an open one)."""
    theta = path.theta
    if path.closed:
        period = theta[-1] - theta[0]
        extended = np.vstack([theta[:-1] - period, theta])
        k += len(theta) - 1
        return _cut(extended[: k + 1], weights)
    arc = arc_length(theta[: k + 1], weights)
    if arc[-1] >= 0.5 * APPROACH or k == len(theta) - 1:
        return _cut(theta[: k + 1], weights)
    return _cut(theta[k:][::-1], weights)


def _cut(theta: np.ndarray, weights) -> np.ndarray:
    """The last stretch of at most `APPROACH` of a sequence of configurations."""
    arc = arc_length(theta[::-1], weights)
    count = int(np.searchsorted(arc, APPROACH, side="right"))
    return theta[len(theta) - max(count, 2) :]


def _continue_from(
    theta: np.ndarray, point: np.ndarray, mechanism, first: bool = False
) -> np.ndarray:
    """Shift a leg by whole turns so that its end (or its first row) meets ``point``,
    and make that row exactly ``point``."""
    theta = np.array(theta, dtype=float)
    row = 0 if first else -1
    gap = point - theta[row]
    revolute = mechanism.dh.revolute
    turns = np.zeros(len(point))
    turns[revolute] = 2 * np.pi * np.round(gap[revolute] / (2 * np.pi))
    theta += turns
    theta[row] = point
    return theta
