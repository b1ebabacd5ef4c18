"""Inside each exact mode of 2 or more DOF: the range of every joint and, of a 2-DOF
mode, its real circuits.

For each moving joint the critical points on the mode are solved
(`loopmodes.analysis.surface_fibres`, msolve, two at a time); on a 2-DOF mode the first
joint with finitely many whose fibres join up gives the circuits
(`loopmodes.analysis.surface_circuits`, traced); every such joint gets its exact range
(`loopmodes.analysis.surface_ranges`). All within the
command's budget and a processor-time allowance (`allowance`: processor time, so that
a busy machine does not change what is done); what is not done says so.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np

from loopmodes.algebra.evaluate import joint_equations
from loopmodes.algebra.realpoints import WORKERS
from loopmodes.analysis.result import JointLimits, ModeCircuit
from loopmodes.analysis.surface_circuits import surface_circuits
from loopmodes.analysis.surface_fibres import critical_points, joint_order, moving_joints
from loopmodes.analysis.surface_ranges import surface_range
from loopmodes.kinematics.forward import loop_residual
from loopmodes.limits import Deadline, ProcessorAllowance
from loopmodes.model.mechanism import Mechanism

MAX_DIMENSION = 3
"""Modes of up to this many DOF (over Q) get exact joint ranges (and, at 2 DOF, circuits):
measured, a planar 6R's 3-DOF mode 3 s, a planar 7R's 4-DOF mode not in 6 s, a spherical
5R in whole degrees (over a number field) 18-55 s per joint."""
LEAST_SECONDS = 6.0
"""Processor seconds the 2-DOF modes of an analysis get at least (`allowance`)."""


def with_surfaces(
    mechanism: Mechanism,
    values,
    components,
    reals,
    modes,
    mode_of: dict[int, int],
    deadline: Deadline,
    seconds: float,
) -> tuple[tuple, tuple, list[str]]:
    """The modes with the joint ranges of each exact mode of 2 or more DOF, and the
    circuits of each 2-DOF one.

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
        The wall-clock bound (the command's budget).
    seconds : float
        Processor seconds for all those modes together (`allowance`).

    Returns
    -------
    modes : tuple of Mode
    limits : tuple of JointLimits
        The range of each joint decided exactly, per mode.
    notes : list of str
    """
    surfaces = [c for c in components if c.dimension >= 2 and c.exact
                and c.route != "numerical" and c.index in mode_of]  # fmt: skip
    if not surfaces:
        return tuple(modes), (), []
    notes: list[str] = []
    if not bool(np.all(mechanism.dh.revolute)):  # its real points need not be compact
        ids = ", ".join(str(mode_of[c.index]) for c in surfaces)
        notes.append(f"mode(s) {ids}: real circuits and exact joint ranges not computed (for "
                     "all-revolute loops only: with a prismatic joint the real points need "
                     "not be compact)")  # fmt: skip
        return tuple(modes), (), notes
    beyond = [c for c in surfaces if c.dimension > MAX_DIMENSION or not c.ring.is_rational]
    if beyond:
        ids = ", ".join(str(mode_of[c.index]) for c in beyond)
        notes.append(f"mode(s) {ids}: real circuits and exact joint ranges not computed (for "
                     f"modes of 2 to {MAX_DIMENSION} DOF over Q: over a number field, or "
                     "with more DOF, msolve's critical points take minutes on the loops "
                     "measured)")  # fmt: skip
        surfaces = [c for c in surfaces if c not in beyond]
    by_id = {m.id: m for m in modes}
    limits: list[JointLimits] = []
    for c in surfaces:
        mode = by_id[mode_of[c.index]]
        budget = ProcessorAllowance(seconds / len(surfaces), deadline)
        updated, found, said = _one_mode(mechanism, values, c, mode, reals[c.index], budget)
        by_id[mode.id] = updated
        limits += found
        notes += said
    return tuple(by_id[m.id] for m in modes), tuple(limits), notes


def _ranges(mechanism: Mechanism, values, component, mode, order, critical, budget):
    """The exact range of every joint whose critical points are known (`surface_range`),
    over the mode's traced ranges; the JointLimits; the joints left traced."""
    names = mechanism.variable_names
    ranges = dict(mode.ranges)
    limits, traced = [], []
    for k in order:
        found = None
        if critical.get(k) is not None and not budget.expired():
            found = surface_range(mechanism, values, component, k, order, critical[k], budget)
        if found is None:
            traced.append(names[k])
            continue
        ranges[names[k]] = found.arcs
        limits.append(JointLimits(
            mode=mode.id, joint=names[k], crank=found.full, positions=found.limits,
            values=tuple(p[k] for p in found.limits), certified=component.certified,
            certificate=found.how if component.certified else "not certified: " + found.how,
        ))  # fmt: skip
    limits.sort(key=lambda lim: names.index(lim.joint))
    return ranges, limits, traced


def allowance(spent: float) -> float:
    """Processor seconds for the modes of 2 or more DOF of an analysis that has used ``spent``
    processor seconds so far: as much again (the extra analysis at most doubles its
    cost), at least `LEAST_SECONDS`."""
    return max(LEAST_SECONDS, spent)


def _one_mode(mechanism: Mechanism, values, component, mode, real, budget: ProcessorAllowance):
    """The mode with its circuits (2 DOF) and exact ranges, its JointLimits, and notes:
    on a 2-DOF mode the critical points of one joint after another until its fibres give
    the circuits; then those of the other joints (two at a time) for their ranges."""
    names = mechanism.variable_names
    samples = np.array([s.theta for s in mode.samples] + list(real.points))
    equations = joint_equations(component.generators, component.ring, mechanism.kinds)
    order = [k for k in joint_order(equations, samples[0], component.dimension)
             if names[k] not in mode.locked]  # fmt: skip
    critical: dict[int, np.ndarray | None] = {}
    found_circuits = None
    if component.dimension == 2:
        for k, j in moving_joints(equations, samples[0]):
            if budget.expired() or names[k] in mode.locked:
                continue
            critical[k] = critical_points(mechanism, values, component, k, budget)
            if critical[k] is not None:
                found_circuits = surface_circuits(mechanism, values, component, equations, k,
                                                  j, critical[k], samples, budget)  # fmt: skip
            if found_circuits is not None:
                break
    rest = [k for k in order if k not in critical]
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:  # msolve runs: one per core
        solved = list(pool.map(
            lambda k: None if budget.expired()
            else critical_points(mechanism, values, component, k, budget), rest))  # fmt: skip
    critical.update(zip(rest, solved, strict=True))
    ranges, limits, traced = _ranges(mechanism, values, component, mode, order, critical, budget)
    notes = []
    if traced:
        notes.append(f"mode {mode.id}: the range of {', '.join(traced)} is traced (critical "
                     "points or fibres not decided exactly within the processor time of "
                     f"{budget.seconds:.1f} s, or not finitely many)")  # fmt: skip
    if found_circuits is None and component.dimension == 2:
        notes.append(f"mode {mode.id}: real circuits not counted (no joint has finitely many "
                     "critical points, found within the processor time, whose fibres were "
                     "joined through every critical point)")  # fmt: skip
    if found_circuits is None:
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
