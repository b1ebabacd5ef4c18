"""A curve proved isomorphic to its projection onto two joints (`algebra.plane_model`),
and the exact circuit count it gives on a six-joint loop.

Expected answers come from outside the code under test:

- hand constructions on a torus of three joints: the circle theta1 = theta2 = theta3
  (its projection onto joints 1, 2 is the circle theta1 = theta2, one-to-one), and the
  circle (theta1, theta2, theta3) = (2 phi, 2 phi, phi), whose projection is two-to-one
  (phi and phi + pi have the same image), so no plane model may exist;
- for the line-symmetric Bricard, an independent continuation written here (hand D-H
  products, scipy's least squares) that follows each circuit's configuration through a
  full turn of theta1: it must come back to its start, and the two
  circuits must sweep disjoint ranges of theta3 (so they are two different pieces).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import least_squares

import loopmodes
from loopmodes.algebra.plane_model import plane_model
from loopmodes.algebra.projection import Projection
from loopmodes.algebra.torsion_hint import CurveHint
from loopmodes.algebra.torus_prime import torus_prime
from loopmodes.analysis.general import find_modes_general
from loopmodes.limits import Deadline

from independent import chain_frames
from toy_projections import toy_projection

CIRCLES = ("c1^2+s1^2-1", "c2^2+s2^2-1", "c3^2+s3^2-1")


def diagonal_hint(projection: Projection) -> CurveHint:
    """theta1 = theta2 in half-angle form: t1 - t2 (written by hand)."""
    return CurveHint((1, 2), "t1-t2", torus_prime("t1-t2", projection))


def test_a_one_to_one_projection_is_a_plane_model(singular):
    projection = toy_projection(["c2-c1", "s2-s1", "c3-c1", "s3-s1"])
    model = plane_model(("c2-c1", "s2-s1", "c3-c1", "s3-s1", *CIRCLES), projection,
                        diagonal_hint(projection), timeout=60)  # fmt: skip
    assert model is not None and model.joints == (1, 2)
    angles = model.kept_angles(0.7, 0.7, projection)
    assert angles[3] == pytest.approx(0.7, abs=1e-12)


def test_a_two_to_one_projection_is_not(singular):
    """(2 phi, 2 phi, phi): c1 = c3^2 - s3^2, s1 = 2 s3 c3; joint 3 is not a function of
    joints 1, 2 (phi and phi + pi)."""
    curve = ("c2-c1", "s2-s1", "c1-(c3^2-s3^2)", "s1-2*s3*c3", *CIRCLES)
    projection = toy_projection(list(curve[:4]))
    assert plane_model(curve, projection, diagonal_hint(projection), timeout=60) is None


def test_a_wrong_curve_equation_is_refused(singular):
    """The hint theta1 = -theta2 does not vanish on the circle theta1 = theta2 = theta3."""
    projection = toy_projection(["c2-c1", "s2-s1", "c3-c1", "s3-s1"])
    wrong = CurveHint((1, 2), "t1+t2", torus_prime("t1+t2", projection))
    curve = ("c2-c1", "s2-s1", "c3-c1", "s3-s1", *CIRCLES)
    assert plane_model(curve, projection, wrong, timeout=60) is None


def _follow(rows, start: np.ndarray, steps: int = 400) -> np.ndarray:
    """Configurations along a full turn of theta1 from ``start`` (continuation in theta1,
    the other joints by least squares on the closure T_1 ... T_6 = I)."""

    def residual(rest, theta1):
        end = chain_frames(rows, np.concatenate([[theta1], rest]))[-1]
        return (end - np.eye(4))[:3].ravel()

    path, rest = [start], start[1:].copy()
    for theta1 in start[0] + np.linspace(0, 2 * np.pi, steps + 1)[1:]:
        rest = least_squares(residual, rest, args=(theta1,), xtol=1e-15, ftol=1e-15, gtol=1e-15).x
        assert np.abs(residual(rest, theta1)).max() < 1e-7
        path.append(np.concatenate([[theta1], rest]))
    return np.array(path)


def test_line_symmetric_bricard_circuits_are_counted_exactly(singular):
    mechanism = loopmodes.load("bricard-line-symmetric")
    found = find_modes_general(mechanism, deadline=Deadline.after(120))
    (mode,) = found.modes
    assert found.certified and mode.circuits == 2
    assert "isomorphic to its projection onto joints 1, 2" in mode.circuits_proof
    rows = [(float(j.alpha), float(j.a), float(j.d)) for j in mechanism.exact_joints()]
    ranges = []
    for circuit in mode.circuit_list:
        start = np.array(circuit.configuration)
        assert np.abs(chain_frames(rows, start)[-1] - np.eye(4)).max() < 1e-9
        path = _follow(rows, start)
        back = np.angle(np.exp(1j * (path[-1] - start)))
        assert np.abs(back).max() < 1e-6  # a full turn of theta1 closes the circuit
        theta3 = np.angle(np.exp(1j * path[:, 2]))
        ranges.append((theta3.min(), theta3.max()))
    (_, high1), (low2, _) = sorted(ranges)
    assert high1 < low2  # two pieces: theta3 never takes a value of the other


def test_line_symmetric_bricard_has_no_plane_model_on_joints_1_and_4(singular):
    """Along its mode theta4 = theta1 (the line symmetry: theta_{i+3} = theta_i; Baker,
    "The Bricard linkages", 1980): the projection onto joints 1, 4 is one circle, onto
    which the two circuits cannot map one-to-one. Onto joints 2, 3 it can."""
    from loopmodes.algebra.polynomials import loop_ideal
    from loopmodes.algebra.projection import project
    from loopmodes.algebra.real_circuits import count_circuits
    from loopmodes.algebra.torsion_hint import curve_hint
    from loopmodes.algebra.torus import torus_components

    projection = project(loop_ideal(loopmodes.load("bricard-line-symmetric")), timeout=60)
    proved, _ = torus_components(projection, timeout=120)
    lifts = set(projection.lift_equations)
    curve = tuple(g for g in proved[0].prime.generators if g not in lifts)
    models = {}
    for pair in ((1, 4), (2, 3)):
        hint = curve_hint(projection, timeout=60, joints=pair)
        models[pair] = plane_model(curve, projection, hint, timeout=60)
    assert models[(1, 4)] is None
    model = models[(2, 3)]
    assert model is not None
    assert count_circuits(model.factor, ("t2", "t3")).count == 2
