"""One `solve` for any loop: every real configuration at given input values.

For a loop of a registered family with a fast solver for these inputs
(`loopmodes.analysis.family.Family.solve`; for an RRRRS at theta_1 values the roots of
the quartic motion equation, about a million input angles per second and core, each
configuration verified by forward kinematics), that solver. For any other loop, or other
inputs, the general solver (`loopmodes.analysis.solve.solve_general`: msolve's certified
real roots, each configuration verified), once per input point.

Heavy modules are imported when `solve` runs, not with this module.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from loopmodes.errors import InputError
from loopmodes.model.mechanism import Mechanism

if TYPE_CHECKING:
    from loopmodes.analysis.solve import GeneralBatch
    from loopmodes.families.rrrrs.solutions import Solutions
    from loopmodes.families.rrrrs.vanishing import VanishingSet
    from loopmodes.limits import Deadline

__all__ = ["solve"]


def solve(
    mechanism: Mechanism,
    inputs: ArrayLike | Mapping[str, ArrayLike],
    *,
    deadline: Deadline | None = None,
    tolerance: float | None = None,
    vanishing: VanishingSet | None = None,
    workers: int | None = None,
    samples: int = 8,
) -> Solutions | GeneralBatch:
    """Every real configuration of a loop at each of N input points.

    Parameters
    ----------
    mechanism : Mechanism
        Any loop of 3 to 7 joints (`loopmodes.load`).
    inputs : array_like or mapping of str to array_like
        An array (or a number): values of the first joint variable (theta_1, radians; d_1
        in length units for a prismatic first joint). A mapping: joint variable name
        (``"theta1"``, ``"d3"``) -> value or values, broadcast together to N points.
    deadline : loopmodes.limits.Deadline, optional
        Budget of the whole call. Default: none for the RRRRS solver (it takes the same
        time on any mechanism), `loopmodes.limits.DEFAULT_TIMEOUT` s for the general one.
    tolerance : float, optional
        RRRRS solver only: closure tolerance relative to the length scale (default
        `loopmodes.tolerance.CLOSURE_TOLERANCE`, which the general solver uses).
    vanishing : loopmodes.families.rrrrs.vanishing.VanishingSet, optional
        RRRRS solver only: input angles where every QME coefficient is known to vanish
        (`loopmodes.find_vanishing`); not needed, each input angle is tested as well.
    workers : int, optional
        Threads or processes of the RRRRS solver (default: the number of CPUs); the
        general solver works in this thread.
    samples : int, optional
        General solver only: sample configurations wanted where the inputs leave the loop
        free to move (a positive-dimensional fibre).

    Returns
    -------
    Solutions or GeneralBatch
        `loopmodes.families.rrrrs.solutions.Solutions` for an RRRRS at theta_1 values (joint
        angles of shape (N, 4, 4), NaN-padded, the QME coefficients, free fibres), else
        `loopmodes.analysis.solve.GeneralBatch` (one
        `loopmodes.analysis.solve.GeneralSolutions` per input point). Both have ``len``,
        ``count`` (configurations per point), ``configurations(n)``,
        ``all_configurations()``, ``tolerance`` and ``length_scale``.

    Raises
    ------
    InputError
        For no input, an unknown joint name, a value that is not a finite number, shapes
        that do not broadcast to one axis, or an RRRRS-only option given for another loop.
    AnalysisError
        If the general solver cannot write the loop equations exactly.
    TimeLimitExceeded
        If the deadline passes first.
    """
    from loopmodes.analysis.family import family_of

    first = mechanism.variable_names[0]
    values = dict(inputs) if isinstance(inputs, Mapping) else {first: inputs}
    family = family_of(mechanism)
    if family is not None:
        finite = {name: _finite(value, name) for name, value in values.items()}
        found = family.solve(mechanism, finite, tolerance=tolerance, vanishing=vanishing,
                             workers=workers, deadline=deadline)  # fmt: skip
        if found is not None:
            return found
    given = {"tolerance": tolerance, "vanishing": vanishing}
    extra = [name for name, value in given.items() if value is not None]
    if extra:
        raise InputError(
            f"{', '.join(extra)} applies to the RRRRS solver only (an RRRRS at theta1 "
            "values); this loop is solved by the general solver",
            source=mechanism.source,
        )
    from loopmodes.analysis.solve import solve_inputs

    return solve_inputs(mechanism, values, deadline=deadline, samples=samples)


def _finite(values: ArrayLike, name: str) -> np.ndarray:
    """``values`` as a flat float array; InputError unless every one is a finite number."""
    try:
        array = np.atleast_1d(np.asarray(values, dtype=float)).ravel()
    except (TypeError, ValueError):
        raise InputError(f"expected numbers, got {values!r}", source="inputs", field=name) from None
    if not np.all(np.isfinite(array)):
        raise InputError("expected finite numbers", source="inputs", field=name)
    return array
