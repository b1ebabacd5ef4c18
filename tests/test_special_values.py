"""Exact special values of one-parameter families, against answers known by construction.

A planar four-bar with links a, b, c, x folds flat (its configuration curve is singular)
exactly where some signed sum +-a +-b +-c +-x vanishes; between those lengths Grashof's
rule gives the circuits: s + l < p + q two, s + l > p + q one; a loop whose longest link
exceeds the sum of the others cannot be assembled and one whose longest link equals it
closes only stretched flat (one rigid assembly). Equal opposite links make a
parallelogram: two modes meeting at two configurations. A spherical four-bar obeys the
same rules with the twists in place of the lengths (twists below 90 degrees here).
"""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp
from numpy.linalg import norm as np_norm

from loopmodes.algebra.parametric import NotTreated, U
from loopmodes.limits import Deadline
from loopmodes.model.mechfile import parse_mechanism
from loopmodes.special.candidates import exceptional_set
from loopmodes.special.family_curve import family_curve
from loopmodes.special.roots import compare, number, rational_between, real_roots
from loopmodes.special.special_values import family_special_values, special_values
from loopmodes.special.text import family_values_text
from loopmodes.sweep.family import load_family


def _four_bar(links, free: str = "x", angle_unit: str = "rad", spherical: bool = False,
              parameters: str | None = None) -> str:  # fmt: skip
    rows = []
    for value in links:
        if spherical:
            rows.append(f'[[joints]]\nalpha = "{value}"\na = 0\nd = 0\n')
        else:
            rows.append(f'[[joints]]\nalpha = 0\na = "{value}"\nd = 0\n')
    return (
        f'name = "family"\nangle_unit = "{angle_unit}"\n'
        f"[parameters]\n{parameters or free + ' = 1'}\n"
        + "\n".join(rows)
        + '\n[closure]\ntype = "rigid"\n'
    )


def _folding(fixed) -> set[float]:
    """x > 0 with +-a +-b +-c +-x = 0."""
    out = set()
    for signs in itertools.product((1, -1), repeat=len(fixed)):
        x = abs(sum(s * v for s, v in zip(signs, fixed, strict=True)))
        if x > 0:
            out.add(round(x, 12))
    return out


def _grashof_circuits(lengths) -> int | None:
    """2 (Grashof), 1 (non-Grashof), 0 (cannot be assembled), None on a boundary."""
    s = sorted(lengths)
    if s[3] > s[0] + s[1] + s[2]:
        return 0
    shortest_longest, others = s[0] + s[3], s[1] + s[2]
    if math.isclose(shortest_longest, others):
        return None
    return 2 if shortest_longest < others else 1


def test_exceptional_set_of_a_four_bar_is_its_folding_lengths():
    mechanism = parse_mechanism(_four_bar([2, 3, 4, "x"]))
    curve = family_curve(mechanism, "x")
    assert curve.bidegree == (2, 2)
    found = exceptional_set(curve, timeout=60)
    roots = {round(r.decimal(), 12) for f in found.factors for r in real_roots(f)}
    expected = _folding([2, 3, 4])
    assert {r for r in roots if r > 0} == expected  # 1, 3, 5, 9
    assert roots - expected <= {0.0} | {-v for v in expected}


@pytest.mark.parametrize("fixed", [(2, 3, 4), (2, 3, 2), (2, 2, 3)])
def test_four_bar_family_special_values_and_grashof_intervals(fixed):
    mechanism = parse_mechanism(_four_bar([*fixed, "x"]))
    low, high = sp.Rational(1, 2), sp.Integer(10)
    result = special_values(mechanism, "x", low, high, deadline=Deadline.after(300))
    assert result.certified
    special = [v.member.decimal for v in result.special]
    assert special == sorted(v for v in _folding(fixed) if 0.5 <= v <= 10)
    for interval in result.intervals:
        x = interval.member.decimal
        assert interval.low_decimal < x < interval.high_decimal
        expected = _grashof_circuits([*fixed, x])
        member = interval.member
        if expected == 0:
            assert member.signature == "cannot be assembled"
        else:
            assert member.dofs == (1,) and member.circuits == (expected,)
            assert member.transitions == member.isolated == 0
    stretched = sum(fixed)  # the longest link equals the sum of the others
    [at_stretched] = [v.member for v in result.special if v.member.decimal == stretched]
    assert at_stretched.dofs == () and at_stretched.isolated == 1
    if fixed in ((2, 3, 2), (2, 2, 3)):  # x = 3: a parallelogram or a kite, two modes
        [equal] = [v.member for v in result.special if v.member.decimal == 3]  # meeting twice
        assert equal.dofs == (1, 1) and equal.transitions == 2
    text = family_values_text(result)
    assert "Special values (" in text and "Proof:" in text


