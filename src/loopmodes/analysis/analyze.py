"""The analysis of one mechanism, for any loop: every motion mode and transition
(`loopmodes.analysis.modes`), the paths along them (`loopmodes.analysis.paths`) and, for
a loop of a registered family (`loopmodes.analysis.family`), the family's own method first
(for an RRRRS, the paper's quartic motion equation and its claims).

`analyze` runs the engines once and returns an immutable `Analysis`; views (text, JSON,
figures, pictures, animations, viewer, report, CSV) read from it and never recompute
kinematics.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from loopmodes.analysis.family import family_of
from loopmodes.analysis.modes import find_modes
from loopmodes.analysis.path_computation import compute_paths
from loopmodes.analysis.paths import Paths
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.errors import AnalysisError
from loopmodes.limits import RUN_TIMEOUT, Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE


@dataclass(frozen=True)
class Analysis:
    """Everything loopmodes finds for one mechanism.

    Attributes
    ----------
    mechanism : Mechanism
    modes : ModeAnalysis or None
        Every motion mode and transition (None if not computed or not computable).
    modes_error : str or None
        Why the modes could not be computed.
    paths : Paths
        Configuration paths along every mode, through every transition and along every
        branch of the family's method (`loopmodes.analysis.paths`), each closing the loop.
    tolerance : float
        Closure tolerance of every reported configuration, relative to ``length_scale``.
    length_scale : float
    timings : mapping of str to float
        Seconds per stage.
    method : object or None
        The family's own method (`loopmodes.analysis.family.Family.method`; for an RRRRS
        the paper's quartic motion equation), None for a loop of no family.
    """

    mechanism: Mechanism
    modes: ModeAnalysis | None
    modes_error: str | None
    paths: Paths
    tolerance: float
    length_scale: float
    timings: Mapping[str, float] = field(default_factory=dict)
    method: Any = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "timings", MappingProxyType(dict(self.timings)))

    def __repr__(self) -> str:
        parts = [self.mechanism.name]
        if self.modes is not None:
            parts.append(repr(self.modes))
        elif self.modes_error:
            parts.append(f"modes not computed: {self.modes_error}")
        parts.append(
            f"{len(self.paths.modes)} mode paths, {len(self.paths.transitions)} transition "
            f"paths; tolerance {self.tolerance:g} x {self.length_scale:g}"
        )
        if self.method is not None:
            parts.append(repr(self.method))
        return "Analysis(" + "; ".join(parts) + ")"

    def _repr_html_(self) -> str:
        """HTML for Jupyter: the modes table and the figures (`loopmodes.views.notebook`)."""
        from loopmodes.views.notebook import analysis_html

        return analysis_html(self)


def analyze(
    mechanism: Mechanism,
    *,
    grid: int = 1440,
    progress=None,
    modes: bool = True,
    engine: str = "auto",
    timeout: float = RUN_TIMEOUT,
    binary=None,
    paths: bool = True,
    deadline: Deadline | None = None,
) -> Analysis:
    """Analyse a mechanism: every motion mode and transition, the paths along them and,
    for a loop of a registered family, the family's method first.

    Parameters
    ----------
    mechanism : Mechanism
    grid : int, optional
        Grid nodes of the family's method (for an RRRRS: on the theta_1 circle, for the
        QME branches).
    progress : callable, optional
        Called with a short message before each stage (the CLI prints them on stderr).
    modes : bool, optional
        Also find the motion modes and transitions (`loopmodes.analysis.modes.find_modes`).
    engine : str, optional
        Route for the components (`loopmodes.analysis.engine_names.engine_choices`, see
        `find_modes`);
        for a family's loop with ``singular``, the family's check (an RRRRS: Singular) runs
        in the background while its method runs.
    timeout : float, optional
        Time limit of that background check, seconds.
    binary : path-like, optional
        Singular binary.
    paths : bool, optional
        Compute the configuration paths (`loopmodes.analysis.path_computation.compute_paths`);
        without them ``paths`` is empty.
    deadline : loopmodes.limits.Deadline, optional
        Budget of the mode analysis (its engines fall back within it); paths not
        computed by then are left out, with a note.

    Returns
    -------
    Analysis
        ``modes`` is None and ``modes_error`` says why if the modes cannot be computed
        (e.g. values that are not algebraic numbers, or no engine for this loop yet).

    Raises
    ------
    InputError
        From the family's method (for an RRRRS: a loop that closes for no theta_1, or a
        degenerate RRRRS).
    """
    say = progress or (lambda message: None)
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[name] = now - clock
        clock = now

    family = family_of(mechanism)
    check = None
    if family is not None and modes and engine == "singular":
        check = family.start_check(mechanism, timeout=timeout, binary=binary)
        if check is not None:
            say(f"Singular started in the background (limit {timeout:g} s)")
    method = family.method(mechanism, grid=grid, progress=say) if family else None
    lap("method")
    found, error = None, None
    if modes:
        options = {"method": method, "check": check} if method is not None else {}
        try:
            found = find_modes(
                mechanism,
                engine=engine,
                deadline=deadline,
                timeout=timeout,
                progress=say,
                **options,
            )
        except AnalysisError as exc:
            error = str(exc)
    lap("modes")
    if method is not None and found is not None:
        method = method.with_modes(found)
    if paths:
        say("paths along every mode and through every transition")
    computed = _paths(mechanism, found, method, paths, deadline)
    lap("paths")
    return Analysis(
        mechanism=mechanism,
        modes=found,
        modes_error=error,
        paths=computed,
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
        timings=timings,
        method=method,
    )


def from_modes(
    mechanism: Mechanism,
    modes: ModeAnalysis,
    *,
    method: Any = None,
    paths: bool = True,
    deadline: Deadline | None = None,
) -> Analysis:
    """An `Analysis` of modes found elsewhere (read from JSON, or built by hand).

    Parameters
    ----------
    mechanism : Mechanism
    modes : ModeAnalysis
    method : object, optional
        The family's method (`Analysis.method`).
    paths : bool
        Compute the paths along the modes and through the transitions.
    deadline : loopmodes.limits.Deadline, optional

    Returns
    -------
    Analysis
    """
    begin = time.perf_counter()
    computed = _paths(mechanism, modes, method, paths, deadline)
    return Analysis(
        mechanism=mechanism,
        modes=modes,
        modes_error=None,
        paths=computed,
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
        timings={"paths": time.perf_counter() - begin},
        method=method,
    )


def _paths(mechanism, modes, method, wanted, deadline) -> Paths:
    if not wanted:
        return Paths(length_scale=mechanism.length_scale)
    branches = getattr(method, "branches", None)
    return compute_paths(mechanism, modes, branches, deadline=deadline)
