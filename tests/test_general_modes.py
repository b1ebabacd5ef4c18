"""Motion modes of general loops: literature answers, hand derivations, independent FK.

Expected answers come from outside the code under test: the planar four-bars (generic:
one mode; parallelogram: 2 modes meeting in the 2 folded configurations; rhombus: 3
modes, each pair meeting once), the Bennett linkage (one 1-DOF mode on which
tan(theta1/2) tan(theta2/2) = sin((alpha2 + alpha1)/2) / sin((alpha2 - alpha1)/2), Bennett
1903), a general 6R (16 complex assemblies; its real ones found here again by a
least-squares search written in the test), and the RRRRS presets, whose modes and
transitions test_modes.py derives by hand. Every configuration is checked by explicit
4x4 products (tests/independent.py).
"""

from __future__ import annotations

import functools
from fractions import Fraction

import numpy as np
import pytest
from linkages import anti_parallelogram_theta, parallelogram_theta
from scipy.optimize import least_squares
from test_algebra_singular import same_ideal, vanish
from test_modes import EXPECTED, TRANSITIONS

import loopmodes
from loopmodes.analysis.general import find_modes_general
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.errors import InputError
from loopmodes.limits import Deadline
from loopmodes.model.mechfile import parse_mechanism

from independent import chain_frames

PI = np.pi
PRESETS = ("planar-4r-generic", "planar-parallelogram", "planar-rhombus", "bennett",
           "general-6r", "spherical-3r-mixed", "sarrus", "rrrrs-perpendicular",
           "rrrrs-parallel")  # fmt: skip


@pytest.fixture(scope="module")
def analyses(singular):
    return {name: find_modes_general(loopmodes.load(name), deadline=Deadline.after(120))
            for name in PRESETS}  # fmt: skip


def rows_of(name: str):
    mech = loopmodes.load(name)
    return [(float(j.alpha), float(j.a), float(j.d)) for j in mech.exact_joints()], mech


def closure(name: str, theta) -> float:
    """Independent loop residual: rigid closure |T_1...T_n - I|, spherical |O_n - S|."""
    rows, mech = rows_of(name)
    end = chain_frames(rows, theta)[-1]
    if mech.closure.type == "rigid":
        return float(np.abs(end - np.eye(4)).max() * max(1.0, mech.length_scale))
    return float(np.linalg.norm(end[:3, 3] - mech.dh.center))


def same_angles(a, b, tol=1e-7) -> bool:
    return bool(np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))).max() < tol)


