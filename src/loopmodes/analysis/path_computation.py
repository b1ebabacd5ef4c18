"""Every path of an analysis, computed once: along each mode, through each transition and
each crossing inside a 1-DOF mode, along each QME branch; a path that does not close the
loop is left out, with a note.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from loopmodes.analysis.branch_paths import branch_path, modes_of_branch
from loopmodes.analysis.mode_circuits import trace_modes
from loopmodes.analysis.mode_grids import mode_grid
from loopmodes.analysis.mode_tangents import start_sample
from loopmodes.analysis.mode_tours import tour_path
from loopmodes.analysis.path_metric import joint_distance, joint_weights
from loopmodes.analysis.paths import ConfigurationPath, ModeGrid, Paths, readonly
from loopmodes.analysis.transition_paths import crossing_path, transition_path
from loopmodes.kinematics.forward import loop_residual
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, closure_limit


def compute_paths(
    mechanism: Mechanism,
    modes=None,
    branches=None,
    *,
    deadline: Deadline | None = None,
) -> Paths:
    """Every path of an analysis: along each mode, through each transition, along each
    QME branch.

    Parameters
    ----------
    mechanism : Mechanism
    modes : loopmodes.analysis.result.ModeAnalysis, optional
    branches : loopmodes.families.rrrrs.branches.BranchSet, optional
        The QME branches (RRRRS only).
    deadline : loopmodes.limits.Deadline, optional
        Paths not computed by then are left out, with a note.

    Returns
    -------
    Paths
    """
    deadline = deadline or Deadline.none()
    notes: list[str] = []
    mode_paths: list[ConfigurationPath] = []
    grids: list[ModeGrid] = []
    pictures: dict[int, np.ndarray] = {}
    transition_list: list[ConfigurationPath] = []
    crossing_list: list[ConfigurationPath] = []
    if modes is not None:
        by_id = {m.id: m for m in modes.modes}
        starts = {m.id: start_sample(mechanism, m) for m in modes.modes}
        pictures = {i: readonly(start[0]) for i, start in starts.items() if start is not None}
        mode_paths, grids = _along_modes(mechanism, modes, starts, deadline, notes)
        transition_list = _through_transitions(
            mechanism, modes, by_id, mode_paths, starts, deadline, notes
        )
        crossing_list = _through_crossings(mechanism, modes, by_id, deadline, notes)
    branch_list, branch_modes = _along_branches(mechanism, branches, modes, mode_paths)
    # every configuration shown closes the loop: a path that does not is left out, said
    limit = closure_limit(mechanism.length_scale)
    return Paths(
        modes=_closing(mechanism, mode_paths, limit, notes),
        grids=tuple(_closing_nodes(mechanism, g, limit) for g in grids),
        transitions=_closing(mechanism, transition_list, limit, notes),
        singular=_closing(mechanism, crossing_list, limit, notes),
        branches=_closing(mechanism, branch_list, limit, notes),
        branch_modes=tuple(branch_modes),
        pictures=pictures,
        notes=tuple(notes),
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
    )


def _along_modes(
    mechanism, modes, starts, deadline: Deadline, notes: list[str]
) -> tuple[list[ConfigurationPath], list[ModeGrid]]:
    """The paths along every mode (the 1-DOF modes traced all at once, one path per
    circuit; a tour of each mode of 2+ DOF) and the grid of every 2-DOF mode (one per
    counted circuit, from its configuration, where the first does not reach it); what
    could not be traced is added to ``notes``."""
    curves = [m for m in modes.modes if m.dof == 1 and starts[m.id] is not None]
    traced = trace_modes(mechanism, curves, starts, deadline)
    paths: list[ConfigurationPath] = []
    grids: list[ModeGrid] = []
    for m in modes.modes:
        if starts[m.id] is None:
            notes.append(f"mode {m.id}: no sample configuration to start from")
        elif m.dof == 0:
            notes.append(f"mode {m.id}: an isolated configuration (0 DOF), nothing moves")
        elif m.dof == 1:
            circuits = traced.get(m.id, [])
            if not circuits:
                notes.append(f"mode {m.id}: the continuation could not leave its sample")
            paths += circuits
        elif deadline.expired():
            notes.append(f"mode {m.id}: not traced (time limit)")
        else:
            path = tour_path(mechanism, m, starts[m.id])
            paths.append(path)
            if m.dof == 2:
                mine = [mode_grid(mechanism, m, starts[m.id], path.drive)]
                for circuit in m.circuit_list:  # a grid on every other circuit too
                    theta = np.array(circuit.configuration, dtype=float)
                    if circuit.isolated or not len(theta) or _on_grids(mechanism, mine, theta):
                        continue
                    start = (theta, None, starts[m.id][2])
                    mine.append(mode_grid(mechanism, m, start, path.drive))
                grids += mine
    return paths, grids


_ON_GRID = 0.5
"""Joint units: a configuration this close to a grid's node lies on that grid's sheet."""


def _on_grids(mechanism, grids, theta: np.ndarray) -> bool:
    """True when the configuration lies near a node of one of the grids."""
    weights = joint_weights(mechanism)
    for grid in grids:
        nodes = grid.theta.reshape(-1, grid.theta.shape[-1])
        nodes = nodes[np.isfinite(nodes).all(axis=1)]
        if len(nodes) and joint_distance(nodes - theta, mechanism, weights).min() < _ON_GRID:
            return True
    return False


def _through_transitions(
    mechanism, modes, by_id, mode_paths, starts, deadline: Deadline, notes: list[str]
) -> list[ConfigurationPath]:
    """The path through every transition, from its first mode into its second; why a
    transition could not be passed is added to ``notes``."""
    out = []
    for t in modes.transitions:
        if deadline.expired():
            notes.append(f"transition {t.id}: no path (time limit)")
            continue
        path, why = transition_path(mechanism, t, by_id, mode_paths, starts)
        if path is None:
            notes.append(f"transition {t.id}: {why}")
        else:
            out.append(path)
    return out


def _through_crossings(
    mechanism, modes, by_id, deadline: Deadline, notes: list[str]
) -> list[ConfigurationPath]:
    """The path through every crossing inside a 1-DOF mode, from one branch onto the
    other; why a crossing could not be passed is added to ``notes``."""
    out = []
    for c in modes.singular:
        if c.kind != "crossing" or by_id[c.mode].dof != 1:
            continue
        if deadline.expired():
            notes.append(f"singular configuration {c.id}: no path (time limit)")
            continue
        path, why = crossing_path(mechanism, c, by_id[c.mode])
        if path is None:
            notes.append(f"singular configuration {c.id}: {why}")
        else:
            out.append(path)
    return out


def _along_branches(
    mechanism, branches, modes, mode_paths
) -> tuple[list[ConfigurationPath], list[tuple[int, ...]]]:
    """The path along every QME branch (none without branches), labelled with the modes
    it lies on, and those modes."""
    paths: list[ConfigurationPath] = []
    on_modes: list[tuple[int, ...]] = []
    if branches is None:
        return paths, on_modes
    for k, branch in enumerate(branches.branches, start=1):
        on = modes_of_branch(mechanism, branch.theta, modes, mode_paths) if modes else ()
        on_modes.append(on)
        t1 = np.degrees(branch.theta[[0, -1], 0])
        where = f" (mode {', '.join(map(str, on))})" if on else ""
        label = f"branch {k}{where}: θ1 from {t1[0]:.0f}° to {t1[1]:.0f}°"
        paths.append(branch_path(mechanism, branch, name=f"branch-{k}", label=label))
    return paths, on_modes


def _closing(
    mechanism, items: list[ConfigurationPath], limit: float, notes: list[str]
) -> tuple[ConfigurationPath, ...]:
    """The paths whose every configuration closes the loop to ``limit`` (length units);
    one that does not is left out, with a note."""
    kept = []
    for p in items:
        worst = float(loop_residual(mechanism, p.theta).max())
        if worst <= limit:
            kept.append(p)
        else:
            notes.append(f"{p.name}: left out, residual {worst:.1e} > {limit:.1e}")
    return tuple(kept)


def _closing_nodes(mechanism, grid: ModeGrid, limit: float) -> ModeGrid:
    """The grid with NaN at every node that does not close the loop to ``limit``."""
    bad = grid.closes.copy()
    bad[bad] = loop_residual(mechanism, grid.theta[grid.closes]) > limit
    if not bad.any():
        return grid
    theta = np.array(grid.theta)
    theta[bad] = np.nan
    return replace(grid, theta=readonly(theta))
