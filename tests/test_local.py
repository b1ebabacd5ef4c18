"""Local mobility: first order against finite differences of hand-written kinematics, the
higher-order test against hand-derived modes and transitions, and the error paths.

The local test never looks at a decomposition; its answers are compared with the hand
parametrizations of test_modes.py and the first-order DOF of finite differences.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_algebra_singular import GENERIC_PARAMETERS, TABLES, first_order_dof
from test_modes import EXPECTED

import loopmodes
import loopmodes.model.mechfile
from loopmodes.analysis.local import local_mobilities, local_mobility
from loopmodes.cli import main
from loopmodes.errors import InputError
from loopmodes.kinematics.jacobian import loop_jacobian as jacobian

from independent import chain_frames, random_rrrrs

PI = np.pi
PERPENDICULAR = loopmodes.load("rrrrs-perpendicular")


def fd_jacobian(rows, theta, h=1e-6) -> np.ndarray:
    """Central differences of O_4 by explicit 4x4 products."""
    cols = []
    for k in range(4):
        e = np.zeros(4)
        e[k] = h
        plus = chain_frames(rows, theta + e)[-1][:3, 3]
        minus = chain_frames(rows, theta - e)[-1][:3, 3]
        cols.append((plus - minus) / (2 * h))
    return np.array(cols).T


def test_jacobian_against_finite_differences(rng):
    for seed in range(3):
        mech, rows, _pose = random_rrrrs(np.random.default_rng(seed))
        thetas = rng.uniform(-PI, PI, size=(5, 4))
        for theta in thetas:
            np.testing.assert_allclose(jacobian(mech, theta), fd_jacobian(rows, theta), atol=1e-8)


# Hand points (test_modes.py): generic points of A..E and the five transitions.
GENERIC = {
    "A": ((PI / 4, 0.3, -1.2, PI / 4), 2, 2, "regular"),
    "B": ((-PI / 4, 0.7, PI / 2, 3 * PI / 4), 1, 1, "regular"),
    "C": ((3 * PI / 4, -PI / 2, 0.4, -PI / 4), 1, 1, "regular"),
    "E": ((0.3, -PI / 2, PI / 2, PI / 2 - 0.3), 1, 2, "singular"),  # non-reduced: 1st order 2
}
TRANSITIONS = {
    "A n E": ((PI / 4, -PI / 2, PI / 2, PI / 4), [2, 1]),
    "A n D": ((PI / 4, PI / 2, -PI / 2, PI / 4), [2, 1]),
    "D n E": ((-3 * PI / 4, -PI / 2, PI / 2, -3 * PI / 4), [1, 1]),
    "B n E": ((-PI / 4, -PI / 2, PI / 2, 3 * PI / 4), [1, 1]),
    "C n E": ((3 * PI / 4, -PI / 2, PI / 2, -PI / 4), [1, 1]),
}


@pytest.mark.parametrize("label", list(GENERIC))
def test_generic_points_of_the_perpendicular_modes(label):
    theta, dof, first, kind = GENERIC[label]
    result = local_mobility(PERPENDICULAR, theta)
    assert result.first_order_dof == first == first_order_dof("rrrrs-perpendicular",
                                                               np.array(theta))  # fmt: skip
    assert result.local_dof == dof
    assert result.classification == kind
    assert result.branch_dimensions == [dof]


@pytest.mark.parametrize("label", list(TRANSITIONS))
def test_transitions_of_the_perpendicular(label):
    theta, dims = TRANSITIONS[label]
    result = local_mobility(PERPENDICULAR, theta)
    assert result.classification == "transition"
    assert result.branch_dimensions == dims
    assert result.local_dof == max(dims)
    assert result.first_order_dof > result.local_dof or len(dims) > 1


def test_smooth_mode_point_is_regular():
    theta = loopmodes.solve(PERPENDICULAR, [2.0]).configurations(0)
    smooth = next(t for t in theta if abs(abs(t[1]) - PI / 2) > 0.1)  # not the folded mode
    result = local_mobility(PERPENDICULAR, smooth)
    assert (result.local_dof, result.first_order_dof, result.classification) == (1, 1, "regular")
    (branch,) = result.branches
    assert branch.half_branches == 2  # passes through
    # its tangent is the kernel of the Jacobian (hand FD Jacobian)
    kernel = np.linalg.svd(fd_jacobian(TABLES["rrrrs-perpendicular"], smooth))[2][-1]
    assert abs(abs(float(branch.tangent[0] @ kernel)) - 1) < 1e-3


@pytest.mark.parametrize(("name", "singular"), [("rrrrs-perpendicular", 3), ("rrrrs-parallel", 0)])
def test_local_dof_is_the_hand_dof_on_every_mode(name, singular):
    """Independent of the decomposition: at generic points of each hand mode (test_modes.py,
    three per mode) the higher-order test gives the mode's DOF, and says "singular"
    exactly where the first-order DOF (finite differences of 4x4 products) exceeds it:
    on the perpendicular folded mode E only (its three points)."""
    mech = loopmodes.load(name)
    points, dofs = [], []
    for dof, _, param in EXPECTED[name]:
        for u, v in GENERIC_PARAMETERS:
            points.append(param(u, v))
            dofs.append(dof)
    results = local_mobilities(mech, np.array(points), seed=5)
    seen = 0
    for theta, dof, result in zip(points, dofs, results, strict=True):
        first = first_order_dof(name, np.array(theta))
        assert result.local_dof == dof
        assert result.first_order_dof == first
        assert result.classification == ("singular" if first > dof else "regular")
        seen += first > dof
    assert seen == singular


def test_random_architecture_regular():
    mech, _rows, pose = random_rrrrs(np.random.default_rng(3))
    result = local_mobility(mech, pose)
    assert result.residual < 1e-9
    assert (result.local_dof, result.classification) == (1, "regular")


def test_configuration_must_close():
    with pytest.raises(InputError, match=r"does not close the loop"):
        local_mobility(PERPENDICULAR, (0.1, 0.2, 0.3, 0.4))
    with pytest.raises(InputError, match=r"expected 4 joint angles"):
        local_mobility(PERPENDICULAR, (0.1, 0.2, 0.3))
    with pytest.raises(InputError, match=r"finite"):
        local_mobility(PERPENDICULAR, (np.nan, 0.2, 0.3, 0.4))


def test_cli_local_json(capsys):
    code = main(["local", "rrrrs-perpendicular", "--theta", "-45", "30", "90", "135", "--json"])
    out, _err = capsys.readouterr()
    assert code == 0
    doc = json.loads(out)
    assert doc["first_order_dof"] == 1 and doc["local_dof"] == 1
    assert doc["classification"] == "regular"
    assert doc["theta"] == pytest.approx(np.radians([-45, 30, 90, 135]).tolist())
    code = main(["local", "rrrrs-perpendicular", "--theta", "45", "-90", "90", "45"])
    out, _ = capsys.readouterr()
    assert code == 0
    assert "Classification: transition" in out and "instantaneous DOF 3" in out


def test_cli_local_bad_input_exit_2(capsys):
    code = main(["local", "rrrrs-perpendicular", "--theta", "10", "20", "30", "40"])
    _, err = capsys.readouterr()
    assert code == 2
    assert "--theta" in err and "does not close the loop" in err and "Traceback" not in err
    code = main(["local", "rrrrs-perpendicular", "--theta", "10", "20", "30"])
    _, err = capsys.readouterr()
    assert code == 2
    assert "--theta: expected 4 values (theta1, theta2, theta3, theta4), got 3" in err
    with pytest.raises(SystemExit) as caught:
        main(["local", "rrrrs-perpendicular", "--theta", "10", "20", "30", "inf"])
    assert caught.value.code == 2


def test_cli_local_projects_a_rounded_configuration(capsys):
    """A configuration printed with 4 decimals (as 'solve' prints it) is accepted: it is
    projected onto the loop and the output says by how much."""
    mech = loopmodes.load("rrrrs-perpendicular")
    configs = loopmodes.solve(mech, np.radians([100.0])).configurations(0)

    def rounded(theta):
        return [f"{np.degrees(x):.4f}" for x in theta]

    def residual(text):
        return float(loopmodes.loop_residual(mech, np.radians([float(x) for x in text])))

    rounded = max((rounded(c) for c in configs), key=residual)
    assert residual(rounded) > 1e-8  # refused before (the closure check was 1e-8)
    code = main(["local", "rrrrs-perpendicular", "--theta", *rounded, "--json"])
    out, _ = capsys.readouterr()
    assert code == 0
    data = json.loads(out)
    assert 0 < data["projection"]["moved"] < 1e-5
    assert data["residual"] <= 1e-9 * mech.length_scale


def test_a_three_dimensional_branch_is_seen():
    """RRRRS with O_2 = S for every theta_1, theta_2 and joints 3, 4 parallel with
    a_3 = a_4 (hand derivation in test_modes.THREE_DOF): near theta_4 = pi the set is
    {theta_4 = pi}, a smooth 3-manifold: local DOF 3, regular."""
    from test_modes import THREE_DOF

    mech = loopmodes.model.mechfile.parse_mechanism(THREE_DOF)
    result = local_mobility(mech, [0.3, 1.0, -0.5, np.pi])
    assert (result.first_order_dof, result.local_dof, result.classification) == (3, 3, "regular")
