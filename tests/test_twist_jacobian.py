"""Singular configurations of 1-DOF modes on routes other than elimination: where the
loop's twist Jacobian drops rank, checked against the numerical Jacobian.

- A configuration of a 1-DOF mode is first-order singular exactly where the loop's
  Jacobian has rank below n - 1: computed here from `loop_jacobian` (finite-dimensional
  linear algebra on the closure residual, not the exact minors) by its singular values.
- Where two modes meet (a transition) the rank drops (two independent velocities): the
  Sarrus's 1-DOF modes meet its 2-DOF mode, and every such point is listed as a
  transition, not as a singular configuration inside a mode.
- The orthogonal Bricard's one mode: its singular values along the traced mode stay away
  from zero, so the exact answer "no singular configuration" must hold.
"""

from __future__ import annotations

import numpy as np
import pytest

from loopmodes.algebra.evaluate import numeric_polynomial
from loopmodes.algebra.polynomials import loop_ideal, trig_point
from loopmodes.algebra.twist_jacobian import rank_drop_equations
from loopmodes.analysis.general import find_modes_general
from loopmodes.kinematics.jacobian import loop_jacobian
from loopmodes.model.mechfile import load

pytest.importorskip("flint")


def numerical_rank(mechanism, theta) -> int:
    values = np.linalg.svd(loop_jacobian(mechanism, np.asarray(theta)), compute_uv=False)
    return int(np.sum(values > 1e-7 * values[0]))


def test_minors_vanish_exactly_where_the_numerical_rank_drops():
    mechanism = load("sarrus")
    result = find_modes_general(mechanism)
    ideal = loop_ideal(mechanism)
    minors = [numeric_polynomial(e, ideal.ring)
              for e in rank_drop_equations(mechanism, 1, values=ideal.values)]  # fmt: skip
    assert minors
    n = mechanism.n_joints
    for t in result.transitions:
        assert numerical_rank(mechanism, t.theta) < n - 1
        point = trig_point(np.array(t.theta))
        assert max(abs(m(point)) for m in minors) < 1e-8
    one_dof = [m for m in result.modes if m.dof == 1]
    assert one_dof
    for mode in one_dof:
        for sample in mode.samples:
            if numerical_rank(mechanism, sample.theta) == n - 1:
                point = trig_point(np.array(sample.theta))
                assert max(abs(m(point)) for m in minors) > 1e-6


def test_sarrus_meetings_are_transitions_not_singular_configurations():
    result = find_modes_general(load("sarrus"))
    assert not result.singular
    notes = " ".join(result.engine_notes)
    assert "are transitions (listed there)" in notes


def test_orthogonal_bricard_has_no_singular_configuration():
    mechanism = load("bricard-orthogonal")
    result = find_modes_general(mechanism)
    (mode,) = result.modes
    assert mode.dof == 1 and mode.route == "elimination"  # the Noether-position proof
    assert result.singular_known and not result.singular
    points = np.concatenate([b.points for b in mode.branches])
    ranks = {numerical_rank(mechanism, theta) for theta in points[:: max(1, len(points) // 200)]}
    assert ranks == {mechanism.n_joints - 1}
