"""The structured route: components known by hand or by construction, agreement with Singular.

Reference values come from outside the code under test: the hand parametrizations of the
preset components and the hand-built mechanisms of test_algebra_singular.py (each checked
by forward kinematics there), forward kinematics by explicit 4x4 products
(tests/independent.py), and the QME solver's configurations.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_algebra_singular import (
    CENTER,
    PARALLEL,
    PERPENDICULAR,
    TABLES,
    axis_mechanism,
    closure_error,
    generic_mechanism,
)

import loopmodes
from loopmodes.algebra.decompose import minimal_primes
from loopmodes.algebra.polynomials import loop_ideal
from loopmodes.families.rrrrs.agreement import compare_routes
from loopmodes.families.rrrrs.complex_points import sample_piece
from loopmodes.families.rrrrs.sampling import piece_residual
from loopmodes.families.rrrrs.structured import structured_decomposition
from loopmodes.model.mechfile import parse_mechanism, preset_text

from independent import chain_frames, random_rrrrs

PI = np.pi
HAND = {"rrrrs-perpendicular": PERPENDICULAR, "rrrrs-parallel": PARALLEL}


@pytest.fixture(scope="module")
def decompositions():
    return {name: structured_decomposition(loopmodes.load(name)) for name in HAND}


def on_pieces(decomposition, theta: np.ndarray) -> list[set[int]]:
    """For each configuration, the components whose pieces contain it."""
    out = []
    for t in theta:
        hits = set()
        for c in decomposition.components:
            if any(piece_residual(decomposition, p, t) <= 1e-7 for p in c.pieces):
                hits.add(c.index)
        out.append(hits)
    return out


def complex_closure(rows, center, cs: np.ndarray) -> np.ndarray:
    """|O_4 - S| at complex configurations given by (c_i, s_i), by explicit 4x4 products."""
    theta = -1j * np.log(cs[:, 0::2] + 1j * cs[:, 1::2])
    return np.array([np.abs(chain_frames(rows, t)[-1][:3, 3] - center).max() for t in theta])


@pytest.mark.parametrize("name", list(HAND))
def test_preset_components_match_hand_parametrizations(name, decompositions, rng):
    """Each hand-parametrized component (closing by FK) lies in exactly one structured
    component, of the same dimension; distinct hand components in distinct ones."""
    d = decompositions[name]
    assert sorted(c.dimension for c in d.components) == sorted(x[0] for x in HAND[name])
    matched = []
    for dimension, _, param in HAND[name]:
        if param is None:
            continue
        theta = np.array([param(u, v) for u, v in rng.uniform(-PI, PI, size=(12, 2))])
        assert closure_error(name, theta).max() < 1e-12
        hits = on_pieces(d, theta)
        assert all(h == hits[0] for h in hits) and len(hits[0]) == 1
        (index,) = hits[0]
        assert d.components[index].dimension == dimension
        matched.append(index)
    assert len(set(matched)) == len(matched)


@pytest.mark.parametrize("name", list(HAND))
def test_every_solver_configuration_lies_on_a_component(name, decompositions):
    """Completeness against the QME solver: its configurations on a grid all lie on the
    structured components; away from the vanishing angles on exactly the curves."""
    d = decompositions[name]
    solutions = loopmodes.solve(loopmodes.load(name), np.linspace(-3.1, 3.1, 47))
    theta = solutions.all_configurations()
    assert closure_error(name, theta).max() < 1e-9
    assert all(on_pieces(d, theta))


@pytest.mark.parametrize("name", list(HAND))
def test_complex_samples_close_the_loop(name, decompositions, rng):
    d = decompositions[name]
    for piece in d.pieces:
        cs = sample_piece(d, piece, rng, 6)
        assert complex_closure(TABLES[name], CENTER, cs).max() < 1e-9


def test_perpendicular_exact_definitions(decompositions):
    """The exact fixed angles (hand: theta1 = +-pi/4 where x~ = 0; the folded point where
    S lies on the axis of joint 3 at theta1 = 3pi/4)."""
    d = decompositions["rrrrs-perpendicular"]
    equations = {c.equations for c in d.components}
    assert ("theta1 = pi/4", "theta4 = pi/4", "theta2 free", "theta3 free") in equations
    assert ("theta1 = -pi/4", "theta2 free") in equations
    assert ("theta1 = 3*pi/4", "theta2 = -pi/2", "theta4 = -pi/4", "theta3 free") in equations
    assert ("theta2 = -pi/2",) in equations
    assert d.field == "QQ<sqrt(2)>" and d.case == "quartic"


SCALED = [("rrrrs-perpendicular", "1"), ("rrrrs-parallel", "1"), ("rrrrs-perpendicular", "3"),
          ("rrrrs-parallel", "2/3")]  # fmt: skip


@pytest.mark.parametrize(("name", "r"), SCALED)
def test_both_routes_give_the_same_components(name, r, singular):
    mech = loopmodes.load(name, r=r)
    structured = structured_decomposition(mech)
    primes = minimal_primes(loop_ideal(mech), timeout=30)
    agreement = compare_routes(structured, primes)
    assert agreement.agree, agreement
    assert len(agreement.pairs) == len(primes) == len(structured.components)


def test_routes_agree_with_s_on_the_axis_of_joint_1(singular):
    mech, _, _ = axis_mechanism()
    assert compare_routes(structured_decomposition(mech), minimal_primes(loop_ideal(mech))).agree


def test_theta1_free_when_s_on_axis_of_joint_1(rng):
    """Hand derivation (test_algebra_singular.axis_mechanism): S on Z_0 makes x~, y~, z~
    independent of theta1, so the QME does not involve u and every component keeps
    theta2 fixed while theta1 turns; the hand pose has cos theta2 = 3/5, sin = -4/5."""
    mech, rows, z = axis_mechanism()
    d = structured_decomposition(mech)
    assert all(c.kind == "curve" for c in d.components)
    assert all(p.theta2 is not None and p.theta1 is None for p in d.pieces)
    texts = [p.theta2.text for p in d.pieces]
    assert "atan2(-4/5, 3/5)" in texts
    piece = next(p for p in d.pieces if p.theta2.text == "atan2(-4/5, 3/5)")
    cs = sample_piece(d, piece, rng, 6)
    assert complex_closure(rows, np.array([0, 0, z]), cs).max() < 1e-9


def test_generic_rational_structured(rng):
    """Twist cosines 3/5, 5/13, 8/17, -7/25 and rational lengths (S placed at a rational
    pose by hand FK): the full ideal does not finish, the structured route must."""
    mech = generic_mechanism()
    d = structured_decomposition(mech)
    assert [c.dimension for c in d.components] == [1]
    assert d.field == "QQ"
    rows = [(float(np.arccos(c)), float(a), float(dd)) for c, a, dd in
            zip([3 / 5, 5 / 13, 8 / 17, -7 / 25], mech.dh.a, mech.dh.d, strict=True)]  # fmt: skip
    for piece in d.pieces:
        cs = sample_piece(d, piece, rng, 6)
        assert complex_closure(rows, mech.dh.center, cs).max() < 1e-9
    solutions = loopmodes.solve(mech, np.linspace(-3, 3, 31))
    assert all(on_pieces(d, solutions.all_configurations()))


def variant(name: str, old: str, new: str):
    text = preset_text(name)
    assert old in text
    return parse_mechanism(text.replace(old, new), source=f"{name}-variant.toml")


DEGENERATE = {
    # a_3 = 0: the projection on (theta1, theta2) is 2:1 with cos theta4 a square root
    "a3-zero": (
        "rrrrs-perpendicular", 'a = "r/sqrt(2)"\nd = "r/sqrt(2)"', 'a = 0\nd = "r/sqrt(2)"'
    ),
    # joints 3, 4 parallel with |a3| != |a4|: no 2-DOF fibre, the sheets do not split
    "parallel-a4": ("rrrrs-parallel", 'a = "r"\nd = "-r/sqrt(2)"', 'a = "r/2"\nd = "-r/sqrt(2)"'),
    # joints 3, 4 parallel, S moved: fibres at input angles outside Q(sqrt 2)
    "parallel-s": ("rrrrs-parallel", 'center = ["r", 0, 0]', 'center = ["r", "1/3", 0]'),
}  # fmt: skip


@pytest.mark.parametrize("case", list(DEGENERATE))
def test_degenerate_projections_are_sound_and_complete(case, rng):
    """Where Singular does not finish in reasonable time: every piece's complex points close
    the loop (independent FK) and every solver configuration lies on a piece."""
    name, old, new = DEGENERATE[case]
    mech = variant(name, old, new)
    d = structured_decomposition(mech)
    assert d.case in ("a3zero", "parallel34")
    rows = [(float(a), float(x), float(y)) for a, x, y in
            zip(mech.dh.alpha, mech.dh.a, mech.dh.d, strict=True)]  # fmt: skip
    for piece in d.pieces:
        cs = sample_piece(d, piece, rng, 4)
        assert complex_closure(rows, mech.dh.center, cs).max() < 1e-8
    solutions = loopmodes.solve(mech, np.linspace(-3.1, 3.1, 37))
    theta = solutions.all_configurations()
    assert len(theta) > 0
    assert all(on_pieces(d, theta))


def test_decimal_twist_is_replaced_with_a_note(rng):
    """A twist of 1.9... rad (decimal) has a transcendental cosine; the route uses the angle
    with the nearest rational half-angle tangent and says so."""
    mech, rows, _ = random_rrrrs(np.random.default_rng(7))
    d = structured_decomposition(mech)
    assert d.notes and "not algebraic" in d.notes[0]
    for piece in d.pieces:
        assert complex_closure(rows, mech.dh.center, sample_piece(d, piece, rng, 4)).max() < 1e-8


def test_transcendental_length_is_replaced_with_a_note(rng):
    """S_y = cos(1)/10 is transcendental; the route uses its double-precision rational."""
    mech = variant("rrrrs-perpendicular", 'center = ["r", 0, 0]', 'center = ["r", "cos(1)/10", 0]')
    d = structured_decomposition(mech)
    assert any("S_y = cos(1)/10 is not algebraic" in note for note in d.notes)
    rows = [(float(a), float(x), float(y)) for a, x, y in
            zip(mech.dh.alpha, mech.dh.a, mech.dh.d, strict=True)]  # fmt: skip
    for piece in d.pieces:
        assert complex_closure(rows, mech.dh.center, sample_piece(d, piece, rng, 4)).max() < 1e-8


@pytest.mark.parametrize("name", list(HAND))
def test_routes_agree_on_absolute_pieces(name, decompositions, singular):
    """Singular's absolutely irreducible components of each prime (all real here: the
    hand parametrizations are real) pair one to one with the structured pieces."""
    from loopmodes.algebra.absolute import absolute_components

    mech = loopmodes.load(name)
    primes = minimal_primes(loop_ideal(mech), timeout=30)
    absolute = [absolute_components(p, timeout=30) for p in primes]
    assert all(len(parts) == 1 and parts[0].real for parts in absolute)
    agreement = compare_routes(decompositions[name], primes, absolute=absolute)
    assert agreement.agree, agreement
    assert len(agreement.piece_pairs) == len(decompositions[name].pieces) == len(HAND[name])


def test_merged_elbows_disagree_with_absolute_pieces(singular):
    """The comparison can fail: two elbows written as one piece (both square roots, the
    old answer) lie on two absolute components, so they match none alone."""
    import dataclasses

    from architectures import offset_conjugate_elbows

    from loopmodes.algebra.absolute import absolute_components
    from loopmodes.families.rrrrs.pieces import Sheet

    mech = offset_conjugate_elbows()[0]
    d = structured_decomposition(mech)
    (component,) = d.components
    merged, seen = [], set()
    for piece in component.pieces:
        if piece.theta2.text not in seen:
            seen.add(piece.theta2.text)
            both = Sheet(coordinate=piece.sheet.coordinate, kind="both")
            merged.append(dataclasses.replace(piece, sheet=both))
    wrong = dataclasses.replace(
        d, components=(dataclasses.replace(component, pieces=tuple(merged)),)
    )
    primes = minimal_primes(loop_ideal(mech), timeout=30)
    absolute = [absolute_components(p, timeout=30) for p in primes]
    assert compare_routes(wrong, primes).agree  # over Q the prime looks the same
    agreement = compare_routes(wrong, primes, absolute=absolute)
    assert not agreement.agree and agreement.unmatched_absolute
    assert compare_routes(d, primes, absolute=absolute).agree
