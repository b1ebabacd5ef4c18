"""msolve: the safe input form, output parsing, real solutions over Q and Q(w).

Expected values are closed forms worked out by hand in each test; the output texts are
msolve 0.10.1's own formats (copied from its runs), so the parser is tested on what the
program writes.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from loopmodes.algebra.msolve import (
    MsolveNotFound,
    MsolveSystem,
    dimension_mod_p,
    find_msolve,
    largest_independent_set,
    msolve_input,
    parse_msolve_output,
    ring_real_solutions,
    solve_system,
)
from loopmodes.algebra.ring import Ring
from loopmodes.algebra.terms import polynomial_terms, terms_text


@pytest.fixture(scope="module")
def msolve():
    try:
        return find_msolve()
    except MsolveNotFound as exc:
        pytest.skip(f"msolve is not installed: {exc}")


def test_terms_never_write_a_division():
    # Singular reads 7*c4^2/2 as 7*c4^(2/2); msolve reads 1/3*x^2 as 1/3*x: the text
    # written from exact terms has integer coefficients first and no '/'.
    terms = polynomial_terms("7*c4^2/2-1/3*c4+1", ["c4"])
    assert terms == {(2,): Fraction(7, 2), (1,): Fraction(-1, 3), (0,): Fraction(1)}
    assert terms_text(terms, ["c4"]) == "21*c4^2-2*c4+6"


def test_input_is_the_safe_form():
    system = MsolveSystem(("x", "y"), ({(2, 0): Fraction(1, 3), (0, 1): Fraction(-1)},))
    text = msolve_input(system)
    assert text == "x,y\n0\n1*x^2-3*y\n"


def test_parse_inconsistent_and_positive_dimensional():
    assert parse_msolve_output("[-1]:\n", ["x"]).status == "inconsistent"
    assert parse_msolve_output("[1, 2, -1, []]:\n", ["x", "y"]).status == "positive-dimensional"
    assert parse_msolve_output("[0, [1,\n[]\n]]:\n", ["x"]).status == "no real points"


def test_parse_boxes_and_reorder_by_the_parametrisation():
    # -P 1 output with msolve's variable order (y, x): the boxes follow it and must be
    # put back in input order (x, y).
    text = (
        "[0, [0, \n2, \n2, \n['y', 'x'],\n[0, 1],\n[1,\n[[2, [-1, 0, 1]],\n[1, [0, 2]],\n"
        "[\n[[1, [0, 0]],\n1]\n]]]],[1,\n"
        "[[[-1, -1], [3 / 2^1, 3 / 2^1]], [[1, 1], [3 / 2, 3 / 2]]]\n]]:"
    )
    answer = parse_msolve_output(text, ["x", "y"])
    assert answer.status == "real points"
    assert answer.parametrization.order == ("y", "x")
    assert answer.parametrization.distinct == 2
    assert np.allclose(answer.midpoints(), [[1.5, -1.0], [1.5, 1.0]])


def test_real_solutions_of_a_circle_and_a_hyperbola(msolve):
    # x^2 + y^2 = 4, x y = 1: x^2 = 2 +- sqrt(3), four real points.
    ring = Ring(variables=("x", "y"))
    solutions = ring_real_solutions(("x^2+y^2-4", "x*y-1"), ring, timeout=30, parametrize=True)
    assert solutions.status == "real points" and solutions.complex_count == 4
    x = np.sort(solutions.points[:, 0])
    expected = np.sort([s * np.sqrt(2 + t * np.sqrt(3)) for s in (1, -1) for t in (1, -1)])
    assert np.allclose(x, expected, atol=1e-14)
    assert np.allclose(solutions.points[:, 0] * solutions.points[:, 1], 1, atol=1e-14)


def test_number_field_keeps_the_rings_embedding(msolve):
    # Over Q(w), w = sqrt(2): x^2 = w has the real roots +-2^(1/4); with w = -sqrt(2)
    # (the other embedding) it has none.
    ring = Ring(variables=("x",), minpoly="w^2-2", parameter_value=2**0.5)
    solutions = ring_real_solutions(("x^2-w",), ring, timeout=30)
    assert np.allclose(np.sort(solutions.points[:, 0]), [-(2**0.25), 2**0.25], atol=1e-14)
    other = Ring(variables=("x",), minpoly="w^2-2", parameter_value=-(2**0.5))
    assert ring_real_solutions(("x^2-w",), other, timeout=30).status == "no real points"


def test_fixed_variables_and_no_complex_solution(msolve):
    ring = Ring(variables=("x", "y"))
    fixed = ring_real_solutions(("x^2+y^2-1",), ring, timeout=30, fixed={"x": Fraction(3, 5)})
    assert np.allclose(np.sort(fixed.points[:, 1]), [-0.8, 0.8], atol=1e-14)
    none = solve_system(
        MsolveSystem(("x",), (polynomial_terms("x-1", ["x"]), polynomial_terms("x-2", ["x"]))),
        timeout=30,
    )
    assert none.status == "inconsistent"


def test_dimension_from_the_leading_ideal(msolve):
    # x y z = 0 in 3-space: dimension 2 (three planes); the twisted cubic: 1.
    planes = MsolveSystem(("x", "y", "z"), (polynomial_terms("x*y*z", ["x", "y", "z"]),))
    assert dimension_mod_p(planes, timeout=30) == 2
    names = ["x", "y", "z"]
    cubic = MsolveSystem(
        tuple(names), tuple(polynomial_terms(g, names) for g in ("y-x^2", "z-x^3"))
    )
    assert dimension_mod_p(cubic, timeout=30) == 1
    assert largest_independent_set([frozenset({"x"}), frozenset({"y"})], ["x", "y", "z"]) == ("z",)


def test_huge_coefficients_modulo_a_prime(msolve):
    # A line with 60-digit coefficients has dimension 1 in the plane; msolve misreads such
    # integers modulo p unless they are reduced before writing (measured: unit ideal).
    big = 10**60 + 7
    names = ["x", "y"]
    line = MsolveSystem(tuple(names), (polynomial_terms(f"{big}*x-{3 * big + 1}*y+5", names),))
    assert dimension_mod_p(line, timeout=30) == 1


def _dense_quadrics(n: int, seed: int) -> tuple[tuple[str, ...], Ring]:
    """n random dense quadrics in n variables (2^n complex solutions: msolve needs
    seconds for n = 8)."""
    rng = np.random.default_rng(seed)
    names = [f"x{i}" for i in range(n)]
    generators = []
    for _ in range(n):
        terms = [f"{rng.integers(1, 10)}*{names[i]}*{names[j]}"
                 for i in range(n) for j in range(i, n)]  # fmt: skip
        terms += [f"{rng.integers(1, 10)}*{x}" for x in names] + ["-7"]
        generators.append("+".join(terms))
    return tuple(generators), Ring(variables=tuple(names))


def test_a_processor_allowance_stops_msolve_and_counts_its_time(msolve):
    from loopmodes.algebra.msolve import MsolveTimeout
    from loopmodes.limits import Deadline, ProcessorAllowance

    generators, ring = _dense_quadrics(8, seed=1)
    allowance = ProcessorAllowance(0.3, Deadline.after(120))
    with pytest.raises(MsolveTimeout):
        ring_real_solutions(generators, ring, timeout=120, allowance=allowance)
    assert allowance.spent() >= 0.3  # msolve's own processor time was counted
    assert allowance.expired() and allowance.left() == 0.0
    enough = ProcessorAllowance(60, Deadline.after(120))
    circle_hyperbola = ring_real_solutions(("x^2+y^2-4", "x*y-1"), Ring(variables=("x", "y")),
                                           timeout=120, allowance=enough)  # fmt: skip
    assert len(circle_hyperbola.points) == 4  # x^2 = 2 +- sqrt(3), as in the test above
    assert 0.0 < enough.spent() < 60
