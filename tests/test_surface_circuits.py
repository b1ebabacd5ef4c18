"""Real circuits of 2-DOF modes (`loopmodes.analysis.surface_circuits`), against answers
known from outside the code:

- the planar pentagon linkage (5R, one link fixed): its configuration space is the planar
  polygon space modulo orientation-preserving isometries, which is connected unless three
  sides are long (each pair of them longer than half the perimeter), and then has exactly
  two components (Kapovich and Millson, On the moduli space of polygons in the Euclidean
  plane, J. Differential Geom. 42 (1995), Theorem 1; for four sides it is Grashof's
  rule). With three long sides i, j, the sign of the cross product of their directions
  tells the two components apart (they can never be parallel: parallel, the other sides
  could not close the polygon), which is checked at the two reported configurations;
- the Sarrus linkage's folded mode (theta2 = theta5 = pi, theta3 = -theta1, theta6 =
  -theta4, both limbs turning freely: a torus, one circuit; derived by hand in the
  preset's notes).
"""

from __future__ import annotations

import numpy as np
import pytest

import loopmodes
from loopmodes.analysis.modes import find_modes
from loopmodes.model.mechfile import parse_mechanism

from independent import chain_frames


def planar_5r(lengths) -> str:
    rows = "".join(f"[[joints]]\nalpha = 0\na = {a}\nd = 0\n" for a in lengths)
    name = "p5-" + "-".join(str(a) for a in lengths)
    return f'name = "{name}"\nangle_unit = "rad"\n{rows}[closure]\ntype = "rigid"\n'


def long_sides(lengths) -> tuple[int, ...]:
    """The sides each pair of which is longer than half the perimeter (three or none)."""
    half = sum(lengths) / 2
    order = sorted(range(len(lengths)), key=lambda i: -lengths[i])[:3]
    i, j, k = order
    pairs = (lengths[i] + lengths[j], lengths[i] + lengths[k], lengths[j] + lengths[k])
    return tuple(sorted(order)) if min(pairs) > half else ()


def the_surface(lengths):
    mechanism = parse_mechanism(planar_5r(lengths), source="test")
    found = find_modes(mechanism)
    (mode,) = [m for m in found.modes if m.dof == 2]
    return mode


def link_directions(lengths, theta) -> np.ndarray:
    """Unit direction of each link in the base plane, from hand D-H products."""
    rows = [(0.0, float(a), 0.0) for a in lengths]
    frames = chain_frames(rows, theta)
    return np.array([f[:3, 0] for f in frames[1:]])


@pytest.mark.parametrize(
    "lengths",
    [(5, 5, 5, 1, 2), (5, 1, 5, 2, 5), (2, 3, 5, 7, 8), (3, 4, 4, 4, 6)],
)
def test_planar_pentagon_circuits_follow_kapovich_millson(lengths):
    mode = the_surface(lengths)
    long = long_sides(lengths)
    assert mode.circuits == (2 if long else 1)
    assert mode.circuits_reached
    assert not mode.circuits_proof  # traced joins: not claimed as proved
    assert len(mode.circuit_list) == mode.circuits
    for circuit in mode.circuit_list:
        frames = chain_frames([(0.0, float(a), 0.0) for a in lengths], circuit.configuration)
        assert np.allclose(frames[-1], np.eye(4), atol=1e-8)  # the loop closes
    if long:
        i, j = long[:2]
        signs = []
        for circuit in mode.circuit_list:
            u = link_directions(lengths, circuit.configuration)
            signs.append(np.sign(u[i][0] * u[j][1] - u[i][1] * u[j][0]))
        assert sorted(signs) == [-1.0, 1.0]


def test_sarrus_folded_mode_is_one_torus():
    found = find_modes(loopmodes.load("sarrus"))
    (folded,) = [m for m in found.modes if m.dof == 2]
    assert folded.circuits == 1
    (circuit,) = folded.circuit_list
    theta = np.array(circuit.configuration)
    assert np.allclose(np.cos(theta[[1, 4]]), -1.0, atol=1e-8)  # both limbs folded
    assert np.allclose(np.sin(theta[0] + theta[2]), 0.0, atol=1e-8)
    assert any("real critical point" in n for n in folded.notes)
    # theta1, theta4 free on the whole torus, theta3 = -theta1, theta6 = -theta4: every
    # moving joint takes every value (theta3 follows theta1: sliced by another joint)
    limits = {j.joint: j for j in found.joint_limits if j.mode == folded.id}
    assert set(limits) == {"theta1", "theta3", "theta4", "theta6"}
    assert all(j.crank and j.certified for j in limits.values())


def test_a_singular_pentagon_is_counted_right_or_not_at_all():
    # links 1, 1, 1, 1, 2 (no three long sides: connected, Kapovich-Millson); folding two
    # unit links back makes two joints coaxial and the joint between them turns alone:
    # the critical set of joints 2, 3, 4 is a curve, and the mode is singular along it
    mode = the_surface((1, 1, 1, 1, 2))
    assert mode.circuits in (None, 1)


