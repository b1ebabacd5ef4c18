"""The value-expression parser: exact values, ``^`` exactly as ``**``, bounded work.

The reference for precedence and exact values is Python itself: its own parser (``ast``)
reads the ``**`` spelling and `fractions.Fraction` evaluates it, independently of
loopmodes' parser.
"""

import ast
import math
import random
import re
from fractions import Fraction

import pytest
import sympy as sp

from loopmodes.errors import InputError
from loopmodes.limits import Deadline, run_limited
from loopmodes.model.expressions import (
    MAX_DEPTH,
    MAX_DIGITS,
    MAX_EXPONENT,
    MAX_LENGTH,
    MAX_MAGNITUDE,
    MIN_MAGNITUDE,
    check_finite_real,
    parse_value,
    substitute,
)

R = sp.Symbol("r", real=True)
S = sp.Symbol("s", real=True)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("r/sqrt(2)", R / sp.sqrt(2)),
        ("-pi/2", -sp.pi / 2),
        ("2^3", sp.Integer(8)),
        ("2**-1", sp.Rational(1, 2)),
        ("0.1", sp.Rational(1, 10)),
        ("0.10000000000000000001", sp.Rational(10**19 + 1, 10**20)),
        ("acos(3/5)", sp.acos(sp.Rational(3, 5))),
        ("  r*(1+r) ", R * (1 + R)),
        (
            "1_000 + .5 + 5. + 1E-3",
            sp.Rational(1000) + sp.Rational(1, 2) + 5 + sp.Rational(1, 1000),
        ),
        ("sqrt(r^2)", sp.Abs(R)),
        ("2^0.5", sp.sqrt(2)),
        ("-(8^(1/3))", sp.Integer(-2)),
        ("0^0", sp.Integer(1)),
        ("0^0.5", sp.Integer(0)),
        ("(-1)^1000", sp.Integer(1)),
        ("1/3^100", sp.Rational(1, 3**100)),
        ("10^120/10^110", sp.Integer(10**10)),
        ("tan(pi/4) + asin(1) - acos(0)", sp.Integer(1)),
        ("atan(1)*4", sp.pi),
        ("sin(pi/6)^2 + cos(pi/6)^2", sp.Integer(1)),
    ],
)
def test_parse_exact(text, expected):
    assert sp.simplify(parse_value(text, {"r": R}) - expected) == 0


def test_numbers_are_exact_rationals():
    assert parse_value(0.7071, {}) == sp.Rational(7071, 10000)
    assert parse_value(3, {}) == 3
    assert parse_value(-0.0, {}) == 0


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("rr/2", r"undefined name 'rr'.*did you mean 'r'"),
        ("r/", "syntax error.*column 3.*end of the expression"),
        ("exp(1)", "unknown function 'exp'"),
        ("__import__('os')", "unknown function '__import__'"),
        ("r.real", "unsupported syntax.*column 2.*'\\.'"),
        ("1/0", "division by zero; expected a nonzero divisor"),
        ("1/(1-1)", "division by zero"),
        ("sqrt(-1)", "not real; expected an argument >= 0"),
        ("", "empty expression"),
        ("   ", "empty expression"),
        ("2r", "directly followed by 'r'.*2\\*r"),
        ("1j", "directly followed by 'j'"),
        ("0x10", "directly followed by 'x'"),
        ("1.2.3", "directly followed by '.'"),
        ("1,2", "syntax error.*','"),
        ("sqrt(1, 2)", r"sqrt\(\) takes one argument"),
        ("sqrt", "'sqrt' is a function: expected sqrt\\(x\\)"),
        ("(1+2", "expected '\\)' to close the '\\(' at column 1"),
        ("2 3", "expected an operator"),
        ("2^^3", "syntax error"),
        ("2^r", "exponent depends on r; expected a number"),
        ("2^sqrt(2)", "not a rational number; expected a rational exponent"),
        ("−1", "U\\+2212"),
        ("r²", "undefined name 'r²'"),
        ("１", "U\\+FF11"),
        ("acos(2)", r"acos\(2\) is not real; expected an argument in \[-1, 1\]"),
        ("asin(-1.5)", r"asin\(-3/2\) is not real"),
        ("tan(pi/2)", "tan is infinite"),
        ("tan(3*pi/2)", "tan is infinite"),
        ("0^-1", "0 raised to a negative power"),
        ("0^-0.5", "0 raised to a negative power"),
        ("(-8)^(1/3)", "negative number \\(-8\\).*not real.*-\\(8\\^\\(1/3\\)\\)"),
        ("(-2)^0.5", "not real"),
        ("1/(cos(2*pi/7)+cos(4*pi/7)+cos(6*pi/7)+1/2)", "cannot decide whether a divisor is zero"),
        ("1e13", "too large; expected a magnitude of at most 1e\\+12"),
        ("1e-101", "too small; expected 0 or a magnitude of at least 1e-100"),
        ("10^13", "too large"),
        ("sin(1e13)", "argument 10000000000000 of sin is too large"),
        ("pi^1000", "intermediate value.*too large"),
        ("2^1001", "exponent 1001 is too large; expected .* at most 1000"),
        ("1" * (MAX_DIGITS + 1), "out of range; expected exact numbers of at most 120 digits"),
    ],
)
def test_parse_errors(text, match):
    with pytest.raises(InputError, match=match):
        parse_value(text, {"r": R})


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_numbers_rejected(value):
    with pytest.raises(InputError, match="finite"):
        parse_value(value, {})


