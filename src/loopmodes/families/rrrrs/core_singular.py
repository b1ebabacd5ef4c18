"""The singular configurations inside the structured route's modes, from the general core.

The structured route (`loopmodes.families.rrrrs.structured`) factors the QME, which says
which modes there are but not where a curve mode crosses itself. The general core's
elimination route for chains closed by a spherical joint
(`loopmodes.algebra.spherical_projection`) writes the same configuration set as a
hypersurface on the torus of joints 1 and 2, proves its components and gives each the
equations of its singular locus (`loopmodes.algebra.singular_locus`). Each of those
components is matched to the structured mode whose sample configurations lie on it, and
the core's singular stage (`loopmodes.analysis.singularities`: msolve's real points of the
locus, each classified by the curve's Hessian or the local test) answers for that mode.

Where the elimination route does not apply (a twist alpha_3 = 0 or pi, a centre that can
sit on axis 3, values outside a small number field) or a mode matches no component, the
answer says that the singular configurations were not computed, and why.
"""

from __future__ import annotations

import numpy as np

from loopmodes.algebra.fields import MAX_FIELD_DEGREE, field_values
from loopmodes.algebra.polynomials import NotAlgebraicError, loop_ideal, trig_point
from loopmodes.analysis.engines import EliminationRoute, EngineDeclined
from loopmodes.analysis.result import Mode, SingularConfiguration, Transition
from loopmodes.analysis.singularities import singular_configurations
from loopmodes.limits import Deadline, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import MEMBERSHIP


def core_singular_configurations(
    mechanism: Mechanism,
    modes: tuple[Mode, ...],
    transitions: tuple[Transition, ...],
    deadline: Deadline,
) -> tuple[tuple[SingularConfiguration, ...], bool, list[str]]:
    """The real singular configurations of the structured modes (module docstring).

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
    singular : tuple of SingularConfiguration
    known : bool
        True when every mode's singular locus was decided.
    notes : list of str
    """
    try:
        values = field_values(mechanism, max_degree=MAX_FIELD_DEGREE)
    except NotAlgebraicError as exc:
        return (), False, [f"singular configurations not computed: no exact loop ideal ({exc})"]
    if values.notes:  # the loci of nearby values are not this loop's
        return (), False, ["singular configurations not computed: the exact values span too "
                           "large a field (" + "; ".join(values.notes) + ")"]  # fmt: skip
    ideal = loop_ideal(mechanism, values=values.values)
    try:
        found = EliminationRoute().run(mechanism, ideal, deadline.share(0.5))
    except (EngineDeclined, TimeLimitExceeded) as exc:
        why = str(exc).removeprefix("engine elimination not used: ")
        return (), False, [f"singular configurations not computed (elimination route): {why}"]
    mode_of = _modes_of(found.components, modes)
    missing = sorted({m.id for m in modes} - set(mode_of.values()))
    singular, known, notes = singular_configurations(mechanism, found.components, mode_of,
                                                     transitions, deadline)  # fmt: skip
    if missing:
        notes.append(
            f"mode(s) {', '.join(map(str, missing))}: singular configurations not computed "
            "(no component of the elimination route holds its samples)"
        )
    notes.insert(0, "singular configurations inside the modes: from the elimination route's "
                    "components (projection onto joints 1, 2), each matched to the mode "
                    "whose samples it holds")  # fmt: skip
    return singular, known and not missing, notes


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
