"""Loop equations as exact polynomials (no Singular needed).

Reference values: forward kinematics written out by hand (tests/independent.py), the D-H
tables of docs/sources.md typed in here, and minimal polynomials derived by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import loopmodes
from loopmodes.algebra.parse import PolynomialSyntaxError, parse_polynomial
from loopmodes.algebra.polynomials import (
    NotAlgebraicError,
    loop_ideal,
    number_field,
    trig_point,
    trig_variables,
)
from loopmodes.algebra.ring import Ring
from loopmodes.algebra.singular import SingularFailed, run_singular
from loopmodes.errors import AnalysisError
from loopmodes.model.mechfile import parse_mechanism

from independent import chain_frames

R2 = np.sqrt(2.0)
TABLE_1 = [(-np.pi / 2, 1 / R2, 0.0), (np.pi / 2, 0.0, -1 / R2), (np.pi / 2, 1 / R2, 1 / R2)]
TABLE_1 += [(np.pi / 2, -1.0, 0.0)]
TABLE_2 = [(-np.pi / 2, 1 / R2, 0.0), (np.pi / 2, 0.0, -1 / R2), (0.0, 1.0, 1 / R2)]
TABLE_2 += [(np.pi / 2, 1.0, -1 / R2)]
CENTER = np.array([1.0, 0.0, 0.0])


def toml_text(rows, center, name="test") -> str:
    """A mechanism file with expression strings (exact values) for every entry."""
    lines = [f'name = "{name}"', 'angle_unit = "rad"', ""]
    for alpha, a, d in rows:
        lines += ["[[joints]]", f'alpha = "{alpha}"', f'a = "{a}"', f'd = "{d}"', ""]
    lines += ["[closure]", 'type = "spherical"']
    lines.append("center = [" + ", ".join(f'"{c}"' for c in center) + "]")
    return "\n".join(lines)


def evaluate(ideal, theta) -> np.ndarray:
    """Closure generators at joint angles, by SymPy substitution (w by its value)."""
    names = ideal.ring.names()
    values = {names[v]: x for v, x in zip(ideal.variables, trig_point(theta), strict=True)}
    if ideal.minpoly is not None:
        values[names["w"]] = ideal.ring.parameter_value
    return np.array([float(parse_polynomial(g, names).subs(values)) for g in ideal.generators])


# ----- parsing ------------------------------------------------------------------------
def test_parse_singular_syntax():
    x, y, w = sp.symbols("x y w")
    names = {"x": x, "y": y, "w": w}
    assert parse_polynomial("x^2*y-3/2*x+1", names) == x**2 * y - sp.Rational(3, 2) * x + 1
    assert parse_polynomial("(-1/2*w)*x+(w+1)*y^3", names) == -w * x / 2 + (w + 1) * y**3
    assert parse_polynomial("-x", names) == -x
    long_sum = "+".join(f"{k}*x^{k}" for k in range(1, 1001))
    assert parse_polynomial(long_sum, names).subs(x, 1) == 1000 * 1001 // 2


@pytest.mark.parametrize(
    ("text", "match"),
    [("x+z", "unknown name 'z'"), ("x^y", "integer exponent"), ("(x+1", "missing"),
     ("x;", "unexpected character"), ("", "empty"), ("x y", "unexpected 'y'")],
)  # fmt: skip
def test_parse_errors(text, match):
    with pytest.raises(PolynomialSyntaxError, match=match):
        parse_polynomial(text, {"x": sp.Symbol("x"), "y": sp.Symbol("y")})


def test_ring_declaration():
    assert Ring(("x", "y")).declaration() == "ring R=0,(x,y),dp;"
    ring = Ring(("x",), minpoly="w^2-2", parameter_value=1.4142135623730951)
    assert ring.declaration("S") == "ring S=(0,w),(x),dp; minpoly=w^2-2;"
    with pytest.raises(ValueError, match="parameter's value"):
        Ring(("x",), minpoly="w^2-2")


# ----- the loop ideal -----------------------------------------------------------------
def test_variables_and_points():
    assert trig_variables(2) == ("c1", "s1", "c2", "s2")
    point = trig_point([0.0, np.pi / 2])
    np.testing.assert_allclose(point, [1.0, 0.0, 0.0, 1.0], atol=1e-15)


def test_perpendicular_ideal_is_over_q_sqrt2():
    ideal = loop_ideal(loopmodes.load("rrrrs-perpendicular"))
    assert ideal.ring.declaration() == ("ring R=(0,w),(c1,s1,c2,s2,c3,s3,c4,s4),dp; minpoly=w^2-2;")
    assert ideal.ring.parameter_value == pytest.approx(np.sqrt(2), abs=1e-15)
    assert ideal.generators[3:] == tuple(f"c{i}^2+s{i}^2-1" for i in range(1, 5))
    # The split form has degree 2 (hand: R2^T R1^T (S - t1) ... vs t3 + R3 t4).
    for expr in ideal.sympy()[:3]:
        assert sp.Poly(expr, *ideal.ring.symbols()).total_degree() == 2


@pytest.mark.parametrize(("name", "rows"), [("rrrrs-perpendicular", TABLE_1),
                                            ("rrrrs-parallel", TABLE_2)])  # fmt: skip
def test_direct_form_is_closure_error(name, rows, rng):
    """Direct generators are O_4(theta) - S, each scaled by one positive constant (the
    denominators are cleared), checked against 4x4 products by hand."""
    ideal = loop_ideal(loopmodes.load(name), form="direct")
    scale = None
    for theta in rng.uniform(-np.pi, np.pi, size=(5, 4)):
        expected = chain_frames(rows, theta)[-1][:3, 3] - CENTER
        values = evaluate(ideal, theta)
        if scale is None:
            scale = values[:3] / expected
            assert np.all(scale > 0)
            assert np.allclose(scale, np.round(scale))  # integers: cleared denominators
        np.testing.assert_allclose(values[:3], scale * expected, atol=1e-12)
        np.testing.assert_allclose(values[3:], 0.0, atol=1e-12)


@pytest.mark.parametrize("name", ["rrrrs-perpendicular", "rrrrs-parallel"])
def test_split_form_vanishes_on_configurations(name, rng):
    """Both forms vanish at closed configurations; the split form does not vanish elsewhere."""
    mech = loopmodes.load(name)
    theta = loopmodes.solve(mech, np.linspace(-3.0, 3.0, 7)).all_configurations()
    assert len(theta) >= 7
    split = loop_ideal(mech)
    for config in theta:
        np.testing.assert_allclose(evaluate(split, config), 0.0, atol=1e-9)
    for config in rng.uniform(-np.pi, np.pi, size=(5, 4)):
        assert np.abs(evaluate(split, config)[:3]).max() > 1e-3


def test_two_irrationals_give_one_primitive_element(rng):
    """cos(pi/6) = sqrt(3)/2 and a = sqrt(2): Q(sqrt 2, sqrt 3) has degree 4 over Q."""
    rows = [("pi/6", "sqrt(2)", "1/3"), ("pi/2", "1", "0"), ("acos(3/5)", "1/2", "1"),
            ("1", "1", "0")]  # fmt: skip
    mech = parse_mechanism(toml_text(rows, ["1", "0", "1/2"]), source="two.toml")
    ideal = loop_ideal(mech, form="direct")
    w = sp.Symbol("w")
    minpoly = sp.Poly(parse_polynomial(ideal.minpoly, {"w": w}), w)
    assert minpoly.degree() == 4 and minpoly.is_irreducible
    assert minpoly.eval(ideal.ring.parameter_value) == pytest.approx(0.0, abs=1e-9)
    # Every element of Q(sqrt 2, sqrt 3) is a polynomial in w: sqrt(2) and sqrt(3) are.
    float_rows = [(np.pi / 6, R2, 1 / 3), (np.pi / 2, 1.0, 0.0), (np.arccos(0.6), 0.5, 1.0),
                  (1.0, 1.0, 0.0)]  # fmt: skip
    thetas = rng.uniform(-np.pi, np.pi, size=(3, 4))
    expected = [chain_frames(float_rows, theta)[-1][:3, 3] - [1.0, 0.0, 0.5] for theta in thetas]
    assert_scaled([evaluate(ideal, theta)[:3] for theta in thetas], expected, atol=1e-12)


def test_cubic_field_root_choice(rng):
    """cos(pi/7) and sin(pi/7) generate a field of degree 6 whose minimal polynomial has
    several real roots; w must be the one that reproduces the float values."""
    rows = [("pi/7", "1", "0"), ("pi/3", "1/2", "1/2"), ("pi/2", "1", "0"), ("0", "1", "0")]
    mech = parse_mechanism(toml_text(rows, ["1", "1/2", "0"]), source="seven.toml")
    ideal = loop_ideal(mech, form="direct")
    float_rows = [(np.pi / 7, 1.0, 0.0), (np.pi / 3, 0.5, 0.5), (np.pi / 2, 1.0, 0.0),
                  (0.0, 1.0, 0.0)]  # fmt: skip
    thetas = rng.uniform(-np.pi, np.pi, size=(3, 4))
    expected = [chain_frames(float_rows, theta)[-1][:3, 3] - [1.0, 0.5, 0.0] for theta in thetas]
    assert_scaled([evaluate(ideal, theta)[:3] for theta in thetas], expected, atol=1e-10)


def test_rational_mechanism_has_no_parameter():
    rows = [("acos(3/5)", "1", "1/2"), ("acos(5/13)", "3/2", "-1/3"),
            ("acos(8/17)", "4/5", "2/3"), ("acos(-7/25)", "6/5", "0")]  # fmt: skip
    ideal = loop_ideal(parse_mechanism(toml_text(rows, ["1", "1/2", "1/3"])))
    assert ideal.minpoly is None
    assert ideal.ring.declaration() == "ring R=0,(c1,s1,c2,s2,c3,s3,c4,s4),dp;"
    assert "w" not in "".join(ideal.generators)


def test_not_algebraic_twist_is_refused():
    rows = [("1", "1", "0"), ("pi/2", "1", "0"), ("pi/2", "1", "0"), ("pi/2", "1", "0")]
    mech = parse_mechanism(toml_text(rows, ["1", "0", "0"]), source="one-radian.toml")
    with pytest.raises(NotAlgebraicError, match=r"one-radian.toml: cos\(alpha_1\) = cos\(1\)"):
        loop_ideal(mech)
    assert issubclass(NotAlgebraicError, AnalysisError)


def test_last_twist_may_be_transcendental():
    """alpha_4 enters no position equation, so alpha_4 = 1 rad is accepted."""
    rows = [("pi/2", "1", "0"), ("pi/2", "1", "0"), ("pi/2", "1", "0"), ("1", "1", "0")]
    ideal = loop_ideal(parse_mechanism(toml_text(rows, ["1", "0", "0"])))
    assert ideal.minpoly is None


def test_number_field_rejects_pi_length():
    with pytest.raises(NotAlgebraicError, match="a_1 = pi is not an algebraic number"):
        number_field([("a_1", sp.pi)])


def test_unknown_form():
    with pytest.raises(ValueError, match="form must be one of"):
        loop_ideal(loopmodes.load("rrrrs-parallel"), form="half-angle")


def assert_scaled(values, expected, atol):
    """Each generator is its closure error times one positive constant (denominators
    cleared), the same at every point."""
    values, expected = np.array(values), np.array(expected)
    scale = values[0] / expected[0]
    assert np.all(scale > 0)
    np.testing.assert_allclose(values, scale * expected, atol=atol * scale.max())


def test_denominators_are_cleared_before_singular_sees_them(singular):
    """Regression: Singular reads ``7*c4^2/2`` as ``7*c4^(2/2)``, so a generator written
    with a denominator after a power silently changes the ideal. Every generator loopmodes
    writes has integer coefficients; and the misreading is real (checked in Singular)."""
    rows = [("pi/2", "7/2", "1/3"), ("pi/3", "1/2", "0"), ("acos(3/5)", "5/7", "1/9"),
            ("0", "1", "0")]  # fmt: skip
    ideal = loop_ideal(parse_mechanism(toml_text(rows, ["1/2", "0", "1/3"])))
    assert not any("/" in g for g in ideal.generators)
    with pytest.raises(SingularFailed, match="failed"):  # x^2/2 is read as x^(2/2)
        run_singular("ring r=0,(x),dp; poly f = 7*x^2/2; print(f);", timeout=30)
    script = ideal.ring.declaration("R") + ideal.singular_definition("I")
    out = run_singular(script + "print(size(I));", timeout=30).output.split()
    assert out == [str(len(ideal.generators))]
