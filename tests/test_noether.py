"""The Noether-position proof of a spatial loop's single component (`algebra.noether`).

Expected answers come from outside the route:

- Singular's minimal primes over Q of the whole loop ideal (minAssGTZ on all joint
  variables, an independent algorithm on an independent formulation), where they finish:
  the orthogonal Bricard (one prime of degree 8) and the Sarrus linkage with offsets;
- hand constructions on a torus of three joints: a circle theta1 = theta2 = theta3 (one
  component, by construction), and the same with theta3 = +-theta1 (two components);
- the literature: a plane-symmetric Bricard linkage has one mode of one DOF and, by its
  symmetry plane, theta_{7-i} = theta_i along it (Bricard 1897; Baker, "The Bricard
  linkages", Mech. Mach. Theory 15 (1980)); the line-symmetric Bricard with these offsets
  has isolated assemblies beside its curve (benchmark notes), so the route must decline.
"""

from __future__ import annotations

import numpy as np
import pytest

import loopmodes
from loopmodes.algebra.decompose import minimal_primes
from loopmodes.algebra.noether import noether_components
from loopmodes.algebra.polynomials import loop_ideal
from loopmodes.algebra.projection import project
from loopmodes.algebra.proved import NotTreated
from loopmodes.algebra.singular import (
    SingularProcessorLimit,
    run_singular,
    run_singular_processor_limited,
)
from loopmodes.analysis.general import find_modes_general
from loopmodes.limits import Deadline

from independent import chain_frames
from toy_projections import toy_projection

LOOPS = "benchmarks/loops"


def test_a_circle_on_three_joints_is_one_component_with_its_prime(singular):
    """theta1 = theta2 = theta3: one circle, irreducible over Q (c^2 + s^2 = 1)."""
    projection = toy_projection(["c2-c1", "s2-s1", "c3-c1", "s3-s1"])
    proved, notes = noether_components(projection, timeout=60)
    assert len(proved) == 1 and proved[0].prime.dimension == 1
    assert "one Galois orbit" in notes[0]
    assert not proved[0].sliced


def test_two_circles_are_not_called_one_component(singular):
    """theta1 = theta2 and s3 = +-s1, c3 = c1: two circles (theta3 = theta1 and
    theta3 = -theta1), so the fibre has two Galois orbits and the route declines."""
    projection = toy_projection(["c2-c1", "s2-s1", "c3-c1", "(s3-s1)*(s3+s1)"])
    with pytest.raises(NotTreated, match="2 Galois orbits"):
        noether_components(projection, timeout=60)


def test_a_circle_and_an_isolated_point_are_split(singular):
    """The products of the equations of the circle theta1 = theta2 = theta3 with those of
    the point theta = (0, pi, pi/2) vanish exactly on their union: the route must find
    the circle as its one curve and the point as a set of isolated configurations."""
    circle = ["c2-c1", "s2-s1", "c3-c1", "s3-s1"]
    point = ["c1-1", "s1", "c2+1", "s2", "c3", "s3-1"]
    conditions = [f"({a})*({b})" for a in circle for b in point]
    proved, notes = noether_components(toy_projection(conditions), timeout=60)
    assert [c.prime.dimension for c in proved] == [1, 0]
    assert "1 set(s) of isolated configurations" in notes[0]
    ring = toy_projection(conditions).ring
    names = list(ring.variables)
    at_point = dict(zip(names, [1, 0, -1, 0, 0, 1], strict=True))
    on_circle = dict(zip(names, [0.6, 0.8] * 3, strict=True))
    curve, isolated = proved
    assert all(abs(eval(g.replace("^", "**"), {}, on_circle)) < 1e-12
               for g in curve.prime.generators)  # fmt: skip
    assert any(abs(eval(g.replace("^", "**"), {}, at_point)) > 1e-6
               for g in curve.prime.generators)  # fmt: skip
    assert all(eval(g.replace("^", "**"), {}, at_point) == 0 for g in isolated.prime.generators)


@pytest.mark.parametrize("name", ["bricard-orthogonal", f"{LOOPS}/sarrus-offsets.toml"])
def test_single_component_matches_singulars_minimal_primes(singular, name):
    mechanism = loopmodes.load(name)
    ideal = loop_ideal(mechanism)
    proved, _ = noether_components(project(ideal, timeout=60), timeout=60)
    primes = [p for p in minimal_primes(ideal, timeout=120) if p.dimension >= 0]
    assert [p.dimension for p in primes] == [1] == [c.prime.dimension for c in proved]


