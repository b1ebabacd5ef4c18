"""The real circuits of the structured route's curve modes, counted by tracing.

The traced branches of theta2(theta1) (`loopmodes.families.rrrrs.branches`: continuous
pieces along which theta1 increases, with their ends) are placed on the curve piece that
holds most of their points (`branch_lines`). A circuit is a connected piece of the
mode's real points, so branches lie on one circuit where one ends on another (at a fold,
where two branches continue each other, at a vanishing angle, or where the mode passes a
transition) and where they pass through one crossing inside the mode (a singular
configuration with two or more branches: the branches of theta2(theta1) run straight
through it). The count is numerical, like the general core's traced count
(`loopmodes.analysis.assembly`): branches are grid samples, joined within `TOUCH`; it is
not proved.
"""

from __future__ import annotations

import numpy as np

from loopmodes.analysis.assembly import polyline_distance
from loopmodes.families.rrrrs.sampling import piece_keys, piece_residual
from loopmodes.kinematics.joint_space import configuration_distance
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import MEMBERSHIP

TOUCH = 1e-3
"""Joint-space distance (radians) within which a run's end lies on another run, or a run
passes through a crossing (the runs' grid has steps of about 4e-3 rad: their chords are
off the curve by far less)."""


def branch_lines(decomposition, branches) -> dict[tuple[int, int], list[np.ndarray]]:
    """Each traced branch, its ends included (a closed one ending on its first point), as a
    line of configurations (shape (m, 4), radians), under the key of the curve piece that
    holds most of its points."""
    curves = [(key, p) for key, p in piece_keys(decomposition) if p.kind == "curve"]
    out: dict[tuple[int, int], list[np.ndarray]] = {key: [] for key, _ in curves}
    if not curves:
        return out
    for branch in branches.branches:
        parts = [branch.theta]
        if branch.start is not None:
            parts.insert(0, branch.start.theta[None, :])
        if branch.stop is not None:
            parts.append(branch.stop.theta[None, :])
        if branch.closed:
            parts.append(branch.theta[:1])  # it goes round: the line closes
        line = np.concatenate(parts)
        held = [np.count_nonzero(piece_residual(decomposition, p, line) <= MEMBERSHIP)
                for _, p in curves]  # fmt: skip
        best = int(np.argmax(held))
        if held[best] * 2 > len(line):
            out[curves[best][0]].append(line)
    return out


def traced_circuits(runs, crossings, mechanism: Mechanism) -> int | None:
    """Number of real circuits of a curve mode from its lines of configurations.

    Parameters
    ----------
    runs : sequence of numpy.ndarray, each shape (m, n)
        Configurations in order along the mode (radians; `branch_lines`).
    crossings : sequence of array_like, each shape (n,)
        The mode's crossings (singular configurations with two or more branches).
    mechanism : Mechanism

    Returns
    -------
    int or None
        0 when no line has two points; None when a line ends on no other line (and is not
        closed): the tracer missed a piece there (e.g. a part of the mode along which
        theta1 hardly moves), so the count is not known.
    """
    revolute = mechanism.dh.revolute
    lines = [_unwrapped(np.asarray(r, dtype=float), revolute) for r in runs if len(r) >= 2]
    group = list(range(len(lines)))

    def root(k: int) -> int:
        while group[k] != k:
            k = group[k]
        return k

    for a, first in enumerate(lines):
        closed = configuration_distance(mechanism, first[0], first[-1]) < TOUCH
        for end in (first[0], first[-1]):
            touched = [b for b, second in enumerate(lines) if b != a
                       and polyline_distance(end[None, :], second, revolute) < TOUCH]  # fmt: skip
            if not touched and not closed:
                return None  # an end on no other branch: the tracer missed a piece
            for b in touched:
                group[root(a)] = root(b)
    for q in crossings:
        point = np.asarray(q, dtype=float)[None, :]
        through = [k for k, line in enumerate(lines)
                   if polyline_distance(point, line, revolute) < TOUCH]  # fmt: skip
        for k in through[1:]:
            group[root(k)] = root(through[0])
    return len({root(k) for k in range(len(lines))})


def _unwrapped(run: np.ndarray, revolute: np.ndarray) -> np.ndarray:
    """A run with its revolute angles made continuous (no jump of 2 pi between
    consecutive points, which would draw a segment across the whole circle)."""
    out = run.copy()
    out[:, revolute] = np.unwrap(run[:, revolute], axis=0)
    return out
