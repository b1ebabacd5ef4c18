"""Which joints of a 1-DOF mode turn fully (cranks) and where the others stop.

The limit positions of each joint along a mode (`loopmodes.algebra.joint_limits`: the
twist Jacobian's minors, for any exact route) are found like a meeting
(`loopmodes.algebra.meetings`: msolve lists the real points of a zero-dimensional system
completely). The mode's singular configurations and transitions also solve those
equations; there the local test's branch tangents decide whether the joint stops on a
branch. A joint with no limit position turns fully on every real circuit of the
mode (a crank in the four-bar's sense); one with limit positions rocks on the circuits
through them (the dead-centre positions of a crank-rocker's rocker).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np

from loopmodes.algebra.evaluate import joint_equations
from loopmodes.algebra.joint_limits import limit_equations
from loopmodes.algebra.meetings import Meeting, meeting
from loopmodes.algebra.realpoints import RealSampling
from loopmodes.analysis.local import local_mobility
from loopmodes.analysis.ranges import joint_ranges
from loopmodes.analysis.result import JointLimits, SingularConfiguration
from loopmodes.kinematics.joint_space import configuration_distance, wrap_configuration
from loopmodes.kinematics.tracing import splice_onto
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import SAME_CONFIGURATION

STOPPED = 1e-6
"""A unit branch tangent whose component along a joint is below this (radians per unit
length) stops that joint."""
WORKERS = 2
"""msolve runs at a time."""
SMOOTH = 1e-8
"""Singular values of a component's Jacobian below this (relative) count as zero."""
OWN = 1e-4
"""A local branch lies on the component when its Jacobian maps the unit tangent below this
(relative): the local test's tangents are accurate to about the probing radius squared."""


def joint_limits(
    mechanism: Mechanism,
    values,
    components,
    mode_of: dict[int, int],
    singular: tuple[SingularConfiguration, ...],
    transitions,
    locked: dict[int, tuple[str, ...]],
    deadline: Deadline,
    known: dict[tuple[int, int], Meeting] | None = None,
) -> tuple[tuple[JointLimits, ...], list[str]]:
    """Cranks and limit positions of every joint of every exact 1-DOF mode.

    Parameters
    ----------
    mechanism : Mechanism
    values : tuple of (str, sympy.Expr)
        The exact values of the components (``LoopIdeal.values``).
    components : sequence of Component
    mode_of : dict of int to int
        Component index -> mode id.
    singular : tuple of SingularConfiguration
        The modes' singular configurations (excluded from the limit positions unless a
        branch through them stops the joint).
    transitions : tuple of Transition
        Where modes meet (excluded likewise: the twist Jacobian drops rank there).
    locked : dict of int to tuple of str
        Mode id -> the joints it holds fixed (nothing to say about them).
    deadline : Deadline
    known : dict of (int, int) to Meeting, optional
        (component index, joint) -> its limit positions, already solved
        (`reach_every_circuit`).

    Returns
    -------
    limits : tuple of JointLimits
        One per (mode, moving joint), in mode then joint order.
    notes : list of str
    """
    names = mechanism.variable_names
    out: list[JointLimits] = []
    notes: list[str] = []
    curves = [c for c in components if mode_of.get(c.index) is not None and c.dimension == 1
              and c.exact and c.route != "numerical"]  # fmt: skip
    if not curves:
        return (), notes
    equations_of = limit_equations(mechanism, values=values, expired=deadline.expired)
    if equations_of is None:
        notes.append("cranks and limit positions not computed (time)")
        return (), notes
    for c in curves:
        mode = mode_of[c.index]
        points = [(s.theta, s.tangents) for s in singular if s.mode == mode]
        unreached = [s.theta for s in singular if s.mode == mode and s.kind == "acnode"]
        points += [(t.theta, None) for t in transitions if mode in t.modes]
        tangents = [_mode_tangents(mechanism, c, theta, local) for theta, local in points]
        points = [theta for theta, _ in points]
        moving = [(j, e) for j, e in equations_of.items()
                  if e and names[j - 1] not in locked.get(mode, ())]  # fmt: skip
        solved = _solve_limits(mechanism, c, moving, deadline, known)
        for (joint, _), found in zip(moving, solved, strict=True):
            undecided = _undecided(mode, names[joint - 1], found)
            if undecided is not None:
                notes.append(undecided)
                continue
            limits, excused = _limit_positions(mechanism, found, joint, points, tangents,
                                               unreached)  # fmt: skip
            out.append(_joint_limits(mode, names[joint - 1], joint, limits, c.certified, excused))
    return tuple(out), notes