@pytest.mark.parametrize("value", [1e308, -1.7976931348623157e308, 5e-324, 1e13, 10**13, 10**400])
def test_numbers_out_of_range_rejected(value):
    with pytest.raises(InputError, match="out of range|too large|too small"):
        parse_value(value, {})


def test_booleans_rejected():
    with pytest.raises(InputError, match="expected a number"):
        parse_value(True, {})


# ----- ^ is ** ------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "names", "expected"),
    [  # the four examples of issue 7 (XOR precedence gave 3, 9, 4 and 64)
        ("r^2/2", {"r": sp.Integer(3)}, sp.Rational(9, 2)),
        ("1+2^2", {}, sp.Integer(5)),
        ("-2^2", {}, sp.Integer(-4)),
        ("2^3^2", {}, sp.Integer(512)),
        ("2^-1", {}, sp.Rational(1, 2)),
        ("2*3^2", {}, sp.Integer(18)),
        ("(2*3)^2", {}, sp.Integer(36)),
        ("2^3*2", {}, sp.Integer(16)),
        ("-2^-2^2", {}, sp.Rational(-1, 16)),
        ("2^(1+1)^2", {}, sp.Integer(16)),
        ("sqrt(2^2)^3", {}, sp.Integer(8)),
        ("4^0.5^2", {}, sp.sqrt(2)),
        ("1 ^ 2", {}, sp.Integer(1)),  # XOR would give 3
        ("3^1", {}, sp.Integer(3)),  # XOR would give 2
    ],
)
def test_caret_is_power(text, names, expected):
    assert parse_value(text, names) == expected
    assert parse_value(text.replace("^", "**"), names) == expected


VALUES = {"r": Fraction(3), "s": Fraction(1, 2)}
LITERALS = ["0", "1", "2", "3", "5", "10", "0.5", "1.5", "2.25", ".5", "3.", "25e-1", "1_0"]
SMALL_EXPONENTS = ["0", "1", "2", "3", "(1+1)", "(2*1)", "(4/2)", "0.5", "(1/2)", "(3-1)"]


