"""The lean classification: the signatures known by hand or computed independently,
failures as data."""

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp
from test_algebra_singular import (
    GENERIC_A,
    GENERIC_COS,
    GENERIC_D,
    GENERIC_SIN,
    generic_center,
)
from test_modes import signature_by_hand

import loopmodes
import loopmodes.model.mechfile
from loopmodes.analysis.modes import find_modes
from loopmodes.model.closures import SphericalClosure
from loopmodes.model.mechanism import Joint, Mechanism
from loopmodes.sweep.classify import classify, exact_out_of_reach, rounded_mechanism

from independent import newton_multistart, qme_curve_components


def generic_rational_signature(singular, rng) -> str:
    """rrrrs-generic-rational (test_algebra_singular.generic_mechanism), counted without
    the code under test. By hand: a_3 a_4 sin(alpha_3) = 4/5 * 6/5 * 15/17 != 0, so on the
    loop (theta1, theta2) fix theta4 (see `independent.rrrrs_qme_polynomial`) and theta3
    unless the sub-chain beyond joint 2 folds onto the axis of joint 3: a_3 + a_4 c_4 = 0
    and cos(alpha_3) a_4 s_4 - sin(alpha_3) d_4 = 0, i.e. c_4 = -2/3 and (d_4 = 0,
    cos(alpha_3) = 8/17) s_4 = 0, impossible; theta1 is never free (S is off the axis of
    joint 1: S_x, S_y != 0), nor theta4 (a_4 != 0). Computed here: the QME curve is one
    complex component (one absolute factor, full bidegree) with real configurations
    (Gauss-Newton from random starts): one mode, no transitions."""
    rows = [(sp.Rational(GENERIC_COS[i]), sp.Rational(GENERIC_SIN[i]),
             sp.Rational(GENERIC_A[i]), sp.Rational(GENERIC_D[i])) for i in range(4)]  # fmt: skip
    center = [sp.Rational(c) for c in generic_center()]
    assert center[0] != 0 and center[1] != 0
    assert qme_curve_components(rows, center, singular) == 1
    float_rows = [(math.acos(GENERIC_COS[i]), float(GENERIC_A[i]), float(GENERIC_D[i]))
                  for i in range(4)]  # fmt: skip
    found = sum(len(newton_multistart(float_rows, np.array(center, dtype=float), t, 60, rng))
                for t in (-2.0, 0.0, 2.0))  # fmt: skip
    assert found > 0
    return "modes 1; transitions 0"


def test_lean_signature_is_the_hand_signature(singular, rng):
    """rrrrs-parallel: the hand modes and transitions of test_modes.py (7 modes, DOF 2
    and six times 1; 10 transitions); rrrrs-generic-rational: one mode, counted here."""
    expected = {
        "rrrrs-parallel": signature_by_hand("rrrrs-parallel"),
        "rrrrs-generic-rational": generic_rational_signature(singular, rng),
    }
    assert expected["rrrrs-parallel"] == "modes 2,1,1,1,1,1,1; transitions 10"
    for name, signature in expected.items():
        result = classify(loopmodes.load(name), timeout=120)
        assert result.status == "ok" and result.route == "exact"
        assert result.signature == signature
        assert result.kinematotropic == (len(set(result.dofs)) > 1)
        assert 0 <= result.residual <= result.tolerance * result.length_scale


def test_parallel_preset_signature_from_the_paper():
    # Ruggiu & Kong: the parallel architecture has a 2-DOF mode where O_2 meets S, next to
    # 1-DOF modes; it is kinematotropic.
    result = classify(loopmodes.load("rrrrs-parallel"), timeout=120)
    assert result.dofs[0] == 2 and set(result.dofs[1:]) == {1}
    assert result.kinematotropic
    assert result.signature.startswith("modes 2,1")


def test_no_time_left_is_a_timeout_not_an_exception():
    result = classify(loopmodes.load("rrrrs-perpendicular"), timeout=1e-6)
    assert (result.status, result.route, result.signature) == ("timeout", "", "")
    assert result.row()["modes"] is None and result.row()["kinematotropic"] is None
    assert "did not finish" in result.message


def test_a_mechanism_that_cannot_close_is_a_class_of_its_own():
    """A planar four-bar whose longest link (10) exceeds the sum of the others (3) closes
    nowhere: the sweep records it as "cannot be assembled", an answer, not a failure."""
    text = "\n".join(
        ['name = "open"']
        + [f"[[joints]]\nalpha = 0\na = {a}\nd = 0" for a in (10, 1, 1, 1)]
        + ['[closure]\ntype = "rigid"']
    )
    result = classify(loopmodes.model.mechfile.parse_mechanism(text), timeout=60)
    assert result.status == "ok"
    assert "cannot close" in result.message  # says why
    row = result.row()
    assert row["signature"] == "cannot be assembled"
    assert row["modes"] == 0 and row["isolated"] == 0 and not row["kinematotropic"]


