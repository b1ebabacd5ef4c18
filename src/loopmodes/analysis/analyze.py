"""The analysis of one mechanism, for any loop: every motion mode and transition
(`loopmodes.analysis.modes`), the paths along them (`loopmodes.analysis.paths`) and, for
the RRRRS family, the paper's method (QME summary, vanishing angles, branches) compared
with the paper's claims (`loopmodes.families.rrrrs.claims`).

`analyze` runs the engines once and returns an immutable `Analysis`; views (text, JSON,
figures, pictures, animations, viewer, report, CSV) read from it and never recompute
kinematics.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from loopmodes.analysis.modes import find_modes, start_singular
from loopmodes.analysis.paths import Paths, compute_paths
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.errors import AnalysisError, InputError
from loopmodes.families.rrrrs.branches import BranchEnd, BranchSet, trace_branches
from loopmodes.families.rrrrs.claims import Claim, paper_claims
from loopmodes.families.rrrrs.modes import qme_applies
from loopmodes.families.rrrrs.qme import chain_values, coefficients_at
from loopmodes.families.rrrrs.vanishing import VanishingSet, find_vanishing
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE

COEFFICIENT_SAMPLES = 1441
"""Samples of theta_1 (over the closed circle) for the coefficient curves."""


@dataclass(frozen=True)
class CoefficientCurves:
    """phi_0..phi_4 sampled over the theta_1 circle (Figures 3 and 8 of the paper).

    Attributes
    ----------
    theta1 : numpy.ndarray, shape (S,)
        Radians from -pi to pi.
    phi : numpy.ndarray, shape (S, 5)
    max_abs : numpy.ndarray, shape (5,)
        max |phi_i| over the circle; the paper's normaliser (R_i = phi_i / max |phi_i|).
    identically_zero : numpy.ndarray of bool, shape (5,)
        phi_i vanishes for every theta_1 (to 1e-12 of the largest coefficient).
    """

    theta1: np.ndarray
    phi: np.ndarray
    max_abs: np.ndarray
    identically_zero: np.ndarray

    @property
    def normalized(self) -> np.ndarray:
        """R_i = phi_i / max |phi_i|, shape (S, 5); zero where phi_i is identically zero."""
        scale = np.where(self.identically_zero, 1.0, self.max_abs)
        return np.where(self.identically_zero, 0.0, self.phi / scale)


@dataclass(frozen=True)
class QMEAnalysis:
    """The RRRRS family's part of an analysis: the paper's method and its claims.

    Attributes
    ----------
    case : str
        ``"quartic"``; ``"parallel34"`` (sin alpha_3 = 0: the QME is a square, the 2R
        sub-chain has two elbow solutions) or ``"a3zero"``.
    coefficients : CoefficientCurves
    vanishing : VanishingSet
    branches : BranchSet
    paper : tuple of Claim
        The paper's claims beside the findings (its two architectures only).
    """

    case: str
    coefficients: CoefficientCurves
    vanishing: VanishingSet
    branches: BranchSet
    paper: tuple[Claim, ...] = ()

    def ends(self) -> list[BranchEnd]:
        """Distinct branch ends."""
        return self.branches.ends()

    def __repr__(self) -> str:
        points = ", ".join(p.exact or f"{p.theta1:.6f}" for p in self.vanishing.points)
        return (
            f"QMEAnalysis({self.case} QME, vanishing at theta1 = [{points}] "
            f"({self.vanishing.method}), {len(self.branches.branches)} branches, "
            f"{len(self.ends())} branch ends, {len(self.paper)} claims of the paper)"
        )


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
        QME branch (`loopmodes.analysis.paths`), each closing the loop.
    tolerance : float
        Closure tolerance of every reported configuration, relative to ``length_scale``.
    length_scale : float
    timings : mapping of str to float
        Seconds per stage.
    qme : QMEAnalysis or None
        The RRRRS family's part (None for other loops).
    """

    mechanism: Mechanism
    modes: ModeAnalysis | None
    modes_error: str | None
    paths: Paths
    tolerance: float
    length_scale: float
    timings: Mapping[str, float] = field(default_factory=dict)
    qme: QMEAnalysis | None = None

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
        if self.qme is not None:
            parts.append(repr(self.qme))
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
    timeout: float = 60.0,
    binary=None,
    paths: bool = True,
    deadline: Deadline | None = None,
) -> Analysis:
    """Analyse a mechanism: every motion mode and transition, the paths along them and,
    for an RRRRS, the paper's method first.

    Parameters
    ----------
    mechanism : Mechanism
    grid : int, optional
        Grid nodes on the theta_1 circle for the QME branches (RRRRS).
    progress : callable, optional
        Called with a short message before each stage (the CLI prints them on stderr).
    modes : bool, optional
        Also find the motion modes and transitions (`loopmodes.analysis.modes.find_modes`).
    engine : str, optional
        Route for the components (`loopmodes.analysis.modes.ENGINES`, see `find_modes`);
        for an RRRRS with ``singular``, Singular runs in the background while the paper's
        method runs.
    timeout : float, optional
        Time limit of the Singular run of an RRRRS, seconds.
    binary : path-like, optional
        Singular binary.
    paths : bool, optional
        Compute the configuration paths (`loopmodes.analysis.paths.compute_paths`);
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
        If an RRRRS's loop closes for no theta_1, or the RRRRS is degenerate.
    """
    say = progress or (lambda message: None)
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[name] = now - clock
        clock = now

    rrrrs = qme_applies(mechanism)  # an RRRRS without an idle joint: the paper's method
    singular = None
    if modes and engine == "singular":
        say(f"Singular started in the background (limit {timeout:g} s)")
        singular = start_singular(mechanism, timeout=timeout, binary=binary)
    qme = qme_part(mechanism, grid=grid, progress=say) if rrrrs else None
    lap("qme")
    found, error = None, None
    if modes:
        options = {"branches": qme.branches, "singular": singular} if qme else {}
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
    if qme is not None and found is not None:
        qme = QMEAnalysis(
            qme.case, qme.coefficients, qme.vanishing, qme.branches, paper_claims(found)
        )
    if paths:
        say("paths along every mode and through every transition")
    computed = _paths(mechanism, found, qme, paths, deadline)
    lap("paths")
    return Analysis(
        mechanism=mechanism,
        modes=found,
        modes_error=error,
        paths=computed,
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
        timings=timings,
        qme=qme,
    )


