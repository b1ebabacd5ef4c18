"""The paper's method for an RRRRS (Ruggiu and Kong 2018): the coefficient curves of the
quartic motion equation (QME), the angles where all its coefficients vanish, the branches
theta_2(theta_1), and the paper's claims beside the modes found.

`qme_part` computes it as a `QMEAnalysis`, the family's part of an analysis
(`loopmodes.analysis.analyze.Analysis.method`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from loopmodes.errors import InputError
from loopmodes.families.rrrrs.branches import BranchEnd, BranchSet, trace_branches
from loopmodes.families.rrrrs.claims import Claim, paper_claims
from loopmodes.families.rrrrs.qme import chain_values, coefficients_at
from loopmodes.families.rrrrs.vanishing import VanishingSet, find_vanishing
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import DIVISOR_FLOOR, NEGLIGIBLE_COEFFICIENT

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

    def with_modes(self, modes) -> QMEAnalysis:
        """The same, with the paper's claims beside the modes found
        (`loopmodes.analysis.result.ModeAnalysis`)."""
        return replace(self, paper=paper_claims(modes))

    def __repr__(self) -> str:
        points = ", ".join(p.exact or f"{p.theta1:.6f}" for p in self.vanishing.points)
        return (
            f"QMEAnalysis({self.case} QME, vanishing at theta1 = [{points}] "
            f"({self.vanishing.method}), {len(self.branches.branches)} branches, "
            f"{len(self.ends())} branch ends, {len(self.paper)} claims of the paper)"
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
    zero = max_abs <= NEGLIGIBLE_COEFFICIENT * max(max_abs.max(), DIVISOR_FLOOR)
    for array in (theta1, phi, max_abs, zero):
        array.setflags(write=False)
    return CoefficientCurves(theta1=theta1, phi=phi, max_abs=max_abs, identically_zero=zero)
