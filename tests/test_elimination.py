"""The elimination route: a loop projected onto n - 2 joints and decomposed there.

Expected answers come from outside the route:

- Singular's minAssGTZ over Q on the whole loop ideal (an independent algorithm on an
  independent formulation), where it finishes: every four-bar preset and Bennett;
- the literature: the configuration space of a planar polygon of five or more generic
  links is connected and irreducible (Kapovich and Millson, J. Differential Geom. 44
  (1996) 479-513), of dimension n - 3; a four-bar with an idle joint is the four-bar's
  answer times a circle;
- the witness slice (msolve on random rational slices of the whole loop ideal, another
  independent computation) for the number and degree of top-dimensional components;
- configurations found here by least squares on hand-written 4 x 4 products, whose
  Jacobian rank gives the DOF.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

import loopmodes
from loopmodes.algebra.decompose import minimal_primes
from loopmodes.algebra.polynomials import loop_ideal
from loopmodes.algebra.projection import project
from loopmodes.algebra.singular import run_singular
from loopmodes.algebra.torus import torus_components
from loopmodes.algebra.witness import witness_outline
from loopmodes.analysis.general import find_modes_general
from loopmodes.limits import Deadline
from loopmodes.model.mechfile import parse_mechanism

from independent import chain_frames, least_squares_configurations

PI = np.pi


def toml(name, twists, lengths, offsets=None, unit="rad") -> str:
    offsets = offsets or ["0"] * len(twists)
    rows = "".join(
        f'[[joints]]\nalpha = "{x}"\na = "{a}"\nd = "{d}"\n'
        for x, a, d in zip(twists, lengths, offsets, strict=True)
    )
    return f'name = "{name}"\nangle_unit = "{unit}"\n{rows}[closure]\ntype = "rigid"\n'


def planar(name, lengths):
    return parse_mechanism(toml(name, ["0"] * len(lengths), lengths), source=f"{name}.toml")


def rows_of(mechanism):
    return [(float(j.alpha), float(j.a), float(j.d)) for j in mechanism.exact_joints()]


def pose_error(rows, theta) -> float:
    return float(np.abs(chain_frames(rows, theta)[-1] - np.eye(4)).max())


def independent_configurations(rows, count, seed=0):
    """Closing configurations by least squares on hand-written 4x4 products, with the
    rank of the closure's Jacobian there (central differences)."""

    def residual(theta):
        end = chain_frames(rows, theta)[-1]
        return np.concatenate([(end[:3, :3] - np.eye(3)).ravel(), end[:3, 3]])

    return least_squares_configurations(residual, len(rows), count, seed)


def same_ideal(ring, first, second) -> bool:
    """Mutual containment of two ideals, by Singular's reduction to standard bases."""
    script = "\n".join(
        [
            ring.declaration("R"),
            "ideal A=std(ideal(" + ",".join(first) + "));",
            "ideal B=std(ideal(" + ",".join(second) + "));",
            'print("@@ " + string(size(reduce(A,B))==0 && size(reduce(B,A))==0));',
        ]
    )
    out = run_singular(script, timeout=60).output
    return "@@ 1" in out


@pytest.mark.parametrize(
    "name",
    ["planar-4r-generic", "planar-parallelogram", "planar-rhombus", "planar-kite",
     "planar-4r-flat", "bennett"],
)  # fmt: skip
def test_four_bar_components_are_singulars_minimal_primes(singular, name):
    ideal = loop_ideal(loopmodes.load(name))
    proved, _ = torus_components(project(ideal, timeout=60), timeout=60)
    reference = minimal_primes(ideal, timeout=120)
    assert len(proved) == len(reference)
    for p in proved:
        assert p.prime.dimension == 1
        matches = [r for r in reference if same_ideal(ideal.ring, p.prime.generators, r.generators)]
        assert len(matches) == 1, p.proof


def test_rhombus_folded_modes_come_from_the_tori_theta_equal_pi(singular):
    """The rhombus (1, 1, 1, 1): besides the parallelogram theta1 + theta2 = pi, the two
    folded modes theta2 = pi and theta1 = pi (by hand: two equal neighbouring links fold
    onto each other) lie where the half-angle chart of a kept joint fails."""
    projection = project(loop_ideal(loopmodes.load("planar-rhombus")), timeout=60)
    assert projection.kept == (1, 2) and projection.hypersurface
    assert projection.main_on_pi == (1, 2)
    proved, _ = torus_components(projection, timeout=60)
    on_pi = sorted(p.prime.generators[:2] for p in proved if "pi" in p.proof)
    assert on_pi == [("c1+1", "s1"), ("c2+1", "s2")]


