"""The paper's analysis of one RRRRS: QME summary, vanishing angles, branches.

`analyze` runs the engines once and returns an immutable `QMEAnalysis`; views (text,
JSON, figures, CSV) read from it and never recompute kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loopmodes.branches import BranchEnd, BranchSet, trace_branches
from loopmodes.errors import InputError
from loopmodes.mechanism import Mechanism
from loopmodes.qme import chain_values, coefficients_at
from loopmodes.solver import TOLERANCE, _setup
from loopmodes.vanishing import VanishingSet, find_vanishing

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
    """Everything the paper's method finds for one mechanism.

    Attributes
    ----------
    mechanism : Mechanism
    case : str
        ``"quartic"``; ``"parallel34"`` (sin alpha_3 = 0: the QME is a square, the 2R
        sub-chain has two elbow solutions) or ``"a3zero"``.
    coefficients : CoefficientCurves
    vanishing : VanishingSet
    branches : BranchSet
    tolerance : float
        Closure tolerance relative to ``length_scale``.
    length_scale : float
    """

    mechanism: Mechanism
    case: str
    coefficients: CoefficientCurves
    vanishing: VanishingSet
    branches: BranchSet
    tolerance: float
    length_scale: float

    def ends(self) -> list[BranchEnd]:
        """Distinct branch ends."""
        return self.branches.ends()

    def __repr__(self) -> str:
        points = ", ".join(p.exact or f"{p.theta1:.6f}" for p in self.vanishing.points)
        return (
            f"QMEAnalysis({self.mechanism.name}: {self.case} QME, "
            f"vanishing at theta1 = [{points}] ({self.vanishing.method}), "
            f"{len(self.branches.branches)} branches, {len(self.ends())} branch ends, "
            f"tolerance {self.tolerance:g} x {self.length_scale:g})"
        )


def analyze(mechanism: Mechanism, *, grid: int = 1440, progress=None) -> QMEAnalysis:
    """Run the paper's method on an RRRRS: coefficients, vanishing angles, branches.

    Parameters
    ----------
    mechanism : Mechanism
    grid : int, optional
        Grid nodes on the theta_1 circle for the branches.
    progress : callable, optional
        Called with a short message before each stage (the CLI prints them on stderr).

    Returns
    -------
    QMEAnalysis

    Raises
    ------
    InputError
        If the mechanism is not an RRRRS, or if its loop closes for no theta_1.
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
    setup = _setup(mechanism, TOLERANCE, vanishing)
    return QMEAnalysis(
        mechanism=mechanism,
        case=setup.case,
        coefficients=curves,
        vanishing=vanishing,
        branches=branches,
        tolerance=setup.tolerance,
        length_scale=setup.length_scale,
    )


def coefficient_curves(mechanism: Mechanism, samples: int = COEFFICIENT_SAMPLES):
    """phi_0..phi_4 over the theta_1 circle, with the paper's normalisation."""
    theta1 = np.linspace(-np.pi, np.pi, samples)
    phi = coefficients_at(chain_values(mechanism), np.cos(theta1), np.sin(theta1))
    max_abs = np.abs(phi).max(axis=0)
    zero = max_abs <= 1e-12 * max(max_abs.max(), 1e-300)
    for array in (theta1, phi, max_abs, zero):
        array.setflags(write=False)
    return CoefficientCurves(theta1=theta1, phi=phi, max_abs=max_abs, identically_zero=zero)
