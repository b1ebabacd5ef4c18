"""Classic linkages from the literature and families with isolated assemblies.

Every expected answer comes from outside the code under test:

- hand derivations (the Grashof criterion for the number of real circuits of a planar
  four-bar; the stretched four-bar 1, 1, 1, 3; the Bennett condition
  a1 / sin(alpha1) = a2 / sin(alpha2) and the sign pairing of its twists);
- the literature (Bennett 1903, Sarrus 1853, Bricard 1897/1927, Baker 1980, the
  spherical four-bar's isogram, rhombus and kite cases);
- an independent computation: a research script (its own loop ideal written with SymPy,
  Singular's minAssGTZ over Q or modulo 32003 and 536870909 on it, pairwise
  intersections with real root counts, least squares and complex Newton from random
  starts on its own 4x4 products) whose answers are quoted in each test; the pairwise
  intersections of the six-right-angle 6R were computed the same way for this file
  (5 primes of dimension 2; pairs (deg 6, deg 4) meet along curves, the other pairs in the
  single configuration theta = pi for every joint).

Every reported configuration is checked again by explicit 4x4 products
(tests/independent.py).
"""

from __future__ import annotations

import numpy as np
import pytest

import loopmodes
from loopmodes.algebra.modular import (
    check_lifts,
    lift_components,
    lift_generators,
    modular_primes,
)
from loopmodes.algebra.polynomials import variable_point
from loopmodes.algebra.ring import Ideal, Ring
from loopmodes.algebra.witness import on_positive_dimensional
from loopmodes.analysis.general import exact_loop_ideal
from loopmodes.analysis.modes import find_modes
from loopmodes.errors import InputError
from loopmodes.limits import Deadline
from loopmodes.model.mechfile import parse_mechanism

from independent import chain_frames

PI = np.pi
A, B, C = "acos(3/5)", "acos(5/13)", "acos(8/17)"
SARRUS_TWISTS = ["0", "0", "pi/2", "0", "0", "-pi/2"]
LINKAGES = {
    "grashof": (["0"] * 4, ["4", "2", "3", "7/2"], ["0"] * 4),
    "non-grashof": (["0"] * 4, ["4", "2", "3", "5/2"], ["0"] * 4),
    "spherical-generic": ([A, B, C, "acos(7/25)"], ["0"] * 4, ["0"] * 4),
    "spherical-isogram": ([A, B, A, B], ["0"] * 4, ["0"] * 4),
    "spherical-rhombus": ([A] * 4, ["0"] * 4, ["0"] * 4),
    "spherical-kite": ([A, A, B, B], ["0"] * 4, ["0"] * 4),
    "spherical-right": (["pi/2"] * 4, ["0"] * 4, ["0"] * 4),
    "bennett-wrong-sign": (["pi/2", A, "-pi/2", A], ["5", "4", "5", "4"], ["0"] * 4),
    "bennett-wrong-ratio": (["pi/2", B, "pi/2", B], ["5", "4", "5", "4"], ["0"] * 4),
    "sarrus-equal": (SARRUS_TWISTS, ["1", "1", "0", "1", "1", "0"], ["0"] * 6),
    "sarrus-matched": (SARRUS_TWISTS, ["3", "2", "0", "3", "2", "0"], ["0"] * 6),
    "sarrus-generic": (SARRUS_TWISTS, ["3", "2", "1", "4", "5/2", "3/2"], ["0"] * 6),
    "six-right-angles": (["pi/2"] * 6, ["1"] * 6, ["0"] * 6),
    "bricard-line-zero-offsets": (["pi/2", A, B] * 2, ["1", "2", "3/2"] * 2, ["0"] * 6),
    "research-6r": (
        [A, B, "acos(-8/17)", "acos(7/25)", "-acos(20/29)", "acos(12/37)"],
        ["3/2", "1", "7/4", "2/3", "5/4", "4/5"],
        ["1/2", "-3/4", "1/3", "6/5", "-1/2", "2/7"],
    ),
}


def toml_text(name: str) -> str:
    twists, lengths, offsets = LINKAGES[name]
    lines = [f'name = "{name}"', 'angle_unit = "rad"', ""]
    for alpha, a, d in zip(twists, lengths, offsets, strict=True):
        lines += ["[[joints]]", f'alpha = "{alpha}"', f'a = "{a}"', f'd = "{d}"', ""]
    return "\n".join([*lines, "[closure]", 'type = "rigid"', ""])


def mechanism(name: str):
    if name in LINKAGES:
        return parse_mechanism(toml_text(name), source=f"{name}.toml")
    return loopmodes.load(name)


