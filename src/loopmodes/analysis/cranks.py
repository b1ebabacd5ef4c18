"""Which joints of a 1-DOF mode turn fully (cranks) and where the others stop.

The limit positions of each joint along a mode (`loopmodes.algebra.joint_limits`) are
found like a meeting (`loopmodes.algebra.meetings`: msolve lists the real points of a
zero-dimensional system completely). The singular configurations of the mode also solve
those equations; there the local test's branch tangents decide whether the joint stops
on a branch. A joint with no limit position turns fully on every real circuit of the
mode (a crank in the four-bar's sense); one with limit positions rocks on the circuits
through them (the dead-centre positions of a crank-rocker's rocker).
"""

from __future__ import annotations

import numpy as np

from loopmodes.algebra.meetings import meeting
from loopmodes.analysis.local import local_mobility
from loopmodes.analysis.result import JointLimits, SingularConfiguration
from loopmodes.kinematics.joint_space import configuration_distance, wrap_configuration
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism

STOPPED = 1e-6
"""A unit branch tangent whose component along a joint is below this (radians per unit
length) stops that joint."""


def joint_limits(
    mechanism: Mechanism,
    components,
    mode_of: dict[int, int],
    singular: tuple[SingularConfiguration, ...],
    deadline: Deadline,
) -> tuple[tuple[JointLimits, ...], list[str]]:
    """Cranks and limit positions of every joint of every 1-DOF mode whose route gives
    their equations.

    Parameters
    ----------
    mechanism : Mechanism
    components : sequence of Component
    mode_of : dict of int to int
        Component index -> mode id.
    singular : tuple of SingularConfiguration
        The modes' singular configurations (excluded from the limit positions unless a
        branch through them stops the joint).
    deadline : Deadline

    Returns
    -------
    limits : tuple of JointLimits
        One per (mode, moving joint), in mode then joint order.
    notes : list of str
    """
    names = mechanism.variable_names
    out: list[JointLimits] = []
    notes: list[str] = []
    tangents: dict[int, list[np.ndarray]] = {}
    for c in components:
        mode = mode_of.get(c.index)
        if mode is None or c.dimension != 1 or not c.limit_equations:
            continue
        points = [s for s in singular if s.mode == mode]
        for s in points:
            if s.id not in tangents:
                branches = local_mobility(mechanism, s.theta).branches
                tangents[s.id] = [np.asarray(b.tangent, dtype=float)[0] for b in branches]
        for joint, equations in c.limit_equations:
            if not equations:
                continue  # the joint does not move along the mode
            found = meeting(c.generators, equations, c.ring, mechanism,
                            pair=(c.index, c.index), deadline=deadline)  # fmt: skip
            if found.dimension is None:
                notes.append(f"mode {mode}: limit positions of {names[joint - 1]} not "
                             "decided (time)")  # fmt: skip
                continue
            if found.dimension > 0:
                notes.append(f"mode {mode}: {names[joint - 1]} stops along a set of dimension "
                             f"{found.dimension}; its limits not listed")  # fmt: skip
                continue
            limits, excused = [], 0
            for theta in found.points if found.real is not None else ():
                at = [s for s in points if configuration_distance(mechanism, s.theta, theta) < 1e-6]
                if at and all(abs(t[joint - 1]) > STOPPED for t in tangents[at[0].id]):
                    excused += 1  # a singular configuration every branch passes moving it
                    continue
                limits.append(tuple(float(x) for x in wrap_configuration(mechanism, theta)))
            limits.sort(key=lambda q: q[joint - 1])
            out.append(_joint_limits(mode, names[joint - 1], joint, limits, c.certified, excused))
    return tuple(out), notes


def _joint_limits(mode: int, name: str, joint: int, limits, certified: bool,
                  excused: int) -> JointLimits:  # fmt: skip
    passed = (
        f"; at {excused} singular configuration(s) of the mode every branch moves it (by the "
        "local test, numerical)"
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
