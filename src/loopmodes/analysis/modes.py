"""Every motion mode of a mechanism: one entry point for every loop and every engine.

`find_modes` chooses the route: for an RRRRS the structured route of the family
(`loopmodes.families.rrrrs.modes`, milliseconds; with ``engine="singular"`` checked against
Singular's components; the few architectures it does not treat go to the general core),
for any other loop the general core
(`loopmodes.analysis.general.find_modes_general`: the elimination route, msolve's
rigidity check, Singular's minimal primes, a witness slice, the modular outline), with the
structured engine in its registry. Both return the same `loopmodes.analysis.result.ModeAnalysis`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from loopmodes.analysis.engine_names import ENGINES
from loopmodes.analysis.engines import (
    NUMERICAL_FAILURES,
    default_engines,
    numerical_failure,
)
from loopmodes.analysis.general import find_modes_general
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.errors import InputError
from loopmodes.families.rrrrs.modes import ENGINES as RRRRS_ENGINES
from loopmodes.families.rrrrs.modes import (
    StructuredEngine,
    find_rrrrs_modes,
    is_rrrrs,
    start_singular,
)
from loopmodes.families.rrrrs.qme import qme_degeneracy
from loopmodes.families.rrrrs.structured import StructuredUnsupported
from loopmodes.limits import DEFAULT_TIMEOUT, Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE as TOLERANCE

__all__ = ["ENGINES", "TOLERANCE", "find_modes", "start_singular"]


def find_modes(
    mechanism: Mechanism,
    *,
    engine: str = "auto",
    deadline: Deadline | None = None,
    timeout: float = 60.0,
    progress: Callable[[str], object] | None = None,
    **rrrrs_options: Any,
) -> ModeAnalysis:
    """Every motion mode, transition and isolated configuration of a single loop.

    Parameters
    ----------
    mechanism : Mechanism
        3 to 7 revolute or prismatic joints, spherical or rigid closure.
    engine : str
        One of `ENGINES`. ``auto``: the structured route for an RRRRS, else the general
        core's order; ``structured``: the RRRRS route (RRRRS only); ``singular``: for an
        RRRRS the structured route checked against Singular, else Singular's minimal
        primes; ``elimination``, ``msolve``, ``witness``, ``modular``: that engine of the
        general core.
    deadline : loopmodes.limits.Deadline, optional
        Budget of the whole analysis (default: `loopmodes.limits.DEFAULT_TIMEOUT` seconds
        from now).
    timeout : float, optional
        For an RRRRS, the limit of the Singular check (``engine="singular"``), seconds.
    progress : callable, optional
        Called with a short message before each stage.
    **rrrrs_options
        Passed to `loopmodes.families.rrrrs.modes.find_rrrrs_modes` (``branches``,
        ``binary``, ``singular``) for an RRRRS.

    Returns
    -------
    ModeAnalysis

    Raises
    ------
    InputError
        If ``engine`` is unknown, if ``engine="structured"`` is asked of a loop that is not
        an RRRRS, or if the loop cannot close anywhere.
    """
    if engine not in ENGINES:
        raise InputError(f"expected one of {', '.join(ENGINES)}, got {engine!r}", source="engine")
    if deadline is None:
        deadline = Deadline.after(DEFAULT_TIMEOUT)
    else:
        timeout = min(timeout, deadline.remaining())
    if is_rrrrs(mechanism) and engine in RRRRS_ENGINES:
        idle = qme_degeneracy(mechanism)
        if idle is not None:  # an idle joint: the QME method does not apply
            return _general_core(mechanism, idle[0], deadline, progress)
        try:
            return find_rrrrs_modes(
                mechanism,
                engine=engine,
                deadline=deadline,
                timeout=timeout,
                progress=progress,
                **rrrrs_options,
            )
        except StructuredUnsupported as exc:  # a rare architecture: the general core answers
            return _general_core(mechanism, str(exc), deadline, progress)
        except NUMERICAL_FAILURES as exc:  # a failed route: the next one answers
            reason = numerical_failure("the structured route", exc).rsplit(";", 1)[0]
            return _general_core(mechanism, reason, deadline, progress)
    if engine == "structured":
        raise InputError(
            "the structured engine treats RRRRS loops only (4 revolute joints and a "
            "spherical closure); engine='auto' chooses a route for any loop",
            source=mechanism.source,
        )
    return find_modes_general(
        mechanism,
        engine=engine,
        deadline=deadline,
        engines=default_engines(structured=StructuredEngine()),
        progress=progress,
    )


def _general_core(mechanism: Mechanism, reason: str, deadline: Deadline, progress):
    """An RRRRS the structured route does not treat, answered by the general core."""
    found = find_modes_general(
        mechanism, deadline=deadline, engines=default_engines(), progress=progress
    )
    note = f"the structured route does not treat this architecture ({reason}); "
    note += f"the general core answered ({found.engine})"
    return dataclasses.replace(found, engine_notes=(note, *found.engine_notes))