def test_spherical_four_bar_over_a_twist_in_degrees():
    # twists 2 atan(1/2), 2 atan(1/3), 2 atan(1/4) (rational cosines), the fourth free
    fixed = [2 * math.atan(1 / 2), 2 * math.atan(1 / 3), 2 * math.atan(1 / 4)]
    texts = [f"2*atan(1/{k})*180/pi" for k in (2, 3, 4)]
    mechanism = parse_mechanism(_four_bar([*texts, "b"], free="b", angle_unit="deg",
                                          spherical=True))  # fmt: skip
    result = special_values(mechanism, "b", sp.Integer(10), sp.Integer(170),
                            deadline=Deadline.after(300))  # fmt: skip
    assert result.certified
    expected = sorted(math.degrees(v) for v in _folding(fixed) if 10 <= math.degrees(v) <= 170)
    assert [v.member.decimal for v in result.special] == pytest.approx(expected, abs=1e-9)
    # every special value is exact: 2 atan of a rational, in degrees
    assert all("atan" in v.member.value for v in result.special)
    for interval in result.intervals:
        twist = math.radians(interval.member.decimal)
        circuits = _grashof_circuits([*fixed, twist])
        if circuits == 0:
            assert interval.member.signature == "cannot be assembled"
        else:
            assert interval.member.circuits == (circuits,)


def test_spatial_and_unused_parameters_are_refused():
    bennett = parse_mechanism(
        'name = "b"\nangle_unit = "rad"\n[parameters]\nx = 1\n'
        '[[joints]]\nalpha = "pi/2"\na = "x"\nd = 0\n'
        '[[joints]]\nalpha = "pi/3"\na = 2\nd = 0\n'
        * 1
        + '[[joints]]\nalpha = "pi/2"\na = 1\nd = 0\n[[joints]]\nalpha = "pi/3"\na = 2\nd = 0\n'
        + '[closure]\ntype = "rigid"\n'
    )
    with pytest.raises(NotTreated, match="spatial"):
        family_curve(bennett, "x")
    four_bar = parse_mechanism(_four_bar([2, 3, 4, 5]))
    with pytest.raises(NotTreated, match="does not enter"):
        family_curve(four_bar, "x")


def _bennett_family(twist: str, length: str) -> str:
    """Links (length, 4, length, 4), twists (pi/2, twist, pi/2, twist), no offsets."""
    rows = [("pi/2", length), (twist, "4")] * 2
    body = "".join(f'[[joints]]\nalpha = "{t}"\na = "{a}"\nd = 0\n' for t, a in rows)
    free = "p = 1" if twist == "p" else "x = 1"
    return (f'name = "bennett-family"\nangle_unit = "rad"\n[parameters]\n{free}\n{body}'
            '[closure]\ntype = "rigid"\n')  # fmt: skip


def _assemblies(twists, links, starts: int = 400) -> int:
    """Real assemblies of a rigid 4R counted numerically, independently of loopmodes:
    least squares on the entries of T_1 T_2 T_3 T_4 - I (standard D-H, written here) from
    random starts, distinct solutions."""
    import numpy as np
    from scipy.optimize import least_squares

    def residual(q):
        total = np.eye(4)
        for theta, alpha, a in zip(q, twists, links, strict=True):
            c, s, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
            total = total @ np.array([[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s],
                                      [0, sa, ca, 0], [0, 0, 0, 1]])  # fmt: skip
        return (total - np.eye(4))[:3].ravel()

    rng = np.random.default_rng(7)
    found: list[np.ndarray] = []
    for _ in range(starts):
        fit = least_squares(residual, rng.uniform(-np.pi, np.pi, 4), xtol=1e-15, ftol=1e-15,
                            gtol=1e-15)  # fmt: skip
        if np.abs(residual(fit.x)).max() < 1e-9:
            q = np.angle(np.exp(1j * fit.x))
            if all(np.abs(np.angle(np.exp(1j * (q - f)))).max() > 1e-4 for f in found):
                found.append(q)
    return len(found)