_CACHE: dict = {}


def analysis(name: str):
    """find_modes (engine auto, 120 s), once per mechanism."""
    if name not in _CACHE:
        _CACHE[name] = find_modes(mechanism(name), deadline=Deadline.after(120))
    return _CACHE[name]


def closure(name: str, theta) -> float:
    """Independent loop residual |T_1 ... T_n - I| (max entry, times the length scale)."""
    mech = mechanism(name)
    rows = [(float(j.alpha), float(j.a), float(j.d)) for j in mech.exact_joints()]
    end = chain_frames(rows, theta)[-1]
    return float(np.abs(end - np.eye(4)).max() * max(1.0, mech.length_scale))


def wrapped(x) -> np.ndarray:
    return np.angle(np.exp(1j * np.asarray(x, dtype=float)))


def same_angles(a, b, tol=1e-6) -> bool:
    return bool(np.abs(wrapped(np.asarray(a) - np.asarray(b))).max() < tol)


def configurations(a):
    for m in a.modes:
        yield from (s.theta for s in m.samples)
        for b in m.branches:
            yield from b.points[:: max(1, len(b.points) // 10)]
    for t in a.transitions:
        yield t.theta
        yield from t.samples
    yield from (c.theta for c in a.isolated)


def assert_closes(name: str, a) -> None:
    worst = max((closure(name, theta) for theta in configurations(a)), default=0.0)
    assert worst <= 1e-8 * max(1.0, mechanism(name).length_scale)


def point_transitions(a):
    return [t for t in a.transitions if t.dimension == 0]


# ----- planar four-bars -----------------------------------------------------------------
@pytest.mark.parametrize(("name", "circuits"), [("grashof", 2), ("non-grashof", 1)])
def test_four_bar_real_circuits_follow_grashof(singular, name, circuits):
    # Grashof: shortest + longest <= sum of the other two. (2 + 4 < 3 + 7/2): the curve,
    # irreducible over C (genus 1), has two real circuits (the two assembly modes);
    # (2 + 4 > 3 + 5/2): one circuit.
    a = analysis(name)
    assert [m.dof for m in a.modes] == [1] and a.transitions == () and a.isolated == ()
    assert a.certified and a.modes[0].degree == 6
    assert a.modes[0].circuits == circuits
    assert all(b.closed for b in a.modes[0].branches)
    assert_closes(name, a)


def test_kite_four_bar_preset(singular):
    # Kite 2, 2, 1, 1: the kite motion and the folded mode (theta2 = theta4 = pi,
    # theta3 = -theta1), meeting in the two configurations with every angle 0 or pi
    # (research notes, section b).
    a = analysis("planar-kite")
    assert sorted((m.dof, m.degree) for m in a.modes) == [(1, 2), (1, 4)]
    assert len(a.transitions) == 2
    found = sorted(tuple(np.round(np.degrees(wrapped(t.theta))) % 360) for t in a.transitions)
    assert found == [(0, 180, 0, 180), (180, 180, 180, 180)]
    folded = next(m for m in a.modes if m.degree == 2)
    for s in folded.samples:
        assert same_angles([s.theta[1], s.theta[3], s.theta[0] + s.theta[2]], [PI, PI, 0])
    assert_closes("planar-kite", a)


def test_flat_four_bar_is_an_isolated_point_of_a_complex_curve(singular):
    # 1 + 1 + 1 = 3: over Q one prime of dimension 1 and degree 6 (research notes, section
    # i), but its only real point is the stretched configuration (pi, 0, 0, pi), where the
    # Jacobian drops rank (first-order DOF 2) and nothing moves: not a 1-DOF mode.
    a = analysis("planar-4r-flat")
    assert a.modes == () and a.transitions == ()
    assert len(a.isolated) == 1
    iso = a.isolated[0]
    assert same_angles(iso.theta, (PI, 0, 0, PI))
    assert (iso.local_dof, iso.first_order_dof, iso.dimension) == (0, 2, 1)
    assert "isolated real point of a 1-dimensional complex component" in iso.note
    assert a.to_json()["isolated_configurations"][0]["dimension"] == 1


# ----- spherical four-bars ----------------------------------------------------------------
def test_generic_spherical_four_bar_has_one_mode_with_two_circuits(singular):
    # Research notes, section d: one prime of dimension 1 and degree 8, absolutely
    # irreducible, with 2 real circuits.
    a = analysis("spherical-generic")
    assert [(m.dof, m.degree, m.circuits) for m in a.modes] == [(1, 8, 2)]
    assert a.transitions == () and a.isolated == ()
    assert_closes("spherical-generic", a)


@pytest.mark.parametrize(
    ("name", "modes", "transitions"),
    [("spherical-isogram", 2, 2), ("spherical-rhombus", 3, 3), ("spherical-kite", 2, 2),
     ("spherical-right", 4, 4)],
)  # fmt: skip
def test_special_spherical_four_bars(singular, name, modes, transitions):
    # Research notes, section d (Singular over Q, pairwise intersections): isogram (a, b,
    # a, b) 2 modes, 2 meetings; rhombus 3 modes, each pair meeting once; kite (a, a, b, b)
    # 2 modes, 2 meetings; all twists pi/2: 4 modes of degree 2 whose meetings form a
    # 4-cycle (1-3, 1-4, 2-3, 2-4 meet once each; 1-2 and 3-4 do not meet).
    a = analysis(name)
    assert len(a.modes) == modes and all(m.dof == 1 for m in a.modes)
    assert len(a.transitions) == transitions and a.isolated == ()
    pairs = [t.modes for t in a.transitions]
    assert all(len(p) == 2 for p in pairs)
    if name == "spherical-right":
        # a 4-cycle: every mode in exactly two meetings, the two missing pairs disjoint
        assert all(sum(m.id in p for p in pairs) == 2 for m in a.modes)
        missing = {(i, j) for i in range(1, 5) for j in range(i + 1, 5)} - set(pairs)
        assert len(missing) == 2 and not set(missing.pop()) & set(missing.pop())
    if name == "spherical-rhombus":
        assert sorted(pairs) == [(1, 2), (1, 3), (2, 3)]  # each pair meets exactly once
    assert_closes(name, a)


# ----- Bennett controls -------------------------------------------------------------------
def test_bennett_with_the_wrong_sign_pairing_cannot_close(singular):
    # Signed D-H: alpha1 = alpha3 is needed; alpha3 = -alpha1 gives the unit ideal
    # (research notes, section e).
    with pytest.raises(InputError, match="cannot close anywhere") as info:
        find_modes(mechanism("bennett-wrong-sign"), deadline=Deadline.after(60))
    assert info.value.field == "joints" and "bennett-wrong-sign.toml" in str(info.value)


def test_bennett_with_the_wrong_ratio_is_rigid_with_two_assemblies(singular):
    # 5 / sin(pi/2) != 4 / sin(acos(5/13)): not a Bennett linkage; the 4R is rigid with the
    # two folded assemblies (pi, 0, pi, 0) and (0, pi, 0, pi) (research notes, section e).
    a = analysis("bennett-wrong-ratio")
    assert a.modes == () and a.engine == "elimination" and a.certified
    found = sorted(tuple(np.round(np.degrees(wrapped(c.theta))) % 360) for c in a.isolated)
    assert found == [(0, 180, 0, 180), (180, 0, 180, 0)]
    assert all(c.local_dof == 0 and c.dimension == 0 for c in a.isolated)
    assert_closes("bennett-wrong-ratio", a)


# ----- Sarrus -----------------------------------------------------------------------------
def test_sarrus_with_equal_links(singular):
    # Research notes, section f: three primes of degree 4, two 1-DOF modes and one 2-DOF
    # mode (theta2 = theta5 = pi); each pair meets in 2 real points: 6 transitions.
    a = analysis("sarrus-equal")
    assert sorted(m.dof for m in a.modes) == [1, 1, 2]
    assert all(m.degree == 4 for m in a.modes)
    assert len(point_transitions(a)) == len(a.transitions) == 6
    surface = next(m for m in a.modes if m.dof == 2)
    for s in surface.samples:
        assert same_angles([s.theta[1], s.theta[4]], [PI, PI])
    assert_closes("sarrus-equal", a)


def test_sarrus_with_matched_limbs(singular):
    # Research notes, section f: a = (3, 2, 0, 3, 2, 0): 2 modes of degree 6 meeting in 4
    # real points.
    a = analysis("sarrus-matched")
    assert [(m.dof, m.degree) for m in a.modes] == [(1, 6), (1, 6)]
    assert len(a.transitions) == 4 and all(t.modes == (1, 2) for t in a.transitions)
    assert_closes("sarrus-matched", a)


def test_generic_sarrus_is_one_certified_mode_without_a_decomposition(singular):
    # Research notes, section f: over Q Singular does not finish in 120 s; modulo 32003
    # one prime of dimension 1 and degree 16. By hand: theta = (pi, pi, 0, pi, pi, 0)
    # folds both limbs (3 - 2 - 1 = 0 and 4 - 5/2 - 3/2 = 0) and closes the loop; it is
    # rigid, yet on that complex curve (an isolated real point of it). The elimination
    # route proves the single component (a free module over a linear form,
    # `loopmodes.algebra.noether`), with the degree the modular primes gave.
    a = analysis("sarrus-generic")
    assert a.engine == "elimination" and a.certified
    assert [(m.dof, m.degree) for m in a.modes] == [(1, 16)]
    assert a.modes[0].certified and a.modes[0].route == "elimination"
    assert any("Noether position" in n for n in a.engine_notes)
    fold = [c for c in a.isolated if same_angles(c.theta, (PI, PI, 0, PI, PI, 0))]
    assert len(fold) == 1 and fold[0].local_dof == 0 and fold[0].dimension == 1
    assert_closes("sarrus-generic", a)


# ----- Bricard ----------------------------------------------------------------------------
def test_line_symmetric_bricard_preset_mode_and_four_isolated_assemblies(singular):
    # Preset bricard-line-symmetric (research notes, section h): one 1-DOF mode of degree
    # 12 with theta(i+3) = theta(i), and 4 real isolated assemblies (two primes of degree
    # 2), none on the mode; one of them given to 6 digits, another its half swap.
    a = analysis("bricard-line-symmetric")
    assert [(m.dof, m.degree) for m in a.modes] == [(1, 12)]
    assert a.transitions == ()
    assert len(a.isolated) == 4
    assert all(c.local_dof == 0 and c.first_order_dof == 0 for c in a.isolated)
    assert all(c.dimension == 0 for c in a.isolated)
    known = np.radians([-42.174046, -144.741305, 111.235392, 144.58113, 89.18461, -145.463347])
    for q in (known, np.roll(known, 3)):
        assert any(same_angles(c.theta, q, 1e-6) for c in a.isolated)
    for c in a.isolated:  # off the line-symmetric motion
        assert np.abs(wrapped(np.subtract(c.theta[:3], c.theta[3:]))).max() > 0.5
    mode = a.modes[0]
    for theta in [s.theta for s in mode.samples] + list(mode.branches[0].points[::50]):
        assert same_angles(theta[:3], theta[3:], 1e-6)
    assert_closes("bricard-line-symmetric", a)


def test_line_symmetric_bricard_without_offsets_has_two_modes(singular):
    # Research notes, section h: modulo p two modes of degree 12 (theta(i+3) = theta(i) and
    # theta(i+3) = -theta(i)) meeting in (0,0,pi)^2, (0,pi,0)^2, (pi,0,0)^2, (pi,pi,pi)^2;
    # Singular over Q takes more than 900 s, so both modes need the lift from GF(p).
    a = analysis("bricard-line-zero-offsets")
    assert [(m.dof, m.degree) for m in a.modes] == [(1, 12), (1, 12)]
    assert all(m.equations and "known modulo p" not in " ".join(m.notes) for m in a.modes)
    assert a.complex_components == ()
    expected = sorted(
        tuple(np.round(np.degrees(q)) % 360)
        for q in ([0, 0, PI] * 2, [0, PI, 0] * 2, [PI, 0, 0] * 2, [PI] * 6)
    )
    found = sorted(tuple(np.round(np.degrees(wrapped(t.theta))) % 360) for t in a.transitions)
    assert found == expected
    for m in a.modes:
        sign = 1 if same_angles(m.samples[0].theta[:3], m.samples[0].theta[3:]) else -1
        for s in m.samples:
            assert same_angles(np.multiply(sign, s.theta[:3]), s.theta[3:])
    assert_closes("bricard-line-zero-offsets", a)


def test_orthogonal_bricard_preset(singular):
    # Research notes, section h (Singular over Q): one prime of degree 8: theta1 = theta3 =
    # theta5, theta2 = theta4 = theta6, cos(theta1) cos(theta2) + cos(theta1) + cos(theta2)
    # = 0.
    a = analysis("bricard-orthogonal")
    assert [(m.dof, m.degree) for m in a.modes] == [(1, 8)]
    assert a.transitions == () and a.isolated == () and a.certified
    for b in a.modes[0].branches:
        for q in b.points[::20]:
            assert same_angles([q[2], q[4], q[3], q[5]], [q[0], q[0], q[1], q[1]])
            c1, c2 = np.cos(q[0]), np.cos(q[1])
            assert abs(c1 * c2 + c1 + c2) < 1e-8
    assert_closes("bricard-orthogonal", a)


def test_six_right_angle_6r_has_five_two_dof_modes(singular):
    # Research notes, section h: 5 modes, all of 2 DOF (coaxial joints). Their meetings
    # (Singular minAssGTZ of each P_i + P_j, for this file): each of the two degree-6 modes
    # meets each of the three degree-4 modes along a curve; the other four pairs meet only
    # at theta = pi for every joint, where all five modes pass.
    a = analysis("six-right-angles")
    assert [m.dof for m in a.modes] == [2] * 5
    degree = {m.id: m.degree for m in a.modes}
    assert sorted(degree.values()) == [4, 4, 4, 6, 6]
    points = point_transitions(a)
    assert len(points) == 1 and same_angles(points[0].theta, [PI] * 6)
    assert points[0].modes == (1, 2, 3, 4, 5)
    curves = [t for t in a.transitions if t.dimension == 1]
    assert len(curves) == 6
    assert all(sorted(degree[i] for i in t.modes) == [4, 6] for t in curves)
    assert len({t.modes for t in curves}) == 6
    assert_closes("six-right-angles", a)


# ----- rigid 6R ---------------------------------------------------------------------------
def test_research_general_6r_is_rigid_with_16_complex_and_8_real_assemblies(singular):
    # Research notes, section g: modulo three primes the total degree is 16; Newton from
    # random complex starts: 16 complex, 8 real; one real assembly given to 6 digits.
    a = analysis("research-6r")
    assert a.modes == () and a.engine == "msolve" and a.complex_count == 16
    assert len(a.isolated) == 8 and all(c.dimension == 0 for c in a.isolated)
    known = np.radians([84.784169, -173.676393, -35.18181, -168.266409, -76.562155, 55.647503])
    assert any(same_angles(c.theta, known, 1e-6) for c in a.isolated)
    assert_closes("research-6r", a)


# ----- the pieces: lifting from several primes, complex probes --------------------------
def test_coefficients_beyond_one_prime_are_lifted_with_more(singular):
    # The line 43211 c1 = 98765 s1 on the circle: two points, one prime of degree 2 over Q.
    # Its reduced basis (c1 > s1) is c1 - 98765/43211 s1 and s1^2 - 43211^2 / (43211^2 +
    # 98765^2): heights about 10^5 and 10^10, beyond sqrt(p/2) ~ 16384 for one prime near
    # 2^29; the product of several primes reconstructs them.
    ring = Ring(variables=("c1", "s1"))
    ideal = Ideal(ring=ring, generators=("c1^2+s1^2-1", "43211*c1-98765*s1"))
    outline = modular_primes(ideal, timeout=60)
    assert [(c.dimension, c.degree) for c in outline.components] == [(0, 2)]
    single = lift_generators(outline.components[0], ring)  # one prime: a wrong fraction
    assert single is None or check_lifts(ideal, [(single, 0)], timeout=60) == [False]
    lifted = lift_components(ideal, outline, deadline=Deadline.after(60))
    assert len(lifted.primes) >= 2
    (generators,) = lifted.generators
    norm = 43211**2 + 98765**2
    expected = {"43211*c1-98765*s1", f"{norm}*s1^2-{43211**2}"}
    assert set(generators) == expected
    assert check_lifts(ideal, [(generators, 0)], timeout=60) == [True]


@pytest.mark.parametrize(
    ("name", "degrees", "expected"),
    [("planar-4r-flat", (180, 0, 0, 180), True),  # the only real point of a complex curve
     ("bennett-wrong-ratio", (180, 0, 180, 0), False),  # a point of a 0-dimensional set
     ("planar-rhombus", (180, 0, 180, 0), True)],  # where two modes cross
)  # fmt: skip
def test_complex_probes_tell_points_of_curves_from_isolated_points(name, degrees, expected):
    mech = mechanism(name)
    ideal, _ = exact_loop_ideal(mech)
    point = variable_point(mech.kinds, np.radians(degrees))
    assert on_positive_dimensional(ideal.generators, ideal.ring, point).tolist() == [expected]


def test_new_result_fields_survive_json(singular):
    # circuits, the dimension and note of isolated configurations, transition sets
    from loopmodes.analysis.result import ModeAnalysis

    for name in ("grashof", "planar-4r-flat", "six-right-angles"):
        a = analysis(name)
        b = ModeAnalysis.from_json(a.to_json())
        assert [m.circuits for m in b.modes] == [m.circuits for m in a.modes]
        assert [(c.dimension, c.note) for c in b.isolated] == [
            (c.dimension, c.note) for c in a.isolated
        ]
        assert [(t.dimension, t.samples) for t in b.transitions] == [
            (t.dimension, t.samples) for t in a.transitions
        ]
