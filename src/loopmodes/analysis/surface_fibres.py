"""A joint on a mode of 2 or more DOF: its critical points and its fibres, exactly.

For a revolute joint k on an exact component M of dimension d >= 2 (every joint
revolute, so its real points M_R are compact), the critical points of k on M are where
the twist Jacobian J without column k has rank below n - d (every (n - d)-minor vanishes:
`loopmodes.algebra.joint_limits.limit_equations` with ``dof=d``). They include the
singular points of M and where other modes cross it; msolve lists the real ones exactly.
Between two consecutive critical values joint k is a proper submersion of M_R onto the
open arc, hence a locally trivial fibration (Ehresmann): every fibre over the arc looks
the same, empty or not.

On a 2-DOF mode the fibre at a level is a curve; a point on each of its compact circuits
is found exactly as for a 1-DOF mode: the limit positions of a second joint j on the
fibre (`limit_equations` with joint k held) and the slice where j takes one value. Whether
a fibre of any dimension has a real point at all is decided the same way, recursively
(`has_real_point`).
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
    """Joints k that move on a 2-DOF mode at the sample (`joint_order`), each with the
    joint j that moves most along the fibre of k there (0-based).

    Parameters
    ----------
    equations : JointEquations
        The component's equations.
    sample : numpy.ndarray, shape (n,)
        A smooth real point of the 2-DOF component (radians).
    """
    kernel = _tangent_space(equations, sample, 2)
    out = []
    for k in joint_order(equations, sample, 2):
        along = kernel[0] * kernel[1][k] - kernel[1] * kernel[0][k]  # no rate of joint k
        along[k] = 0.0
        out.append((k, int(np.argmax(np.abs(along)))))
    return out


def joint_order(equations, sample: np.ndarray, dof: int) -> list[int]:
    """Joints that move on a mode of ``dof`` dimensions at the sample (0-based), largest
    rate on its tangent space first."""
    rates = np.linalg.norm(_tangent_space(equations, sample, dof), axis=0)
    return [int(k) for k in np.argsort(-rates) if rates[k] >= 1e-6]


def _tangent_space(equations, sample: np.ndarray, dof: int) -> np.ndarray:
    """Rows spanning the mode's tangent space at a smooth sample (rank n - dof), (dof, n)."""
    _, jac = equations(sample[None])
    return np.linalg.svd(jac[0])[2][-dof:]


def has_real_point(mechanism: Mechanism, values, component, held: dict[int, list[str]],
                   order: list[int], budget: ProcessorAllowance) -> bool | None:  # fmt: skip
    """Whether the fibre of a component over held joints has a real point, decided
    exactly: True, False, or None (not decided in time, or a critical set of positive
    dimension).

    The fibre X (compact) of dimension m = d - (held joints) is sliced by a free joint j
    of ``order`` at one value, recursively down to dimension 0 (msolve); if that slice is
    empty, X has a real point exactly where j has a real critical point on X (a
    submersion of a nonempty compact X onto the circle would meet every slice): the
    (n - d)-minors of the twist Jacobian without the columns of j and the held joints.
    Where those are not finitely many (j is fixed along the fibre, e.g. a joint that
    follows the held one) the next joint of ``order`` is tried.

    Parameters
    ----------
    held : dict of int to list of str
        Held joint (0-based) -> the equations that hold it (`held_at`).
    order : list of int
        The joints (0-based) to slice by, in turn.
    """
    fibre = [*component.generators, *(e for equations in held.values() for e in equations)]
    pair = (component.index, component.index)
    if len(held) >= component.dimension:
        found = meeting(fibre, (), component.ring, mechanism, pair=pair,
                        deadline=budget.deadline, allowance=budget)  # fmt: skip
        if found.dimension is None or found.dimension > 0:
            return None
        return found.real is not None and found.dimension == 0 and bool(found.real.count)
    for j in (j for j in order if j not in held):  # a joint fixed on the fibre: the next
        sliced = has_real_point(mechanism, values, component, {**held, j: _slice(j)}, order,
                                budget)  # fmt: skip
        if sliced:
            return True
        limits = limit_equations(mechanism, values=values, joints=(j + 1,),
                                 dof=component.dimension, held=tuple(h + 1 for h in held),
                                 expired=budget.expired)  # fmt: skip
        if limits is None or budget.expired():
            return None
        if not limits.get(j + 1):
            continue
        found = meeting(fibre, limits[j + 1], component.ring, mechanism, pair=pair,
                        deadline=budget.deadline, allowance=budget)  # fmt: skip
        if found.dimension is None and budget.expired():
            return None
        if found.dimension is None or found.dimension > 0:
            continue  # j is critical all along a part of the fibre: slice by another
        if found.real is not None and found.dimension == 0 and found.real.count:
            return True
        return None if sliced is None else False
    return None


def critical_points(mechanism: Mechanism, values, component, joint: int,
                    budget: ProcessorAllowance) -> np.ndarray | None:  # fmt: skip
    """The real critical points of a joint on a component of dimension d >= 2 (module
    docstring; the (n - d)-minors of the twist Jacobian without the joint's column).

    Parameters
    ----------
    mechanism : Mechanism
    values : tuple of (str, sympy.Expr) or None
        The exact values of the component (``LoopIdeal.values``).
    component : Component
        Exact, of dimension 2 or more.
    joint : int
        0-based.
    budget : ProcessorAllowance
        The stage's processor time (and wall-clock deadline).

    Returns
    -------
    numpy.ndarray, shape (N, n), or None
        The points (radians); None when they are not finitely many or the time ran out.
    """
    equations = limit_equations(mechanism, values=values, joints=(joint + 1,),
                                dof=component.dimension, expired=budget.expired)  # fmt: skip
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


def _slice(joint: int) -> list[str]:
    """Equations holding a revolute joint (0-based) at the one slicing value: the
    rational point of the circle with tan(theta / 2) = 1/4 (theta about 0.49 rad; any
    value serves)."""
    c, s = circle_point(0.25, 4)
    return [_linear(f"c{joint + 1}", c), _linear(f"s{joint + 1}", s)]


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
) -> tuple[list[np.ndarray], bool]:
    """Exact real points of the fibre of joint k (held by the equations ``held``) on
    every compact circuit of it: a slice of joint j and the limit positions of j on the
    fibre.

    Parameters
    ----------
    budget : ProcessorAllowance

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
    found = meeting(fibre, _slice(j), component.ring, mechanism, pair=pair,
                    deadline=budget.deadline, allowance=budget)  # fmt: skip
    complete = found.dimension is not None and found.dimension <= 0
    if found.real is not None and found.dimension == 0:
        points += list(found.real.points)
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
