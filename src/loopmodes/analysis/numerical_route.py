"""The numerical route: configurations of a loop found by Newton projection from random
starts (`numerical_closure_search`), grouped by component when no exact engine answered
(`numerical_route`), and real points of components from such searches."""

from __future__ import annotations

import numpy as np

from loopmodes.algebra.msolve import MsolveError, independent_set, ring_system
from loopmodes.algebra.polynomials import (
    variable_point,
)
from loopmodes.algebra.realpoints import (
    RealSampling,
)
from loopmodes.analysis.assembly import (
    distances,
    spread_samples,
)
from loopmodes.analysis.components import Component
from loopmodes.analysis.engines import (
    Components,
)
from loopmodes.analysis.local import local_mobilities
from loopmodes.analysis.separation import group_by_orbits
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import first_order_dof
from loopmodes.kinematics.joint_space import wrap_angle as wrap
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.limits import Deadline, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import MEMBERSHIP

NUMERIC_STARTS = 400
"""Random starts of a numerical search of the configuration space."""

_SAME_START = 1e-5
"""Chordal distance at most which two projected random starts found the same configuration."""


_SNAP = 1e-3
"""Radians: an angle this close to a multiple of the step is snapped onto it."""


def numerical_route(
    mechanism: Mechanism, ideal, deadline: Deadline, seed: int = 0
) -> Components | None:
    """The last route, when no engine answered: modes from configurations found
    numerically, grouped by component.

    Taken only when the dimension d >= 1 of the configuration set is known (msolve,
    modulo a prime) and some configuration found by projecting random starts onto the
    loop has first-order DOF d: there the loop moves with d DOF (a point of a
    d-dimensional component where the Jacobian has its smallest rank). The real points of
    a few fibres are grouped by the component they lie on (Galois orbits, linked by
    tracing: `loopmodes.analysis.separation`), one mode per group; modes are then traced
    like any other's and verified by forward kinematics. If no fibre can be solved, every
    configuration found is one set.

    Parameters
    ----------
    mechanism : Mechanism
    ideal : LoopIdeal or None
    deadline : Deadline
    seed : int

    Returns
    -------
    Components or None
        One component per group (route ``"numerical"``, not certified) with its real
        points.
    """
    if ideal is None or deadline.expired():
        return None
    try:
        independent = independent_set(
            ring_system(ideal.generators, ideal.ring),
            timeout=max(1.0, deadline.share(0.25).remaining()),
        )
    except (MsolveError, TimeLimitExceeded):
        return None
    if not independent:
        return None
    dimension = len(independent)
    closed, _ = numerical_closure_search(mechanism, seed=seed)
    if not len(closed):
        return None
    found = len(closed)
    dofs = first_order_dof(mechanism, closed)
    smooth = int((dofs == dimension).sum())
    if not smooth:
        return None
    # a point of a d-dimensional component has first-order DOF >= d: the others lie on
    # components of lower dimension only (e.g. isolated assemblies) and are left out
    closed = closed[dofs >= dimension]
    seen = (
        f"numerical route (not certified): the configuration set has dimension {dimension} "
        f"(msolve modulo a prime); {found} configuration(s) found by projecting "
        f"{NUMERIC_STARTS} random starts onto the loop, {smooth} of them with first-order "
        f"DOF {dimension} (the loop moves there); those of lower first-order DOF left out"
    )
    moving = closed[dofs[dofs >= dimension] == dimension]
    grouping = group_by_orbits(mechanism, ideal, independent, deadline=deadline.share(0.6),
                               seed=seed, extra=moving)  # fmt: skip
    if grouping is not None and grouping.groups:
        groups = list(grouping.groups)
        how = grouping.describe()
        certificate = (
            "not certified: the real configurations of one group of Galois orbits on fibres "
            "(one component by Hilbert's irreducibility theorem, probabilistic), traced; its "
            "own equations are not known (the loop equations are shown)"
            + (
                "; it was not compared with every other group, so some groups may be one mode"
                if grouping.uncompared
                else ""
            )
        )
        search = f"real points of fibres ({how})"
    else:
        groups = [closed]
        how = "every configuration found numerically, as one set (no fibre was solved)"
        certificate = (
            "not certified: configurations found numerically where the loop moves with "
            f"{dimension} DOF, traced; how many components they lie on and their equations "
            "are not known"
        )
        search = (f"{len(closed)} configuration(s) of a numerical search "
                  f"({NUMERIC_STARTS} random starts projected onto the loop)")  # fmt: skip
    components, reals = [], {}
    for k, points in enumerate(groups, start=1):
        components.append(Component(
            index=k, dimension=dimension, generators=ideal.generators, ring=ideal.ring,
            degree=None, route="numerical", certified=False,
            notes=(seen, how, "the mode is written by the loop equations"),
            certificate=certificate))  # fmt: skip
        reals[k] = RealSampling(points=points, residuals=loop_residual(mechanism, points),
                                inputs=(), slices=grouping.fibres if grouping else 0,
                                complete=False, search=search)  # fmt: skip
    return Components("numerical", tuple(components), (seen, how), False,
                      ideal.ring.field_text(), reals)  # fmt: skip


