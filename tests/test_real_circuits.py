"""Real circuits of four-joint loops, counted exactly, against Grashof's theorem and an
independent count on a grid.

- Grashof's theorem (e.g. McCarthy and Soh, Geometric Design of Linkages, sec. 3.3): a
  planar four-bar with shortest link s, longest l and the others p, q has two assembly
  circuits when s + l < p + q, one when s + l > p + q (a triple rocker whose branches
  join at the folded positions), and one that crosses itself when s + l = p + q (a change
  point).
- The grid count, written here without the code under test: the loop's closure
  condition g(theta_a, theta_b) in angles (not the half-angle polynomial) on a 1440 x 1440
  grid of the torus, the cells where g changes sign, and their connected pieces with the
  torus's wrap-around. It sees every circuit whose pieces are farther apart than a cell.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy import ndimage

from loopmodes.algebra.real_circuits import count_circuits
from loopmodes.analysis.general import find_modes_general
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.kinematics.forward import loop_residual
from loopmodes.model.mechfile import parse_mechanism

t1, t3 = sp.symbols("t1 t3")


def freudenstein(l1, l2, l3, l4):
    """Half-angle polynomial of a four-bar: crank l1 at the origin (angle theta1), rocker
    l3 at (l4, 0) (angle theta3), coupler l2 between their tips (derived here)."""
    c1, s1 = (1 - t1**2) / (1 + t1**2), 2 * t1 / (1 + t1**2)
    c3, s3 = (1 - t3**2) / (1 + t3**2), 2 * t3 / (1 + t3**2)
    g = (l4 + l3 * c3 - l1 * c1) ** 2 + (l3 * s3 - l1 * s1) ** 2 - l2**2
    return sp.expand(sp.cancel(g * (1 + t1**2) * (1 + t3**2)))


def four_bar_condition(l1, l2, l3, l4):
    def g(a, b):
        return (
            (l4 + l3 * np.cos(b) - l1 * np.cos(a)) ** 2
            + (l3 * np.sin(b) - l1 * np.sin(a)) ** 2
            - l2**2
        )

    return g


def grid_circuits(g, n: int = 1440) -> int:
    """Connected pieces of {g = 0} on the torus, from the sign changes on a grid."""
    angles = np.linspace(-math.pi, math.pi, n, endpoint=False)
    a, b = np.meshgrid(angles, angles, indexing="ij")
    sign = np.sign(g(a, b))
    right, up = np.roll(sign, -1, axis=0), np.roll(sign, -1, axis=1)
    diagonal = np.roll(right, -1, axis=1)
    cell = (sign != right) | (sign != up) | (sign != diagonal)
    labels, count = ndimage.label(cell, structure=np.ones((3, 3)))
    parent = list(range(count + 1))

    def root(k):
        while parent[k] != k:
            k = parent[k]
        return k

    for edge, other in ((labels[0, :], labels[-1, :]), (labels[:, 0], labels[:, -1])):
        for shift in (-1, 0, 1):
            for p, q in zip(edge, np.roll(other, shift), strict=True):
                if p and q:
                    parent[root(p)] = root(q)
    return len({root(k) for k in range(1, count + 1)})


def grashof(lengths) -> int:
    s, p, q, l_ = sorted(lengths)
    return 2 if s + l_ < p + q else 1


FOUR_BARS = [
    (2, 5, 4, 6),  # crank-rocker
    (6, 2, 5, 4),  # Grashof, shortest link the coupler: double rocker
    (5, 5, 5, 2),  # Grashof, shortest link the ground: drag link
    (4, 5, sp.Rational(9, 2), 6),  # non-Grashof: triple rocker
    (3, 7, 4, 5),  # non-Grashof
    (3, 5, 4, 6),  # change point: 3 + 6 = 5 + 4
    (1, 2, 3, 4),  # change point: 1 + 4 = 2 + 3
    (sp.Rational(7, 3), 3, sp.Rational(11, 4), sp.Rational(5, 2)),
]


@pytest.mark.parametrize("lengths", FOUR_BARS)
def test_four_bar_circuits_follow_grashof(lengths):
    polynomial = str(freudenstein(*lengths))
    for variables in (("t1", "t3"), ("t3", "t1")):
        result = count_circuits(polynomial, variables)
        assert result.count == grashof(lengths), (lengths, variables, result.proof)
        assert result.isolated == 0


NOT_CHANGE_POINTS = [bar for bar in FOUR_BARS if sum(sorted(bar)[::3]) != sum(sorted(bar)[1:3])]


@pytest.mark.parametrize("lengths", NOT_CHANGE_POINTS)
def test_four_bar_circuits_match_a_grid(lengths):
    g = four_bar_condition(*(float(v) for v in lengths))
    assert count_circuits(str(freudenstein(*lengths)), ("t1", "t3")).count == grid_circuits(g)


def spherical_condition(cos_alpha, sin_alpha):
    """f(theta1, theta2) = (Rx(-alpha4) e_z)^T Rz(theta1) Rx(alpha1) Rz(theta2) Rx(alpha2)
    e_z - cos(alpha3): the spherical four-bar's closure condition (derived here)."""

    def rz(c, s):
        return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    def rx(c, s):
        return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])

    c1, s1 = (1 - t1**2) / (1 + t1**2), 2 * t1 / (1 + t1**2)
    c2, s2 = (1 - t3**2) / (1 + t3**2), 2 * t3 / (1 + t3**2)
    ez = sp.Matrix([0, 0, 1])
    (ca1, ca2, ca3, ca4), (sa1, sa2, _, sa4) = cos_alpha, sin_alpha
    left = rx(ca4, -sa4) * ez
    value = (left.T * rz(c1, s1) * rx(ca1, sa1) * rz(c2, s2) * rx(ca2, sa2) * ez)[0] - ca3
    return sp.expand(sp.cancel(value * (1 + t1**2) * (1 + t3**2)))