def test_bennett_family_is_mobile_only_at_the_bennett_condition():
    # a1 / sin(alpha1) = a2 / sin(alpha2) (Bennett 1903): 5 / 1 = 4 / sin(p), so
    # sin(p) = 4/5: p = asin(4/5) and pi - asin(4/5); tan(p/2) = 1/2 and 2
    mechanism = parse_mechanism(_bennett_family("p", "5"))
    found = special_values(mechanism, "p", sp.Rational(1, 10), sp.Integer(3),
                           deadline=Deadline.after(120))  # fmt: skip
    assert found.argument == "rigid" and found.certified
    expected = [math.asin(4 / 5), math.pi - math.asin(4 / 5)]
    assert [v.member.decimal for v in found.special] == pytest.approx(expected, abs=1e-12)
    assert [v.member.value for v in found.special] == ["2*atan(1/2)", "2*atan(2)"]
    for v in found.special:
        assert v.member.dofs == (1,)
    assert found.intervals[0].low == "1/10" and found.intervals[-1].high == "3"
    for interval in found.intervals:
        assert interval.member.dofs == () and interval.consistent
    # the rigid members' assemblies, counted numerically at the member checked
    middle = found.intervals[1]
    assert middle.member.value == "pi/2"
    right = math.pi / 2
    assert middle.member.isolated == _assemblies([right] * 4, [5, 4, 5, 4]) == 2
    # over a length: x / 1 = 4 / (4/5), only x = 5
    by_length = parse_mechanism(_bennett_family("acos(3/5)", "x"))
    lengths = special_values(by_length, "x", sp.Integer(1), sp.Integer(8),
                             deadline=Deadline.after(120))  # fmt: skip
    assert [v.member.value for v in lengths.special] == ["5"]
    assert lengths.special[0].member.dofs == (1,)


def test_sarrus_family_gains_its_folded_mode_only_at_equal_links():
    # the first limb folded (theta2 = pi) brings its end back |a1 - a2| = |1 - x| from
    # hinge 1; the folded 2-DOF mode needs it on the hinge line: x = 1 (x = -1 outside)
    path = Path(__file__).resolve().parent.parent / "docs" / "examples" / "sarrus-family.toml"
    found = family_special_values(path, deadline=Deadline.after(200))
    assert found.argument == "mobility" and not found.certified
    assert "below 6" in found.not_regular  # overconstrained: rank 5 everywhere
    assert [v.member.value for v in found.special] == ["1"]
    at_one = found.special[0].member
    assert sorted(at_one.dofs) == [1, 1, 2] and at_one.transitions == 6  # the Sarrus preset
    for interval in found.intervals:
        assert 2 not in interval.member.dofs
    assert "NOT proved" in found.proof()


def _polygon(links, free: str, interval: tuple[str, str]) -> str:
    rows = [f'[[joints]]\nalpha = 0\na = "{value}"\nd = 0\n' for value in links]
    return (
        f'name = "polygon"\nangle_unit = "rad"\n[parameters]\n'
        f'{free} = {{ from = "{interval[0]}", to = "{interval[1]}", count = 5 }}\n'
        + "\n".join(rows)
        + '\n[closure]\ntype = "rigid"\n'
    )


def _three_long(links) -> bool:
    """Kapovich and Millson (J. Differential Geom. 42, 1995): the planar polygon space of
    five sides is disconnected (two components) exactly when three sides are long, each
    pair of them longer than half the perimeter."""
    half = sum(links) / 2
    return any(all(links[i] + links[j] > half for i, j in itertools.combinations(three, 2))
               for three in itertools.combinations(range(len(links)), 3))  # fmt: skip


