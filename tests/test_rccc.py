"""The RCCC preset (a spatial loop with prismatic joints), against its known structure.

Yang and Freudenstein (1964), Duffy (1980): the rotations of an RCCC close by themselves,
so its four angles obey the loop of the spherical four-bar with the same twists, and for
given angles the three slides solve a linear system (the translation part of the loop).
So, checked here independently of the analysis:

- every sample's angles close the spherical loop Rz Rx Rz Rx Rz Rx Rz Rx = I (numpy);
- every sample's slides are the solution of that linear system (solved in the test);
- the modes, circuits and limit positions of the angles are those of the spherical
  four-bar, analysed by another route (the elimination route, circuits counted exactly)
  and predicted by Grashof's rule for spherical four-bars (shortest + longest twist <=
  the other two: two circuits, the joints at the shortest link turn fully).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import loopmodes
from loopmodes.analysis.general import find_modes_general
from loopmodes.kinematics.forward import loop_residual
from loopmodes.model.mechfile import parse_mechanism

pytest.importorskip("flint")

COSINES = (12 / 13, 3 / 5, 5 / 13, 8 / 17)
"""cos of the twists alpha_1, alpha_3, alpha_5, alpha_7 (the spherical four-bar's links)."""
LENGTHS = (1.0, 2.0, 3.0, 2.0)
ANGLES, SLIDES = (0, 1, 3, 5), (2, 4, 6)
"""0-based joints: the four rotations, the three slides."""

SPHERICAL = """
name = "spherical-of-rccc"
angle_unit = "rad"
[closure]
type = "rigid"
""" + "".join(
    f'[[joints]]\nalpha = "acos({c})"\na = 0\nd = 0\n' for c in ("12/13", "3/5", "5/13", "8/17")
)


def _rx(c: float, s: float) -> np.ndarray:
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _rz(t: float) -> np.ndarray:
    return np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])


def _spherical_residual(angles) -> float:
    product = np.eye(3)
    for t, c in zip(angles, COSINES, strict=True):
        product = product @ _rz(t) @ _rx(c, math.sqrt(1 - c * c))
    return float(np.abs(product - np.eye(3)).max())


def _slides(angles) -> np.ndarray:
    """The slides (d3, d5, d7) closing the translation part for given angles: the end
    position sum_k R_k (d_k z + a_k x) is affine in the slides; solved as a 3 x 3 system."""

    def position(d: np.ndarray) -> np.ndarray:
        rotation, point = np.eye(3), np.zeros(3)
        offsets = (0.0, *d)
        for t, c, a, offset in zip(angles, COSINES, LENGTHS, offsets, strict=True):
            rotation = rotation @ _rz(t)
            point = point + rotation @ np.array([0.0, 0.0, offset])
            point = point + rotation @ np.array([a, 0.0, 0.0])
            rotation = rotation @ _rx(c, math.sqrt(1 - c * c))
        return point

    base = position(np.zeros(3))
    matrix = np.column_stack([position(e) - base for e in np.eye(3)])
    return np.linalg.solve(matrix, -base)


@pytest.fixture(scope="module")
def analysed():
    return find_modes_general(loopmodes.load("rccc"))


def test_rccc_is_one_mode_with_two_circuits(analysed):
    (mode,) = analysed.modes
    assert mode.dof == 1 and analysed.certified
    assert mode.circuits == 2 and mode.circuits_reached
    mechanism = loopmodes.load("rccc")
    for s in mode.samples:
        theta = np.asarray(s.theta)
        assert loop_residual(mechanism, theta) < 1e-9
        assert _spherical_residual(theta[list(ANGLES)]) < 1e-9
        assert np.allclose(theta[list(SLIDES)], _slides(theta[list(ANGLES)]), atol=1e-8)
    # the joints at the shortest twist turn fully; the others rock, on both circuits
    limits = {j.joint: j for j in analysed.joint_limits}
    assert limits["theta1"].crank and limits["theta2"].crank
    for name in ("theta4", "theta6"):
        assert not limits[name].crank and len(limits[name].values) == 4
        arcs = mode.ranges[name]
        assert len(arcs) == 2 and arcs[0][1] < 0 < arcs[1][0]  # one circuit on each side


def test_rccc_angles_are_the_spherical_four_bar(analysed):
    spherical = find_modes_general(parse_mechanism(SPHERICAL, source="spherical-of-rccc"))
    (mode,) = spherical.modes
    assert spherical.engine == "elimination" and mode.circuits_proof  # counted exactly
    assert mode.circuits == analysed.modes[0].circuits == 2
    here = {j.joint: sorted(j.values) for j in analysed.joint_limits}
    there = {j.joint: sorted(j.values) for j in spherical.joint_limits}
    # RCCC joints 4 and 6 are the spherical four-bar's joints 3 and 4
    assert np.allclose(here["theta4"], there["theta3"], atol=1e-9)
    assert np.allclose(here["theta6"], there["theta4"], atol=1e-9)
    slide = {j.joint: j for j in analysed.joint_limits}["d3"]
    assert not slide.crank and len(slide.positions) == 4
    for theta in slide.positions:  # where d3 stops: points of the mode, slides as solved
        theta = np.asarray(theta)
        assert loop_residual(loopmodes.load("rccc"), theta) < 1e-9
        assert np.allclose(theta[list(SLIDES)], _slides(theta[list(ANGLES)]), atol=1e-8)