def _tree(rng: random.Random, depth: int, chain: int = 0) -> str:
    """A random expression in the ``**`` spelling, without spaces or needless parentheses."""
    if depth == 0 or rng.random() < 0.2:
        return rng.choice([*LITERALS, "r", "s"])
    kind = rng.randrange(10)
    if kind == 0:
        return "-" + _tree(rng, depth - 1)
    if kind == 1:
        return "+" + _tree(rng, depth - 1)
    if kind == 2:
        return "(" + _tree(rng, depth - 1) + ")"
    if kind in (3, 4):  # a power: small exponents keep Python's own evaluation fast
        exponent = rng.choice(SMALL_EXPONENTS)
        if rng.random() < 0.3:
            exponent = "-" + exponent
        if chain < 2 and rng.random() < 0.3:  # a right-associative chain, integer powers
            exponent = f"{rng.choice(['1', '2', '3'])}**{rng.choice(['0', '1', '2', '-1', '-2'])}"
        return _tree(rng, depth - 1, chain + 1) + "**" + exponent
    operator = rng.choice(["+", "-", "*", "/"])
    return _tree(rng, depth - 1) + operator + _tree(rng, depth - 1)


class _Skip(Exception):
    """The reference evaluation would leave the range this test compares."""


def _python_value(text: str) -> Fraction | float | complex:
    """Python's value of the ``**`` spelling: Python's parser, Fraction arithmetic."""

    def value(node: ast.AST):
        if isinstance(node, ast.Constant):
            return Fraction(ast.get_source_segment(text, node).replace("_", ""))
        if isinstance(node, ast.Name):
            return VALUES[node.id]
        if isinstance(node, ast.UnaryOp):
            operand = value(node.operand)
            return -operand if isinstance(node.op, ast.USub) else +operand
        assert isinstance(node, ast.BinOp), ast.dump(node)
        left, right = value(node.left), value(node.right)
        if isinstance(node.op, ast.Pow) and not isinstance(right, Fraction):
            raise _Skip  # Python allows irrational exponents (floats); loopmodes does not
        if isinstance(node.op, ast.Pow) and abs(right) > 50:
            raise _Skip
        result = {
            ast.Add: lambda: left + right,
            ast.Sub: lambda: left - right,
            ast.Mult: lambda: left * right,
            ast.Div: lambda: left / right,
            ast.Pow: lambda: left**right,
        }[type(node.op)]()
        if isinstance(result, Fraction) and max(abs(result.numerator), result.denominator) > 10**90:
            raise _Skip  # near the parser's digit limit, where the order of work matters
        return result

    return value(ast.parse(text, mode="eval").body)


def _spellings(rng: random.Random, text: str) -> list[str]:
    """The ``**`` spelling, the ``^`` spelling, and a random mixture of both."""
    parts = text.split("**")
    mixed = parts[0] + "".join(rng.choice(["^", "**"]) + p for p in parts[1:])
    return [text, text.replace("**", "^"), mixed]


def test_caret_and_double_star_agree_with_python_on_random_expressions():
    rng = random.Random(20260107)
    names = {k: sp.Rational(v.numerator, v.denominator) for k, v in VALUES.items()}
    symbols = {"r": R, "s": S}
    exact = inexact = errors = 0
    for _ in range(400):
        text = _tree(rng, rng.randrange(1, 6))
        try:
            reference = _python_value(text)
            problem = None
        except ZeroDivisionError:
            reference, problem = None, "division by zero|0 raised to a negative power"
        except (_Skip, OverflowError):
            continue
        if isinstance(reference, complex):
            problem = "not real"
        elif reference is not None and reference != 0:
            if not MIN_MAGNITUDE <= abs(reference) <= MAX_MAGNITUDE:
                problem = "too large|too small|digits|out of range"
        for spelling in _spellings(rng, text):
            if problem is not None:
                with pytest.raises(InputError, match=problem):
                    parse_value(spelling, names)
                continue
            got = parse_value(spelling, names)
            if isinstance(reference, Fraction):
                assert got == sp.Rational(reference.numerator, reference.denominator), spelling
            else:
                assert math.isclose(float(got.evalf(30)), reference, rel_tol=1e-12), spelling
            symbolic = parse_value(spelling, symbols)
            assert substitute(symbolic, names) == got, spelling
        if problem is not None:
            errors += 1
        elif isinstance(reference, Fraction):
            exact += 1
        else:
            inexact += 1
    print(f"exact {exact}, inexact {inexact}, errors {errors}")
    # the comparison covers each kind of outcome many times
    assert exact >= 300 and inexact >= 30 and errors >= 10, (exact, inexact, errors)


