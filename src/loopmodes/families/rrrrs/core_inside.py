"""Inside the structured route's modes, from the general core: singular configurations,
cranks and limit positions.

The structured route (`loopmodes.families.rrrrs.structured`) factors the QME, which says
which modes there are but not where a curve mode crosses itself or where a joint stops.
The general core's elimination route for chains closed by a spherical joint
(`loopmodes.algebra.spherical_projection`) writes the same configuration set as a
hypersurface on the torus of joints 1 and 2, proves its components and gives each the
equations of its singular locus (`loopmodes.algebra.singular_locus`). Each of those
components is matched to the structured mode whose sample configurations lie on it; the
core's stages then answer for that mode: its singular configurations
(`loopmodes.analysis.singularities`: msolve's real points of the locus, each classified by
the curve's Hessian or the local test) and, for a 1-DOF mode, which joints turn fully and
where the others stop (`loopmodes.analysis.cranks`: the minors of the centre's velocity
Jacobian with the component's prime).

Where the elimination route does not apply (a twist alpha_3 = 0 or pi, a centre that can
sit on axis 3, values outside a small number field) or a mode matches no component, the
answer says that these were not computed, and why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loopmodes.algebra.polynomials import trig_point
from loopmodes.analysis.cranks import joint_limits
from loopmodes.analysis.engines import EliminationRoute, EngineDeclined
from loopmodes.analysis.general import exact_loop_ideal
from loopmodes.analysis.result import JointLimits, Mode, SingularConfiguration, Transition
from loopmodes.analysis.singularities import singular_configurations
from loopmodes.limits import Deadline, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import MEMBERSHIP


@dataclass(frozen=True)
class Inside:
    """What the core found inside the structured modes.

    Attributes
    ----------
    singular : tuple of SingularConfiguration
    known : bool
        True when every mode's singular locus was decided.
    limits : tuple of JointLimits
        Per (1-DOF mode, moving joint): crank, or its limit positions.
    notes : tuple of str
    """

    singular: tuple[SingularConfiguration, ...] = ()
    known: bool = False
    limits: tuple[JointLimits, ...] = ()
    notes: tuple[str, ...] = ()


def core_inside(
    mechanism: Mechanism,
    modes: tuple[Mode, ...],
    transitions: tuple[Transition, ...],
    deadline: Deadline,
) -> Inside:
    """Singular configurations and joint limits of the structured modes (module docstring).

    Parameters
    ----------
    mechanism : Mechanism
        An RRRRS.
    modes : tuple of Mode
        The structured route's modes (their samples place each core component).
    transitions : tuple of Transition
    deadline : Deadline
        Budget of this stage (the elimination route gets half of it).

    Returns
    -------
    Inside
    """
    ideal, replaced = exact_loop_ideal(mechanism)
    if ideal is None or replaced:  # the loci of nearby values are not this loop's
        return Inside(notes=(f"{_NOT}: no exact loop ideal of the values given ("
                             + "; ".join(replaced) + ")",))  # fmt: skip
    try:
        found = EliminationRoute().run(mechanism, ideal, deadline.share(0.5))
    except (EngineDeclined, TimeLimitExceeded) as exc:
        why = str(exc).removeprefix("engine elimination not used: ")
        return Inside(notes=(f"{_NOT} (elimination route): {why}",))
    mode_of = _modes_of(found.components, modes)
    missing = sorted({m.id for m in modes} - set(mode_of.values()))
    singular, known, notes = singular_configurations(mechanism, found.components, mode_of,
                                                     transitions, deadline.share(0.5))  # fmt: skip
    locked = {m.id: tuple(m.locked) for m in modes}
    limits, more = joint_limits(mechanism, ideal.values, found.components, mode_of, singular,
                                transitions, locked, deadline)  # fmt: skip
    notes = [
        "singular configurations, cranks and limit positions inside the modes: from the "
        "elimination route's components (projection onto joints 1, 2), each matched to "
        "the mode whose samples it holds",
        *notes,
        *more,
    ]
    if missing:
        notes.append(f"mode(s) {', '.join(map(str, missing))}: {_NOT} (no component of the "
                     "elimination route holds its samples)")  # fmt: skip
    return Inside(singular, known and not missing, limits, tuple(notes))


_NOT = "singular configurations, cranks and limit positions not computed"


def _modes_of(components, modes: tuple[Mode, ...]) -> dict[int, int]:
    """Component index -> id of the mode of the same dimension all of whose samples lie on
    that component (`loopmodes.tolerance.MEMBERSHIP`)."""
    out: dict[int, int] = {}
    for c in components:
        for mode in modes:
            if mode.dof != c.dimension or not mode.samples:
                continue
            point = trig_point(np.array([s.theta for s in mode.samples]))
            residual = max(float(np.max(q.normalized(point))) for q in c.numeric)
            if residual < MEMBERSHIP:
                out[c.index] = mode.id
                break
    return out