def _solve_limits(mechanism: Mechanism, component, moving, deadline: Deadline,
                  known: dict[tuple[int, int], Meeting] | None) -> list[Meeting]:  # fmt: skip
    """The limit positions of each moving joint (``moving``: (joint, its limit equations))
    on the component: those ``known`` already, the others solved by msolve, `WORKERS` at
    a time."""

    def solve(item):
        if known and (component.index, item[0]) in known:
            return known[(component.index, item[0])]
        return meeting(component.generators, item[1], component.ring, mechanism,
                       pair=(component.index, component.index), deadline=deadline)  # fmt: skip

    with ThreadPoolExecutor(max_workers=WORKERS) as pool:  # msolve runs: one per core
        return list(pool.map(solve, moving))


def _undecided(mode: int, name: str, found: Meeting) -> str | None:
    """The note when a joint's limit positions are not listed (not decided in time, or
    a set of positive dimension); None when they are."""
    if found.dimension is None:
        return f"mode {mode}: limit positions of {name} not decided (time)"
    if found.dimension > 0:
        return (f"mode {mode}: {name} stops along a set of dimension {found.dimension}; its "
                "limits not listed")  # fmt: skip
    return None


def _limit_positions(mechanism: Mechanism, found: Meeting, joint: int, points, tangents,
                     unreached=()) -> tuple[list[tuple[float, ...]], int]:  # fmt: skip
    """The real limit positions of a joint (1-based), wrapped and sorted by its value,
    and how many were excused: at a singular configuration or transition of the mode
    (``points``, with the mode's branch tangents there, ``tangents``) where every branch
    of the mode passes moving the joint. The mode's acnodes (``unreached``: no motion
    reaches them) are no limit positions."""
    limits, excused = [], 0
    for theta in found.points if found.real is not None else ():
        if any(configuration_distance(mechanism, q, theta) < SAME_CONFIGURATION
               for q in unreached):  # fmt: skip
            continue
        at = [k for k, q in enumerate(points)
              if configuration_distance(mechanism, q, theta) < SAME_CONFIGURATION]  # fmt: skip
        if at and tangents[at[0]] and all(abs(t[joint - 1]) > STOPPED
                                          for t in tangents[at[0]]):  # fmt: skip
            excused += 1  # a singular configuration or transition that every branch
            continue  # of this mode passes moving this joint
        limits.append(tuple(float(x) for x in wrap_configuration(mechanism, theta)))
    limits.sort(key=lambda q: q[joint - 1])
    return limits, excused


def reach_every_circuit(
    mechanism: Mechanism, values, component, real: RealSampling, deadline: Deadline
) -> tuple[RealSampling, dict[tuple[int, int], Meeting]]:
    """Real points of a 1-DOF component completed to one on every compact real circuit.

    The slices of ``real`` hold one joint k at chosen values. On a compact real circuit
    joint k either turns fully (every slice meets the circuit) or takes a largest value
    there, where its velocity along the mode vanishes or the mode is singular: a limit
    position of joint k (`loopmodes.algebra.joint_limits`), all of which msolve lists
    exactly. The slices' points and these together lie on every compact real circuit.

    Parameters
    ----------
    mechanism : Mechanism
        Rigid closure.
    values : tuple of (str, sympy.Expr) or None
        The exact values of the component (``LoopIdeal.values``).
    component : Component
        Exact, of dimension 1.
    real : RealSampling
        Its points found on slices (one input joint).
    deadline : Deadline

    Returns
    -------
    sampling : RealSampling
        ``real`` with the limit positions added, and ``every_circuit`` set, when they were
        found; else ``real`` with the reason in its search text.
    limits : dict of (int, int) to Meeting
        ``{(component index, k): its limit positions}`` (to be reused by `joint_limits`);
        empty if not found.
    """
    (name,) = real.inputs
    joint = mechanism.variable_names.index(name) + 1
    equations = limit_equations(mechanism, values=values, joints=(joint,),
                                expired=deadline.expired)  # fmt: skip
    missing = f"; limit positions of {name} not found (time), so a circuit may be missed"
    if equations is None:
        return replace(real, search=real.search + missing), {}
    found = meeting(component.generators, equations[joint], component.ring, mechanism,
                    pair=(component.index, component.index), deadline=deadline)  # fmt: skip
    if found.dimension is None:
        return replace(real, search=real.search + missing), {}
    if found.dimension > 0:
        why = f"; {name} stops along a set of dimension {found.dimension}: a circuit may be missed"
        return replace(real, search=real.search + why), {}
    points = found.points if found.real is not None else np.zeros((0, mechanism.n_joints))
    residuals = found.real.residuals if found.real is not None else np.zeros(0)
    search = (
        f"{real.search}; with the {len(points)} real limit position(s) of {name} (twist "
        "Jacobian minors with the prime, msolve, exact) a point on every compact real circuit"
    )
    sampling = replace(real, points=np.concatenate([real.points, points]),
                       residuals=np.concatenate([real.residuals, residuals]), search=search,
                       every_circuit=True)  # fmt: skip
    return sampling, {(component.index, joint): found}


