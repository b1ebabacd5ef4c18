"""The exact range of a joint on a mode of 2 or more DOF: full turn or limit values.

The range of a revolute joint on the compact real points M_R of such a component is a
union of closed arcs whose ends are critical values of the joint (an extreme value is
taken at a critical point). Over each open arc between consecutive critical values the
fibres are all empty or all not (`loopmodes.analysis.surface_fibres`: Ehresmann), so one
fibre, at an exact level inside the arc, decides the whole arc: whether it has a real
point is decided exactly (`loopmodes.analysis.surface_fibres.has_real_point`, msolve).
The range is then the closure of the arcs with points, with every critical value (a
critical point is a real point of M_R). The joint turns fully when no arc is empty;
where one is, the critical points at its ends are the joint's limit configurations.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from loopmodes.algebra.realpoints import WORKERS
from loopmodes.analysis.ranges import arc_union
from loopmodes.analysis.surface_fibres import (
    SAME_LEVEL,
    critical_levels,
    has_real_point,
    held_at,
    middle_levels,
)
from loopmodes.kinematics.joint_space import wrap_configuration
from loopmodes.limits import ProcessorAllowance
from loopmodes.model.mechanism import Mechanism


@dataclass(frozen=True)
class SurfaceRange:
    """The range of one joint on a mode of 2 or more DOF, exactly.

    Attributes
    ----------
    joint : int
        0-based.
    arcs : tuple of (float, float)
        Sorted arcs [lo, hi] (radians; `loopmodes.analysis.ranges` conventions), ``((-pi,
        pi),)`` for the whole circle.
    full : bool
        True when the joint takes every value on the mode.
    limits : tuple of tuple of float
        The critical points at the ends of the range (limit configurations, radians).
    how : str
        The certificate.
    """

    joint: int
    arcs: tuple[tuple[float, float], ...]
    full: bool
    limits: tuple[tuple[float, ...], ...]
    how: str


def surface_range(
    mechanism: Mechanism,
    values,
    component,
    k: int,
    order: list[int],
    critical: np.ndarray,
    budget: ProcessorAllowance,
) -> SurfaceRange | None:
    """The range of joint k on an exact component of dimension 2 or more (module
    docstring).

    Parameters
    ----------
    mechanism : Mechanism
        Every joint revolute.
    values : tuple of (str, sympy.Expr) or None
        The exact values of the component (``LoopIdeal.values``).
    component : Component
        Exact, of dimension 2 or more, with real points.
    k : int
        0-based: the joint.
    order : list of int
        The joints (0-based) that slice its fibres, in turn (`has_real_point`).
    critical : numpy.ndarray, shape (N, n)
        The real critical points of joint k on the component (exact).
    budget : ProcessorAllowance
        The stage's processor time (and wall-clock deadline).

    Returns
    -------
    SurfaceRange or None
        None when a fibre was not decided (time, or not finitely many points to find).
    """
    name = mechanism.variable_names[k]
    levels = critical_levels(critical[:, k])
    if not len(levels):
        how = (f"{name} has no critical point on the mode (msolve): a submersion of the "
               "compact real mode onto the circle, so it takes every value")  # fmt: skip
        return SurfaceRange(k, ((-np.pi, np.pi),), True, (), how)
    middles, widths = middle_levels(levels)
    held = [held_at(k, m, lo, lo + w) for m, lo, w in zip(middles, levels, widths, strict=True)]
    if any(h is None for h in held):
        return None

    others = [i for i in order if i != k]

    def decide(equations):
        return has_real_point(mechanism, values, component, {k: equations}, others, budget)

    with ThreadPoolExecutor(max_workers=WORKERS) as pool:  # msolve runs: one per core
        occupied = list(pool.map(decide, held))
    if any(o is None for o in occupied):
        return None
    arcs = [(lo, w) for lo, w, o in zip(levels, widths, occupied, strict=True) if o]
    arcs += [(v, 0.0) for v in levels]  # every critical value is taken
    before = np.roll(np.array(occupied), 1)  # the arc ending at each level
    ends = np.array([v for v, b, a in zip(levels, before, occupied, strict=True)
                     if not (b and a)])  # fmt: skip
    at_end = [p for p in critical if len(ends)
              and np.min(np.abs(np.angle(np.exp(1j * (p[k] - ends))))) < SAME_LEVEL]  # fmt: skip
    limits = tuple(tuple(float(x) for x in wrap_configuration(mechanism, p)) for p in at_end)
    full = all(occupied)
    how = (
        f"{len(critical)} real critical point(s) of {name} on the mode (msolve, "
        f"zero-dimensional); the fibre at an exact level inside each of the {len(levels)} "
        f"arc(s) between their values solved (msolve): {sum(not o for o in occupied)} "
        "empty"
    )
    how += (", so it takes every value" if full
            else f", so it stops at {len(limits)} limit configuration(s)")  # fmt: skip
    return SurfaceRange(k, arc_union(arcs), full, limits, how)
