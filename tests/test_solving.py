"""The public `loopmodes.solve` for any loop, and the public API's errors.

Expected values come from outside the code under test: the Bennett linkage's one-DOF
motion tan(theta1/2) tan(theta2/2) = sin((alpha2 + alpha1)/2) / sin((alpha2 - alpha1)/2)
(Bennett 1903; the relation of test_solve_general), the parallelogram's two assemblies at
each crank angle (the parallelogram and the anti-parallelogram, by hand), every
configuration checked by explicit 4x4 D-H products (tests/independent.py), and for an
RRRRS the roots of the quartic motion equation found by numpy.roots on coefficients built
here from the loop's forward kinematics.
"""

from __future__ import annotations

import importlib.resources
import inspect

import numpy as np
import pytest

import loopmodes
from loopmodes.errors import InputError

from independent import chain_frames, end_points

PI = np.pi
PERPENDICULAR_ROWS = [
    (-PI / 2, 1 / np.sqrt(2), 0.0),
    (PI / 2, 0.0, -1 / np.sqrt(2)),
    (PI / 2, 1 / np.sqrt(2), 1 / np.sqrt(2)),
    (PI / 2, -1.0, 0.0),
]  # Ruggiu & Kong, Table 1, r = 1; S = (1, 0, 0)


def rows_of(mech):
    return [(float(j.alpha), float(j.a), float(j.d)) for j in mech.exact_joints()]


def rigid_residual(mech, theta) -> float:
    return float(np.abs(chain_frames(rows_of(mech), theta)[-1] - np.eye(4)).max())


def test_bennett_is_solved_along_its_one_dof_motion(singular):
    bennett = loopmodes.load("bennett")
    theta1 = np.array([0.4, 1.0, 2.5])
    found = loopmodes.solve(bennett, theta1)
    assert list(found.count) == [1, 1, 1]
    alpha1, alpha2 = PI / 2, np.arccos(3 / 5)
    ratio = np.sin((alpha2 + alpha1) / 2) / np.sin((alpha2 - alpha1) / 2)
    for n, t in enumerate(theta1):
        (theta,) = found.configurations(n)
        assert theta[0] == pytest.approx(t, abs=1e-12)
        assert np.tan(theta[0] / 2) * np.tan(theta[1] / 2) == pytest.approx(ratio, abs=1e-9)
        assert rigid_residual(bennett, theta) < 1e-12
    assert found.all_configurations().shape == (3, 4)


def test_any_joint_may_be_the_input_and_values_broadcast(singular):
    para = loopmodes.load("planar-parallelogram")
    found = loopmodes.solve(para, {"theta1": [0.3, 0.7]})
    assert list(found.count) == [2, 2]
    for n, t in enumerate([0.3, 0.7]):
        configs = found.configurations(n)
        # the parallelogram (t, pi - t, t, pi - t) is one of the two, by hand
        target = np.exp(1j * np.array([t, PI - t, t, PI - t]))
        assert any(np.allclose(np.exp(1j * q), target, atol=1e-9) for q in configs)
        assert max(rigid_residual(para, q) for q in configs) < 1e-12
    bennett = loopmodes.load("bennett")
    (theta,) = loopmodes.solve(bennett, {"theta2": 0.5}).configurations(0)
    assert theta[1] == pytest.approx(0.5, abs=1e-12)
    assert rigid_residual(bennett, theta) < 1e-12


def qme_roots_by_numpy(theta1: float) -> list[float]:
    """theta_2 of every configuration at theta_1 of the perpendicular RRRRS, by numpy.roots.

    Seen from frame 2, the centre S must be reachable by joints 3 and 4 alone: its height
    and its distance fix cos and sin of theta_4, and cos^2 + sin^2 = 1 is a trigonometric
    polynomial of degree 2 in theta_2, times (1 + T^2)^2 a quartic in T = tan(theta_2 / 2).
    Its coefficients are fitted here from 9 values computed by explicit D-H products.
    """
    (al3, a3, d3), (_, a4, d4) = PERPENDICULAR_ROWS[2], PERPENDICULAR_ROWS[3]
    center = np.array([1.0, 0.0, 0.0])

    def equation(theta2: float) -> float:
        # S in frame 2 is w = Rz(t3) Tz(d3) Tx(a3) Rx(al3) (a4 c4, a4 s4, d4): its height
        # z = d3 + sin(al3) a4 s4 + cos(al3) d4 and |w|^2 - 2 d3 z + d3^2 = a3^2 + a4^2 +
        # d4^2 + 2 a3 a4 c4 give s4 and c4; cos^2 + sin^2 = 1 eliminates theta_4.
        frame2 = chain_frames(PERPENDICULAR_ROWS[:2], [theta1, theta2])[-1]
        x, y, z = np.linalg.solve(frame2, np.append(center, 1.0))[:3]
        s4 = (z - d3 - np.cos(al3) * d4) / (np.sin(al3) * a4)
        c4 = ((x * x + y * y + (z - d3) ** 2) - a3 * a3 - a4 * a4 - d4 * d4) / (2 * a3 * a4)
        return c4 * c4 + s4 * s4 - 1

    nodes = np.linspace(-0.9, 0.9, 9)  # T values; theta2 = 2 atan(T)
    values = [equation(2 * np.arctan(t)) * (1 + t * t) ** 2 for t in nodes]
    coefficients = np.polyfit(nodes, values, 4)
    roots = sorted(2 * np.arctan(r.real) for r in np.roots(coefficients) if abs(r.imag) < 1e-7)
    # a double root (on this architecture theta2 = -pi/2 is one at every theta1) is one
    # configuration; numpy.roots splits it by about sqrt(eps)
    return [r for k, r in enumerate(roots) if k == 0 or r - roots[k - 1] > 1e-6]


