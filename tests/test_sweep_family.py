"""Family files: members, exact values, seeded samples, and every way a file can be bad."""

import math
import time

import numpy as np
import pytest
import sympy as sp

from loopmodes.errors import InputError
from loopmodes.model.expressions import parse_value
from loopmodes.model.mechfile import load, preset_text
from loopmodes.sweep.family import load_family, parse_family


def perpendicular_family(parameters: str, family: str = "", unit: str = "rad") -> str:
    """The rrrrs-perpendicular preset with twist 3 given by the parameter alpha3."""
    text = preset_text("rrrrs-perpendicular")
    head, *rows = text.split("[[joints]]")
    rows[2] = rows[2].replace('alpha = "pi/2"', 'alpha = "alpha3"')
    if unit == "deg":
        head = head.replace('angle_unit = "rad"', 'angle_unit = "deg"')
        rows = [r.replace('"-pi/2"', "-90").replace('"pi/2"', "90") for r in rows]
    head = head.replace("[parameters]\nr = 1\n", f"[parameters]\n{parameters}\n")
    return head + "[[joints]]".join(["", *rows]) + ("\n" + family if family else "")


TWIST = 'r = 1\nalpha3 = { from = "pi/2 - 1/10", to = "pi/2 + 1/10", count = 5 }'


def test_product_in_file_order_with_exact_range_values():
    family = parse_family(perpendicular_family(TWIST + "\nq = { values = [1, 2] }").replace(
        'center = ["r", 0, 0]', 'center = ["r*q", 0, 0]'))  # fmt: skip
    assert family.parameters == ("alpha3", "q")
    assert family.size == 10
    members = list(family.members())
    assert [m.index for m in members] == list(range(10))
    # the last axis varies fastest
    assert [dict(m.values)["q"] for m in members[:4]] == ["1", "2", "1", "2"]
    middle = dict(members[4].values)["alpha3"]
    assert parse_value(middle, {}) == sp.pi / 2  # exact, not a float near it
    ends = [parse_value(dict(m.values)["alpha3"], {}) for m in (members[0], members[-1])]
    assert ends == [sp.pi / 2 - sp.Rational(1, 10), sp.pi / 2 + sp.Rational(1, 10)]
    assert members[4].floats == pytest.approx((math.pi / 2, 1.0))


def test_a_million_member_range_is_made_as_members_are_asked_for():
    """A range of 10^6 values was made whole when the file was read (55 s before the first
    line of a sweep); its values now come one at a time, the same exact values."""
    start = time.monotonic()
    axis = 'r = 1\nalpha3 = { from = "pi/2 - 1/10", to = "pi/2 + 1/10", count = 1000001 }'
    family = parse_family(perpendicular_family(axis))
    [member] = family.members([123456])
    assert family.size == 1000001 and family.fingerprint
    assert time.monotonic() - start < 20
    exact = sp.pi / 2 - sp.Rational(1, 10) + sp.Rational(1, 5) * sp.Rational(123456, 1000000)
    assert parse_value(dict(member.values)["alpha3"], {}) == exact
    assert member.floats == pytest.approx((math.pi / 2 - 0.1 + 0.2 * 0.123456,))
    other = parse_family(perpendicular_family(axis.replace("1000001", "1000000")))
    assert other.fingerprint != family.fingerprint


def test_step_range_and_list():
    family = parse_family(
        perpendicular_family('r = { from = 0.5, to = 1.5, step = "1/4" }\nalpha3 = "pi/2"')
    )
    values = [parse_value(dict(m.values)["r"], {}) for m in family.members()]
    assert values == [sp.Rational(k, 4) for k in (2, 3, 4, 5, 6)]


def test_members_are_the_mechanisms_they_say():
    family = parse_family(
        'name = "scaled"\nbase = "rrrrs-perpendicular"\n[parameters]\nr = { values = [2, "3/2"] }'
    )
    base = load("rrrrs-perpendicular").dh
    for member, scale in zip(family.members(), (2.0, 1.5), strict=True):
        dh = family.mechanism_of(member).dh
        np.testing.assert_allclose(dh.a, scale * base.a)
        np.testing.assert_allclose(dh.center, scale * base.center)


def test_seeded_samples_repeat_and_respect_their_law():
    text = perpendicular_family(
        'r = { uniform = [0.5, 2], digits = 4 }\nalpha3 = { values = ["pi/3", "pi/2"] }',
        family="[family]\nsamples = 40\nseed = 7",
    )
    first = [m.values for m in parse_family(text).members()]
    again = [m.values for m in parse_family(text).members()]
    other = [m.values for m in parse_family(text.replace("seed = 7", "seed = 8")).members()]
    assert first == again
    assert first != other
    assert len(first) == 40
    r = np.array([float(dict(v)["r"]) for v in first])
    assert np.all((r >= 0.5) & (r <= 2))
    assert all(len(dict(v)["r"].replace(".", "").lstrip("0")) <= 4 for v in first)
    assert {dict(v)["alpha3"] for v in first} == {"pi/3", "pi/2"}