PYTHAGOREAN = [
    (sp.Rational(3, 5), sp.Rational(4, 5)),
    (sp.Rational(4, 5), sp.Rational(3, 5)),
    (sp.Rational(5, 13), sp.Rational(12, 13)),
    (sp.Rational(12, 13), sp.Rational(5, 13)),
    (sp.Rational(8, 17), sp.Rational(15, 17)),
    (sp.Rational(15, 17), sp.Rational(8, 17)),
    (sp.Rational(-7, 25), sp.Rational(24, 25)),
    (sp.Rational(24, 25), sp.Rational(7, 25)),
]


@pytest.mark.parametrize("seed", range(6))
def test_spherical_four_bar_circuits_match_a_grid(seed):
    rng = np.random.default_rng(seed)
    twists = [PYTHAGOREAN[k] for k in rng.choice(len(PYTHAGOREAN), 4)]
    cos_alpha = [c for c, _ in twists]
    sin_alpha = [s for _, s in twists]
    polynomial = spherical_condition(cos_alpha, sin_alpha)
    factors = sp.factor_list(polynomial)[1]
    if len(factors) != 1:
        pytest.skip("reducible")
    f = sp.lambdify((t1, t3), polynomial, "numpy")

    def g(a, b):  # the half-angle polynomial over the positive (1 + t^2) factors
        x, y = np.tan(a / 2), np.tan(b / 2)
        return f(x, y) / ((1 + x**2) * (1 + y**2))

    exact = count_circuits(str(polynomial), ("t1", "t3"))
    assert exact.count == grid_circuits(g), exact.proof


def test_odd_degree_without_roots_is_one_circuit():
    """x y^2 + y - x: the discriminant 1 + 4 x^2 > 0 on the whole circle and the degree
    in x is odd, so the two sheets swap after a turn: one circuit. Checked by following
    one root of the quadratic in y (numpy.roots) once round the circle of theta_x."""
    result = count_circuits("t1*t3^2+t3-t1", ("t1", "t3"))
    assert result.count == 1

    def roots(a):  # the grid avoids x = 0, where the quadratic drops a degree
        x = math.tan(a / 2)
        return [2 * math.atan(r.real) for r in np.roots([x, 1.0, -x])]

    start = -math.pi + 1e-3
    current = roots(start)[0]
    first = current
    for a in np.linspace(start, math.pi - 1e-3, 20000)[1:]:
        candidates = roots(a)
        current = min(candidates, key=lambda r: abs(math.remainder(r - current, 2 * math.pi)))
    others = [r for r in roots(start) if abs(math.remainder(r - first, 2 * math.pi)) > 1e-6]
    assert abs(math.remainder(current - others[0], 2 * math.pi)) < 1e-2


def test_acnode_and_circle_at_pi():
    """x^2 + y^2 on the torus: the form x^2 y1^2 + x0^2 y^2 of bidegree (2, 2) vanishes at
    (0, 0) and at (oo, oo), two isolated real points (theta = (0, 0) and (pi, pi)); and
    the circle theta1 = pi."""
    point = count_circuits("t1^2+t3^2", ("t1", "t3"))
    assert (point.count, point.isolated) == (0, 2)
    samples = sorted(c.sample for c in point.circuits)
    assert [v for p in samples for v in p] == pytest.approx([0, 0, math.pi, math.pi], abs=1e-12)
    circle = count_circuits("1", ("t1", "t3"), degrees=(1, 0))
    assert circle.count == 1
    assert circle.circuits[0].sample[0] == pytest.approx(math.pi)


