"""Sweeps whose answers are known by construction, run through the whole sweep.

- Scaling: in rrrrs-perpendicular every length and the centre of S are multiples of r,
  so for r > 0 the loop equations of r and of 1 differ by the factor r: every member has
  the configuration set of r = 1, hence its signature, the one derived by hand in
  test_modes.py (modes A-E: DOF 2, 1, 1, 1, 1; five transitions); the hand modes and
  transitions are checked here to close the loop of every member (own D-H product).
- Twist: the paper's 2-DOF mode needs alpha_3 = pi/2 exactly (joint axes 3 and 4
  perpendicular); a twist family crossing pi/2 is kinematotropic at pi/2 only. The
  members next to pi/2 are counted here without the code under test (see
  `one_curve_signature`).
"""

import math

import numpy as np
import pyarrow.parquet as pq
import pytest
import sympy as sp
from test_algebra_singular import TABLES
from test_modes import EXPECTED, TRANSITIONS, signature_by_hand
from test_sweep_family import perpendicular_family

from loopmodes.sweep.engines import ProcessEngine
from loopmodes.sweep.family import parse_family
from loopmodes.sweep.runner import run_sweep

from independent import chain_frames, newton_multistart, qme_curve_components

PI = np.pi
PERPENDICULAR = "rrrrs-perpendicular"


def sweep(text, folder, workers=2):
    family = parse_family(text, source="family.toml")
    outcome = run_sweep(family, folder, engine=ProcessEngine(workers), timeout=120)
    assert outcome.complete
    return family, outcome.table


def closure(rows, theta, r: float = 1.0) -> float:
    """|O_4 - S| by explicit 4x4 products, S = (r, 0, 0) as in Table 1."""
    return float(np.linalg.norm(chain_frames(rows, theta)[-1][:3, 3] - (r, 0.0, 0.0)))


def test_scaling_family_has_one_signature(tmp_path, rng):
    text = (
        'name = "perpendicular-scaled"\nbase = "rrrrs-perpendicular"\n'
        '[parameters]\nr = { values = ["1/3", 1, "sqrt(2)", 4] }\n'
    )
    _, table = sweep(text, tmp_path / "out")
    for r in (1 / 3, 1.0, math.sqrt(2), 4.0):  # the hand answer holds for every member
        rows = [(alpha, r * a, r * d) for alpha, a, d in TABLES[PERPENDICULAR]]
        for _, _, param in EXPECTED[PERPENDICULAR]:
            for u, v in rng.uniform(-PI, PI, size=(5, 2)):
                assert closure(rows, param(u, v), r) < 1e-12 * r
        assert max(closure(rows, t, r) for t in TRANSITIONS[PERPENDICULAR]) < 1e-12 * r
    expected = signature_by_hand(PERPENDICULAR)
    assert expected == "modes 2,1,1,1,1; transitions 5"
    assert table["signature"].to_pylist() == [expected] * 4
    assert table["kinematotropic"].to_pylist() == [True] * 4  # DOF 2 beside DOF 1
    assert table["route"].to_pylist() == ["exact"] * 4
    assert table["r"].to_pylist() == pytest.approx([1 / 3, 1, math.sqrt(2), 4])
    assert table["member"].to_pylist() == [0, 1, 2, 3]
    again = pq.read_table(tmp_path / "out" / "results.parquet")
    assert again.drop_columns(["seconds"]).equals(table.drop_columns(["seconds"]))


def one_curve_signature(tan_half, singular, rng) -> str:
    """The signature of Table 1 with alpha_3 = 2 atan(tan_half) != pi/2, without the code
    under test.

    By hand: a_3 a_4 sin(alpha_3) != 0, so on the loop (theta1, theta2) fix theta4
    (a_4 q_3 s_4 = K1, a_3 a_4 c_4 = K2, see `independent.rrrrs_qme_polynomial`), and
    theta3 too unless the sub-chain beyond joint 2 folds onto the axis of joint 3
    (w_x = a_3 + a_4 c_4 = 0 and w_y = p_3 a_4 s_4 - q_3 d_4 = 0): with a_3 = 1/sqrt2,
    a_4 = -1, d_4 = 0 that needs c_4 = 1/sqrt2 and p_3 s_4 = 0, so p_3 = 0, alpha_3 = pi/2.
    theta1 and theta4 are never free (S is off the axis of joint 1; a_4 != 0). So every
    component of the configuration set with real points maps one to one onto a component
    of the QME curve f(u, T) = 0. Computed here: f has its full
    bidegree (the lines theta1 = pi, theta2 = pi are not components), Singular's
    absFactorize finds one absolute factor (one complex component: one mode, so no
    transitions and no fibre u = const), and Gauss-Newton from random starts finds real
    configurations on it.
    """
    h = sp.sqrt(2) / 2
    t = sp.Rational(tan_half)
    p3, q3 = (1 - t**2) / (1 + t**2), 2 * t / (1 + t**2)
    rows = [(0, -1, h, 0), (0, 1, 0, -h), (p3, q3, h, h), (0, 1, -1, 0)]
    assert qme_curve_components(rows, (1, 0, 0), singular) == 1
    float_rows = [(-PI / 2, 1 / math.sqrt(2), 0.0), (PI / 2, 0.0, -1 / math.sqrt(2)),
                  (2 * math.atan(float(t)), 1 / math.sqrt(2), 1 / math.sqrt(2)),
                  (PI / 2, -1.0, 0.0)]  # fmt: skip
    found = [newton_multistart(float_rows, np.array([1.0, 0, 0]), theta1, 60, rng)
             for theta1 in (-2.5, -1.0, 0.5, 2.0)]  # fmt: skip
    assert sum(len(x) for x in found) > 0  # the one component has real points
    return "modes 1; transitions 0"