def test_generic_planar_pentagon_is_one_certified_two_dof_mode(singular):
    mech = planar("pentagon", ["2", "3", "5", "7", "8"])
    found = find_modes_general(mech, deadline=Deadline.after(120))
    assert found.engine == "elimination" and found.certified
    assert [m.dof for m in found.modes] == [2] and not found.isolated
    assert any("joints 4 and 5 eliminated" in note for note in found.engine_notes)
    assert found.modes[0].route == "elimination" and found.modes[0].certified
    # the witness slice of the whole loop ideal: one top-dimensional component, same degree
    outline = witness_outline(loop_ideal(mech), timeout=60)
    assert outline.dimension == 2 and outline.count == 1
    assert found.modes[0].degree == outline.degrees[0]
    rows = rows_of(mech)
    for s in found.modes[0].samples:
        assert pose_error(rows, s.theta) < 1e-9
    # an independent closing configuration has a rank-3 Jacobian: 2 DOF
    assert {rank for _, rank in independent_configurations(rows, 3)} == {3}


@pytest.mark.parametrize("lengths", [["2", "3", "4", "5", "6", "7"],
                                     ["2", "3", "4", "5", "6", "7", "8"]])  # fmt: skip
def test_generic_planar_six_and_seven_bars_are_certified(singular, lengths):
    n = len(lengths)
    mech = planar(f"planar-{n}r", lengths)
    found = find_modes_general(mech, deadline=Deadline.after(300))
    assert found.engine == "elimination" and found.certified
    assert [m.dof for m in found.modes] == [n - 3] and not found.isolated
    rows = rows_of(mech)
    assert all(pose_error(rows, s.theta) < 1e-9 for s in found.modes[0].samples)
    assert {rank for _, rank in independent_configurations(rows, 3)} == {3}


def test_planar_five_bar_with_an_idle_joint_has_the_parallelograms_two_modes(singular):
    """Links 2, 0, 1, 2, 1: joints 2 and 3 coaxial (a_2 = 0), so only theta2 + theta3
    matters and the loop is the parallelogram four-bar (2, 1, 2, 1) with an idle joint:
    its two modes (parallelogram and anti-parallelogram), each one DOF more. By hand, on
    the parallelogram mode theta4 = theta1 and theta5 = pi - theta1."""
    mech = planar("idle", ["2", "0", "1", "2", "1"])
    found = find_modes_general(mech, deadline=Deadline.after(120))
    assert found.engine == "elimination" and found.certified
    assert sorted(m.dof for m in found.modes) == [2, 2]
    rows = rows_of(mech)
    parallelogram = 0
    for mode in found.modes:
        for s in mode.samples:
            assert pose_error(rows, s.theta) < 1e-9
        t = np.asarray(mode.samples[0].theta)
        if abs(np.exp(1j * t[3]) - np.exp(1j * t[0])) < 1e-7:
            assert all(abs(np.exp(1j * s.theta[4]) + np.exp(-1j * s.theta[0])) < 1e-7
                       for s in mode.samples)  # fmt: skip
            parallelogram += 1
    assert parallelogram == 1


def test_spherical_four_bar_with_whole_degree_twists_is_certified(singular):
    """Twists 30, 70, 50, 80 deg: the field is Q(2 cos(pi/18)), of degree 6, where
    Singular's minAssGTZ over the field does not finish in minutes. The witness slice of
    the whole loop ideal finds one component of degree 8 over Q(w); the route proves it."""
    text = toml("sph", ["30", "70", "50", "80"], ["0"] * 4, unit="deg")
    mech = parse_mechanism(text, source="sph.toml")
    found = find_modes_general(mech, deadline=Deadline.after(120))
    assert found.engine == "elimination" and found.certified
    assert [(m.dof, m.degree) for m in found.modes] == [(1, 8)]
    outline = witness_outline(loop_ideal(mech), timeout=60)
    assert outline.count == 1
    rows = rows_of(mech)
    assert all(pose_error(rows, p) < 1e-9 for b in found.modes[0].branches for p in b.points)


@pytest.mark.parametrize("twists", [["30", "70", "50", "80", "60"],
                                    ["30", "70", "50", "80", "60", "40"]])  # fmt: skip
