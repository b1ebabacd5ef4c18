"""Singular configurations inside a mode, against hand derivations and polygon spaces.

- A four-bar whose lengths satisfy s + l = p + q (change point) has one mode whose two
  branches cross at the configuration where all links are collinear; a Grashof or
  non-Grashof four-bar with s + l != p + q has no singular configuration.
- For a planar nR loop (polygon space with the last link's direction fixed by the rigid
  closure), the singular configurations are exactly the collinear ones: link directions
  phi_i in {0, pi} with sum a_i cos(phi_i) = 0 and phi_n = 0 (the total rotation of a
  closed rigid loop is 0). Enumerated here from the sign vectors.
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from test_rrrrs_acnodes import TEXT

import loopmodes
from loopmodes.analysis.general import find_modes_general
from loopmodes.analysis.modes import find_modes
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import first_order_dof
from loopmodes.model.mechfile import parse_mechanism

pytest.importorskip("flint")


def planar_loop(lengths) -> str:
    joints = "".join(f"\n[[joints]]\nalpha = 0\na = {a}\nd = 0\n" for a in lengths)
    name = "planar-" + "-".join(map(str, lengths))
    return f'name = "{name}"\nangle_unit = "rad"\n{joints}\n[closure]\ntype = "rigid"\n'


def collinear_configurations(lengths) -> set[tuple[int, ...]]:
    """Joint angles (degrees, rounded) of the collinear closed configurations."""
    out = set()
    for signs in itertools.product((1, -1), repeat=len(lengths) - 1):
        epsilon = (*signs, 1)
        if sum(a * e for a, e in zip(lengths, epsilon, strict=True)) != 0:
            continue
        phi = [0 if e == 1 else 180 for e in epsilon]
        theta = [phi[0]] + [(phi[i] - phi[i - 1]) % 360 for i in range(1, len(phi))]
        out.add(tuple(t % 360 for t in theta))
    return out


def degrees(theta) -> tuple[int, ...]:
    return tuple(round(float(np.degrees(t))) % 360 for t in theta)


def analysed(lengths) -> tuple[ModeAnalysis, object]:
    mechanism = parse_mechanism(planar_loop(lengths))
    return find_modes_general(mechanism), mechanism


def test_change_point_four_bar_has_one_crossing_at_its_flat_configuration():
    # 3 + 6 = 5 + 4: the links fold onto one line at theta = (0, 180, 0, 180)
    analysis, mechanism = analysed((3, 5, 4, 6))
    assert len(analysis.modes) == 1 and not analysis.transitions
    assert analysis.singular_known
    (point,) = analysis.singular
    assert degrees(point.theta) == (0, 180, 0, 180)
    assert {degrees(point.theta)} == collinear_configurations((3, 5, 4, 6))
    theta = np.asarray(point.theta)
    assert loop_residual(mechanism, theta) < 1e-9
    assert first_order_dof(mechanism, theta) == 2  # the rank drops where the links align
    assert point.kind == "crossing" and point.branches == 2
    assert point.certified and point.mode == 1


@pytest.mark.parametrize("lengths", [(2, 5, 4, 6), (5, 6, 4, 8)])
def test_grashof_and_non_grashof_four_bars_are_smooth(lengths):
    assert not collinear_configurations(lengths)  # s + l != p + q
    analysis, _ = analysed(lengths)
    assert analysis.singular_known
    assert analysis.singular == ()


def test_planar_five_bar_singular_configurations_are_the_collinear_ones():
    lengths = (1, 1, 1, 1, 2)
    expected = collinear_configurations(lengths)
    assert len(expected) == 4
    analysis, mechanism = analysed(lengths)
    assert [m.dof for m in analysis.modes] == [2]
    assert {degrees(c.theta) for c in analysis.singular} == expected
    assert len(analysis.singular) == 4
    for c in analysis.singular:
        assert c.certified and c.kind == "singular" and c.branches is None
        assert loop_residual(mechanism, np.asarray(c.theta)) < 1e-9


def test_generic_planar_five_bar_is_smooth():
    lengths = (1, 2, 1, 2, 3)  # odd total: no signed sum is zero
    assert not collinear_configurations(lengths)
    analysis, _ = analysed(lengths)
    assert analysis.singular_known and analysis.singular == ()


def test_singular_configurations_survive_json():
    analysis, _ = analysed((3, 5, 4, 6))
    again = ModeAnalysis.from_json(json.loads(json.dumps(analysis.to_json())))
    assert again.singular == analysis.singular
    assert again.singular_known


def test_a_path_through_the_crossing_switches_branch():
    from loopmodes.analysis.path_computation import compute_paths

    analysis, mechanism = analysed((3, 5, 4, 6))
    (path,) = compute_paths(mechanism, analysis).singular
    assert path.name == "singular-1" and path.modes == (1,)
    assert loop_residual(mechanism, path.theta).max() < 1e-8
    point = np.asarray(analysis.singular[0].theta)
    gaps = np.linalg.norm(np.angle(np.exp(1j * (path.theta - point))), axis=1)
    at = int(np.argmin(gaps))
    assert gaps[at] < 1e-9  # it rests at the crossing
    before = path.theta[: at + 1]
    after = path.theta[at:]
    assert len(before) > 5 and len(after) > 5

    def direction(rows):  # unit direction from the crossing to a configuration near it
        d = np.angle(np.exp(1j * (rows - point)))
        d = d[np.linalg.norm(d, axis=1) > 0.02][0]
        return d / np.linalg.norm(d)

    arriving = direction(before[::-1])
    leaving = direction(after)
    assert abs(float(arriving @ leaving)) < 0.95  # two different branches, not one passed


TWISTED = TEXT.replace("2*atan(2/3)", "2*atan(19/20)")
"""The twisted perpendicular RRRRS of `test_rrrrs_acnodes` with alpha_3 = 2 atan(19/20)."""


def test_two_nearly_tangent_branches_of_an_rrrrs_are_a_crossing(rng):
    """The perpendicular RRRRS with alpha_3 = 2 atan(19/20): by the test's own Newton
    solves (hand-written D-H products) two configurations pass near (90, -90, 90, 0) deg
    at every theta1 = 90 -+ delta, so two branches cross there, about 12 degrees apart
    (closer than the local test separates); and (-90, -90, 90, 180) closes with nothing
    closing around it (an acnode, `test_rrrrs_acnodes`)."""
    import math

    from independent import newton_multistart

    rows = [(-math.pi / 2, 1 / math.sqrt(2), 0.0), (math.pi / 2, 0.0, -1 / math.sqrt(2)),
            (2 * math.atan(19 / 20), 1 / math.sqrt(2), 1 / math.sqrt(2)),
            (math.pi / 2, -1.0, 0.0)]  # fmt: skip
    crossing = np.radians([90.0, -90.0, 90.0, 0.0])
    directions = []
    for delta in (-0.01, 0.01):
        found = newton_multistart(rows, np.array([1.0, 0.0, 0.0]), crossing[0] + delta, 300, rng)
        near = [x for x in found if np.abs(np.angle(np.exp(1j * (x - crossing)))).max() < 0.05]
        assert len(near) == 2
        directions += [np.angle(np.exp(1j * (x - crossing))) / delta for x in near]
    mechanism = parse_mechanism(TWISTED, source="twisted.toml")
    found = find_modes_general(mechanism, engine="elimination")
    kinds = {c.kind: c for c in found.singular}
    assert sorted(kinds) == ["acnode", "crossing"]
    cross = kinds["crossing"]
    assert cross.branches == 2 and cross.certified
    assert np.abs(np.angle(np.exp(1j * (np.array(cross.theta) - crossing)))).max() < 1e-9
    for tangent in cross.tangents:  # each is the direction of one branch found above
        t = np.array(tangent)
        assert min(1 - abs(t @ d) / np.linalg.norm(d) for d in directions) < 1e-3
    acnode = kinds["acnode"]
    assert acnode.branches == 0
    assert (
        np.abs(
            np.angle(
                np.exp(1j * (np.array(acnode.theta) - np.radians([-90.0, -90.0, 90.0, 180.0])))
            )
        ).max()
        < 1e-9
    )
    # the RRRRS family's own route (the QME) reports the same two points
    structured = find_modes(mechanism)
    assert structured.engine == "structured" and structured.singular_known
    by_kind = {c.kind: c for c in structured.singular}
    assert sorted(by_kind) == ["acnode", "crossing"] and by_kind["crossing"].branches == 2
    for kind, expected in (("crossing", crossing), ("acnode", acnode.theta)):
        gap = np.angle(np.exp(1j * (np.array(by_kind[kind].theta) - expected)))
        assert np.abs(gap).max() < 1e-9


def test_rrrrs_route_says_where_it_cannot_give_singular_configurations():
    """The perpendicular RRRRS of the paper: the centre can sit on axis 3 (its 2-DOF mode),
    so the projection onto joints 1, 2 is not injective and the loci are not computed."""
    found = find_modes(loopmodes.load("rrrrs-perpendicular"))
    assert found.engine == "structured" and not found.singular_known
    assert any("singular configurations" in n and "not computed" in n and "injective" in n
               for n in found.engine_notes)  # fmt: skip