def test_planar_polygon_family_changes_where_it_folds_flat(tmp_path):
    # a five-bar 5, 5, m, 1, 2 folds flat where some signed sum of its links vanishes
    # (m = 1, 3, 7, 9, 11, 13 for m > 0); in [2, 8] that is 3 and 7, with three long sides
    # (two circuits) exactly for 3 < m < 7
    path = tmp_path / "polygon.toml"
    path.write_text(_polygon(["5", "5", "m", "1", "2"], "m", ("2", "8")))
    found = family_special_values(path, deadline=Deadline.after(280))
    assert found.argument == "regular" and found.generic_dof == 2 and not found.certified
    flat = sorted(x for x in _folding([5, 5, 1, 2]) if 2 <= x <= 8)
    assert [float(v.member.value) for v in found.special] == flat == [3.0, 7.0]
    for v in found.special:
        assert v.member.singular  # the flat configurations
    assert [(float(i.low), float(i.high)) for i in found.intervals] == [(2, 3), (3, 7), (7, 8)]
    for interval in found.intervals:
        middle = float(sp.Rational(interval.member.value))
        expected = 2 if _three_long([5, 5, middle, 1, 2]) else 1
        assert interval.member.circuits == (expected,) and interval.consistent
        assert interval.member.dofs == (2,) and not interval.member.singular
    assert "Ehresmann" in found.proof() and "NOT proved: which real circuits" in found.proof()


def test_an_offset_out_of_the_plane_leaves_only_the_planar_member(tmp_path):
    # the five-bar 5, 5, 5, 1, 2 with an offset m on its third joint: its axes stay
    # parallel, so the offsets must add up to zero for the loop to close (no complex
    # solution otherwise: "cannot be assembled"); at m = 0 it is the planar five-bar with
    # three long sides, two circuits (Kapovich and Millson)
    text = _polygon(["5", "5", "5", "1", "2"], "m", ("-1", "1")).replace(
        'a = "5"\nd = 0\n\n[[joints]]\nalpha = 0\na = "1"',
        'a = "5"\nd = "m"\n\n[[joints]]\nalpha = 0\na = "1"',
    )
    path = tmp_path / "offset.toml"
    path.write_text(text)
    found = family_special_values(path, deadline=Deadline.after(200))
    assert found.argument == "regular"
    [flat] = found.special
    assert flat.member.value == "0" and flat.member.dofs == (2,) and flat.member.circuits == (2,)
    assert len(found.intervals) == 2
    for interval in found.intervals:
        assert interval.member.dofs == () and interval.member.isolated == 0
        assert interval.member.signature == "cannot be assembled"


def test_five_bar_over_two_links_has_its_flat_lines_and_the_three_long_triangle():
    # links 5, 5, m, k, 2: flat where a signed sum vanishes, in the box m + k = 8 and
    # m - k = 2; two circuits exactly where 5, 5, m are the three long sides
    path = Path(__file__).resolve().parent.parent / "docs" / "examples" / "five-bar-two-links.toml"
    found = family_special_values(path, deadline=Deadline.after(280))
    assert found.argument == "regular" and not found.certified
    m, k = sp.symbols("m k")
    lines = [sp.expand(sp.sympify(c.polynomial.split("=")[0])) for c in found.curves]
    assert {e if e.coeff(m) > 0 else -e for e in lines} == {m + k - 8, m - k - 2}
    for curve in found.curves:
        assert curve.member.singular  # a flat configuration
    for cell in found.cells:
        a, b = cell.point
        assert cell.member.circuits == (2 if _three_long([5, 5, a, b, 2]) else 1,)
    assert {c.member.circuits for c in found.cells} == {(1,), (2,)}
    assert "Ehresmann" in found.proof()


def test_critical_values_of_a_planar_six_bar_are_its_flat_lengths():
    # every configuration of a planar six-bar 1, 2, 3, 4, 5, m is regular (the Jacobian's
    # three rows of rank 3) unless it lies on a line: m = |+-1 +-2 +-3 +-4 +-5|
    from dataclasses import replace

    from loopmodes.special.critical_values import critical_values
    from loopmodes.special.mobility_values import family_ideal

    text = _polygon(["1", "2", "3", "4", "5", "m"], "m", ("1", "16"))
    family = load_family_text(text)
    mechanism = replace(family.mechanism, parameters={**family.mechanism.parameters, "m": 1})
    found = critical_values(mechanism, family_ideal(mechanism, "m"),
                            deadline=Deadline.after(60))  # fmt: skip
    assert found.rank == 3
    roots = sorted({float(r.expr()) for f in found.factors for r in real_roots(f)})
    flat = _folding([1, 2, 3, 4, 5])
    assert roots == sorted(flat | {-x for x in flat})


