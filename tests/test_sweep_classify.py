"""The lean classification: the same signature as the full mode analysis, failures as data."""

import dataclasses
import math

import pytest
import sympy as sp

import loopmodes
import loopmodes.model.mechfile
from loopmodes.analysis.modes import find_modes
from loopmodes.model.closures import SphericalClosure
from loopmodes.model.mechanism import Joint, Mechanism
from loopmodes.sweep.classify import classify, exact_out_of_reach, rounded_mechanism


def full_signature(mechanism):
    """DOFs (descending) and transition count from the full, independent mode analysis."""
    analysis = find_modes(mechanism)
    return tuple(sorted((m.dof for m in analysis.modes), reverse=True)), len(analysis.transitions)


@pytest.mark.parametrize("name", ["rrrrs-parallel", "rrrrs-generic-rational"])
def test_lean_signature_is_the_full_analysis(name):
    mechanism = loopmodes.load(name)
    result = classify(mechanism, timeout=120)
    assert result.status == "ok" and result.route == "exact"
    assert (result.dofs, result.transitions) == full_signature(mechanism)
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
