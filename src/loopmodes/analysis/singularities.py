"""The singular configurations inside each mode: found exactly, checked locally.

A mode's component carries, where its route gives them, the equations of its singular
locus (`loopmodes.algebra.singular_locus`). Their real points are found like a meeting of
two components (`loopmodes.algebra.meetings`: msolve decides whether there are none,
finitely many, listed completely, or infinitely many, sampled). Each point is then
examined by the higher-order local test (`loopmodes.analysis.local`), which counts the
real branches of the configuration set through it:

- two or more: a *crossing*, where the linkage can switch branch inside its mode (the
  change-point four-bar at its flat configuration);
- one branch with one half-branch: a *cusp*;
- none: an *acnode*, an isolated real point of the mode's complex curve that the real
  motion never reaches;
- one smooth branch: *singular* (the component is singular there, e.g. two complex
  conjugate branches meeting on a real one, or two tangent branches the test does not
  separate).

On a curve given by one equation g on the torus of two kept joints i, j
(`loopmodes.analysis.components.Component.curve`: the elimination route's four-joint loops
and spherically closed chains, whose modes are isomorphic to that curve near every real
point), g's Hessian in (theta_i, theta_j) is taken by central differences. Where it is
clearly non-degenerate (`DOUBLE_POINT`) the Morse lemma decides instead of the local
test (which can merge two branches a few degrees apart, and costs far more): a negative
determinant is a *crossing* of exactly two smooth real branches (their tangents from the
kernel of the loop Jacobian), a positive one an *acnode*.
"""

from __future__ import annotations

import numpy as np

from loopmodes.algebra.evaluate import numeric_polynomial
from loopmodes.algebra.meetings import Meeting, meeting
from loopmodes.analysis.local import local_mobility
from loopmodes.analysis.result import SingularConfiguration, Transition
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import first_order_dof, loop_jacobian
from loopmodes.kinematics.joint_space import configuration_distance
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import SAME_CONFIGURATION

DOUBLE_POINT = 1e-6
"""The Hessian's determinant at a singular point, relative to the square of its largest
entry, beyond which the point is a non-degenerate double point (crossing or acnode)."""
STEP = 1e-4
"""Central-difference step (rad) of the Hessian of a torus equation (second differences:
error about STEP^2 relative, rounding about 1e-16 / STEP^2)."""
RANK = 1e-8
"""Singular values of the loop Jacobian below this (relative) span its kernel."""


def double_point(mechanism: Mechanism, component, theta) -> tuple[int, np.ndarray] | None:
    """A non-degenerate double point of a curve mode given by one torus equation of two
    joints (module docstring).

    Returns
    -------
    (int, numpy.ndarray) or None
        (2, the two unit tangents, shape (2, n)) at a crossing, (0, shape (0, n)) at an
        acnode; None where the mode is not such a curve or the Hessian is degenerate.
    """
    if component.curve is None or component.dimension != 1 or component.singular_criterion:
        return None
    equation, joints = component.curve
    i, j = joints[0] - 1, joints[1] - 1
    g = numeric_polynomial(equation, component.ring)
    theta = np.asarray(theta, dtype=float)

    def value(di: float, dj: float) -> float:
        t = theta.copy()
        t[i] += di
        t[j] += dj
        return float(g(np.ravel(np.column_stack([np.cos(t), np.sin(t)]))))

    h = STEP
    centre = value(0, 0)
    h11 = (value(h, 0) - 2 * centre + value(-h, 0)) / h**2
    h22 = (value(0, h) - 2 * centre + value(0, -h)) / h**2
    h12 = (value(h, h) - value(h, -h) - value(-h, h) + value(-h, -h)) / (4 * h**2)
    hessian = np.array([[h11, h12], [h12, h22]])
    determinant = float(np.linalg.det(hessian))
    if abs(determinant) <= DOUBLE_POINT * float(np.abs(hessian).max()) ** 2:
        return None
    if determinant > 0:
        return 0, np.zeros((0, len(theta)))
    tangents = _crossing_tangents(mechanism, hessian, theta, i, j)
    return (2, tangents) if tangents is not None else None