def from_modes(
    mechanism: Mechanism,
    modes: ModeAnalysis,
    *,
    qme: QMEAnalysis | None = None,
    paths: bool = True,
    deadline: Deadline | None = None,
) -> Analysis:
    """An `Analysis` of modes found elsewhere (read from JSON, or built by hand).

    Parameters
    ----------
    mechanism : Mechanism
    modes : ModeAnalysis
    qme : QMEAnalysis, optional
    paths : bool
        Compute the paths along the modes and through the transitions.
    deadline : loopmodes.limits.Deadline, optional

    Returns
    -------
    Analysis
    """
    begin = time.perf_counter()
    computed = _paths(mechanism, modes, qme, paths, deadline)
    return Analysis(
        mechanism=mechanism,
        modes=modes,
        modes_error=None,
        paths=computed,
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
        timings={"paths": time.perf_counter() - begin},
        qme=qme,
    )


def qme_part(mechanism: Mechanism, *, grid: int = 1440, progress=None) -> QMEAnalysis:
    """The paper's method for an RRRRS: coefficient curves, vanishing angles, branches.

    Raises
    ------
    InputError
        If the RRRRS is degenerate, or if its loop closes for no theta_1.
    """
    say = progress or (lambda message: None)
    say("coefficients")
    curves = coefficient_curves(mechanism)
    say("vanishing configurations (exact)")
    vanishing = find_vanishing(mechanism)
    say(f"branches ({grid} grid nodes, ends refined by bisection)")
    branches = trace_branches(mechanism, grid=grid, vanishing=vanishing)
    if not branches.branches and not vanishing.points and not vanishing.everywhere:
        raise InputError(
            "the loop closes for no theta_1: the spherical joint centre is out of reach of "
            "the chain (expected a centre the chain can reach)",
            source=mechanism.source,
            field="closure.center",
        )
    return QMEAnalysis(
        case=qme_case(mechanism), coefficients=curves, vanishing=vanishing, branches=branches
    )


def qme_case(mechanism: Mechanism) -> str:
    """Which form the QME takes: ``"parallel34"`` (sin alpha_3 = 0), ``"a3zero"``
    (a_3 = 0) or ``"quartic"`` (as `loopmodes.families.rrrrs.solver` classifies it)."""
    dh = mechanism.dh
    if dh.sin_alpha[2] == 0:
        return "parallel34"
    if dh.a[2] == 0:
        return "a3zero"
    return "quartic"


def coefficient_curves(mechanism: Mechanism, samples: int = COEFFICIENT_SAMPLES):
    """phi_0..phi_4 over the theta_1 circle, with the paper's normalisation."""
    theta1 = np.linspace(-np.pi, np.pi, samples)
    phi = coefficients_at(chain_values(mechanism), np.cos(theta1), np.sin(theta1))
    max_abs = np.abs(phi).max(axis=0)
    zero = max_abs <= 1e-12 * max(max_abs.max(), 1e-300)
    for array in (theta1, phi, max_abs, zero):
        array.setflags(write=False)
    return CoefficientCurves(theta1=theta1, phi=phi, max_abs=max_abs, identically_zero=zero)


def _paths(mechanism, modes, qme, wanted, deadline) -> Paths:
    if not wanted:
        return Paths(length_scale=mechanism.length_scale)
    branches = qme.branches if qme is not None else None
    return compute_paths(mechanism, modes, branches, deadline=deadline)