def test_rrrrs_goes_the_fast_path_and_agrees_with_numpy_roots():
    mech = loopmodes.load("rrrrs-perpendicular")
    theta1 = [1.0, 2.0, -0.5]
    found = loopmodes.solve(mech, theta1)
    assert isinstance(found, loopmodes.Solutions)  # the batched QME solver
    assert type(loopmodes.solve(mech, {"theta1": theta1})) is type(found)
    for n, t in enumerate(theta1):
        configs = found.configurations(n)
        expected = qme_roots_by_numpy(t)
        assert len(configs) == len(expected) > 0
        np.testing.assert_allclose(sorted(configs[:, 1]), expected, atol=1e-6)
        closure = np.linalg.norm(end_points(PERPENDICULAR_ROWS, configs) - [1, 0, 0], axis=1)
        assert closure.max() < 1e-9


def test_rrrrs_with_other_inputs_goes_the_general_solver(singular):
    mech = loopmodes.load("rrrrs-perpendicular")
    found = loopmodes.solve(mech, {"theta1": 1.0, "theta2": 0.3})
    assert isinstance(found, loopmodes.GeneralBatch)
    for theta in found.all_configurations():
        assert theta[:2] == pytest.approx([1.0, 0.3], abs=1e-12)
        assert np.linalg.norm(end_points(PERPENDICULAR_ROWS, theta[None]) - [1, 0, 0]) < 1e-9


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda b, p: loopmodes.qme_coefficients(b, 0.1), r"RRRRS.*rigid closure"),
        (lambda b, p: loopmodes.find_vanishing(b), r"RRRRS.*rigid closure"),
        (lambda b, p: loopmodes.find_modes(b, engine="fast"), r"engine: expected one of"),
        (lambda b, p: loopmodes.find_modes(b, engine="structured"), r"treats only RRRRS loops"),
        (lambda b, p: loopmodes.solve(b, {}), r"no input joint"),
        (lambda b, p: loopmodes.solve(b, {"theta9": 1.0}), r"theta9: unknown joint"),
        (lambda b, p: loopmodes.solve(b, {"theta1": [1, 2], "theta2": [1, 2, 3]}), "length"),
        (lambda b, p: loopmodes.solve(b, [0.1], tolerance=1e-6), r"RRRRS solver only"),
        (lambda b, p: loopmodes.solve(p, [0.1, np.nan]), r"theta1: expected finite"),
        (lambda b, p: loopmodes.local_mobility(b, [0.1, 0.2]), r"theta: expected 4"),
    ],
)
def test_public_api_errors_are_input_errors_without_command_line_flags(call, match):
    bennett, perpendicular = loopmodes.load("bennett"), loopmodes.load("rrrrs-perpendicular")
    with pytest.raises(InputError, match=match) as caught:
        call(bennett, perpendicular)
    assert " --" not in str(caught.value) and not str(caught.value).startswith("--")


def test_the_package_says_it_is_typed():
    assert importlib.resources.files("loopmodes").joinpath("py.typed").is_file()


def test_every_public_function_is_annotated():
    for name in loopmodes.__all__:
        obj = getattr(loopmodes, name)
        if not inspect.isfunction(obj):
            continue
        signature = inspect.signature(obj)
        bare = [p for p, v in signature.parameters.items() if v.annotation is v.empty]
        assert bare == [], f"loopmodes.{name}: parameters without a type: {bare}"
        assert signature.return_annotation is not signature.empty, f"loopmodes.{name}"