def _crossing_tangents(mechanism: Mechanism, hessian, theta, i: int, j: int):
    """The two unit tangents at a crossing, shape (2, n): the null directions (a, b) of
    the Hessian in (theta_i, theta_j), each continued to every joint inside the kernel of
    the loop Jacobian; None if that kernel does not map onto the (theta_i, theta_j) plane."""
    h11, h12, h22 = hessian[0, 0], hessian[0, 1], hessian[1, 1]
    root = np.sqrt(h12**2 - h11 * h22)
    if abs(h22) > abs(h11):
        directions = [(h22, -h12 + r) for r in (root, -root)]
    else:
        directions = [(-h12 + r, h11) for r in (root, -root)]
    _, sigma, vt = np.linalg.svd(loop_jacobian(mechanism, theta))
    rank = int((sigma > RANK * max(1.0, float(sigma[0]))).sum())
    kernel = vt[rank:].T  # (n, n - rank)
    plane = kernel[[i, j], :]
    if kernel.shape[1] < 2 or np.linalg.matrix_rank(plane, tol=RANK) < 2:
        return None
    out = []
    for a, b in directions:
        c, *_ = np.linalg.lstsq(plane, np.array([a, b]), rcond=None)
        v = kernel @ c
        out.append(v / np.linalg.norm(v))
    return np.array(out)


def singular_configurations(
    mechanism: Mechanism,
    components,
    mode_of: dict[int, int],
    transitions: tuple[Transition, ...],
    deadline: Deadline,
) -> tuple[tuple[SingularConfiguration, ...], bool, list[str]]:
    """The real singular configurations of every mode.

    Parameters
    ----------
    mechanism : Mechanism
    components : sequence of Component
        The components; those that are modes (in ``mode_of``) are examined.
    mode_of : dict of int to int
        Component index -> mode id.
    transitions : tuple of Transition
    deadline : Deadline
        Budget of this stage.

    Returns
    -------
    singular : tuple of SingularConfiguration
    known : bool
        True when every mode's singular locus was decided.
    notes : list of str
        One line per mode whose singular locus is positive-dimensional or not known.
    """
    found: list[SingularConfiguration] = []
    notes: list[str] = []
    known = True
    for c in components:
        mode = mode_of.get(c.index)
        if mode is None:
            continue
        if c.singular_equations is None:
            known = False
            notes.append(f"mode {mode}: singular configurations not computed (the {c.route} "
                         "route gives no equations for them)")  # fmt: skip
            continue
        if not c.singular_equations:
            continue  # a smooth component
        locus = meeting(c.generators, c.singular_equations, c.ring, mechanism,
                        pair=(c.index, c.index), deadline=deadline)  # fmt: skip
        if locus.dimension is None:
            known = False
            notes.append(f"mode {mode}: singular configurations not decided (time)")
            continue
        if locus.dimension < 0 or locus.real is None:
            continue
        if c.singular_criterion == "twist" and locus.dimension >= c.dimension:
            known = False  # the criterion sees every point: it cannot tell the singular ones
            notes.append(f"mode {mode}: the loop Jacobian drops rank all along it (its "
                         "first-order DOF exceeds its DOF everywhere), so this criterion does "
                         "not tell its singular configurations apart; none listed")  # fmt: skip
            continue
        examined, said = _examined_locus(mechanism, c, mode, locus, transitions, len(found))
        found += examined
        notes += said
    return tuple(found), known, notes


def _examined_locus(mechanism: Mechanism, component, mode: int, locus: Meeting, transitions,
                    numbered: int) -> tuple[list[SingularConfiguration], list[str]]:  # fmt: skip
    """The real points of one mode's singular locus, each examined by the local test
    (numbered after the ``numbered`` found before), and the notes on them; under the twist
    criterion, points at transitions are left to the transitions."""
    found: list[SingularConfiguration] = []
    notes: list[str] = []
    complete = locus.dimension == 0 and component.certified
    if locus.dimension > 0:
        notes.append(
            f"mode {mode}: singular along a set of dimension {locus.dimension}; "
            f"{locus.real.count} sample(s) of it listed"
        )
    skipped = 0
    twist = component.singular_criterion == "twist"
    for theta in locus.points:
        if twist and _transitions_at(mechanism, theta, transitions):
            skipped += 1  # the twist Jacobian drops rank where modes meet: a transition
            continue
        found.append(_examined(mechanism, theta, mode, component.dimension, transitions,
                               complete, numbered + len(found) + 1, locus.dimension,
                               component.singular_criterion, component))  # fmt: skip
    if skipped:
        notes.append(f"mode {mode}: {skipped} point(s) where the loop Jacobian drops rank "
                     "are transitions (listed there)")  # fmt: skip
    return found, notes