def test_planar_pentagon_joint_ranges_are_exact():
    # links 2, 3, 5, 7, 8; joint i lies between links i - 1 and i (link 0 is link 5), and
    # the distance between the far ends of links i - 1 and i is
    # d^2 = a^2 + b^2 + 2 a b cos(theta_i); the other three links span every distance in
    # [max(0, longest - the other two), their sum]. Joint 4 (links 5, 7; the rest 8, 2, 3
    # spans [3, 13]) stops where d = 3: cos(theta4) = (9 - 74) / 70; joint 5 (links 7, 8;
    # the rest 2, 3, 5 spans [0, 10]) where d = 10: cos(theta5) = (100 - 113) / 112;
    # joints 1, 2, 3 take every value (their d ranges lie inside the rest's spans)
    found = find_modes(parse_mechanism(planar_5r((2, 3, 5, 7, 8)), source="test"))
    (mode,) = found.modes
    limits = {j.joint: j for j in found.joint_limits if j.mode == mode.id}
    assert {name for name, j in limits.items() if j.crank} == {"theta1", "theta2", "theta3"}
    stop4 = np.arccos((9 - 74) / 70)
    stop5 = np.arccos((100 - 113) / 112)
    assert np.allclose(sorted(limits["theta4"].values), [-stop4, stop4], atol=1e-9)
    assert np.allclose(sorted(np.abs(limits["theta5"].values)), [stop5, stop5], atol=1e-9)
    assert np.allclose(mode.ranges["theta4"], [(-stop4, stop4)], atol=1e-9)
    rows = [(0.0, float(a), 0.0) for a in (2, 3, 5, 7, 8)]
    for theta in limits["theta4"].positions + limits["theta5"].positions:
        assert np.allclose(chain_frames(rows, theta)[-1], np.eye(4), atol=1e-8)


@pytest.mark.parametrize("middle", [2, 5, 8])
def test_five_bar_sweep_members_see_the_long_triangle(middle):
    # links 5, 5, m, 1, 2: the three long sides are 5, 5, m when 3 < m < 7 (each pair
    # longer than half the perimeter (13 + m) / 2), so two circuits there and one outside
    from loopmodes.sweep.classify import classify

    lengths = (5, 5, middle, 1, 2)
    result = classify(parse_mechanism(planar_5r(lengths), source="test"), timeout=120)
    assert result.status == "ok" and result.dofs == (2,)
    assert result.circuits == ((2,) if long_sides(lengths) else (1,))
    assert ("circuits 2" in result.signature) == (3 < middle < 7)


def planar_stops(lengths) -> dict[str, tuple[float, float] | None]:
    """By hand, for a planar polygon linkage: joint i lies between links i - 1 and i
    (lengths a, b); the distance between their far ends is d, d^2 = a^2 + b^2 +
    2 a b cos(theta_i), and the other links span every distance from max(0, longest -
    the others) to their sum. The joint stops (returns the interval of cos(theta_i))
    where d would leave that span, None where it takes every value."""
    out = {}
    n = len(lengths)
    for i in range(n):
        a, b = lengths[i - 1], lengths[i]
        rest = [lengths[k] for k in range(n) if k not in (i, (i - 1) % n)]
        low, high = max(0, 2 * max(rest) - sum(rest)), sum(rest)
        cos_low = max(-1.0, (low**2 - a * a - b * b) / (2 * a * b))
        cos_high = min(1.0, (high**2 - a * a - b * b) / (2 * a * b))
        full = cos_low <= -1.0 and cos_high >= 1.0
        out[f"theta{i + 1}"] = None if full else (cos_low, cos_high)
    return out


def test_planar_six_bar_joint_ranges_are_exact():
    # a 3-DOF mode: links 1, 2, 3, 4, 5, 12 (the long link makes four joints rock)
    lengths = (1, 2, 3, 4, 5, 12)
    rows = "".join(f"[[joints]]\nalpha = 0\na = {a}\nd = 0\n" for a in lengths)
    text = f'name = "p6"\nangle_unit = "rad"\n{rows}[closure]\ntype = "rigid"\n'
    found = find_modes(parse_mechanism(text, source="test"))
    (mode,) = found.modes
    assert mode.dof == 3
    limits = {j.joint: j for j in found.joint_limits if j.mode == mode.id}
    expected = planar_stops(lengths)
    assert set(limits) == set(expected)
    for name, cosines in expected.items():
        assert limits[name].crank == (cosines is None)
        if cosines is not None:
            stops = sorted({round(float(np.cos(v)), 9) for v in limits[name].values})
            bound = [c for c in cosines if -1.0 < c < 1.0]
            assert np.allclose(stops, sorted(bound), atol=1e-9)
            assert limits[name].certified


def test_each_circuit_of_a_five_bar_gets_its_grid():
    # links 5, 5, 5, 1, 2: the two circuits have theta2 of opposite signs (theta2 is
    # never 0 or 180 deg there: the first two links can neither lie straight, 10 > 8,
    # nor fold, 0 < 2); the figures draw each circuit's grid
    from loopmodes.analysis.analyze import analyze

    result = analyze(parse_mechanism(planar_5r((5, 5, 5, 1, 2)), source="test"))
    grids = [g for g in result.paths.grids if g.mode == 1]
    assert len(grids) == 2
    signs = []
    for g in grids:
        theta2 = g.theta[..., 1][np.isfinite(g.theta[..., 1])]
        assert len(theta2) > 100
        assert np.all(np.sin(theta2) > 0) or np.all(np.sin(theta2) < 0)
        signs.append(float(np.sign(np.sin(theta2[0]))))
    assert sorted(signs) == [-1.0, 1.0]
    # the viewer offers both, each its own entry with two sliders
    from loopmodes.views.viewer import viewer_data

    entries = [e for e in viewer_data(result)["paths"] if e["kind"] == "grid"]
    assert [e["name"] for e in entries] == ["mode-1-grid", "mode-1-grid-2"]
    assert entries[0]["title"].endswith("(circuit 1 of 2)")
    assert entries[1]["title"].endswith("(circuit 2 of 2)")