def test_twists_of_high_degree_go_to_the_fallback():
    # exp(i 91 pi/180) is a primitive 360th root of unity: degree phi(360) = 96 over Q.
    degree = sp.degree(sp.minimal_polynomial(sp.exp(sp.I * 91 * sp.pi / 180), sp.Symbol("x")))
    assert degree == 96
    text = loopmodes.model.mechfile.preset_text("rrrrs-perpendicular")
    head, *rows = text.split("[[joints]]")
    rows[2] = rows[2].replace('alpha = "pi/2"', 'alpha = "91*pi/180"')
    mechanism = loopmodes.model.mechfile.parse_mechanism("[[joints]]".join([head, *rows]))
    assert f"degree {degree}" in exact_out_of_reach(mechanism)
    assert exact_out_of_reach(loopmodes.load("rrrrs-perpendicular")) is None
    result = classify(mechanism, timeout=60)
    assert (result.status, result.route) == ("ok", "fallback")
    assert "rounded" in result.message
    # a twist away from pi/2 loses the 2-DOF mode (see test_sweep_known)
    assert result.dofs == (1,)


def test_rounding_keeps_rational_values_and_rational_twists_exact():
    mechanism = Mechanism(
        name="m",
        title="m",
        reference="",
        joints=(
            Joint(sp.acos(sp.Rational(3, 5)), sp.Rational(1, 3), sp.sqrt(2)),
            Joint(sp.pi / 2, sp.Integer(1), sp.Integer(0)),
            Joint(sp.pi / 5, sp.Integer(1), sp.Integer(0)),
            Joint(sp.Integer(0), sp.Integer(1), sp.Integer(0)),
        ),
        closure=SphericalClosure((sp.Integer(1), sp.Integer(0), sp.Integer(0))),
    )
    rounded = rounded_mechanism(mechanism).exact_joints()
    assert rounded[0].alpha == sp.acos(sp.Rational(3, 5))  # cos 3/5, sin 4/5: kept
    assert rounded[0].a == sp.Rational(1, 3)
    assert rounded[0].d.is_Rational and float(rounded[0].d) == math.sqrt(2)
    assert rounded[1].alpha == sp.pi / 2
    twist = rounded[2].alpha  # cos(pi/5) is irrational: 2 atan(t) with t rational
    t = sp.tan(twist / 2)
    assert t.is_Rational and abs(float(twist) - math.pi / 5) < 1e-15


@pytest.mark.parametrize(
    ("twist", "route"), [("pi/2 - 1/20", "rational approximation"), ("pi/2", "exact")]
)
def test_route_is_labelled_as_analyze_labels_it(twist, route):
    """cos(pi/2 - 1/20) is not algebraic: the structured route answers on the twist with
    the nearest rational tan(alpha/2). The full analysis calls that route ``rational
    approximation``; the sweep says the same, not ``exact``."""
    mechanism = loopmodes.load("rrrrs-perpendicular")
    joints = list(mechanism.joints)
    joints[2] = dataclasses.replace(joints[2], alpha=sp.sympify(twist))
    mechanism = dataclasses.replace(mechanism, joints=tuple(joints))
    assert find_modes(mechanism).route == route  # what analyze says
    result = classify(mechanism, timeout=120)
    assert (result.status, result.route) == ("ok", route)
    assert result.row()["route"] == route


def test_a_general_loop_on_replaced_values_is_a_rational_approximation():
    """A spherical 4R with twists of 1, 6/5, 9/10 and 11/10 rad: their cosines are not
    algebraic, so the general core works on nearby twists with rational tan(alpha/2); the
    sweep labels the member by that route (its answer is not certified for the given
    twists, but it is no modular outline)."""
    joints = "".join(f'\n[[joints]]\nalpha = "{t}"\na = 0\nd = 0\n'
                     for t in ("1", "6/5", "9/10", "11/10"))  # fmt: skip
    text = f'name = "radians"\nangle_unit = "rad"\n{joints}\n[closure]\ntype = "rigid"\n'
    mechanism = loopmodes.model.mechfile.parse_mechanism(text)
    found = find_modes(mechanism)
    assert found.route == "rational approximation" and not found.certified
    result = classify(mechanism, timeout=60)
    assert (result.status, result.route) == ("ok", "rational approximation")
    assert result.dofs == tuple(m.dof for m in found.modes)