def with_limit_positions(mechanism: Mechanism, modes, limits) -> tuple:
    """The modes with every joint's exact limit positions spliced into their traced
    branches, so that the ranges reach the exact limits (traced points stop short of a
    joint's extreme value by up to the tracing step).

    Parameters
    ----------
    mechanism : Mechanism
    modes : tuple of Mode
    limits : tuple of JointLimits

    Returns
    -------
    tuple of Mode
    """
    revolute = mechanism.dh.revolute
    out = []
    for mode in modes:
        positions = [np.asarray(q, dtype=float) for j in limits if j.mode == mode.id
                     for q in j.positions]  # fmt: skip
        branches = list(mode.branches)
        if not positions or not branches:
            out.append(mode)
            continue
        for q in positions:
            splice_onto(branches, q, revolute, 0.1)
        runs = [b.points for b in branches] + [q[None, :] for q in positions]
        ranges = joint_ranges(runs, mechanism.variable_names, revolute, mode.locked)
        out.append(replace(mode, branches=tuple(branches), ranges=ranges))
    return tuple(out)


def _mode_tangents(mechanism: Mechanism, component, theta, local=None) -> list[np.ndarray]:
    """Unit tangents of the mode's own branches through a configuration: where the
    component is smooth, the null direction of its equations' Jacobian; where it is not,
    the local test's branches (``local``: their tangents, when already known) that the
    Jacobian annihilates (others belong to other modes). Empty when neither decides."""
    _, jacobian = joint_equations(component.generators, component.ring, mechanism.kinds)(
        np.asarray(theta, dtype=float)[None]
    )
    jacobian = jacobian[0]
    _, sigma, vt = np.linalg.svd(jacobian)
    scale = max(float(sigma[0]) if len(sigma) else 0.0, 1.0)
    rank = int(np.sum(sigma > SMOOTH * scale))
    if rank == mechanism.n_joints - 1:  # smooth point of the curve: one tangent line
        return [vt[-1]]
    if local:
        tangents = [np.asarray(t, dtype=float) for t in local]
    else:
        branches = local_mobility(mechanism, theta).branches
        tangents = [np.asarray(b.tangent, dtype=float)[0] for b in branches]
    return [t for t in tangents if np.linalg.norm(jacobian @ t) <= OWN * scale]


def _joint_limits(mode: int, name: str, joint: int, limits, certified: bool,
                  excused: int) -> JointLimits:  # fmt: skip
    passed = (
        f"; at {excused} transition(s) or singular configuration(s) of the mode, where the "
        "loop Jacobian drops rank, every branch of the mode moves it (its tangents there "
        "computed numerically)"
        if excused
        else ""
    )
    if limits:
        certificate = (
            f"its velocity along the mode vanishes at exactly these {len(limits)} real "
            f"configuration(s) (msolve, zero-dimensional, listed completely){passed}"
        )
    else:
        certificate = (
            "its velocity along the mode vanishes at no real configuration (msolve, "
            f"zero-dimensional){passed}, so it turns fully on every real circuit"
        )
    proved = certified and not excused
    if not proved:
        certificate = "not certified: " + certificate
    return JointLimits(
        mode=mode,
        joint=name,
        crank=not limits,
        positions=tuple(limits),
        values=tuple(q[joint - 1] for q in limits),
        certified=proved,
        certificate=certificate,
    )