# ----- bounded work -------------------------------------------------------------------
def _outcome(text, names):
    try:
        return ("value", parse_value(text, names))
    except InputError as exc:
        return ("error", str(exc))


def _limited(text, names=None):
    """parse_value in a child process that dies after 20 s: a hang fails, not hangs."""
    return run_limited(_outcome, text, names or {}, deadline=Deadline.after(20.0), stage=text[:30])


@pytest.mark.parametrize(
    ("text", "match"),
    [  # the inputs of issue 7 that hung the loader or ended in a Python error
        ("9**9**9", "exponent 387420489 is too large"),
        ("2**10**10", "exponent 10000000000 is too large"),
        ("10**100000", "exponent 100000 is too large"),
        ("sin(10**100000)", "exponent 100000 is too large"),
        ("-" * 10_000 + "1", "too long: expected at most 2000 characters"),
        ("(" * 2000 + "1" + "+1)" * 2000, "too long"),
        ("1" + "+1" * 2000, "too long"),
        ("+".join(["1"] * 500_000), "too long"),
        ("-" * 100 + "1", "nested too deeply.*expected at most 32 levels"),
        ("(" * 100 + "1" + ")" * 100, "nested too deeply"),
        ("(" * 300 + "1" + "+1)" * 300, "nested too deeply"),
        ("sin(" * 100 + "1" + ")" * 100, "nested too deeply"),
        ("1e308*10", "'1e308' is out of range"),
        ("1e308", "out of range"),
        ("sqrt(-1)", "not real"),
        ("acos(2)", "not real"),
        ("tan(pi/2)", "tan is infinite"),
        ("0**-1", "0 raised to a negative power"),
        ("(-8)**(1/3)", "not real"),
        ("1/3**100000", "exponent 100000 is too large"),
        ("2" + "^0.5" * 30, "not a rational number"),
        ("(1+sqrt(2))^1000", "intermediate value"),
        ("sqrt(2)^1000", "would have about 150 digits"),
        ("+".join(f"1/{p}" for p in sp.primerange(2, 700)), "more than 120 digits"),
        ("*".join(["1e99"] * 100), "more than 120 digits"),
    ],
)
def test_pathological_inputs_end_in_clear_errors(text, match):
    kind, message = _limited(text)
    assert kind == "error", message
    assert re.search(match, message), message
    assert "expected" in message


def test_limits_are_where_documented():
    longest = ("+".join(["0"] * 999) + "+1").ljust(MAX_LENGTH)
    assert len(longest) == MAX_LENGTH and parse_value(longest, {}) == 1
    with pytest.raises(InputError, match="too long"):
        parse_value(longest + " ", {})
    assert parse_value("-" * (MAX_DEPTH - 1) + "1", {}) == -1  # odd number of signs
    assert parse_value("-" * MAX_DEPTH + "1", {}) == 1
    with pytest.raises(InputError, match="nested too deeply"):
        parse_value("-" * (MAX_DEPTH + 1) + "1", {})
    assert parse_value(f"1^{MAX_EXPONENT}", {}) == 1
    assert parse_value(f"(-1)^-{MAX_EXPONENT}", {}) == 1
    with pytest.raises(InputError, match="exponent 1001 is too large"):
        parse_value(f"1^{MAX_EXPONENT + 1}", {})
    assert parse_value(f"1e{MAX_DIGITS - 1}/1e{MAX_DIGITS - 1}", {}) == 1
    with pytest.raises(InputError, match="out of range"):
        parse_value(f"1e{MAX_DIGITS}/1e{MAX_DIGITS}", {})
    assert parse_value("1e12", {}) == 10**12
    assert parse_value("-1e-100", {}) == sp.Rational(-1, 10**100)


