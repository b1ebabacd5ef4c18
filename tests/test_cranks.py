"""Cranks and limit positions of four-bars, against Grashof's theorem and hand geometry.

Planar four-bar with links a1 (joints 1-2), a2 (2-3), a3 (3-4), a4 (4-1); theta_k is the
angle at joint k between the links meeting there.

- Grashof (s + l < p + q): the shortest link turns fully relative to both neighbours, so
  the two joints at its ends are cranks; the other two rock. Non-Grashof: no joint turns
  fully (a triple rocker).
- A joint k of a four-bar stops exactly when the two links meeting at the opposite joint
  k + 2 are collinear (theta_{k+2} = 0 or 180 deg): then the two triangles through the
  diagonal degenerate and joint k's angle is extreme.
- At a limit position the loop's velocity (the null vector of the loop Jacobian) has no
  component along joint k: checked numerically, independently of the exact equations.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from loopmodes.analysis.general import find_modes_general
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import loop_jacobian
from loopmodes.model.mechfile import parse_mechanism

pytest.importorskip("flint")


def four_bar(lengths):
    joints = "".join(f"\n[[joints]]\nalpha = 0\na = {a}\nd = 0\n" for a in lengths)
    text = f'name = "four-bar"\nangle_unit = "rad"\n{joints}\n[closure]\ntype = "rigid"\n'
    mechanism = parse_mechanism(text)
    return find_modes_general(mechanism), mechanism


def velocity(mechanism, theta) -> np.ndarray:
    """Unit null vector of the loop Jacobian (the direction of motion)."""
    _, _, vt = np.linalg.svd(loop_jacobian(mechanism, np.asarray(theta)))
    return vt[-1]


def check_limits(mechanism, limits):
    for j in limits:
        k = int(j.joint.removeprefix("theta")) - 1
        opposite = (k + 2) % 4
        for theta in j.positions:
            assert loop_residual(mechanism, np.asarray(theta)) < 1e-9
            assert abs(velocity(mechanism, theta)[k]) < 1e-7
            assert min(abs(np.sin(theta[opposite])), 1.0) < 1e-7  # opposite joint flat


def test_grashof_crank_rocker_turns_the_joints_at_the_shortest_link():
    analysis, mechanism = four_bar((2, 5, 4, 6))  # shortest a1: joints 1 and 2
    limits = {j.joint: j for j in analysis.joint_limits}
    assert set(limits) == {"theta1", "theta2", "theta3", "theta4"}
    assert limits["theta1"].crank and limits["theta2"].crank
    assert not limits["theta3"].crank and not limits["theta4"].crank
    # two assembly circuits, the rocking joint stops twice on each
    assert len(limits["theta3"].positions) == 4 and len(limits["theta4"].positions) == 4
    assert all(j.certified for j in limits.values())
    check_limits(mechanism, limits.values())
    # the traced ranges end where the exact limits are
    ranges = analysis.modes[0].ranges["theta4"]
    ends = sorted(x for arc in ranges for x in arc)
    assert np.allclose(ends, sorted(limits["theta4"].values), atol=1e-3)


def test_non_grashof_four_bar_is_a_triple_rocker():
    analysis, mechanism = four_bar((5, 6, 4, 8))
    assert len(analysis.joint_limits) == 4
    assert not any(j.crank for j in analysis.joint_limits)
    for j in analysis.joint_limits:
        assert len(j.positions) == 2  # one circuit: each joint stops twice
    check_limits(mechanism, analysis.joint_limits)


def test_joint_limits_survive_json():
    analysis, _ = four_bar((2, 5, 4, 6))
    again = ModeAnalysis.from_json(json.loads(json.dumps(analysis.to_json())))
    assert again.joint_limits == analysis.joint_limits


def test_rrrrs_limit_positions_are_the_folds_of_its_branches():
    """A loop closed by a spherical joint (the twisted perpendicular RRRRS of
    `test_rrrrs_acnodes`): theta1 stops exactly at the folds of the branches of
    theta2(theta1) that the QME tracer finds (an independent computation), and at every
    limit position the test's own centre Jacobian (central differences of hand-written
    D-H products, 3 x 4) has a null vector without a component along the joint that
    stops. The acnode (-90, -90, 90, 180) is no limit position: nothing moves there."""
    from test_rrrrs_acnodes import ACNODE, ROWS, TEXT

    from loopmodes.analysis.modes import find_modes
    from loopmodes.families.rrrrs.branches import trace_branches

    from independent import chain_frames

    mechanism = parse_mechanism(TEXT)
    found = find_modes(mechanism)
    assert found.engine == "structured"
    limits = {j.joint: j for j in found.joint_limits}
    assert sorted(limits) == ["theta1", "theta2", "theta3", "theta4"]
    folds = sorted(e.theta1 for e in trace_branches(mechanism).ends() if e.kind == "fold")
    stops = sorted(float(np.angle(np.exp(1j * q[0]))) for q in limits["theta1"].positions)
    assert len(stops) == len(folds) == 8
    assert np.allclose(stops, folds, atol=1e-6)

    def centre(theta):
        return chain_frames(ROWS, theta)[-1][:3, 3]

    h = 1e-6
    for j in found.joint_limits:
        k = int(j.joint.removeprefix("theta")) - 1
        for q in map(np.asarray, j.positions):
            assert np.abs(centre(q) - [1.0, 0.0, 0.0]).max() < 1e-9
            assert np.abs(np.angle(np.exp(1j * (q - ACNODE)))).max() > 1e-3
            jac = np.column_stack([(centre(q + h * e) - centre(q - h * e)) / (2 * h)
                                   for e in np.eye(4)])  # fmt: skip
            _, sigma, vt = np.linalg.svd(jac)
            assert sigma[-1] > 1e-6 * sigma[0]  # rank 3: one direction of motion
            assert abs(vt[-1][k]) < 1e-6