def numerical_closure_search(
    mechanism: Mechanism, *, starts: int = NUMERIC_STARTS, seed: int = 0
) -> tuple[np.ndarray, float]:
    """Project random configurations onto the loop (minimum-norm Gauss-Newton).

    Returns
    -------
    closed : numpy.ndarray, shape (K, n)
        The distinct configurations reached that close the loop.
    smallest : float
        The smallest loop residual reached, length units.
    """
    closed, _, smallest = closure_search(mechanism, starts, seed)
    return closed, smallest


def closure_search(mechanism: Mechanism, starts: int, seed: int):
    """`numerical_closure_search` with the number of starts that reached each point (an
    isolated configuration attracts several; points of a curve are reached once each)."""
    rng = np.random.default_rng(seed)
    n = mechanism.n_joints
    theta = rng.uniform(-np.pi, np.pi, size=(starts, n))
    prismatic = ~mechanism.dh.revolute
    scale = 2 * mechanism.length_scale
    theta[:, prismatic] = rng.normal(scale=scale, size=(starts, int(prismatic.sum())))
    projected = project_to_loop(mechanism, theta, iterations=80)
    closed = np.array(projected.theta[projected.closed])
    closed[:, ~prismatic] = wrap(closed[:, ~prismatic])
    closed = np.array([snap_angles(mechanism, row) for row in closed]).reshape(-1, n)
    distinct: list[np.ndarray] = []
    hits: list[int] = []
    for row in closed:
        if distinct:
            gap = distances(mechanism, np.array(distinct), row[None])[:, 0]
            k = int(np.argmin(gap))
            if gap[k] <= _SAME_START:
                hits[k] += 1
                continue
        distinct.append(row)
        hits.append(1)
    out = np.array(distinct).reshape(len(distinct), n)
    return out, np.array(hits, dtype=int), float(projected.residual.min())


def snap_angles(mechanism: Mechanism, theta: np.ndarray, step: float = np.pi / 12) -> np.ndarray:
    """The configuration with every angle within 1e-3 rad of a multiple of ``step``
    moved onto it, if that closes the loop at least as well (a numerical point at a
    singular configuration is only accurate to about the square root of the residual)."""
    revolute = mechanism.dh.revolute
    candidate = theta.copy()
    nearest = np.round(theta / step) * step
    close = revolute & (np.abs(theta - nearest) < _SNAP)
    candidate[close] = nearest[close]
    if loop_residual(mechanism, candidate) <= loop_residual(mechanism, theta):
        return wrap(candidate) * revolute + candidate * ~revolute
    return theta


RIGID_FIRST = 4
"""Configurations tested first when deciding whether all of a set are rigid: one that
moves decides it (the local test costs about 0.1 s per configuration)."""


def _all_rigid(mechanism: Mechanism, points: np.ndarray) -> bool:
    """True when the local test finds every configuration rigid (local DOF 0); a few
    spread ones first, the rest only when those are all rigid."""
    first = spread_samples(mechanism, points, np.zeros((0, points.shape[1])), RIGID_FIRST)
    if any(m.local_dof > 0 for m in local_mobilities(mechanism, np.array(first), starts=32)):
        return False
    return all(m.local_dof == 0 for m in local_mobilities(mechanism, points, starts=32))


def numeric_real_points(mechanism: Mechanism, components, reals, numeric: np.ndarray) -> list[str]:
    """Give components on which the exact slices found no real point the configurations
    of the numerical search that lie on them: real points off the generic slices (e.g. a
    real isolated point of a complex curve). Returns notes."""
    notes: list[str] = []
    empty = [c for c in components if c.exact and reals.get(c.index) is not None
             and not reals[c.index].count and c.dimension > 0]  # fmt: skip
    if not empty or not len(numeric):
        return notes
    point = variable_point(mechanism.kinds, numeric)
    for c in empty:
        residual = np.max([p.normalized(point) for p in c.numeric], axis=0)
        on = numeric[residual < MEMBERSHIP]
        if not len(on):
            continue
        rigid = _all_rigid(mechanism, on)
        before = reals[c.index]
        reals[c.index] = RealSampling(
            points=on,
            residuals=loop_residual(mechanism, on),
            inputs=before.inputs,
            slices=before.slices,
            complete=False,
            search=(
                f"{before.search}; {len(on)} real configuration(s) on it found by a numerical "
                f"search ({NUMERIC_STARTS} random starts projected onto the loop), off every "
                "generic slice: its real points form a set of lower dimension"
                + (" (isolated: the local test finds each rigid)" if rigid else "")
            ),
            isolated=rigid,
        )
        notes.append(
            f"component {c.index} (dimension {c.dimension}) has real points only off the "
            "generic slices (numerical search)"
        )
    return notes