def test_substitution_is_bounded():
    """expr.subs built r**300 with r = 999999999999 (11 s); substitute refuses it at once."""
    big = {"r": sp.Integer(999_999_999_999)}
    kind, message = run_limited(
        lambda: _outcome_of(substitute, parse_value("sqrt(r^300+1)", {"r": R}), big),
        deadline=Deadline.after(20.0),
        stage="substitute",
    )
    assert kind == "error" and "would have about 3599 digits" in message, message
    assert substitute(parse_value("sqrt(r^2+s)", {"r": R, "s": S}), {"r": 3, "s": 7}) == 4
    assert substitute(parse_value("r/s", {"r": R, "s": S}), {"r": 1}) == 1 / S
    with pytest.raises(InputError, match="division by zero|0 raised to a negative power"):
        substitute(parse_value("1/(r-3)", {"r": R}), {"r": 3})
    with pytest.raises(InputError, match="not real"):
        substitute(parse_value("sqrt(r-4)", {"r": R}), {"r": 3})
    with pytest.raises(InputError, match="acos.*not real"):
        substitute(parse_value("acos(r)", {"r": R}), {"r": 3})


def _outcome_of(function, *args):
    try:
        return ("value", function(*args))
    except InputError as exc:
        return ("error", str(exc))


@pytest.mark.parametrize(
    ("expr", "match"),
    [
        (sp.Integer(10) ** 5000, "about 5001 digits"),  # no int-to-text conversion
        (sp.Rational(1, 3**100000), "digits"),
        (sp.sin(sp.Integer(10) ** 200), "digits"),
        (sp.sin(sp.Integer(10) ** 50), "argument .* of sin is too large"),
        (sp.I, "not real"),
        (1 + sp.sqrt(-2), "not real"),
        (sp.zoo, "not finite"),
        (sp.nan, "not finite"),
        (sp.exp(2), "unsupported part exp"),
        (sp.Integer(10) ** 13, "too large"),
    ],
)
def test_check_finite_real_is_bounded(expr, match):
    kind, message = run_limited(
        _outcome_of, check_finite_real, expr, "x", deadline=Deadline.after(20.0), stage="check"
    )
    assert kind == "error" and re.search(match, message), message


def test_messages_never_write_huge_integers_as_text():
    huge = sp.Integer(10) ** 6000  # str() of it raises ValueError (4300-digit limit)
    with pytest.raises(InputError, match="thousands of digits"):
        check_finite_real(huge, huge)
    with pytest.raises(InputError, match="about 6001 digits"):
        parse_value(10**6000, {})


def test_check_finite_real_accepts_what_parse_value_builds():
    for text in ["r/sqrt(2)", "acos(-7/25)", "2*pi/3", "atan(1e11)", "sqrt(3)/2 - sin(pi/3)"]:
        value = parse_value(text, {"r": sp.Integer(2)})
        assert check_finite_real(value, text) is None
    with pytest.raises(InputError, match="still depends on r"):
        check_finite_real(R + 1, "r+1")


@pytest.mark.parametrize("text", ["1e-130", "1e130", "1" * (MAX_DIGITS + 1), "2e-300"])
def test_one_range_of_values_in_every_message(text):
    """The README's range (0, or 1e-100 to 1e12 in magnitude) is the one every message
    states, from the same constants; no other range (the digit limit's) is named."""
    with pytest.raises(InputError) as caught:
        parse_value(text, {})
    message = str(caught.value)
    assert f"{MIN_MAGNITUDE:g}" in message and f"{MAX_MAGNITUDE:g}" in message, message
    assert "1e-120" not in message and "1e120" not in message
    assert (MIN_MAGNITUDE, MAX_MAGNITUDE) == (1e-100, 1e12)  # as the README says