def test_twist_family_is_kinematotropic_only_at_pi_over_2(tmp_path, singular, rng):
    """Twists 2 atan(19/20), pi/2, 2 atan(20/19) (pi/2 -+ 0.051, rational cosines, so the
    members next to pi/2 can be counted exactly here)."""
    values = '["2*atan(19/20)", "pi/2", "2*atan(20/19)"]'
    _, table = sweep(perpendicular_family(f"r = 1\nalpha3 = {{ values = {values} }}"),
                     tmp_path / "out")  # fmt: skip
    expected = [
        one_curve_signature("19/20", singular, rng),
        signature_by_hand(PERPENDICULAR),
        one_curve_signature("20/19", singular, rng),
    ]
    assert table["signature"].to_pylist() == expected
    assert table["kinematotropic"].to_pylist() == [False, True, False]
    # the 2-DOF family theta1 = theta4 = pi/4 closes at pi/2 only (own D-H product)
    for twist, closes in ((2 * math.atan(19 / 20), False), (PI / 2, True),
                          (2 * math.atan(20 / 19), False)):  # fmt: skip
        rows = [TABLES[PERPENDICULAR][0], TABLES[PERPENDICULAR][1],
                (twist, *TABLES[PERPENDICULAR][2][1:]), TABLES[PERPENDICULAR][3]]  # fmt: skip
        gaps = [closure(rows, (PI / 4, u, v, PI / 4)) for u, v in rng.uniform(-PI, PI, (4, 2))]
        assert (max(gaps) < 1e-12) == closes


def test_a_finished_sweep_run_again_computes_nothing(tmp_path):
    text = 'name = "s"\nbase = "rrrrs-perpendicular"\n[parameters]\nr = { values = [1, 2] }\n'
    family = parse_family(text)
    first = run_sweep(family, tmp_path, engine=ProcessEngine(1), timeout=120)
    again = run_sweep(family, tmp_path, engine=ProcessEngine(1), timeout=120)
    assert (first.computed, first.skipped) == (2, 0)
    assert (again.computed, again.skipped) == (0, 2)
    assert again.table.drop_columns(["seconds"]).equals(first.table.drop_columns(["seconds"]))


FOUR_BAR = """
name = "four-bar"
[parameters]
b = { values = [1, 2, 3] }
[[joints]]
alpha = 0
a = 2
d = 0
[[joints]]
alpha = 0
a = 1
d = 0
[[joints]]
alpha = 0
a = "b"
d = 0
[[joints]]
alpha = 0
a = 1
d = 0
[closure]
type = "rigid"
"""


def test_general_loop_family_finds_the_parallelogram(tmp_path):
    """Planar four-bars a = (2, 1, b, 1) with a rigid closure (the general core): at b = 2
    opposite links are equal, the parallelogram, with 2 modes meeting in 2 configurations
    (parallelogram and anti-parallelogram, e.g. Kong 2017); b = 1 and b = 3 are generic
    four-bars (each link shorter than the sum of the others): one mode."""
    _, table = sweep(FOUR_BAR, tmp_path / "four-bar")
    rows = table.to_pylist()
    by_b = {float(r["b"]): r["signature"] for r in rows}
    assert by_b == {
        1.0: "modes 1; circuits 1; transitions 0",  # non-Grashof (1 + 2 > 1 + 1)
        2.0: "modes 1,1; circuits 1,1; transitions 2",
        3.0: "modes 1; circuits 1; transitions 0",  # non-Grashof (1 + 3 > 2 + 1)
    }
    assert all(r["status"] == "ok" and r["route"] == "exact" for r in rows)


GRASHOF = """
name = "grashof"
[parameters]
b = { values = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13] }
[[joints]]
alpha = 0
a = 2
d = 0
[[joints]]
alpha = 0
a = "b"
d = 0
[[joints]]
alpha = 0
a = 4
d = 0
[[joints]]
alpha = 0
a = 6
d = 0
[closure]
type = "rigid"
"""


def grashof_class(lengths) -> str:
    """The textbook signature of a planar four-bar (Grashof's theorem): longest link >=
    the sum of the others: flat (= : one rigid configuration) or not assemblable (>);
    s + l < p + q: Grashof, 2 circuits; > : non-Grashof, 1 circuit; = : a change point,
    1 circuit crossing itself once at its flat configuration."""
    s, p, q, l_ = sorted(lengths)
    if l_ > s + p + q:
        return "cannot be assembled"
    if l_ == s + p + q:
        return "modes none; isolated 1; transitions 0"
    if s + l_ < p + q:
        return "modes 1; circuits 2; transitions 0"
    if s + l_ > p + q:
        return "modes 1; circuits 1; transitions 0"
    return "modes 1; circuits 1; transitions 0; singular 1"


def test_four_bar_family_changes_signature_at_the_grashof_boundaries(tmp_path):
    """Four-bars (2, b, 4, 6) for b = 1 ... 13: non-Grashof, a change point at b = 4,
    Grashof for 4 < b < 8, a change point at b = 8, non-Grashof again, flat at b = 12,
    and not assemblable at b = 13 (a class of its own, not a failure)."""
    _, table = sweep(GRASHOF, tmp_path / "grashof")
    rows = table.to_pylist()
    by_b = {int(float(r["b"])): r["signature"] for r in rows}
    assert by_b == {b: grashof_class((2, b, 4, 6)) for b in range(1, 14)}
    assert all(r["status"] == "ok" for r in rows)
