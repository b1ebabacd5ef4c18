"""Inside each exact 2-DOF mode: its real circuits and the range of every joint.

For each moving joint the critical points on the mode are solved first
(`loopmodes.analysis.surface_fibres`, msolve, two at a time); the first joint with
finitely many gives the circuits (`loopmodes.analysis.surface_circuits`, traced), every
such joint its exact range (`loopmodes.analysis.surface_ranges`). All within the
command's budget and at most `MODE_SECONDS` per mode; what is not done says so.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np

from loopmodes.algebra.evaluate import joint_equations
from loopmodes.algebra.realpoints import WORKERS
from loopmodes.analysis.result import JointLimits, ModeCircuit
from loopmodes.analysis.surface_circuits import surface_circuits
from loopmodes.analysis.surface_fibres import critical_points, moving_joints
from loopmodes.analysis.surface_ranges import surface_range
from loopmodes.kinematics.forward import loop_residual
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism

MODE_SECONDS = 15.0
"""Wall-clock seconds for one 2-DOF mode at most (within the command's budget); what is
not done by then is said to be not computed in time."""


def with_surfaces(
    mechanism: Mechanism,
    values,
    components,
    reals,
    modes,
    mode_of: dict[int, int],
    deadline: Deadline,
) -> tuple[tuple, tuple, list[str]]:
    """The modes with the circuits and joint ranges of each exact 2-DOF mode.

    Parameters
    ----------
    mechanism : Mechanism
    values : tuple of (str, sympy.Expr) or None
        The exact values of the components (``LoopIdeal.values``).
    components : sequence of Component
    reals : dict of int to RealSampling
        Real points of each component.
    modes : tuple of Mode
    mode_of : dict of int to int
        Component index -> mode id.
    deadline : Deadline

    Returns
    -------
    modes : tuple of Mode
    limits : tuple of JointLimits
        The range of each joint decided exactly, per 2-DOF mode.
    notes : list of str
    """
    surfaces = [c for c in components if c.dimension == 2 and c.exact
                and c.route != "numerical" and c.index in mode_of]  # fmt: skip
    if not surfaces or not bool(np.all(mechanism.dh.revolute)):
        return tuple(modes), (), []
    by_id = {m.id: m for m in modes}
    limits: list[JointLimits] = []
    notes: list[str] = []
    for position, c in enumerate(surfaces):
        mode = by_id[mode_of[c.index]]
        share = deadline.share(1.0 / (len(surfaces) - position), at_most=MODE_SECONDS)
        updated, found, said = _one_mode(mechanism, values, c, mode, reals[c.index], share)
        by_id[mode.id] = updated
        limits += found
        notes += said
    return tuple(by_id[m.id] for m in modes), tuple(limits), notes


def _one_mode(mechanism: Mechanism, values, component, mode, real, deadline: Deadline):
    """The mode with its circuits and exact ranges, its JointLimits, and notes."""
    names = mechanism.variable_names
    samples = np.array([s.theta for s in mode.samples] + list(real.points))
    equations = joint_equations(component.generators, component.ring, mechanism.kinds)
    pairs = [(k, j) for k, j in moving_joints(equations, samples[0])
             if names[k] not in mode.locked]  # fmt: skip

    def solve(pair):
        return critical_points(mechanism, values, component, pair[0], deadline)

    with ThreadPoolExecutor(max_workers=WORKERS) as pool:  # msolve runs: one per core
        critical = list(pool.map(solve, pairs))
    notes: list[str] = []
    found_circuits = None
    for (k, j), points in zip(pairs, critical, strict=True):
        if points is not None and not deadline.expired():
            found_circuits = surface_circuits(mechanism, values, component, equations, k, j,
                                              points, samples, deadline)  # fmt: skip
        if found_circuits is not None:
            break
    ranges = dict(mode.ranges)
    limits = []
    for (k, j), points in zip(pairs, critical, strict=True):
        found = None if points is None else surface_range(mechanism, values, component, k, j,
                                                          points, deadline)  # fmt: skip
        if found is None:
            notes.append(f"mode {mode.id}: the range of {names[k]} is traced (its critical "
                         "points or fibres were not decided exactly in time, or not finitely "
                         "many)")  # fmt: skip
            continue
        ranges[names[k]] = found.arcs
        limits.append(JointLimits(
            mode=mode.id, joint=names[k], crank=found.full, positions=found.limits,
            values=tuple(p[k] for p in found.limits), certified=component.certified,
            certificate=found.how if component.certified else "not certified: " + found.how,
        ))  # fmt: skip
    limits.sort(key=lambda lim: names.index(lim.joint))
    if found_circuits is None:
        notes.append(f"mode {mode.id}: real circuits not counted (no joint has finitely many "
                     "critical points found in time whose fibres were joined through every "
                     "critical point)")  # fmt: skip
        return replace(mode, ranges=ranges), limits, notes
    theta = np.array(found_circuits.configurations)
    residuals = loop_residual(mechanism, theta)
    listed = tuple(
        ModeCircuit(index=i + 1, configuration=tuple(float(x) for x in p), residual=float(r),
                    isolated=alone, ranges={})
        for i, (p, r, alone) in enumerate(zip(theta, residuals, found_circuits.isolated,
                                              strict=True))
    )  # fmt: skip
    updated = replace(mode, ranges=ranges, circuits=found_circuits.count, circuits_proof="",
                      circuits_reached=found_circuits.reached, circuit_list=listed,
                      notes=(*mode.notes, found_circuits.how))  # fmt: skip
    return updated, limits, notes
