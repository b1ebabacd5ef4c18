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
"""

from __future__ import annotations

import numpy as np

from loopmodes.algebra.meetings import Meeting, meeting
from loopmodes.analysis.local import local_mobility
from loopmodes.analysis.result import SingularConfiguration, Transition
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.joint_space import configuration_distance
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import SAME_CONFIGURATION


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
                               component.singular_criterion))  # fmt: skip
    if skipped:
        notes.append(f"mode {mode}: {skipped} point(s) where the twist Jacobian drops rank "
                     "are transitions (listed there)")  # fmt: skip
    return found, notes


def _transitions_at(mechanism: Mechanism, theta, transitions) -> tuple[int, ...]:
    """Ids of the transitions at the configuration (within `SAME_CONFIGURATION`)."""
    return tuple(t.id for t in transitions
                 if configuration_distance(mechanism, t.theta, theta)
                 < SAME_CONFIGURATION)  # fmt: skip


def _examined(mechanism: Mechanism, theta, mode: int, dof: int, transitions, complete: bool,
              number: int, dimension: int,
              criterion: str = "") -> SingularConfiguration:  # fmt: skip
    try:
        local = local_mobility(mechanism, theta)
    except np.linalg.LinAlgError:  # the local test's least squares broke down here
        local = None
    # the local test counts the branches of curves; through a singular point of a surface
    # (a cone point of a planar 5R) its traces are not branches
    branches = None if local is None or dof > 1 else len(local.branches)
    if branches is None:
        kind = "singular"
    elif branches >= 2:
        kind = "crossing"
    elif branches == 1 and local.branches[0].half_branches == 1:
        kind = "cusp"
    elif branches == 0:
        kind = "acnode"
    else:
        kind = "singular"
    at = _transitions_at(mechanism, theta, transitions)
    locus = (
        "a real point of the mode where the loop's twist Jacobian drops below rank n - DOF "
        "(its prime plus every minor of that size: the first-order DOF rises there)"
        if criterion == "twist"
        else "a real point of the mode's singular locus (its prime plus the tangential "
        "derivatives of its torus equations: Jacobian criterion)"
    )
    if complete:
        certificate = (
            f"{locus}, zero-dimensional, listed completely by msolve; {_branches_text(branches)}"
        )
    else:
        certificate = (
            f"a sample of the mode's singular locus (dimension {dimension})"
            if dimension > 0
            else "a real point of the singular locus of a component that is not certified"
        ) + f"; {_branches_text(branches)}"
    return SingularConfiguration(
        id=number,
        mode=mode,
        theta=tuple(float(x) for x in theta),
        residual=float(loop_residual(mechanism, theta)),
        kind=kind,
        branches=branches,
        first_order_dof=-1 if local is None else int(local.first_order_dof),
        transitions=at,
        tangents=()
        if branches is None
        else tuple(
            tuple(float(x) for x in np.asarray(b.tangent, dtype=float)[0]) for b in local.branches
        ),
        certified=complete,
        certificate=certificate,
    )


def _branches_text(branches: int | None) -> str:
    if branches is None:
        return "real branches through it not counted (the local test counts those of curves)"
    return f"{branches} real branch(es) through it by the local test"
