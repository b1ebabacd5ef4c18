"""Chains closed by a spherical joint on the elimination route (the spherical projection).

Expected answers come from outside the route:

- configurations found here by least squares on hand-written 4 x 4 products (the end of
  the chain at the centre), whose Jacobian rank gives the DOF, and at which the
  projection's condition must vanish and its lifts give back the eliminated joints;
- the witness slice (msolve on random rational slices of the whole loop ideal, another
  independent computation) for the number, dimension and degree of the top-dimensional
  components;
- by hand: in the perpendicular RRRRS of the paper the centre can lie on axis 3, whose
  joint is then free (the 2-DOF mode theta1 = theta4 = pi/4), so the projection is not
  injective and must be declined; the parallel RRRRS has sin(alpha_3) = 0, so joint 4
  has no polynomial lift.
"""

from __future__ import annotations

import numpy as np
import pytest

import loopmodes
from loopmodes.algebra.evaluate import numeric_polynomial
from loopmodes.algebra.polynomials import loop_ideal
from loopmodes.algebra.projection import NoProjection
from loopmodes.algebra.spherical_projection import project_spherical
from loopmodes.algebra.torus import torus_components
from loopmodes.algebra.witness import witness_outline
from loopmodes.analysis.general import find_modes_general
from loopmodes.limits import Deadline

from independent import chain_frames, least_squares_configurations

PI = np.pi
RRRRRS = "benchmarks/loops/rrrrrs-generic.toml"


def rows_of(mechanism):
    return [(float(j.alpha), float(j.a), float(j.d)) for j in mechanism.exact_joints()]


def closing_configurations(mechanism, count, seed=0):
    """Configurations whose end O_n is the centre, by least squares on hand-written D-H
    products, with the rank of the closure's Jacobian there (central differences)."""
    rows, center = rows_of(mechanism), mechanism.dh.center

    def residual(theta):
        return chain_frames(rows, theta)[-1][:3, 3] - center

    return least_squares_configurations(residual, len(rows), count, seed)


def trig(theta, ring) -> np.ndarray:
    """The ring's variables c1, s1, ... at joint angles theta."""
    return np.ravel(np.column_stack([np.cos(theta), np.sin(theta)]))[: len(ring.variables)]


def test_condition_and_lifts_hold_at_independent_configurations(singular):
    """At configurations closing the loop (found without the route), the condition on the
    kept joints vanishes, the polynomial lift gives joint n and atan2 of the rational
    lift's numerators gives joint n - 1."""
    for name in (RRRRRS, "rrrrs-generic-rational"):
        mechanism = loopmodes.load(name)
        projection = project_spherical(loop_ideal(mechanism), timeout=60)
        n = mechanism.n_joints
        assert projection.kept == tuple(range(1, n - 1)) and projection.hypersurface
        ring = projection.ring
        main = numeric_polynomial(projection.main, ring)
        lifts = {v: numeric_polynomial(p, ring) for v, p in projection.lifts}
        denominator = numeric_polynomial(projection.denominator, ring)
        found = closing_configurations(mechanism, 4)
        assert len(found) == 4
        for theta, _ in found:
            x = trig(theta, ring)
            assert abs(float(main(x))) < 1e-8, name
            assert abs(float(lifts[f"c{n}"](x)) - np.cos(theta[n - 1])) < 1e-8
            assert abs(float(lifts[f"s{n}"](x)) - np.sin(theta[n - 1])) < 1e-8
            assert float(denominator(x)) > 0
            angle = np.arctan2(float(lifts[f"s{n - 1}"](x)), float(lifts[f"c{n - 1}"](x)))
            assert abs(np.angle(np.exp(1j * (angle - theta[n - 2])))) < 1e-7, name


def test_generic_rrrrrs_is_one_certified_two_dof_mode(singular):
    mechanism = loopmodes.load(RRRRRS)
    found = find_modes_general(mechanism, deadline=Deadline.after(120))
    assert found.engine == "elimination" and found.certified
    assert [m.dof for m in found.modes] == [2] and not found.isolated
    assert any("joints 4 and 5 eliminated" in note for note in found.engine_notes)
    rows, center = rows_of(mechanism), mechanism.dh.center
    for s in found.modes[0].samples:
        assert np.abs(chain_frames(rows, s.theta)[-1][:3, 3] - center).max() < 1e-9
    # independent closing configurations have a rank-3 Jacobian: 2 DOF
    assert {rank for _, rank in closing_configurations(mechanism, 3)} == {3}
    # the witness slice of the whole loop ideal: one top-dimensional component, same degree
    outline = witness_outline(loop_ideal(mechanism), timeout=60)
    assert outline.dimension == 2 and outline.count == 1
    if found.modes[0].degree is not None:
        assert found.modes[0].degree == outline.degrees[0]


def test_generic_rrrrs_on_the_core_is_the_witness_answer(singular):
    """The RRRRS of the presets through the core's route (not the family's): one certified
    1-DOF mode with the witness slice's degree."""
    mechanism = loopmodes.load("rrrrs-generic-rational")
    ideal = loop_ideal(mechanism)
    proved, _ = torus_components(project_spherical(ideal, timeout=60), timeout=60)
    assert [p.prime.dimension for p in proved] == [1]
    found = find_modes_general(mechanism, deadline=Deadline.after(120), engine="elimination")
    assert found.certified and [m.dof for m in found.modes] == [1]
    outline = witness_outline(ideal, timeout=60)
    assert outline.dimension == 1 and outline.count == 1
    assert found.modes[0].degree == outline.degrees[0]


@pytest.mark.parametrize(
    ("name", "reason"),
    [("rrrrs-perpendicular", "can be zero"), ("rrrrs-parallel", r"sin\(alpha_3\) = 0")],
)
def test_chains_the_projection_cannot_treat_are_declined_and_say_why(singular, name, reason):
    with pytest.raises(NoProjection, match=reason):
        project_spherical(loop_ideal(loopmodes.load(name)), timeout=60)
