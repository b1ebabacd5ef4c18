"""A joint on a 2-DOF mode: its critical points and its fibres, exactly.

For a revolute joint k on an exact 2-DOF component M (every joint revolute, so its real
points M_R are compact), the critical points of k on M are where the twist Jacobian J
without column k has rank below n - 2 (every (n - 2)-minor vanishes:
`loopmodes.algebra.joint_limits.limit_equations` with ``dof=2``). They include the
singular points of M and where other modes cross it; msolve lists the real ones exactly.
Between two consecutive critical values joint k is a proper submersion of M_R onto the
open arc, hence a locally trivial fibration (Ehresmann): every fibre over the arc looks
the same, empty or not.

The fibre at a level is a curve; a point on each of its compact circuits is found
exactly as for a 1-DOF mode: the limit positions of a second joint j on the fibre
(`limit_equations` with joint k held) and the slice where j takes one value.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from loopmodes.algebra.joint_limits import limit_equations
from loopmodes.algebra.meetings import meeting
from loopmodes.algebra.realpoints import circle_point
from loopmodes.limits import ProcessorAllowance
from loopmodes.model.mechanism import Mechanism

SAME_LEVEL = 1e-7
"""Critical values closer than this (rad) are one level."""
INSIDE = 1e-9
"""An exact level must lie this far (rad) inside its arc."""
_DENOMINATORS = (1000, 10**6, 10**9)  # of tan(level / 2), smallest that lands in the arc


def moving_joints(equations, sample: np.ndarray) -> list[tuple[int, int]]:
    """Joints k that move on the mode at the sample, largest rate on its tangent plane
    first, each with the joint j that moves most along the fibre of k there (0-based).

    Parameters
    ----------
    equations : JointEquations
        The component's equations.
    sample : numpy.ndarray, shape (n,)
        A smooth real point of the 2-DOF component (radians).
    """
    _, jac = equations(sample[None])
    kernel = np.linalg.svd(jac[0])[2][-2:]  # rows span the tangent plane (rank n - 2)
    rates = np.linalg.norm(kernel, axis=0)
    out = []
    for k in np.argsort(-rates):
        if rates[k] < 1e-6:
            break
        along = kernel[0] * kernel[1][k] - kernel[1] * kernel[0][k]  # no rate of joint k
        along[k] = 0.0
        out.append((int(k), int(np.argmax(np.abs(along)))))
    return out


def critical_points(mechanism: Mechanism, values, component, joint: int,
                    budget: ProcessorAllowance) -> np.ndarray | None:  # fmt: skip
    """The real critical points of a joint on a 2-DOF component (module docstring).

    Parameters
    ----------
    mechanism : Mechanism
    values : tuple of (str, sympy.Expr) or None
        The exact values of the component (``LoopIdeal.values``).
    component : Component
        Exact, of dimension 2.
    joint : int
        0-based.
    budget : ProcessorAllowance
        The stage's processor time (and wall-clock deadline).

    Returns
    -------
    numpy.ndarray, shape (N, n), or None
        The points (radians); None when they are not finitely many or the time ran out.
    """
    equations = limit_equations(mechanism, values=values, joints=(joint + 1,), dof=2,
                                expired=budget.expired)  # fmt: skip
    if equations is None:
        return None
    if not equations.get(joint + 1):  # no minor is nonzero: the joint is critical everywhere
        return None
    found = meeting(component.generators, equations[joint + 1], component.ring, mechanism,
                    pair=(component.index, component.index), deadline=budget.deadline,
                    allowance=budget)  # fmt: skip
    if found.dimension is None or found.dimension > 0:
        return None
    if found.real is None:
        return np.zeros((0, mechanism.n_joints))
    return np.asarray(found.real.points, dtype=float).reshape(-1, mechanism.n_joints)


def critical_levels(values: np.ndarray) -> np.ndarray:
    """The distinct critical values, sorted on [0, 2 pi)."""
    c = np.sort(np.mod(values, 2 * np.pi))
    return c[np.concatenate([[True], np.diff(c) > SAME_LEVEL])] if len(c) else c


def middle_levels(levels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The middle of each arc from one critical level to the next (`critical_levels`) and
    the arcs' widths; one level (at 0 or opposite the critical value) with width 2 pi
    when there are fewer than two."""
    if len(levels) == 0:
        return np.array([0.0]), np.array([2 * np.pi])
    following = np.concatenate([levels[1:], [levels[0] + 2 * np.pi]])
    return np.mod(0.5 * (levels + following), 2 * np.pi), following - levels


def held_at(joint: int, angle: float, low: float, high: float) -> list[str] | None:
    """Equations holding a revolute joint (0-based) at a rational point of the circle
    near ``angle`` and strictly inside the arc (low, high) (radians, high > low), or None
    when no such point with a small denominator is found."""
    for denominator in _DENOMINATORS:
        c, s = circle_point(math.tan(angle / 2), denominator)
        exact = math.atan2(float(s), float(c))
        shift = np.mod(exact - low, 2 * np.pi)
        if INSIDE < shift < high - low - INSIDE:
            return [_linear(f"c{joint + 1}", c), _linear(f"s{joint + 1}", s)]
    return None


def _linear(variable: str, value: Fraction) -> str:
    return f"{value.denominator}*{variable}-({value.numerator})"


def fibre_points(
    mechanism: Mechanism,
    values,
    component,
    k: int,
    j: int,
    held: list[str],
    budget: ProcessorAllowance,
    *,
    any_point: bool = False,
) -> tuple[list[np.ndarray], bool]:
    """Exact real points of the fibre of joint k (held by the equations ``held``) on
    every compact circuit of it: a slice of joint j and the limit positions of j on the
    fibre.

    Parameters
    ----------
    budget : ProcessorAllowance
    any_point : bool
        Stop after the slice when it has a point (enough to show the fibre is not empty).

    Returns
    -------
    points : list of numpy.ndarray, each shape (n,)
    complete : bool
        True when both systems were solved completely (zero-dimensional or empty), so
        that every circuit of the fibre has a point among them.
    """
    fibre = [*component.generators, *held]
    pair = (component.index, component.index)
    points: list[np.ndarray] = []
    c, s = circle_point(math.tan(0.25), 1000)
    sliced = [_linear(f"c{j + 1}", c), _linear(f"s{j + 1}", s)]
    found = meeting(fibre, sliced, component.ring, mechanism, pair=pair,
                    deadline=budget.deadline, allowance=budget)  # fmt: skip
    complete = found.dimension is not None and found.dimension <= 0
    if found.real is not None and found.dimension == 0:
        points += list(found.real.points)
    if any_point and points:
        return [np.asarray(p, dtype=float) for p in points], False
    limits = limit_equations(mechanism, values=values, joints=(j + 1,), dof=2, held=(k + 1,),
                             expired=budget.expired)  # fmt: skip
    complete = complete and limits is not None and bool(limits.get(j + 1))
    if complete:
        found = meeting(fibre, limits[j + 1], component.ring, mechanism, pair=pair,
                        deadline=budget.deadline, allowance=budget)  # fmt: skip
        complete = found.dimension is not None and found.dimension <= 0
        if found.real is not None and found.dimension == 0:
            points += list(found.real.points)
    return [np.asarray(p, dtype=float) for p in points], complete