def load_family_text(text: str):
    """`load_family` of a family file's text (through a temporary file)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "family.toml"
        path.write_text(text)
        return load_family(path)


def _end_point(thetas, rows):
    """O_4 of a D-H chain, T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (own product)."""
    import numpy as np

    pose = np.eye(4)
    for theta, (alpha, a, d) in zip(thetas, rows, strict=True):
        c, s, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        pose = pose @ np.array([[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s],
                                [0, sa, ca, d], [0, 0, 0, 1]])  # fmt: skip
    return pose[:3, 3]


def test_perpendicular_rrrrs_gains_its_2dof_mode_only_at_a_right_twist():
    # the check: the perpendicular RRRRS (Table 1) over alpha_3 is kinematotropic
    # only at alpha_3 = pi/2, where theta1 = theta4 = pi/4 leave theta2, theta3 free
    path = Path(__file__).resolve().parent.parent / "docs" / "examples" / "rrrrs-twist-family.toml"
    found = family_special_values(path, deadline=Deadline.after(240))
    assert found.argument == "mobility" and found.generic_dof == 1 and not found.certified
    assert [v.member.value for v in found.special] == ["pi/2"]
    assert max(found.special[0].member.dofs) == 2
    assert found.intervals and all(max(i.member.dofs) == 1 and i.consistent
                                   for i in found.intervals)  # fmt: skip
    # the 2-DOF family closes the loop (own D-H product) at pi/2 and not at 2 atan(2/3)
    h = 1 / math.sqrt(2)
    for twist, closes in ((math.pi / 2, True), (2 * math.atan(2 / 3), False)):
        rows = [(-math.pi / 2, h, 0), (math.pi / 2, 0, -h), (twist, h, h), (math.pi / 2, -1, 0)]
        gaps = [
            float(np_norm(_end_point([math.pi / 4, t2, t3, math.pi / 4], rows) - (1, 0, 0)))
            for t2, t3 in ((0.3, 1.1), (-2.0, 0.4), (2.5, -1.7))
        ]
        assert (max(gaps) < 1e-12) == closes
    # the curve route itself still says which loops it treats
    with pytest.raises(NotTreated, match="spherical closure"):
        family_curve(load_family(path).mechanism, "b")


def test_four_bar_family_over_a_number_field():
    # links sqrt(2), 3, 2, x: folding at x = 1 + sqrt(2), 5 - sqrt(2), 5 + sqrt(2)
    mechanism = parse_mechanism(_four_bar(["sqrt(2)", 3, 2, "x"]))
    result = special_values(mechanism, "x", sp.Rational(1, 2), sp.Integer(8),
                            deadline=Deadline.after(300))  # fmt: skip
    assert result.certified
    fixed = [math.sqrt(2), 3, 2]
    assert [v.member.decimal for v in result.special] == pytest.approx(
        sorted(v for v in _folding(fixed) if 0.5 <= v <= 8), abs=1e-12
    )
    assert {v.member.value for v in result.special} == {"1 + sqrt(2)", "5 - sqrt(2)",
                                                        "sqrt(2) + 5"}  # fmt: skip
    for interval in result.intervals:
        expected = _grashof_circuits([*fixed, interval.member.decimal])
        assert interval.member.circuits == (() if expected == 0 else (expected,))


def test_exact_comparisons_of_algebraic_numbers():
    sqrt2 = number(sp.sqrt(2))
    assert compare(sqrt2, number(sp.Rational(141421356, 100000000))) == 1
    assert compare(number(sp.tan(sp.pi / 12)), number(2 - sp.sqrt(3))) == 0
    [cube] = real_roots(sp.Poly(U**3 - 2, U))
    assert compare(cube, number(sp.Rational(126, 100))) == -1
    # every root of a polynomial with several real roots keeps its own exact value
    sextic = sp.Poly(299811 * U**6 - 7124112 * U**5 + 6557085 * U**4 + 23747040 * U**3
                     - 2872335 * U**2 - 7124112 * U + 928439, U)  # fmt: skip
    roots = real_roots(sextic)
    assert len(roots) >= 3
    for root in roots:
        assert float(sp.N(root.expr(), 30)) == pytest.approx(root.decimal(), abs=1e-9)
    between = rational_between(cube, sqrt2)
    assert sp.root(2, 3) < between < sp.sqrt(2)
    with pytest.raises(ValueError):
        rational_between(sqrt2, cube)


def _cli(*args: str, cwd: Path):
    return subprocess.run([sys.executable, "-m", "loopmodes", *args], capture_output=True,
                          text=True, timeout=300, cwd=cwd)  # fmt: skip


@pytest.mark.parametrize(
    ("parameters", "third", "message"),
    [
        ("x = 1", "4", "at least one varied parameter"),
        (
            "x = { from = 1, to = 2, count = 3 }\ny = { from = 1, to = 2, count = 3 }\n"
            "z = { from = 1, to = 2, count = 3 }",
            "y*z",
            "one or two free parameters",
        ),
        ("x = { from = 2, to = 2, count = 1 }", "4", "interval is empty"),
        ("x = { normal = [1, 2] }\n[family]\nsamples = 3", "4", "unbounded"),
        ("x = 1\nz = { from = 1, to = 2, count = 3 }", "4", "no joint or closure value uses it"),
    ],
)
def test_family_command_bad_input(tmp_path, parameters, third, message):
    path = tmp_path / "family.toml"
    path.write_text(_four_bar([2, 3, third, "x"], parameters=parameters))
    proc = _cli("family", str(path), cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr and str(path) in proc.stderr
    assert "Traceback" not in proc.stderr


def test_family_command_json_and_plot(tmp_path):
    path = tmp_path / "family.toml"
    path.write_text(_four_bar([2, 3, 4, "x"], parameters="x = { from = 1, to = 8, count = 8 }"))
    plot = tmp_path / "values.png"
    proc = _cli("family", str(path), "--json", "--plot", str(plot), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert [v["value"] for v in data["special_values"]] == ["1", "3", "5"]
    assert data["certified"] is True
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*tmp*"))


def test_two_link_lengths_give_the_grashof_lines_and_regions():
    from loopmodes.special.plane import special_curves

    mechanism = parse_mechanism(_four_bar(["p", 3, 4, "q"], parameters="p = 1\nq = 1"))
    box = ((sp.Rational(1, 2), sp.Integer(6)), (sp.Rational(1, 2), sp.Integer(6)))
    result = special_curves(mechanism, ("p", "q"), box, deadline=Deadline.after(600))
    assert result.certified
    p, q = sp.symbols("p q")
    found = {sp.expand(sp.sympify(c.polynomial.removesuffix(" = 0"))) for c in result.curves}
    # folding lines +-p +-3 +-4 +-q = 0 that meet the box, up to sign
    expected = set()
    for s3, s4, sq in itertools.product((1, -1), repeat=3):
        line = p + s3 * 3 + s4 * 4 + sq * q
        corners = [line.subs({p: x, q: y}) for x in (0.5, 6) for y in (0.5, 6)]
        if min(corners) < 0 < max(corners):
            expected.add(line if line.coeff(p) == 1 else -line)
    assert {f if f.coeff(p) == 1 else -f for f in found} == expected
    for curve in result.curves:
        assert curve.member.singular == 1  # a change point: the circuit crosses itself
    for cell in result.cells:
        x, y = cell.point
        assert cell.member.circuits == (_grashof_circuits([x, 3, 4, y]),)
    assert set(result.regions()) == {
        "modes 1; circuits 1; transitions 0",
        "modes 1; circuits 2; transitions 0",
    }


def test_family_command_two_parameters_text_and_map(tmp_path):
    path = tmp_path / "plane.toml"
    box = "p = { from = 0.5, to = 3, count = 2 }\nq = { from = 0.5, to = 3, count = 2 }"
    path.write_text(_four_bar(["p", 3, 4, "q"], parameters=box))
    plot = tmp_path / "plane.svg"
    proc = _cli("family", str(path), "--plot", str(plot), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    # in [1/2, 3]^2 only q = p + 1 and q = p - 1 cross the box (p + 4 = q + 3 and back)
    assert "p - q + 1 = 0" in proc.stdout and "p - q - 1 = 0" in proc.stdout
    assert "p + q - 7" not in proc.stdout
    assert plot.read_text().lstrip().startswith("<?xml")


def test_sweep_map_gets_the_exact_special_values():
    import numpy as np

    from loopmodes.special.sweep_curves import sweep_curves
    from loopmodes.sweep.family import parse_family

    text = _four_bar([2, 3, 4, "a4"], parameters="a4 = { from = 1, to = 9, step = 1 }")
    family = parse_family(text)
    functions, note = sweep_curves(family, "a4", None)
    assert "drawn" in note
    xs = np.linspace(0.55, 9.45, 8901)  # steps of 0.001: every crossing is seen
    crossings = set()
    for f in functions:
        values = np.asarray(f(xs, np.zeros_like(xs)), dtype=float)
        for k in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) <= 0)[0]:
            crossings.add(round(float(xs[k]), 2))
    assert {round(x) for x in crossings} == {1, 3, 5, 9}  # the folding lengths
    # a parameter off the map: nothing is drawn, and the note says why
    two = parse_family(
        _four_bar(
            [2, 3, "b", "a4"],
            parameters=("a4 = { from = 1, to = 9, step = 1 }\nb = { from = 1, to = 2, count = 2 }"),
        )
    )
    assert sweep_curves(two, "a4", None)[0] == []


def test_sweep_map_gets_the_regular_values_of_a_five_bar():
    # the sweep's map of the five-bar family draws its flat lengths (3 and 7 in the box)
    from loopmodes.special.sweep_curves import sweep_curves

    path = Path(__file__).resolve().parent.parent / "docs" / "examples" / "five-bar-family.toml"
    functions, note = sweep_curves(load_family(path), "m", None)
    assert "drawn" in note and functions
    grid = [2 + k * 0.01 for k in range(601)]
    crossings = sorted(
        round((a + b) / 2, 1)
        for f in functions
        for a, b in itertools.pairwise(grid)
        if f(a, 0.0) == 0 or f(a, 0.0) * f(b, 0.0) < 0
    )
    assert crossings == [3.0, 7.0]


def test_generic_rrrrs_over_a_link_loses_a_circuit_where_it_stops_being_regular():
    # the generic RRRRS of the presets with its second link a2 = x free: the eliminant of
    # its configurations that are not regular has one root in [1, 2], x = 1.7644 (degree
    # 64, not analysed at its own value); the RRRRS family's own route (its quartic,
    # independent of the general core) counts 2 circuits just before it and 1 just after
    from loopmodes.analysis.analyze import analyze

    path = Path(__file__).resolve().parent.parent / "benchmarks" / "families" / "rrrrs-link.toml"
    found = family_special_values(path, deadline=Deadline.after(280))
    assert found.argument == "regular" and not found.certified
    [value] = found.special
    assert value.member.decimal == pytest.approx(1.764383363, abs=1e-8)
    assert value.member.route == "not analysed"
    assert [i.member.circuits for i in found.intervals] == [(2,), (1,)]
    family = load_family(path)
    for x, circuits in ((1.76, 2), (1.77, 1)):
        member = family.mechanism.with_parameters(x=x)
        [mode] = analyze(member, deadline=Deadline.after(120)).modes.modes
        assert mode.circuits == circuits


def test_spherical_five_bar_in_degrees_lists_its_flat_twists():
    # twists 30, 70, 50, 80 deg and b free: flat (all axes in one plane) where
    # b = |+-30 +-70 +-50 +-80| mod 360, i.e. 70 and 90 in [40, 120]; b = 90 is rational in
    # u = tan(b/2) and analysed (a singular configuration), 70 is of degree 6 and listed
    # without being analysed, as are the conjugate families' values
    path = Path(__file__).resolve().parent.parent / "benchmarks" / "families"
    found = family_special_values(path / "spherical-5r-degrees-twist.toml",
                                  deadline=Deadline.after(280))  # fmt: skip
    flat = {abs(a + b + c + d) % 360 for a, b, c, d in itertools.product(
        (30, -30), (70, -70), (50, -50), (80, -80))}  # fmt: skip
    flat = {min(x, 360 - x) for x in flat if 40 <= min(x, 360 - x) <= 120}
    assert flat == {70, 90}
    listed = {round(v.member.decimal, 6): v.member for v in found.special}
    assert flat <= set(listed)
    assert listed[90].route != "not analysed" and listed[90].singular
    assert listed[70].route == "not analysed"
    for interval in found.intervals:
        assert interval.member.dofs == (2,) and not interval.member.singular