def _transitions_at(mechanism: Mechanism, theta, transitions) -> tuple[int, ...]:
    """Ids of the transitions at the configuration (within `SAME_CONFIGURATION`)."""
    return tuple(t.id for t in transitions
                 if configuration_distance(mechanism, t.theta, theta)
                 < SAME_CONFIGURATION)  # fmt: skip


def _examined(mechanism: Mechanism, theta, mode: int, dof: int, transitions, complete: bool,
              number: int, dimension: int, criterion: str = "",
              component=None) -> SingularConfiguration:  # fmt: skip
    branches, tangents, cusp, first_order, by = _branches(mechanism, theta, dof, component)
    if branches is None:
        kind = "singular"
    elif branches >= 2:
        kind = "crossing"
    elif branches == 1 and cusp:
        kind = "cusp"
    elif branches == 0:
        kind = "acnode"
    else:
        kind = "singular"
    at = _transitions_at(mechanism, theta, transitions)
    locus = (
        "a real point of the mode where the loop Jacobian (twists, or the velocity of a "
        "spherical joint's centre) drops below rank n - DOF (its prime plus every minor of "
        "that size: the first-order DOF rises there)"
        if criterion == "twist"
        else "a real point of the mode's singular locus (its prime plus the tangential "
        "derivatives of its torus equations: Jacobian criterion)"
    )
    if complete:
        certificate = (
            f"{locus}, zero-dimensional, listed completely by msolve; "
            f"{_branches_text(branches, by)}"
        )
    else:
        certificate = (
            f"a sample of the mode's singular locus (dimension {dimension})"
            if dimension > 0
            else "a real point of the singular locus of a component that is not certified"
        ) + f"; {_branches_text(branches, by)}"
    return SingularConfiguration(
        id=number,
        mode=mode,
        theta=tuple(float(x) for x in theta),
        residual=float(loop_residual(mechanism, theta)),
        kind=kind,
        branches=branches,
        first_order_dof=first_order,
        transitions=at,
        tangents=tangents,
        certified=complete,
        certificate=certificate,
    )


def _branches(mechanism: Mechanism, theta, dof: int, component):
    """The real branches through a singular point: (count or None, their unit tangents,
    whether the one branch is a cusp, the first-order DOF or -1, what counted them). A
    non-degenerate double point is decided by its curve's Hessian (`double_point`), and
    the local test is then not run; else the local test counts the branches of curves
    (through a singular point of a surface, a cone point of a planar 5R, its traces are
    not branches)."""
    double = double_point(mechanism, component, theta) if component is not None else None
    if double is not None:
        tangents = tuple(tuple(float(x) for x in t) for t in double[1])
        by = "the Hessian of its torus equation (a double point; second differences, numerical)"
        return double[0], tangents, False, int(first_order_dof(mechanism, theta)), by
    try:
        local = local_mobility(mechanism, theta)
    except np.linalg.LinAlgError:  # the local test's least squares broke down here
        return None, (), False, -1, "the local test"
    if dof > 1:
        return None, (), False, int(local.first_order_dof), "the local test"
    tangents = tuple(tuple(float(x) for x in np.asarray(b.tangent, dtype=float)[0])
                     for b in local.branches)  # fmt: skip
    cusp = len(local.branches) == 1 and local.branches[0].half_branches == 1
    return len(local.branches), tangents, cusp, int(local.first_order_dof), "the local test"


def _branches_text(branches: int | None, by: str = "the local test") -> str:
    if branches is None:
        return "real branches through it not counted (the local test counts those of curves)"
    return f"{branches} real branch(es) through it by {by}"