def test_spherical_five_and_six_bars_are_certified(singular, twists):
    n = len(twists)
    mech = parse_mechanism(toml("sph", twists, ["0"] * n, unit="deg"), source="sph.toml")
    found = find_modes_general(mech, deadline=Deadline.after(300))
    assert found.engine == "elimination" and found.certified
    assert [m.dof for m in found.modes] == [n - 3]
    rows = rows_of(mech)
    assert {rank for _, rank in independent_configurations(rows, 2)} == {3}


def test_spatial_loops_beyond_four_joints_are_declined_and_say_why(singular):
    mech = loopmodes.load("sarrus")
    found = find_modes_general(mech, deadline=Deadline.after(120))
    assert found.engine != "elimination"
    assert any("engine elimination not used" in n and "not a hypersurface" in n
               for n in found.engine_notes)  # fmt: skip


def test_a_four_bar_that_cannot_close_is_refused_by_the_route(singular):
    """A spatial 4R with generic twists and lengths has 6 conditions on 4 joints: no
    configuration at all, not even complex (msolve says the same)."""
    twists = ["acos(3/5)", "acos(5/13)", "acos(8/17)", "acos(7/25)"]
    text = toml("r4", twists, ["1", "3/2", "2", "1"], ["1/2", "0", "1/3", "0"])
    mech = parse_mechanism(text, source="r4.toml")
    proved, _ = torus_components(project(loop_ideal(mech), timeout=60), timeout=60)
    assert proved == ()


def test_lifted_joints_close_the_loop_exactly_on_the_projection(singular):
    """Every generator of the loop ideal, with the eliminated joints replaced by their
    lifts, lies in the ideal of the conditions and circle equations of the kept joints."""
    for name in ("planar-4r-generic", "bennett"):
        ideal = loop_ideal(loopmodes.load(name))
        projection = project(ideal, timeout=60)
        subst = "".join("subst(" for _ in projection.lifts)
        script = [ideal.ring.declaration("R"), "ideal G=std(ideal(" + ",".join(
            [*projection.conditions, *projection.kept_circles]) + "));"]  # fmt: skip
        for g in ideal.generators:
            expression = subst + f"({g})"
            for variable, value in projection.lifts:
                expression += f",{variable},({value}))"
            script.append(f'print("@@ "+string(reduce({expression},G)));')
        out = run_singular("\n".join(script), timeout=60).output
        values = [line[3:].strip() for line in out.splitlines() if line.startswith("@@ ")]
        assert values and all(v == "0" for v in values), name


def test_half_angle_factor_prime_vanishes_on_its_curve(singular):
    """The prime of each component of the parallelogram holds at configurations of that
    component built by hand (parallelogram theta = (phi, pi - phi, phi, pi - phi))."""
    ideal = loop_ideal(loopmodes.load("planar-parallelogram"))
    proved, _ = torus_components(project(ideal, timeout=60), timeout=60)
    from loopmodes.analysis.components import Component

    for phi in (Fraction(1, 3), Fraction(2, 1)):
        theta = np.array([phi, PI - phi, phi, PI - phi], dtype=float)
        x = np.ravel(np.column_stack([np.cos(theta), np.sin(theta)]))
        residuals = []
        for p in proved:
            c = Component(1, 1, p.prime.generators, ideal.ring, None, "elimination", True)
            residuals.append(max(abs(float(q.normalized(x))) for q in c.numeric))
        assert min(residuals) < 1e-12 and max(residuals) > 1e-3


def test_spherical_five_bar_with_coaxial_joints_is_the_four_bar_times_a_circle(singular):
    """Twists 30, 0, 70, 50, 80 deg: joints 2 and 3 turn about one axis, so the loop is the
    spherical four-bar 30, 70, 50, 80 (one mode, certified above) with theta2 + theta3 as
    one joint: one mode of 2 DOF, whose samples close the loop and keep their merged
    angles on the four-bar's curve (checked by the four-bar's own closure here)."""
    mech = parse_mechanism(toml("sph", ["30", "0", "70", "50", "80"], ["0"] * 5, unit="deg"),
                           source="sph.toml")  # fmt: skip
    four = parse_mechanism(toml("sph4", ["30", "70", "50", "80"], ["0"] * 4, unit="deg"),
                           source="sph4.toml")  # fmt: skip
    found = find_modes_general(mech, deadline=Deadline.after(120))
    assert found.certified and [m.dof for m in found.modes] == [2]
    rows, four_rows = rows_of(mech), rows_of(four)
    for s in found.modes[0].samples:
        t = np.asarray(s.theta)
        assert pose_error(rows, t) < 1e-9
        assert pose_error(four_rows, [t[0], t[1] + t[2], t[3], t[4]]) < 1e-9