def test_fingerprint_ignores_layout_and_follows_the_members():
    text = perpendicular_family(TWIST)
    same = "# a comment\n" + text.replace("count = 5", "count =   5")
    other = text.replace("count = 5", "count = 7")
    assert parse_family(text).fingerprint == parse_family(same).fingerprint
    assert parse_family(text).fingerprint != parse_family(other).fingerprint


def test_twists_are_shown_in_degrees():
    rad = parse_family(perpendicular_family(TWIST))
    assert dict(rad.angle_parameters) == {"alpha3": pytest.approx(180 / math.pi)}
    deg = parse_family(perpendicular_family("r = 1\nalpha3 = { values = [85, 90] }", unit="deg"))
    assert dict(deg.angle_parameters) == {"alpha3": 1.0}
    assert deg.mechanism_of(deg.member(1)).exact_joints()[2].alpha == sp.pi / 2
    scale = parse_family(perpendicular_family('r = { values = [1, 2] }\nalpha3 = "pi/2"'))
    assert scale.angle_parameters == ()


def test_file_and_relative_base(tmp_path):
    (tmp_path / "base.toml").write_text(preset_text("rrrrs-perpendicular"))
    path = tmp_path / "f.toml"
    path.write_text('name = "f"\nbase = "base.toml"\n[parameters]\nr = { values = [1, 2] }\n')
    assert load_family(path).size == 2
    with pytest.raises(InputError, match="no such family file"):
        load_family(tmp_path / "missing.toml")


BAD = [
    ('r = 1\nalpha3 = "pi/2"', "", "parameters: a family needs at least one varied"),
    ("r = { values = [] }\nalpha3 = 1", "", r"parameters\.r\.values: the list is empty"),
    ("r = 1\nalpha3 = { from = 0, to = 1, count = 0 }", "", r"alpha3\.count: count = 0"),
    ("r = 1\nalpha3 = { from = 0, to = 1, count = -3 }", "", r"alpha3\.count: expected a count"),
    ("r = 1\nalpha3 = { from = 0, to = 1, count = 2.5 }", "", "expected a whole number"),
    ("r = 1\nalpha3 = { from = 0, to = 1 }", "", "exactly one of count and step"),
    ("r = 1\nalpha3 = { from = 0, to = 1, step = -1 }", "", r"alpha3\.step: expected a step"),
    ("r = 1\nalpha3 = { form = 0, to = 1, count = 2 }", "", "unknown key 'form'.*'from'"),
    ("r = 1\nalpha3 = { values = [1], count = 2 }", "", "'count' does not go with 'values'"),
    ("r = 1\nalpha3 = { uniform = [0, 1] }", "", "needs \\[family\\] samples"),
    ("r = 1\nalpha3 = { uniform = [1, 0] }", "[family]\nsamples = 2", "expected low < high"),
    ("r = 1\nalpha3 = { values = [1] }", "[family]\nsamples = -2", r"family\.samples"),
    ("r = 1\nalpha3 = { values = [1] }", "[family]\nsaples = 2", "unknown key 'saples'"),
    ('r = 1\nalpha3 = { values = ["pi/"] }', "", r"values\[1\]: syntax error"),
    ('r = { values = [1, 2] }\nh = "2*r"\nalpha3 = 1', "", r"parameters\.h: depends on"),
    ("r = 1\nalpha3 = 1\nq = { values = [1, 2] }", "", "'q' is varied but no joint"),
]


@pytest.mark.parametrize(("parameters", "family", "match"), BAD)
def test_bad_family_names_file_and_field(parameters, family, match):
    with pytest.raises(InputError, match=match) as info:
        parse_family(perpendicular_family(parameters, family), source="fam.toml")
    assert str(info.value).startswith("fam.toml")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ('name = "f"\nbase = "rrrrs-perpendicular"\n[parameters]\nrr = { values = [1] }',
         r"parameters\.rr: unknown parameter 'rr'.*did you mean 'r'"),
        ('name = "f"\nbase = "rrrrs-perpendiculr"\n[parameters]\nr = { values = [1] }',
         "base: .*did you mean 'rrrrs-perpendicular'"),
        ('name = "f"\nbase = "rrrrs-perpendicular"\nangle_unit = "deg"\n[parameters]\n'
         "r = { values = [1] }", "angle_unit: a family with 'base' takes only"),
        ('name = "f"\nbase = "rrrrs-perpendicular"\n[parameters]\nr = { values = [0, 1] }\n'
         "[family]\nsamples = 1000000000", "at most"),
        ('name = "f\nbase = 1', "not valid TOML"),
    ],
)  # fmt: skip
def test_bad_base_family(text, match):
    with pytest.raises(InputError, match=match):
        parse_family(text, source="fam.toml")
