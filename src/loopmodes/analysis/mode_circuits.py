"""Paths along 1-DOF modes: each mode is traced both ways from its start sample by
continuation (`loopmodes.analysis.continuation`), all modes at once, and a sample of the
mode on no traced circuit starts another circuit (one path per real circuit).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from loopmodes.analysis.continuation import NEAR, continue_curves
from loopmodes.analysis.joint_text import joint_symbol
from loopmodes.analysis.mode_tangents import tangent_basis
from loopmodes.analysis.path_metric import joint_weights, nearest_configuration
from loopmodes.analysis.paths import ConfigurationPath, Segment, readonly

_MONOTONE_SLACK = 1e-12
"""Joint units: steps backwards up to this still count as monotone."""


def trace_modes(mechanism, curves, starts, deadline) -> dict[int, list[ConfigurationPath]]:
    """Trace every 1-DOF mode both ways from its start sample (all modes at once)."""
    if not curves:
        return {}
    weights = joint_weights(mechanism)
    x0, t0, locked = [], [], []
    for m in curves:
        theta, basis, mask = starts[m.id]
        tangent = basis[:, 0] if basis.shape[1] else np.zeros(len(theta))
        for sign in (1.0, -1.0):
            x0.append(theta)
            t0.append(sign * tangent)
            locked.append(mask)
    traces = continue_curves(
        mechanism, np.array(x0), np.array(t0), np.array(locked), weights, deadline
    )
    out: dict[int, list[ConfigurationPath]] = {}
    for k, m in enumerate(curves):
        (ahead, closed), (back, _) = traces[2 * k], traces[2 * k + 1]
        if closed:
            theta = ahead
        else:
            theta = np.vstack([back[::-1], ahead[1:]])
        if len(theta) < 2:
            continue
        mask = starts[m.id][2]
        path = _mode_path(mechanism, m, theta, closed, mask, weights)
        out[m.id] = [path]
        # samples (and traced branches) of the mode on no traced circuit: another circuit
        others = [np.array(sample.theta) for sample in m.samples]
        others += [np.array(b.points[0]) for b in m.branches if len(b.points)]
        for s in others:
            if all(
                nearest_configuration(p.theta, s, mechanism, weights)[1] > NEAR for p in out[m.id]
            ):
                extra = continue_curves(
                    mechanism,
                    np.array([s, s]),
                    _two_ways(mechanism, s, mask, weights),
                    np.array([mask, mask]),
                    weights,
                    deadline,
                )
                (a, c), (b, _) = extra
                theta = a if c else np.vstack([b[::-1], a[1:]])
                if len(theta) >= 2:
                    circuit = _mode_path(mechanism, m, theta, c, mask, weights)
                    k2 = len(out[m.id]) + 1
                    out[m.id].append(
                        replace(
                            circuit,
                            name=f"mode-{m.id}-circuit-{k2}",
                            title=circuit.title + f" (circuit {k2})",
                        )
                    )
    return out


def _two_ways(mechanism, theta, mask, weights) -> np.ndarray:
    """The unit tangent of a 1-DOF mode at ``theta`` and its opposite, shape (2, n)
    (zero where the mode has no tangent direction there)."""
    basis = tangent_basis(mechanism, theta, mask, weights)
    tangent = basis[:, 0] if basis.shape[1] else np.zeros(len(theta))
    return np.array([tangent, -tangent])


def _mode_path(mechanism, mode, theta, closed, locked, weights) -> ConfigurationPath:
    """The path of a traced 1-DOF mode, with its driving joint and labels."""
    names = mechanism.variable_names
    fixed = tuple(int(i) for i in np.flatnonzero(locked))
    moving = [i for i in range(theta.shape[1]) if i not in fixed]
    drive = max(moving, key=lambda i: np.ptp(theta[:, i]) * weights[i]) if moving else 0
    steps = np.diff(theta[:, drive])
    monotone = bool(np.all(steps >= -_MONOTONE_SLACK) or np.all(steps <= _MONOTONE_SLACK))
    symbol = joint_symbol(names[drive])
    how = f"{symbol} driving" if monotone else f"{symbol} driving (back and forth)"
    label = f"mode {mode.id} (1-DOF): {how}"
    title = (
        f"mode {mode.id}: 1-DOF motion, {'a closed circuit' if closed else 'between range ends'}"
    )
    return ConfigurationPath(
        name=f"mode-{mode.id}",
        title=title,
        theta=readonly(theta),
        segments=(Segment(0, len(theta), "mode", label, mode.id, fixed),),
        closed=closed,
        drive=(int(drive),),
        modes=(mode.id,),
    )