def four_bar(lengths):
    joints = "".join(f'\n[[joints]]\nalpha = 0\na = "{a}"\nd = 0\n' for a in lengths)
    text = f'name = "four-bar"\nangle_unit = "rad"\n{joints}\n[closure]\ntype = "rigid"\n'
    mechanism = parse_mechanism(text)
    return find_modes_general(mechanism), mechanism


@pytest.mark.parametrize(
    ("lengths", "expected"),
    [((2, 3, 4, "7/2"), 2), ((4, 5, "9/2", 6), 1), ((3, 5, 4, 6), 1)],
)
def test_analysis_reports_exact_circuits(lengths, expected):
    result, mechanism = four_bar(lengths)
    (mode,) = result.modes
    assert mode.circuits == expected == grashof([sp.Rational(v) for v in lengths])
    assert mode.circuits_proof
    assert len(mode.circuit_list) == expected
    for circuit in mode.circuit_list:
        theta = np.array(circuit.configuration)
        assert loop_residual(mechanism, theta[None, :])[0] <= 1e-9 * mechanism.length_scale
        assert circuit.ranges  # the traced points were placed on every circuit
    if expected == 2:
        # the two assembly circuits of a Grashof four-bar are mirror images: the
        # rocking joints' ranges of one are the negatives of the other's
        one, two = mode.circuit_list
        for name in ("theta3", "theta4"):
            lo1 = sorted(a for a, _ in one.ranges[name])
            hi2 = sorted(-b for _, b in two.ranges[name])
            assert lo1 == pytest.approx(hi2, abs=1e-2)
    again = ModeAnalysis.from_json(json.loads(json.dumps(result.to_json())))
    assert again.modes[0].circuit_list == mode.circuit_list


def spherical_grid(twists_deg) -> int:
    """Grid count of the spherical four-bar's closure condition in angles: with
    R_i = Rz(theta_i) Rx(alpha_i), the loop R1 R2 R3 R4 = I closes iff
    (Rx(-alpha4) e_z) . (R1 R2 e_z) = cos(alpha3) (derived here; see spherical_condition)."""
    a1, a2, a3, a4 = np.radians(twists_deg)

    def g(t1_, t2_):
        # R1 R2 e_z = Rz(t1) Rx(a1) Rz(t2) (0, -sin a2, cos a2)
        x = np.sin(t2_) * np.sin(a2)
        y = -np.cos(t2_) * np.sin(a2)
        z = np.cos(a2)
        y, z = np.cos(a1) * y - np.sin(a1) * z, np.sin(a1) * y + np.cos(a1) * z
        x, y = np.cos(t1_) * x - np.sin(t1_) * y, np.sin(t1_) * x + np.cos(t1_) * y
        return y * np.sin(a4) + z * np.cos(a4) - np.cos(a3)

    return grid_circuits(g)


def spherical_in_degrees(twists):
    joints = "".join(f'\n[[joints]]\nalpha = "{a}"\na = "0"\nd = "0"\n' for a in twists)
    text = f'name = "spherical"\nangle_unit = "deg"\n{joints}\n[closure]\ntype = "rigid"\n'
    return parse_mechanism(text)


@pytest.mark.parametrize(
    "twists", [(30, 70, 50, 80), (40, 60, 75, 70), (60, 65, 70, 85), (85, 50, 65, 55)]
)
def test_spherical_four_bar_in_degrees_counted_exactly_over_its_field(twists):
    """Twists in whole degrees put the loop over Q(w), w = 2 cos(pi / 18) or similar; the
    circuits are still counted exactly, and agree with the grid count and with the
    spherical Grashof criterion (all twists below 90 deg: two circuits iff s + l < p + q;
    F. C. Chiang, Kinematics of Spherical Mechanisms, Cambridge 1988, ch. 4)."""
    mechanism = spherical_in_degrees(twists)
    result = find_modes_general(mechanism)
    (mode,) = result.modes
    assert mode.circuits_proof, mode.notes
    assert "Q(w)" in mode.circuits_proof
    expected = spherical_grid(twists)
    s, p, q, l_ = sorted(twists)
    assert expected == (2 if s + l_ < p + q else 1)
    assert mode.circuits == expected
    for circuit in mode.circuit_list:
        theta = np.array(circuit.configuration)
        assert loop_residual(mechanism, theta[None, :])[0] <= 1e-9
