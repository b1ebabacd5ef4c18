"""Sweeps whose answers are known by construction, run through the whole sweep.

- Scaling: in rrrrs-perpendicular every length and the centre of S are multiples of r,
  so for r > 0 the loop equations of r and of 1 differ by the factor r: every member has
  the configuration set of r = 1, hence its signature, found independently by the full
  mode analysis (`find_modes`) of r = 1.
- Twist: the paper's 2-DOF mode needs alpha_3 = pi/2 exactly (joint axes 3 and 4
  perpendicular); a twist family crossing pi/2 is kinematotropic at pi/2 only, and each
  member's signature is the full analysis's.
"""

import math

import pyarrow.parquet as pq
import pytest
from test_sweep_family import perpendicular_family

import loopmodes
from loopmodes.analysis.modes import find_modes
from loopmodes.sweep.engines import ProcessEngine
from loopmodes.sweep.family import parse_family
from loopmodes.sweep.runner import run_sweep


def full_signature(mechanism) -> str:
    """The signature text built from the full analysis (same wording as the sweep's)."""
    analysis = find_modes(mechanism)
    dofs = ",".join(str(d) for d in sorted((m.dof for m in analysis.modes), reverse=True))
    return f"modes {dofs}; transitions {len(analysis.transitions)}"


def sweep(text, folder, workers=2):
    family = parse_family(text, source="family.toml")
    outcome = run_sweep(family, folder, engine=ProcessEngine(workers), timeout=120)
    assert outcome.complete
    return family, outcome.table


def test_scaling_family_has_one_signature(tmp_path):
    text = (
        'name = "perpendicular-scaled"\nbase = "rrrrs-perpendicular"\n'
        '[parameters]\nr = { values = ["1/3", 1, "sqrt(2)", 4] }\n'
    )
    _, table = sweep(text, tmp_path / "out")
    reference = full_signature(loopmodes.load("rrrrs-perpendicular", r=1))
    assert reference == "modes 2,1,1,1,1; transitions 5"  # the last session's finding
    assert table["signature"].to_pylist() == [reference] * 4
    assert table["kinematotropic"].to_pylist() == [True] * 4
    assert table["route"].to_pylist() == ["exact"] * 4
    assert table["r"].to_pylist() == pytest.approx([1 / 3, 1, math.sqrt(2), 4])
    assert table["member"].to_pylist() == [0, 1, 2, 3]
    again = pq.read_table(tmp_path / "out" / "results.parquet")
    assert again.drop_columns(["seconds"]).equals(table.drop_columns(["seconds"]))


def test_twist_family_is_kinematotropic_only_at_pi_over_2(tmp_path):
    text = perpendicular_family(
        'r = 1\nalpha3 = { from = "pi/2 - 1/20", to = "pi/2 + 1/20", count = 3 }'
    )
    family, table = sweep(text, tmp_path / "out")
    expected = [full_signature(family.mechanism_of(m)) for m in family.members()]
    assert table["signature"].to_pylist() == expected
    assert table["kinematotropic"].to_pylist() == [False, True, False]
    assert expected[1].startswith("modes 2,")  # the 2-DOF mode at pi/2 ...
    assert "modes 2" not in expected[0] + expected[2]  # ... is lost next to it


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
