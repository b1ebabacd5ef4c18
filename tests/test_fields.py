"""Number fields of mechanism values: the a-priori degree bound, rational replacements, and
the structured route on twists given in degrees that are no nice angle.

Reference values come from outside the code under test: degrees of cyclotomic fields by
hand (phi(m) / 2 for cos(2 pi k / m)), SymPy's minimal polynomials of small cases, forward
kinematics by explicit 4x4 products of the *given* mechanism (tests/independent.py), and
configurations found by Gauss-Newton from random starts on it.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from linkages import SPHERICAL_4R_DEG

from loopmodes.algebra.fields import (
    MAX_FIELD_DEGREE,
    FieldTooLargeError,
    NotAlgebraicError,
    degree_bound,
    field_values,
    number_field,
)
from loopmodes.algebra.polynomials import loop_ideal
from loopmodes.families.rrrrs.complex_points import sample_piece
from loopmodes.families.rrrrs.sampling import piece_residual
from loopmodes.families.rrrrs.structured import structured_decomposition
from loopmodes.limits import Deadline
from loopmodes.model.mechfile import parse_mechanism, preset_text

from independent import chain_frames, newton_multistart

PI = np.pi


def degree_file(alpha3: str) -> str:
    """The perpendicular preset (Table 1) with twists in degrees: -90, 90, alpha3, 90."""
    text = preset_text("rrrrs-perpendicular").replace('angle_unit = "rad"', 'angle_unit = "deg"')
    for old, new in [
        ('alpha = "-pi/2"', "alpha = -90"),
        ('alpha = "pi/2"\na = 0', "alpha = 90\na = 0"),
        ('alpha = "pi/2"\na = "r/sqrt(2)"', f'alpha = {alpha3}\na = "r/sqrt(2)"'),
        ('alpha = "pi/2"\na = "-r"', 'alpha = 90\na = "-r"'),
    ]:
        assert old in text
        text = text.replace(old, new)
    return text


def degree_mechanism(alpha3: str):
    mech = parse_mechanism(degree_file(alpha3), source=f"alpha3-{alpha3}.toml")
    r2 = np.sqrt(0.5)
    rows = [(-PI / 2, r2, 0.0), (PI / 2, 0.0, -r2), (np.radians(float(alpha3)), r2, r2),
            (PI / 2, -1.0, 0.0)]  # fmt: skip
    return mech, rows


def complex_closure(rows, center, cs: np.ndarray) -> np.ndarray:
    """|O_4 - S| at complex configurations (c_i, s_i), by explicit 4x4 products."""
    theta = -1j * np.log(cs[:, 0::2] + 1j * cs[:, 1::2])
    return np.array([np.abs(chain_frames(rows, t)[-1][:3, 3] - center).max() for t in theta])


# ----- the bound ----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("value", "expected"),
    [
        # cos(r pi) = cos(2 pi r / 2): order 720 for r = 181/360; phi(720) = 192
        (sp.cos(181 * sp.pi / 360), 96),
        (sp.cos(sp.pi / 7), 3),  # order 14: phi(14)/2 = 3
        (sp.sqrt(2), 2),
        (sp.sqrt(2) + sp.sqrt(3), 4),
        (sp.Rational(3, 5), 1),
        (sp.sqrt(1 + sp.sqrt(2)), 4),  # a radical over Q(sqrt 2)
    ],
)
def test_degree_bound_by_hand(value, expected):
    assert degree_bound([value]) == expected


@pytest.mark.parametrize(
    "values",
    [
        [sp.cos(sp.pi / 7), sp.sin(sp.pi / 7)],
        [sp.cos(sp.pi / 5), sp.sin(sp.pi / 5), sp.sqrt(2)],
        [sp.sqrt(2) / 2, sp.sqrt(3), sp.Rational(1, 3)],
        [sp.cos(sp.pi / 9)],
    ],
)
def test_degree_bound_is_an_upper_bound(values):
    """The true degree of each value (SymPy's minimal polynomial) never exceeds the bound."""
    x = sp.Symbol("x")
    bound = degree_bound(values)
    for v in values:
        assert sp.degree(sp.minimal_polynomial(v, x), x) <= bound


def test_unknown_values_have_no_bound():
    assert degree_bound([sp.pi]) == float("inf")
    assert degree_bound([sp.cos(1)]) == float("inf")


# ----- replacements -------------------------------------------------------------------
def test_nice_values_stay_exact():
    """Table 1 (sqrt 2 lengths, right-angle twists) and 45 / 60 degree twists: small
    fields, nothing is replaced."""
    preset = parse_mechanism(preset_text("rrrrs-perpendicular"), source="p.toml")
    assert field_values(preset, max_degree=MAX_FIELD_DEGREE).replaced == ()
    for alpha in ("90", "45", "60", "36"):
        mech, _ = degree_mechanism(alpha)
        chosen = field_values(mech, max_degree=MAX_FIELD_DEGREE)
        assert chosen.replaced == (), alpha
        assert sp.sqrt(2) / 2 in dict(chosen.values).values()


def test_high_degree_twist_is_replaced_exactly_on_the_circle():
    mech, _ = degree_mechanism("90.5")
    chosen = field_values(mech, max_degree=MAX_FIELD_DEGREE)
    (replaced,) = chosen.replaced
    assert replaced.label == "alpha_3" and replaced.reason == "degree"
    assert replaced.degree == 96
    c, s = replaced.exact
    assert c.is_Rational and s.is_Rational and c * c + s * s == 1
    assert abs(float(sp.atan2(s, c)) - np.radians(90.5)) < 1e-15
    assert replaced.change < 1e-15
    values = dict(chosen.values)
    assert values["a_1"] == sp.sqrt(2) / 2 and values["cos(alpha_1)"] == 0
    note = replaced.note()
    assert "alpha_3 = 181*pi/360" in note and "degree up to 96" in note
    assert chosen.degree_bound == 2


def test_loop_ideal_refuses_a_huge_field_at_once():
    mech, _ = degree_mechanism("90.5")
    # cos, sin of 181 pi/360 lie in Q(zeta_720)^+ (degree phi(720)/2 = 96), and so does
    # sqrt(2) (in Q(zeta_8)^+): 96, not 2 x 96
    with pytest.raises(FieldTooLargeError, match="degree up to 96"):
        loop_ideal(mech)
    assert issubclass(FieldTooLargeError, NotAlgebraicError)


def test_twists_in_whole_tens_of_degrees_stay_exact_in_one_real_cyclotomic_field():
    """cos, sin of multiples of 10 deg and sqrt(3) all lie in Q(2 cos(pi/18)), degree
    phi(36)/2 = 6: no twist is replaced, and each value is a polynomial in w = 2 cos 10 deg
    (checked here numerically, and the minimal polynomial by its roots 2 cos(k pi/18))."""
    mech = parse_mechanism(SPHERICAL_4R_DEG, source="s.toml")
    chosen = field_values(mech, max_degree=MAX_FIELD_DEGREE)
    assert chosen.replaced == () and chosen.degree_bound == 6
    field = number_field(chosen.values, source="s.toml")
    assert field.degree == 6
    roots = sorted(2 * np.cos(np.array([1, 11, 13, 23, 25, 35]) * np.pi / 18))
    w = sp.Symbol("w")
    values = np.array([float(field.minpoly.as_expr().subs(w, r)) for r in roots])
    assert np.abs(values).max() < 1e-9 * float(max(abs(c) for c in field.minpoly.coeffs()))
    w10 = 2 * np.cos(np.radians(10))
    assert abs(field.root_value - w10) < 1e-14
    labelled = dict(chosen.values)
    for i, degrees in enumerate((30, 70, 50, 80), start=1):
        for f, name in ((np.cos, "cos"), (np.sin, "sin")):
            written = field.representation[labelled[f"{name}(alpha_{i})"]]
            assert abs(float(written.subs(w, w10)) - f(np.radians(degrees))) < 1e-13


# ----- the structured route on a non-nice twist -----------------------------------------
@pytest.mark.parametrize("alpha3", ["90.5", "90.25", "91"])
def test_non_nice_twist_answers_for_the_given_mechanism(alpha3, rng):
    """The route answers on the nearby rational twist and says so; its pieces close the
    *given* mechanism (complex points, explicit FK) and every configuration found by
    Gauss-Newton on the given mechanism lies on a piece."""
    mech, rows = degree_mechanism(alpha3)
    d = structured_decomposition(mech, deadline=Deadline.after(60))
    assert d.route == "rational approximation" and not d.route_fell_back
    assert d.field == "QQ<sqrt(2)>"
    assert any("alpha_3" in n and "too large for exact arithmetic" in n for n in d.notes)
    center = np.array([1.0, 0.0, 0.0])
    for piece in d.pieces:
        assert complex_closure(rows, center, sample_piece(d, piece, rng, 4)).max() < 1e-8
    found = 0
    for theta1 in (-2.0, -0.6, 0.4, 1.9):
        for config in newton_multistart(rows, center, theta1, 60, rng):
            found += 1
            residual = min(piece_residual(d, p, config) for p in d.pieces)
            assert residual < 1e-6, (theta1, config)
    assert found > 0


def test_right_angle_in_degrees_keeps_the_special_architecture():
    """alpha_3 = 90 deg is exactly pi/2: the route stays exact and finds Table 1's five
    components (test_modes.py derives them by hand)."""
    mech, _ = degree_mechanism("90")
    d = structured_decomposition(mech)
    assert d.route == "exact" and d.notes == ()
    assert sorted(c.dimension for c in d.components) == [1, 1, 1, 1, 2]


def test_exact_route_past_its_share_falls_back_to_rationals(rng):
    """With the degree limit lifted, alpha_3 = 88.5 deg (degree up to 128) makes the exact
    route run for hours: it is killed at its share of the deadline and the route answers
    over Q, saying so."""
    mech, rows = degree_mechanism("88.5")
    d = structured_decomposition(mech, deadline=Deadline.after(8.0), max_degree=1000)
    assert d.route_fell_back and d.route == "rational approximation"
    assert d.field == "QQ"
    assert "did not finish within" in d.notes[0]
    assert any("a_1 = sqrt(2)/2" in n for n in d.notes)
    center = np.array([1.0, 0.0, 0.0])
    for piece in d.pieces:
        assert complex_closure(rows, center, sample_piece(d, piece, rng, 4)).max() < 1e-8


def test_find_modes_says_which_route_answered():
    """The mode analysis of alpha_3 = 90.5 deg reports the rational route in its notes,
    its route label and its JSON, and every sample closes the *given* mechanism
    (explicit FK) to the stated tolerance."""
    from loopmodes.analysis.modes import find_modes

    mech, rows = degree_mechanism("90.5")
    found = find_modes(mech, timeout=60)
    assert found.route == "rational approximation"
    assert found.to_json()["route"] == "rational approximation"
    assert any("181*pi/360" in n for n in found.engine_notes)
    assert "nearby exact values" in found.report_markdown()
    assert not found.certified  # proved for the nearby values, not for 90.5 deg
    center = np.array([1.0, 0.0, 0.0])
    limit = found.tolerance * found.length_scale * (1 + 1e-6)  # two FKs round differently
    for m in found.modes:
        for s in m.samples:
            assert np.linalg.norm(chain_frames(rows, s.theta)[-1][:3, 3] - center) <= limit
    exact = find_modes(degree_mechanism("90")[0], timeout=60)
    assert exact.route == "exact" and len(exact.modes) == 5


def test_a_field_of_degree_16_is_checked_at_full_precision():
    """Twists pi/5, pi/4, pi/3 with the generic preset's rational rest: Q(sqrt 2, sqrt 3,
    sqrt 5, sin(pi/5)) has degree 2 x 2 x 4 = 16; the representations of its values (degree
    up to 15, coefficients near 1e58) used to be checked at a float root and refused."""
    text = preset_text("rrrrs-generic-rational")
    for old, new in (("acos(3/5)", "pi/5"), ("acos(5/13)", "pi/4"), ("acos(8/17)", "pi/3")):
        text = text.replace(f'alpha = "{old}"', f'alpha = "{new}"')
    ideal = loop_ideal(parse_mechanism(text, source="x.toml"))
    assert sp.degree(sp.sympify(ideal.ring.minpoly.replace("^", "**")), sp.Symbol("w")) == 16


@pytest.mark.parametrize(
    "values",
    [
        # cos 36 deg is written by SymPy with roots, (1 + sqrt(5)) / 4: placed at 2 cos(2 pi/10)
        [("cos(alpha_1)", sp.cos(sp.pi / 5)), ("sin(alpha_1)", sp.sin(sp.pi / 5)),
         ("cos(alpha_2)", sp.cos(sp.pi * 7 / 18)), ("a_1", sp.Rational(3, 2))],
        # sqrt(5) is no cosine of the field: the general route places it
        [("cos(alpha_1)", sp.cos(sp.pi / 9)), ("a_1", sp.sqrt(5))],
        # cos 30 deg with an angle of 1/24 turn
        [("cos(alpha_1)", sp.cos(sp.pi / 6)), ("sin(alpha_1)", sp.sin(sp.pi / 12) / 3)],
    ],
)  # fmt: skip
def test_every_value_is_exactly_its_polynomial_in_w(values):
    """Each value, written as a polynomial in w, equals itself to 40 digits at w's exact
    value (SymPy's own evaluation of both), and w's minimal polynomial vanishes at w."""
    field = number_field(values, source="test")
    w = sp.Symbol("w")
    assert abs(sp.N(field.minpoly.as_expr().subs(w, field.root), 50)) < 1e-40
    for _, value in values:
        written = field.representation[sp.sympify(value)]
        assert abs(sp.N(written.subs(w, field.root) - value, 50)) < 1e-40


def test_an_answer_on_replaced_values_is_not_certified_for_the_given_loop():
    """A spherical 4R with twists 80, 75, 70, 85 deg is a change point (70 + 85 = 80 + 75):
    with every joint angle 0 or pi its four arcs lie on one great circle, 80 + 75 - 70 - 85
    = 0 (found here by the test's own D-H products), where two branches cross. Its field
    is too large, so the exact route runs on nearby rational twists, 1e-16 away, which
    need not keep that crossing: the answer must not be called certified."""
    import itertools

    from loopmodes.analysis.modes import find_modes

    twists = np.radians([80.0, 75.0, 70.0, 85.0])
    rows = [(float(t), 0.0, 0.0) for t in twists]
    folded = [q for q in itertools.product((0.0, np.pi), repeat=4)
              if np.abs(chain_frames(rows, q)[-1][:3, :3] - np.eye(3)).max() < 1e-12]  # fmt: skip
    assert folded  # the exact loop does fold flat
    joints = "".join(f"\n[[joints]]\nalpha = {t}\na = 0\nd = 0\n" for t in (80, 75, 70, 85))
    text = f'name = "change-point"\nangle_unit = "deg"\n{joints}\n[closure]\ntype = "rigid"\n'
    found = find_modes(parse_mechanism(text), timeout=60)
    assert found.route == "rational approximation" and not found.certified
    assert any("alpha_1 = 4*pi/9" in n for n in found.engine_notes)