def every_configuration(analysis: ModeAnalysis):
    for m in analysis.modes:
        for s in m.samples:
            yield s.theta
        for b in m.branches:
            yield from b.points[:: max(1, len(b.points) // 20)]
    for t in analysis.transitions:
        yield t.theta
    for c in analysis.isolated:
        yield c.theta


@pytest.mark.parametrize("name", PRESETS)
def test_every_configuration_closes_by_independent_kinematics(analyses, name):
    a = analyses[name]
    scale = loopmodes.load(name).length_scale
    worst = max(closure(name, theta) for theta in every_configuration(a))
    assert worst <= 1e-8 * scale
    assert a.tolerance == 1e-9


@pytest.mark.parametrize("name", PRESETS)
def test_reported_revolute_angles_are_in_the_principal_range(analyses, name):
    """Samples, transitions and isolated assemblies give revolute angles in (-pi, pi]."""
    revolute = np.array([k == "revolute" for k in loopmodes.load(name).kinds])
    points = [m_s.theta for m in analyses[name].modes for m_s in m.samples]
    points += [t.theta for t in analyses[name].transitions]
    points += [c.theta for c in analyses[name].isolated]
    angles = np.array(points)[:, revolute]
    assert (angles > -PI).all() and (angles <= PI + 1e-12).all()


def test_generic_four_bar_has_one_mode(analyses):
    a = analyses["planar-4r-generic"]
    assert [m.dof for m in a.modes] == [1]
    assert a.transitions == () and a.isolated == ()
    assert all(s.local_dof == 1 for s in a.modes[0].samples)


def test_parallelogram_two_modes_meeting_in_the_folded_configurations(analyses):
    a = analyses["planar-parallelogram"]
    assert [m.dof for m in a.modes] == [1, 1]
    # Hand derivation: theta = (t, pi - t, t, pi - t) closes (2e^it - 1 - 2e^it + 1 = 0).
    assert any({"theta3 = theta1", "theta2 = pi - theta1"} <= set(m.equations) for m in a.modes)
    folded = [(0, PI, 0, PI), (PI, 0, PI, 0)]  # all links on one line
    assert len(a.transitions) == 2
    for t in a.transitions:
        assert t.modes == (1, 2)
        assert any(same_angles(t.theta, f) for f in folded)


def test_rhombus_three_modes_each_pair_meeting_once(analyses):
    a = analyses["planar-rhombus"]
    assert [m.dof for m in a.modes] == [1, 1, 1]
    pairs = sorted(t.modes for t in a.transitions)
    assert pairs == [(1, 2), (1, 3), (2, 3)]
    # Hand derivation: the modes (t, pi - t, t, pi - t), (pi, t, pi, -t), (t, pi, -t, pi)
    # meet pairwise at these three configurations.
    expected = [(PI, 0, PI, 0), (PI, PI, PI, PI), (0, PI, 0, PI)]
    for point in expected:
        assert sum(same_angles(t.theta, point) for t in a.transitions) == 1


def test_bennett_one_mode_with_bennetts_relation(analyses):
    a = analyses["bennett"]
    assert [m.dof for m in a.modes] == [1]
    mode = a.modes[0]
    assert all(s.local_dof == 1 and s.first_order_dof == 1 for s in mode.samples)
    alpha1, alpha2 = PI / 2, np.arccos(3 / 5)
    ratio = np.sin((alpha2 + alpha1) / 2) / np.sin((alpha2 - alpha1) / 2)
    points = np.concatenate([b.points for b in mode.branches])
    keep = (np.abs(np.cos(points[:, 0] / 2)) > 0.2) & (np.abs(np.cos(points[:, 1] / 2)) > 0.2)
    product = np.tan(points[keep, 0] / 2) * np.tan(points[keep, 1] / 2)
    assert np.allclose(product, ratio, atol=1e-6)
    # opposite joints: theta3 = -theta1, theta4 = -theta2 (Bennett's symmetry)
    assert np.allclose(np.exp(1j * (points[:, 0] + points[:, 2])), 1, atol=1e-6)


def test_general_6r_is_rigid_with_16_assemblies(analyses):
    a = analyses["general-6r"]
    assert a.modes == () and a.engine == "msolve" and a.certified
    assert a.complex_count == 16
    assert all(c.local_dof == 0 and c.classification == "isolated" for c in a.isolated)
    listed = np.array([c.theta for c in a.isolated])
    # Independent search: least squares on the hand-written loop from many random starts.
    rows, _ = rows_of("general-6r")
    rng = np.random.default_rng(7)

    def residual(theta):
        return (chain_frames(rows, theta)[-1] - np.eye(4))[:3].ravel()

    found = []
    for start in rng.uniform(-PI, PI, size=(300, 6)):
        fit = least_squares(residual, start, xtol=1e-14, ftol=1e-14, gtol=1e-14)
        if np.abs(residual(fit.x)).max() < 1e-9 and not any(
            same_angles(fit.x, f, 1e-5) for f in found
        ):
            found.append(fit.x)
    assert found and len(found) <= len(listed)
    for f in found:
        assert any(same_angles(f, theta, 1e-6) for theta in listed)
    assert len(found) == len(listed) == 8


def test_rrrrs_presets_have_the_hand_modes_and_transitions(analyses):
    """The general core on the RRRRS presets: the DOFs and transitions of the hand modes
    (test_modes.py: EXPECTED, TRANSITIONS), and the one singular mode (the folded mode E:
    first-order DOF 2 along a curve)."""
    for name in ("rrrrs-perpendicular", "rrrrs-parallel"):
        general = analyses[name]
        dofs = sorted((dof for dof, _, _ in EXPECTED[name]), reverse=True)
        assert sorted((m.dof for m in general.modes), reverse=True) == dofs
        assert len(general.transitions) == len(TRANSITIONS[name])
        for theta in TRANSITIONS[name]:
            assert sum(same_angles(g.theta, theta, 1e-6) for g in general.transitions) == 1
    singular = [m for m in analyses["rrrrs-perpendicular"].modes if m.singular]
    assert len(singular) == 1 and singular[0].dof == 1 and singular[0].first_order_dof == 2


def test_json_round_trip_keeps_general_fields(analyses):
    a = analyses["bennett"]
    back = ModeAnalysis.from_json(a.to_json())
    assert back.variables == ("theta1", "theta2", "theta3", "theta4")
    assert back.modes[0].route == a.modes[0].route == "elimination" and back.modes[0].certified
    assert len(back.modes[0].branches) == len(a.modes[0].branches)
    assert np.allclose(back.modes[0].branches[0].points, a.modes[0].branches[0].points)
    rigid = ModeAnalysis.from_json(analyses["general-6r"].to_json())
    assert rigid.complex_count == 16 and len(rigid.isolated) == 8


def four_bar(tmp_path, lengths, name="four-bar"):
    rows = "\n".join(f"[[joints]]\nalpha = 0\na = {a}\nd = 0\n" for a in lengths)
    path = tmp_path / f"{name}.toml"
    path.write_text(f'name = "{name}"\n{rows}\n[closure]\ntype = "rigid"\n')
    return path


def test_stretched_four_bar_is_one_isolated_configuration(tmp_path, singular):
    # a4 = a1 + a2 + a3: the only real configuration has links 1-3 on one line (by hand:
    # theta = (pi, 0, 0, pi) gives -3 + 3 = 0); the complex curve has no other real point.
    mech = loopmodes.load(four_bar(tmp_path, (1, 1, 1, 3)))
    a = find_modes_general(mech, deadline=Deadline.after(60))
    assert a.modes == ()
    assert len(a.isolated) == 1
    assert same_angles(a.isolated[0].theta, (PI, 0, 0, PI), 1e-6)
    assert a.isolated[0].local_dof == 0
    # a real point of the one 1-dimensional prime (no 0-dimensional component exists)
    assert a.isolated[0].dimension == 1 and a.isolated[0].first_order_dof == 2


def test_loop_that_cannot_close_is_bad_input(tmp_path, singular):
    path = four_bar(tmp_path, (1, 1, 1, 4), name="broken")
    with pytest.raises(InputError, match="cannot close anywhere") as info:
        find_modes_general(loopmodes.load(path), deadline=Deadline.after(60))
    assert info.value.field == "joints" and str(path) in str(info.value)


def test_modular_engine_is_labelled_and_lifts_to_the_hand_primes(singular):
    """The parallelogram's two modes by hand (tests/linkages.py: the parallelogram
    theta = (t, pi - t, t, pi - t) and the anti-parallelogram by the mirror construction,
    both closing by 4x4 products here): each lifted prime vanishes on exactly one of them,
    the parallelogram's is the ideal written down from its parametrization (c1 = -c4,
    s1 = s4, c2 = c4, s2 = s4, c3 = -c4, s3 = s4), and the two modes meet at the two flat
    configurations."""
    mech = loopmodes.load("planar-parallelogram")
    modular = find_modes_general(mech, engine="modular", deadline=Deadline.after(60))
    assert modular.engine == "modular" and not modular.certified
    assert all(m.route == "modular" and not m.certified for m in modular.modes)
    assert any("not certified" in line for line in modular.outline)
    phis = np.linspace(-3.0, 3.0, 13)
    phis = phis[np.abs(np.sin(phis)) > 0.2]  # away from the flat configurations
    hand = {
        "parallelogram": np.array([parallelogram_theta(p) for p in phis]),
        "anti-parallelogram": np.array([anti_parallelogram_theta(p) for p in phis]),
    }
    for points in hand.values():
        assert max(closure("planar-parallelogram", t) for t in points) < 1e-12
    which = []
    for mode in modular.modes:
        on = [k for k, points in hand.items() if vanish(mode.definition, points).all()]
        assert len(on) == 1, mode.definition
        which += on
    assert sorted(which) == ["anti-parallelogram", "parallelogram"]
    lifted = modular.modes[which.index("parallelogram")].definition
    written = {"c1+c4", "s1-s4", "c2-c4", "s2-s4", "c3+c4", "s3-s4", "c4^2+s4^2-1"}
    ring = "ring R=0,(c1,s1,c2,s2,c3,s3,c4,s4),dp;"
    assert same_ideal(ring, lifted, written)
    assert not same_ideal(ring, lifted, written - {"c3+c4"} | {"c3-c4"})
    flat = [(0, PI, 0, PI), (PI, 0, PI, 0)]
    assert len(modular.transitions) == 2
    for point in flat:
        assert sum(same_angles(t.theta, point) for t in modular.transitions) == 1


def test_witness_slice_finds_the_one_mode_of_a_generic_rrrrs(singular, rng):
    # Singular's minimal primes do not finish on this generic RRRRS; the witness slice
    # (probabilistic) finds one 1-DOF mode, the count made without the code under test
    # (test_sweep_classify.generic_rational_signature: one absolute factor of the QME).
    from test_sweep_classify import generic_rational_signature

    assert generic_rational_signature(singular, rng) == "modes 1; transitions 0"
    mech = loopmodes.load("rrrrs-generic-rational")
    witness = find_modes_general(mech, engine="witness", deadline=Deadline.after(60))
    assert witness.engine == "witness" and not witness.certified
    assert [m.dof for m in witness.modes] == [1]
    assert all(s.local_dof == 1 for s in witness.modes[0].samples)
    assert any("not certified" in line for line in witness.outline)


@functools.cache
def mixed_3r_assemblies_off_the_mode() -> tuple[np.ndarray, ...]:
    """Independent search: least squares on the hand-written loop of spherical-3r-mixed
    from random starts, the distinct assemblies off its hand mode (theta1 = 0,
    theta3 = pi/2, every theta2: the preset's notes derive it, checked by FK below)."""
    rows, mech = rows_of("spherical-3r-mixed")
    rng = np.random.default_rng(3)

    def residual(theta):
        return chain_frames(rows, theta)[-1][:3, 3] - mech.dh.center

    off: list[np.ndarray] = []
    for start in rng.uniform(-PI, PI, size=(200, 3)):
        fit = least_squares(residual, start, xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.abs(residual(fit.x)).max() > 1e-10:
            continue
        if same_angles(fit.x[[0, 2]], (0, PI / 2), 1e-5):
            continue
        if not any(same_angles(fit.x, q, 1e-5) for q in off):
            off.append(np.angle(np.exp(1j * fit.x)))
    return tuple(off)


def test_mode_and_isolated_assembly_of_the_mixed_3r(analyses):
    a = analyses["spherical-3r-mixed"]
    assert [m.dof for m in a.modes] == [1] and len(a.isolated) == 1
    assert {"theta1 = 0", "theta3 = pi/2"} <= set(a.modes[0].equations)
    # Hand derivation (preset notes): theta1 = 0, theta3 = pi/2 closes for every theta2.
    assert (
        max(closure("spherical-3r-mixed", (0, t, PI / 2)) for t in np.linspace(-3, 3, 13)) < 1e-12
    )
    isolated = np.array(a.isolated[0].theta)
    assert a.isolated[0].local_dof == 0 and abs(np.angle(np.exp(1j * isolated[0]))) > 0.1
    # Independent search: off the mode it finds one assembly, the isolated one.
    (off,) = mixed_3r_assemblies_off_the_mode()
    assert same_angles(off, isolated, 1e-6)


def test_sarrus_straight_line_modes_and_the_folded_mode(analyses):
    a = analyses["sarrus"]
    assert [m.dof for m in a.modes] == [2, 1, 1]
    rows, _ = rows_of("sarrus")
    for mode in a.modes[1:]:
        # Sarrus (1853): the top plate (frame 3) translates along one line, never turns.
        poses = [chain_frames(rows, t)[3] for t in mode.branches[0].points[::5]]
        rotations = np.array([p[:3, :3] for p in poses])
        assert np.abs(rotations - rotations[0]).max() < 1e-9
        shifts = np.array([p[:3, 3] - poses[0][:3, 3] for p in poses])
        assert np.linalg.svd(shifts, compute_uv=False)[1] < 1e-9 * np.abs(shifts).max()
    # Hand derivation: both limbs folded (theta2 = theta5 = pi) close for any u, v.
    rng = np.random.default_rng(5)
    for u, v in rng.uniform(-PI, PI, size=(5, 2)):
        assert closure("sarrus", (u, PI, -u, v, PI, -v)) < 1e-12
    # The straight-line modes meet where both limbs are stretched.
    stretched = [t for t in a.transitions if t.modes == (2, 3)]
    assert len(stretched) == 2 and len(a.transitions) == 6
    for t in stretched:
        assert np.allclose(np.cos(np.array(t.theta)[[1, 4]]), 1, atol=1e-9)


def test_witness_route_finds_the_isolated_assembly_numerically():
    # The witness slice sees only the 1-DOF mode; the rigid assembly comes from the
    # numerical search and the local test, and must be the one assembly off the mode
    # that the independent least-squares search finds.
    witness = find_modes_general(loopmodes.load("spherical-3r-mixed"), engine="witness")
    assert [m.dof for m in witness.modes] == [1] and not witness.certified
    assert len(witness.isolated) == 1
    (off,) = mixed_3r_assemblies_off_the_mode()
    assert same_angles(witness.isolated[0].theta, off, 1e-6)
    # asked for by name, the outline must not say that an exact route ran out of time
    assert "no exact route was run (engine witness was asked for)" in witness.outline[0]
    assert not any("did not finish" in line for line in witness.outline)


SEVEN_R_ROWS = (("3/5", "1", "1/3"), ("1", "7/5", "0"), ("6/5", "1/2", "2/3"),
                ("2/3", "1", "1/4"), ("4/3", "3/4", "0"), ("1/2", "6/5", "1/5"),
                ("5/4", "1", "1/2"))  # fmt: skip
GENERIC_7R = (
    'name = "generic-7r"\nangle_unit = "rad"\n'
    + "".join(f'[[joints]]\nalpha = "{x}"\na = "{a}"\nd = "{d}"\n' for x, a, d in SEVEN_R_ROWS)
    + '[closure]\ntype = "rigid"\n'
)


def test_a_moving_7r_is_never_reported_as_rigid(tmp_path, capsys, singular):
    """A generic 7R moves with 1 DOF (7 joints, 6 conditions); shown here independently: a
    closing configuration found by least squares where the 6 x 7 Jacobian of the closure
    has rank 6. Under a short time limit the exact engines may not finish; the output must
    then say that the modes are not known (or not computed), never that nothing moves."""
    from loopmodes.cli import main

    rows = [tuple(float(Fraction(v)) for v in row) for row in SEVEN_R_ROWS]

    def residual(theta):
        end = chain_frames(rows, theta)[-1]
        return np.concatenate([(end[:3, :3] - np.eye(3))[[2, 0, 1], [1, 2, 0]], end[:3, 3]])

    rng = np.random.default_rng(3)
    tight = {"xtol": 1e-15, "ftol": 1e-15, "gtol": 1e-15}
    best = min((least_squares(residual, rng.uniform(-PI, PI, 7), **tight) for _ in range(40)),
               key=lambda r: r.cost)  # fmt: skip
    assert np.abs(residual(best.x)).max() < 1e-9
    step = 1e-6
    jacobian = np.array(
        [
            (residual(best.x + step * e) - residual(best.x - step * e)) / (2 * step)
            for e in np.eye(7)
        ]
    ).T
    assert np.linalg.matrix_rank(jacobian, tol=1e-6) == 6  # a smooth 1-DOF motion here

    path = tmp_path / "r7.toml"
    path.write_text(GENERIC_7R, encoding="utf-8")
    code = main(["analyze", str(path), "--timeout", "20"])
    out, _ = capsys.readouterr()
    assert code == 0
    assert "No motion mode" not in out
    honest = ("Motion modes: NOT KNOWN", "Motion modes: not computed", "Motion modes: 1 ")
    assert any(text in out for text in honest), out  # which one depends on the machine


def test_numerical_route_answers_when_no_engine_can(singular):
    """With no engine at all the generic 7R still gets its motion, labelled numerical and
    not certified: every sample closes the loop by the independent 4x4 products, and the
    local test finds 1 DOF there (7 joints, 6 conditions)."""
    mech = parse_mechanism(GENERIC_7R, source="r7.toml")
    found = find_modes_general(mech, engines={}, deadline=Deadline.after(120))
    assert found.engine == "numerical" and not found.certified
    assert [m.dof for m in found.modes] == [1]
    assert any("not known" in line for line in found.outline)
    rows = [tuple(float(Fraction(v)) for v in row) for row in SEVEN_R_ROWS]
    for s in found.modes[0].samples:
        end = chain_frames(rows, s.theta)[-1]
        assert np.abs(end - np.eye(4)).max() < 1e-9
        assert s.local_dof == 1
    branch = found.modes[0].branches[0].points
    steps = np.abs(np.angle(np.exp(1j * np.diff(branch, axis=0)))).max(axis=1)
    assert steps.max() < 0.2  # a traced curve, not scattered points


def test_numerical_route_keeps_isolated_assemblies_apart(singular):
    """Line-symmetric Bricard with offsets (Baker; the preset's source): one 1-DOF mode with
    theta_{i+3} = theta_i and four real isolated assemblies. With no engine, the numerical
    route still finds the mode (its samples of local DOF 1, none of them rigid) and lists
    the rigid assemblies apart; each closes by the independent 4x4 products."""
    found = find_modes_general(
        loopmodes.load("bricard-line-symmetric"), engines={}, deadline=Deadline.after(120)
    )
    assert found.engine == "numerical"
    assert [m.dof for m in found.modes] == [1]
    assert {"theta4 = theta1", "theta5 = theta2", "theta6 = theta3"} <= set(
        found.modes[0].equations
    )
    assert all(s.local_dof == 1 for s in found.modes[0].samples)
    assert len(found.isolated) == 4 and all(c.local_dof == 0 for c in found.isolated)
    assert all(c.dimension == 0 for c in found.isolated)  # rigid over C too, not acnodes
    for c in found.isolated:
        assert closure("bricard-line-symmetric", c.theta) < 1e-8


COAXIAL_34 = """
name = "coaxial34"
angle_unit = "rad"
[[joints]]
alpha = "pi/2"
a = "1"
d = "0"
[[joints]]
alpha = "pi/3"
a = "1/2"
d = "1/3"
[[joints]]
alpha = "0"
a = "0"
d = "1/2"
[[joints]]
alpha = "pi/4"
a = "1"
d = "0"
[closure]
type = "spherical"
center = ["sqrt(3)/4 + 1/2", "-sqrt(3)/2 - 7/12", "1/2"]
"""


def test_an_rrrrs_with_coaxial_joints_gets_its_motion(singular):
    """Joints 3 and 4 coaxial (alpha_3 = a_3 = 0): only theta_3 + theta_4 matters, so the
    QME method does not apply. S is the end point of theta = (0, pi/2, 0, pi/2) (worked out
    by hand), so the loop closes there and, turning theta_3 against theta_4, along a whole
    circle. The modular outline lifts none of its components; the answer must still be
    a moving mode, never 'no motion'."""
    mech = parse_mechanism(COAXIAL_34, source="c.toml")
    rows = [(float(j.alpha), float(j.a), float(j.d)) for j in mech.exact_joints()]
    for t in np.linspace(-PI, PI, 7):  # the idle circle through the known configuration
        end = chain_frames(rows, [0.0, PI / 2, t, PI / 2 - t])[-1]
        assert np.linalg.norm(end[:3, 3] - mech.dh.center) < 1e-12
    found = find_modes_general(mech, engine="modular", deadline=Deadline.after(120))
    assert found.modes and not found.certified
    assert all(m.dof >= 1 for m in found.modes)
    for s in (s for m in found.modes for s in m.samples):
        end = chain_frames(rows, s.theta)[-1]
        assert np.linalg.norm(end[:3, 3] - mech.dh.center) < 1e-9


def test_coaxial_joints_are_merged_and_each_assembly_gives_its_own_mode(singular):
    """COAXIAL_34 with the automatic route: merging joints 3 and 4 leaves an RRRS, rigid;
    each of its real assemblies turned about the common axis is a 1-DOF mode of its own.
    Two real assemblies (one by hand, theta1 = 0, theta2 = pi/2; the other found here by
    least squares on hand-written products, with theta3 + theta4 as one joint), so two
    certified modes, never one."""
    mech = parse_mechanism(COAXIAL_34, source="c.toml")
    rows = [(float(j.alpha), float(j.a), float(j.d)) for j in mech.exact_joints()]
    center = mech.dh.center

    def residual(q):  # theta1, theta2, theta3 + theta4 (theta4 = 0)
        return chain_frames(rows, [q[0], q[1], q[2], 0.0])[-1][:3, 3] - center

    rng = np.random.default_rng(5)
    tight = {"xtol": 1e-15, "ftol": 1e-15, "gtol": 1e-15}
    assemblies = []
    for _ in range(60):
        fit = least_squares(residual, rng.uniform(-PI, PI, 3), **tight)
        if np.abs(residual(fit.x)).max() < 1e-10:
            z = np.exp(1j * fit.x[:2])
            if not any(np.abs(z - a).max() < 1e-6 for a in assemblies):
                assemblies.append(z)
    assert len(assemblies) == 2
    found = find_modes_general(mech, deadline=Deadline.after(120))
    assert found.certified and sorted(m.dof for m in found.modes) == [1, 1]
    assert any("merged into one joint" in n for n in found.engine_notes)
    for mode in found.modes:
        assert set(mode.locked) == {"theta1", "theta2"}
        z = np.exp(1j * np.array([mode.locked["theta1"], mode.locked["theta2"]]))
        assert any(np.abs(z - a).max() < 1e-7 for a in assemblies)
        for s in mode.samples:
            end = chain_frames(rows, s.theta)[-1]
            assert np.linalg.norm(end[:3, 3] - center) < 1e-9


def test_numerical_route_does_not_merge_modes(singular):
    """With no engine, the numerical route groups real configurations by component
    (Galois orbits on fibres, joined by traced curves): the parallelogram's two modes, the
    rhombus's three and the coaxial RRRRS's two stay apart (answers from the literature and
    the hand derivations above), and a Grashof four-bar's two circuits (one component,
    Grashof's criterion: 2 + 4 < 3 + 7/2) stay one mode."""
    cases = {
        "planar-parallelogram": (loopmodes.load("planar-parallelogram"), 2),
        "planar-rhombus": (loopmodes.load("planar-rhombus"), 3),
        "coaxial": (parse_mechanism(COAXIAL_34, source="c.toml"), 2),
    }
    for name, (mech, count) in cases.items():
        found = find_modes_general(mech, engines={}, deadline=Deadline.after(120))
        assert found.engine == "numerical" and not found.certified, name
        assert [m.dof for m in found.modes] == [1] * count, name
    parallelogram = find_modes_general(loopmodes.load("planar-parallelogram"), engines={},
                                       deadline=Deadline.after(120))  # fmt: skip
    on_parallelogram = [
        all(abs(np.exp(1j * s.theta[2]) - np.exp(1j * s.theta[0])) < 1e-7
            and abs(np.exp(1j * s.theta[1]) + np.exp(-1j * s.theta[0])) < 1e-7
            for s in m.samples)
        for m in parallelogram.modes
    ]  # fmt: skip
    assert sorted(on_parallelogram) == [False, True]  # theta = (phi, pi - phi, phi, pi - phi)
    grashof = parse_mechanism(
        'name = "grashof"\n'
        + "".join(f'[[joints]]\nalpha = 0\na = "{a}"\nd = 0\n' for a in ("4", "2", "3", "7/2"))
        + '[closure]\ntype = "rigid"\n',
        source="grashof.toml",
    )
    found = find_modes_general(grashof, engines={}, deadline=Deadline.after(120))
    assert [m.dof for m in found.modes] == [1] and found.modes[0].circuits == 2
