"""Every motion mode of a mechanism: one entry point for every loop and every engine.

`find_modes` chooses the route: for a loop of a registered family
(`loopmodes.analysis.family`) the family's own route, if it answers for the engine asked
(e.g. with ``engine="singular"`` checked against Singular's components); when the
family's route declines a loop, and for any other loop, the general core
(`loopmodes.analysis.general.find_modes_general`: the elimination route, msolve's
rigidity check, Singular's minimal primes, a witness slice, the modular outline), with
the families' engines in its registry. Both return the same
`loopmodes.analysis.result.ModeAnalysis`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from loopmodes.analysis.engine_names import engine_choices, family_engine_names
from loopmodes.analysis.engines import default_engines
from loopmodes.analysis.family import RouteDeclined, families, family_of
from loopmodes.analysis.general import find_modes_general
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.errors import InputError
from loopmodes.limits import DEFAULT_TIMEOUT, RUN_TIMEOUT, Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE as TOLERANCE

__all__ = ["TOLERANCE", "find_modes"]


def find_modes(
    mechanism: Mechanism,
    *,
    engine: str = "auto",
    deadline: Deadline | None = None,
    timeout: float = RUN_TIMEOUT,
    progress: Callable[[str], object] | None = None,
    method: Any = None,
    check: Any = None,
    **family_options: Any,
) -> ModeAnalysis:
    """Every motion mode, transition and isolated configuration of a single loop.

    Parameters
    ----------
    mechanism : Mechanism
        3 to 7 revolute or prismatic joints, spherical or rigid closure.
    engine : str
        One of `loopmodes.analysis.engine_names.engine_choices`. ``auto``: the family's
        route for a loop of a registered family, else the general core's order; a
        family's engine (`loopmodes.analysis.engine_names.family_engine_names`): that
        family's route only; ``singular``: for a family whose route answers it (the
        RRRRS) the route checked against Singular, else Singular's minimal primes;
        ``elimination``, ``msolve``, ``witness``, ``modular``: that engine of the general
        core.
    deadline : loopmodes.limits.Deadline, optional
        Budget of the whole analysis (default: `loopmodes.limits.DEFAULT_TIMEOUT` seconds
        from now).
    timeout : float, optional
        Limit of the family's background check (``engine="singular"``), seconds.
    progress : callable, optional
        Called with a short message before each stage.
    method, check : optional
        The family's method already computed (`loopmodes.analysis.family.Family.method`)
        and its background check already started (`Family.start_check`), passed to the
        family's route.
    **family_options
        Passed to the family's route (for an RRRRS: ``branches``, ``binary``; see
        `loopmodes.families.rrrrs.modes.find_rrrrs_modes`).

    Returns
    -------
    ModeAnalysis

    Raises
    ------
    InputError
        If ``engine`` is unknown, if a family's engine is asked of a loop outside that
        family, or if the loop cannot close anywhere.
    """
    choices = engine_choices()
    if engine not in choices:
        raise InputError(f"expected one of {', '.join(choices)}, got {engine!r}", source="engine")
    if deadline is None:
        deadline = Deadline.after(DEFAULT_TIMEOUT)
    else:
        timeout = min(timeout, deadline.remaining())
    family = family_of(mechanism)
    if family is not None and engine in family.engines:
        try:
            return family.find_modes(mechanism, engine=engine, deadline=deadline,
                                     timeout=timeout, progress=progress, method=method,
                                     check=check, **family_options)  # fmt: skip
        except RouteDeclined as exc:  # the general core answers, and says why
            return _general_core(mechanism, family, str(exc), deadline, progress)
    if engine in family_engine_names():
        owner = next(f for f in families() if f.route == engine)
        raise InputError(
            f"the {engine} engine treats only {owner.treats}; engine='auto' chooses a "
            "route for any loop",
            source=mechanism.source,
        )
    return find_modes_general(
        mechanism,
        engine=engine,
        deadline=deadline,
        engines=default_engines(extra=_family_engines()),
        progress=progress,
    )


def _family_engines() -> dict:
    """The registered families' engines for the general core's registry, by name."""
    engines = (f.engine() for f in families())
    return {e.name: e for e in engines if e is not None}


def _general_core(mechanism: Mechanism, family, reason: str, deadline: Deadline, progress):
    """A family's loop its route declines, answered by the general core."""
    found = find_modes_general(
        mechanism, deadline=deadline, engines=default_engines(), progress=progress
    )
    note = f"the {family.route} route does not treat this architecture ({reason}); "
    note += f"the general core answered ({found.engine})"
    return dataclasses.replace(found, engine_notes=(note, *found.engine_notes))