def test_plane_symmetric_bricard_is_one_certified_symmetric_mode(singular):
    mechanism = loopmodes.load(f"{LOOPS}/bricard-plane-symmetric.toml")
    found = find_modes_general(mechanism, deadline=Deadline.after(120))
    assert found.engine == "elimination" and found.certified
    assert [m.dof for m in found.modes] == [1] and found.isolated == ()
    rows = [(float(j.alpha), float(j.a), float(j.d)) for j in mechanism.exact_joints()]
    points = [q for b in found.modes[0].branches for q in b.points[::10]]
    assert len(points) > 10
    for q in points:
        end = chain_frames(rows, q)[-1]
        assert np.abs(end - np.eye(4)).max() < 1e-8
        wrapped = np.angle(np.exp(1j * (q - q[[0, 5, 4, 3, 2, 1]])))
        assert np.abs(wrapped[[1, 2, 4, 5]]).max() < 1e-6


def test_line_symmetric_bricard_splits_off_its_four_isolated_assemblies(singular):
    """One curve and 4 isolated assemblies (the literature test of the preset gives two of
    them to 6 digits); the point sets' degrees, counted here by Singular's vdim, add to 4."""
    ideal = loop_ideal(loopmodes.load("bricard-line-symmetric"))
    proved, notes = noether_components(project(ideal, timeout=60), timeout=120)
    assert proved[0].prime.dimension == 1
    points = [c for c in proved if c.prime.dimension == 0]
    script = [ideal.ring.declaration("R")]
    for c in points:
        script.append(
            'print("@@ "+string(vdim(std(ideal(' + ",".join(c.prime.generators) + ")))));"
        )
    out = run_singular("\n".join(script), timeout=60).output
    assert sum(int(line.split()[1]) for line in out.splitlines() if line.startswith("@@ ")) == 4
    assert "once its torsion is split off" in notes[0]


def test_processor_limit_stops_singular(singular):
    busy = "int i; int j; for (i=1; i<=100000000; i++) { j=j+i; } print(j);"
    with pytest.raises(SingularProcessorLimit):
        run_singular_processor_limited(busy, processor_seconds=0.5, timeout=60)


def test_a_number_field_is_declined_at_once(singular):
    """Twists in whole degrees (60, 45, 30) put the loop over Q(w); the route says so
    instead of spending the budget on Gröbner bases over the field."""
    import pathlib
    import tempfile

    text = pathlib.Path(f"{LOOPS}/bricard-plane-symmetric.toml").read_text()
    twists = ["60", "45", "30", "-30", "-45", "-60"]
    lines, k = [], 0
    for line in text.splitlines():
        if line.startswith("alpha"):
            line = f'alpha = "{twists[k]}"'
            k += 1
        lines.append(line.replace('angle_unit = "rad"', 'angle_unit = "deg"'))
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "bricard-degrees.toml"
        path.write_text("\n".join(lines))
        ideal = loop_ideal(loopmodes.load(str(path)))
    assert not ideal.ring.is_rational
    with pytest.raises(NotTreated, match="runs over Q"):
        noether_components(project(ideal, timeout=60), timeout=60)


def test_degree_and_block_orders_prove_the_same_curve_and_points(singular):
    """The line-symmetric Bricard's torsion split off in the degree order (its h from the
    curves' equation on joints 1, 2) and in the block order (h from leading coefficients):
    two different computations that must give the same prime of the curve (each
    generator of one reduces to 0 modulo the other's standard basis) and isolated
    configurations of total degree 4."""
    from loopmodes.algebra import noether
    from loopmodes.algebra.torsion_hint import curve_hint

    ideal = loop_ideal(loopmodes.load("bricard-line-symmetric"))
    projection = project(ideal, timeout=60)
    found = curve_hint(projection, timeout=60)
    assert found is not None
    hint = found.torus[0]
    by_order = {
        name: noether._one_order(projection, 1, 0, h, 0, 120, None)
        for name, h in (("degree", hint), ("block", None))
    }
    assert by_order["degree"].substituted == "s4" and by_order["block"].substituted == ""
    assert by_order["degree"].torsion > 0 and by_order["degree"].rank == by_order["block"].rank
    ring = f"ring K=0,({','.join(projection.kept_variables)}),dp;"
    reductions = []
    for one, other in (("degree", "block"), ("block", "degree")):
        basis = ",".join(by_order[other].curve)
        for g in by_order[one].curve:
            reductions.append(f'print("@@R "+string(reduce({g},std(ideal({basis})))));')
    checks = list(reductions)
    for name, certificate in by_order.items():
        for point in certificate.points:
            checks.append(f'print("@@V {name} "+string(vdim(std(ideal({",".join(point)})))));')
    out = run_singular("\n".join([ring, *checks]), timeout=60).output.splitlines()
    assert [line for line in out if line.startswith("@@R ")] == ["@@R 0"] * len(reductions)
    for name in by_order:
        assert sum(int(line.split()[2]) for line in out if line.startswith(f"@@V {name}")) == 4
    # and the output does not depend on which order answered: the same reduced bases
    assert by_order["degree"].curve == by_order["block"].curve
    assert by_order["degree"].points == by_order["block"].points
