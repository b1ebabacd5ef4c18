"""Exact values from numbers and expression strings, safely and within stated limits.

Mechanism files give lengths and angles as numbers or as strings such as ``"r/sqrt(2)"``.
They are parsed here, without ``eval`` or Python's own parser, into exact SymPy
expressions. The language is a small subset of Python's expression syntax::

    expression := term (("+" | "-") term)*
    term       := factor (("*" | "/") factor)*
    factor     := ("+" | "-") factor | power
    power      := atom (("^" | "**") factor)?
    atom       := number | name | function "(" expression ")" | "(" expression ")"

so ``^`` is a power and means exactly what ``**`` means, in every position: it binds
tighter than unary minus on its left and is right-associative (``-2^2`` is -4, ``2^3^2``
is 512, ``2^-1`` is 1/2), as ``**`` does in Python; ``^`` is never XOR. Numbers are
decimal literals (``3``, ``0.1``, ``.5``, ``1e-3``, ``1_000``) and stand for the exact
rational they spell (``0.1`` is 1/10, ``0.10000000000000000001`` is what it says). Names
are the given parameters and ``pi``; the functions are ``sqrt sin cos tan asin acos
atan``. Exponents are rational numbers (``2``, ``-1``, ``1/2``, ``0.5``; SymPy takes
exponential time on towers of irrational powers). Powers are principal values, as in
Python and SymPy: a negative number to a fractional power is not real (write
``-(8^(1/3))`` for the real cube root of -8).

Every value is evaluated along the way in interval arithmetic (mpmath, a fixed working
precision of `WORKING_PRECISION` bits, about 38 digits), which decides signs, zero
divisors and function domains rigorously; where it cannot (an expression that is zero
to 38 digits under a square root or a division, an argument of acos that is 1 to 38
digits), the expression is refused with a request to simplify it. This module never
calls SymPy numerics (``N``, ``evalf``). Whatever the input, parsing ends
quickly in a value or an `InputError` that says what is wrong and what is expected,
because these limits are checked before any work that they bound:

===========================  =================  ==========================================
limit                        value              what it bounds
===========================  =================  ==========================================
`MAX_LENGTH`                 2000 characters    the text of one expression
`MAX_DEPTH`                  32 levels          nesting of parentheses, functions, signs
                                                and exponents (no deep recursion)
`MAX_DIGITS`                 120 digits         numerator and denominator of every exact
                                                rational met on the way (literals,
                                                sums, products, powers), and the size of
                                                every intermediate value (< 1e120)
`MAX_EXPONENT`               1000               the magnitude of every exponent
`MAX_MAGNITUDE`              1e12               a finished value (length, angle,
                                                parameter) and the argument of
                                                sin, cos and tan
`MIN_MAGNITUDE`              1e-100             a finished value that is not zero
===========================  =================  ==========================================

Lengths are thus between 1e-100 and 1e12 in magnitude (or 0), in any unit, so that
squares and products of a few of them stay well inside the range of floats.
`substitute` replaces parameters by their values under the same limits, and
`check_finite_real` checks any expression this module built.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import mpmath
import sympy as sp
from mpmath.ctx_iv import MPIntervalContext

from loopmodes.errors import InputError

MAX_LENGTH = 2000
"""Longest expression text, characters."""
MAX_DEPTH = 32
"""Deepest nesting of parentheses, function calls, unary signs and exponents."""
MAX_DIGITS = 120
"""Most decimal digits of the numerator or denominator of any exact rational on the way;
also every intermediate value is below 10**MAX_DIGITS in magnitude."""
MAX_EXPONENT = 1000
"""Largest magnitude of an exponent."""
MAX_MAGNITUDE = 1e12
"""Largest magnitude of a finished value, and of the argument of sin, cos and tan."""
MIN_MAGNITUDE = 1e-100
"""Smallest magnitude of a finished value that is not zero."""
WORKING_PRECISION = 128
"""Bits of the interval arithmetic that evaluates every value on the way."""

FUNCTIONS = {
    "sqrt": sp.sqrt,
    "sin": sp.sin,
    "cos": sp.cos,
    "tan": sp.tan,
    "asin": sp.asin,
    "acos": sp.acos,
    "atan": sp.atan,
}
CONSTANTS = {"pi": sp.pi}

_MAX_BITS = math.ceil(MAX_DIGITS * math.log2(10))
_MAX_NODES = 100_000  # size of an expression tree `check_finite_real` walks
_ALLOWED = "numbers, names, + - * / ^ **, parentheses and the functions " + " ".join(
    sorted(FUNCTIONS)
)


# ----- public functions ---------------------------------------------------------------
def exact_number(value: int | float) -> sp.Expr:
    """Return the exact rational a Python number stands for (as written in decimal).

    Raises
    ------
    InputError
        If the value is NaN, infinite, not a number, or beyond the limits of this module.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"expected a number or an expression string, got {_shorten(repr(value))}")
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError(f"expected a finite number, got {value!r}")
        if value != 0 and not MIN_MAGNITUDE <= abs(value) <= MAX_MAGNITUDE:
            raise InputError(_range_message(repr(value)))
        return sp.Rational(repr(value))
    if value.bit_length() > _MAX_BITS:
        raise InputError(
            f"the integer of about {_digits(value)} digits is too large "
            f"(expected at most {MAX_MAGNITUDE:g} in magnitude)"
        )
    return sp.Integer(value)


def parse_value(value: object, names: Mapping[str, sp.Expr]) -> sp.Expr:
    """Parse a number or an expression string into an exact SymPy expression.

    Parameters
    ----------
    value : int, float or str
        The value as read from a file or the command line.
    names : mapping of str to sympy.Expr
        The names the expression may use (parameters), mapped to what they stand for
        (a symbol, or a value).

    Returns
    -------
    sympy.Expr
        The exact value, with every name replaced.

    Raises
    ------
    InputError
        On a syntax error, an unknown name or function, a value that is not finite and
        real, or one beyond the limits of this module (see the module's docstring).
    """
    if not isinstance(value, str):
        number = exact_number(value)  # type: ignore[arg-type]
        builder = _Builder(f"value {_shorten(repr(value))}")
        builder.finished(builder.number(number))
        return number
    text = value
    quoted = _quote(text)
    if len(text) > MAX_LENGTH:
        raise InputError(
            f"expression {quoted} is too long: expected at most {MAX_LENGTH} characters"
        )
    if not text.strip():
        raise InputError("empty expression: expected a number or an expression")
    builder = _Builder(f"expression {quoted}", names)
    result = _Parser(text, quoted, builder).parse()
    if result.box is not None:
        builder.finished(result)
    return result.expr


def substitute(expr: sp.Expr, values: Mapping[str, sp.Expr]) -> sp.Expr:
    """Replace the symbols named in ``values`` by their values, under this module's limits.

    The result is what ``expr.subs`` gives, but every power, sum and product is checked
    before SymPy computes it, so that no substitution can build numbers of unbounded
    size (``r**1000`` with r = 10**12 is refused, not computed).

    Parameters
    ----------
    expr : sympy.Expr
        An expression built by `parse_value`, over symbols named like the keys of
        ``values``.
    values : mapping of str to sympy.Expr
        Values of the parameters, by name.

    Raises
    ------
    InputError
        If a value met on the way is not finite and real or beyond the limits.
    """
    expr = sp.sympify(expr)
    if not any(s.name in values for s in expr.free_symbols):
        return expr
    builder = _Builder(
        lambda: f"expression {_quote(_text_of(expr))} with the parameters' values", values
    )
    return builder.rebuild(expr).expr


def check_finite_real(result: sp.Expr, original: object) -> None:
    """Raise `InputError` unless ``result`` is a finite real number within the limits.

    The value must be 0 or between `MIN_MAGNITUDE` and `MAX_MAGNITUDE` in magnitude. It
    is evaluated in interval arithmetic of bounded precision, never by SymPy numerics.

    Parameters
    ----------
    result : sympy.Expr
        An expression without free symbols.
    original : object
        What the user wrote, for the message.
    """
    result = sp.sympify(result)
    shown = _quote(original if isinstance(original, str) else _text_of(original))
    if result.free_symbols:
        names = ", ".join(sorted(str(s) for s in result.free_symbols))
        raise InputError(f"expression {shown} still depends on {names}: expected a number")
    builder = _Builder(f"expression {shown}")
    builder.finished(builder.rebuild(result))


# ----- messages -----------------------------------------------------------------------
def _shorten(text: str, limit: int = 80) -> str:
    if len(text) <= limit:
        return text
    return f"{text[: limit - 20]}... ({len(text)} characters)"


def _quote(text: str) -> str:
    if len(text) <= 80:
        return repr(text)
    return f"{text[:60]!r}... ({len(text)} characters)"


def _text_of(value: object) -> str:
    """``str(value)``, unless it holds integers too long to be written as text."""
    if isinstance(value, sp.Basic):
        if any(max(abs(q.p), q.q).bit_length() > 10_000 for q in value.atoms(sp.Rational)):
            return "(an expression with integers of thousands of digits)"
    elif isinstance(value, int) and value.bit_length() > 10_000:
        return f"(an integer of about {_digits(value)} digits)"
    return str(value)


def _digits(n: int) -> int:
    """Number of decimal digits of a nonzero integer, without converting it to text."""
    n = abs(n)
    return 1 if n == 0 else int(math.log10(n)) + 1


def _range_message(shown: str) -> str:
    return (
        f"value {shown} is out of range: expected 0 or a magnitude between "
        f"{MIN_MAGNITUDE:g} and {MAX_MAGNITUDE:g}"
    )


# ----- tokens -------------------------------------------------------------------------
_DIGITS = r"[0-9](?:_?[0-9])*"  # ASCII digits only, as in Python literals
_TOKEN = re.compile(
    rf"(?P<space>\s+)"
    rf"|(?P<number>(?:{_DIGITS}(?:\.(?:{_DIGITS})?)?|\.{_DIGITS})(?:[eE][+-]?{_DIGITS})?)"
    r"|(?P<name>[^\W\d]\w*)"
    r"|(?P<op>\*\*|[-+*/^(),])"
)
_NUMBER_PARTS = re.compile(
    r"(?P<int>[0-9_]*)(?:\.(?P<frac>[0-9_]*))?(?:[eE](?P<exp>[+-]?[0-9_]+))?"
)


@dataclass(frozen=True)
class _Token:
    kind: str  # "number", "name", "op", "end", or "error" (text: the message)
    text: str
    column: int  # 1-based, in the text as written


def _tokens(text: str, quoted: str) -> list[_Token]:
    """The tokens of ``text``; a lexical error becomes an "error" token, raised when the
    parser reaches it (so that ``f('x')`` says the function is unknown)."""
    tokens: list[_Token] = []
    position = 0
    while position < len(text):
        match = _TOKEN.match(text, position)
        if match is None:
            char = text[position]
            message = (
                f"unsupported syntax in expression {quoted} at column {position + 1}: "
                f"unexpected character {char!r} (U+{ord(char):04X}); allowed: {_ALLOWED}"
            )
            tokens.append(_Token("error", message, position + 1))
            return tokens
        kind = match.lastgroup or ""
        if kind != "space":
            tokens.append(_Token(kind, match.group(), position + 1))
        position = match.end()
        if kind == "number" and position < len(text) and _glued(text[position]):
            message = (
                f"syntax error in expression {quoted} at column {position + 1}: the number "
                f"{_shorten(match.group(), 40)!r} is directly followed by {text[position]!r} "
                "(numbers are decimal; write 2*r for a product)"
            )
            tokens.append(_Token("error", message, position + 1))
            return tokens
    tokens.append(_Token("end", "", len(text) + 1))
    return tokens


def _glued(char: str) -> bool:
    return char.isalnum() or char in "_."


def _decimal(literal: str, quoted: str) -> sp.Rational:
    """The exact rational of a decimal literal, refused before it gets too long."""
    parts = _NUMBER_PARTS.fullmatch(literal)
    if parts is None:  # cannot happen: the token pattern lets only decimals through
        raise InputError(f"syntax error in expression {quoted}: bad number {literal!r}")
    whole = parts.group("int").replace("_", "")
    fraction = (parts.group("frac") or "").replace("_", "")
    scale = int((parts.group("exp") or "0").replace("_", "")) - len(fraction)
    digits = (whole + fraction).lstrip("0")
    if not digits:
        return sp.Integer(0)
    significant = digits.rstrip("0")
    scale += len(digits) - len(significant)
    numerator_digits = len(significant) + max(scale, 0)
    denominator_digits = max(-scale, 0) + 1
    if max(numerator_digits, denominator_digits) > MAX_DIGITS:
        raise InputError(  # the range of values is the one of every value (_range_message)
            f"expression {quoted}: the number {_shorten(literal, 40)!r} is out of range; "
            f"expected exact numbers of at most {MAX_DIGITS} digits, and values 0 or of a "
            f"magnitude between {MIN_MAGNITUDE:g} and {MAX_MAGNITUDE:g}"
        )
    if scale >= 0:
        return sp.Integer(int(significant) * 10**scale)
    return sp.Rational(int(significant), 10**-scale)


# ----- parser -------------------------------------------------------------------------
class _Parser:
    """Recursive descent over the tokens; the depth is bounded by `MAX_DEPTH`."""

    def __init__(self, text: str, quoted: str, builder: _Builder):
        self.tokens = _tokens(text, quoted)
        self.position = 0
        self.quoted = quoted
        self.build = builder

    def parse(self) -> _Value:
        value = self.expression(0)
        token = self.peek()
        if token.kind != "end":
            raise self.syntax_error(token, "an operator or the end of the expression")
        return value

    # tokens
    def peek(self) -> _Token:
        token = self.tokens[self.position]
        if token.kind == "error":
            raise InputError(token.text)
        return token

    def take(self) -> _Token:
        token = self.peek()
        self.position += 1
        return token

    def syntax_error(self, token: _Token, expected: str) -> InputError:
        found = "the end of the expression" if token.kind == "end" else repr(token.text)
        return InputError(
            f"syntax error in expression {self.quoted} at column {token.column}: "
            f"expected {expected}, found {found}"
        )

    def nest(self, depth: int, token: _Token) -> int:
        if depth >= MAX_DEPTH:
            raise InputError(
                f"expression {self.quoted} is nested too deeply at column {token.column}: "
                f"expected at most {MAX_DEPTH} levels of parentheses, function calls, "
                "signs and exponents"
            )
        return depth + 1

    # grammar
    def expression(self, depth: int) -> _Value:
        terms = [self.term(depth)]
        while self.peek().text in ("+", "-") and self.peek().kind == "op":
            sign = self.take().text
            term = self.term(depth)
            terms.append(term if sign == "+" else self.build.negative(term))
        return terms[0] if len(terms) == 1 else self.build.add(terms)

    def term(self, depth: int) -> _Value:
        factors = [self.factor(depth)]
        while self.peek().text in ("*", "/") and self.peek().kind == "op":
            operator = self.take().text
            factor = self.factor(depth)
            factors.append(factor if operator == "*" else self.build.reciprocal(factor))
        return factors[0] if len(factors) == 1 else self.build.multiply(factors)

    def factor(self, depth: int) -> _Value:
        token = self.peek()
        if token.kind == "op" and token.text in ("+", "-"):
            self.take()
            operand = self.factor(self.nest(depth, token))
            return self.build.negative(operand) if token.text == "-" else operand
        return self.power(depth)

    def power(self, depth: int) -> _Value:
        base = self.atom(depth)
        token = self.peek()
        if token.kind == "op" and token.text in ("^", "**"):
            self.take()
            exponent = self.factor(self.nest(depth, token))
            return self.build.power(base, exponent)
        return base

    def atom(self, depth: int) -> _Value:
        token = self.take()
        if token.kind == "number":
            return self.build.number(_decimal(token.text, self.quoted))
        if token.kind == "name":
            if self.peek().text == "(" and self.peek().kind == "op":
                return self.call(token, depth)
            return self.build.name(token.text)
        if token.kind == "op" and token.text == "(":
            inner = self.expression(self.nest(depth, token))
            self.close(token)
            return inner
        raise self.syntax_error(token, "a number, a name, a function or '('")

    def call(self, name: _Token, depth: int) -> _Value:
        if name.text not in FUNCTIONS:
            raise InputError(
                f"unknown function {name.text!r} in expression {self.quoted} "
                f"(known functions: {', '.join(sorted(FUNCTIONS))})"
            )
        opening = self.take()
        argument = self.expression(self.nest(depth, opening))
        if self.peek().text == "," and self.peek().kind == "op":
            raise InputError(
                f"{name.text}() takes one argument, in expression {self.quoted}: expected "
                f"{name.text}(x)"
            )
        self.close(opening)
        return self.build.call(name.text, argument)

    def close(self, opening: _Token) -> None:
        token = self.take()
        if token.kind != "op" or token.text != ")":
            raise self.syntax_error(token, f"')' to close the '(' at column {opening.column}")


# ----- checked arithmetic -------------------------------------------------------------
@lru_cache(maxsize=1)
def _intervals() -> MPIntervalContext:
    """The interval context, at `WORKING_PRECISION` (created once, never changed)."""
    context = MPIntervalContext()
    context.prec = WORKING_PRECISION
    return context


@lru_cache(maxsize=4096)
def _rational_box(p: int, q: int):
    """The interval of p/q (intervals are immutable, so they can be shared)."""
    iv = _intervals()
    return iv.mpf(p) / iv.mpf(q) if q != 1 else iv.mpf(p)


@lru_cache(maxsize=2)
def _exact_limit(limit: float) -> sp.Rational:
    """The decimal number a limit is written as (1e-100 is 10**-100, not the float)."""
    return sp.Rational(repr(limit))


@lru_cache(maxsize=1)
def _floats() -> mpmath.ctx_mp.MPContext:
    """A float context for the numbers shown in messages."""
    context = mpmath.ctx_mp.MPContext()
    context.prec = WORKING_PRECISION
    return context


@dataclass(frozen=True)
class _Value:
    """An exact expression and an interval enclosing its value (None: has free symbols)."""

    expr: sp.Expr
    box: object | None


_UNDECIDED = f"to about {int(WORKING_PRECISION * math.log10(2))} digits"


class _Builder:
    """Builds SymPy expressions one operation at a time, each checked before it is done.

    Every numeric operand carries an interval that encloses its value; every operation
    first checks what it would cost and whether it is defined (signs, zero divisors,
    domains) and raises `InputError` naming ``where`` if not.

    Parameters
    ----------
    where : str or callable returning str
        What is being built, for messages (e.g. ``"expression 'r/2'"``).
    names : mapping of str to sympy.Expr, optional
        What names stand for (symbols or values).
    """

    def __init__(self, where: str | Callable[[], str], names: Mapping[str, sp.Expr] | None = None):
        self._where = where
        self.names = names or {}
        self.iv = _intervals()
        self.limit = _rational_box(10**MAX_DIGITS, 1)
        self.checked: set[sp.Basic] = set()  # nodes whose numbers are known to be small
        self.values: dict[str, _Value] = {}

    # messages
    @property
    def where(self) -> str:
        return self._where if isinstance(self._where, str) else self._where()

    def fail(self, message: str) -> InputError:
        return InputError(f"{self.where}: {message}")

    def show(self, value: _Value) -> str:
        """A short decimal form of a numeric value."""
        expr = value.expr
        if expr.is_Rational and max(abs(expr.p), expr.q) < 10**15:
            return str(expr)
        return mpmath.nstr(_floats().mpf(value.box.mid), 6)  # type: ignore[union-attr]

    # leaves
    def number(self, q: sp.Expr) -> _Value:
        self.check_numbers(q)
        return _Value(q, _rational_box(int(q.p), int(q.q)))

    def name(self, name: str) -> _Value:
        if name in self.values:
            return self.values[name]
        if name in self.names:
            expr = sp.sympify(self.names[name])
            value = _Value(expr, None) if expr.free_symbols else self.rebuild(expr)
        elif name in CONSTANTS:
            value = _Value(CONSTANTS[name], self.iv.pi)
        elif name in FUNCTIONS:
            raise self.fail(f"{name!r} is a function: expected {name}(x)")
        else:
            known = sorted(set(self.names) | set(CONSTANTS))
            hint = difflib.get_close_matches(name, known, n=1)
            suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
            raise InputError(
                f"undefined name {name!r} in {self.where} "
                f"(known names: {', '.join(known)}){suggestion}"
            )
        self.values[name] = value
        return value

    # checks
    def check_numbers(self, expr: sp.Basic) -> None:
        """Refuse any rational in ``expr`` with more than `MAX_DIGITS` digits."""
        stack = [expr]
        while stack:
            node = stack.pop()
            if node in self.checked:
                continue
            if node.is_Rational and max(abs(node.p), node.q).bit_length() > _MAX_BITS:
                raise self.fail(
                    f"an exact number of about {_digits(max(abs(node.p), node.q))} digits "
                    f"appears on the way; expected at most {MAX_DIGITS} digits in numerator "
                    "and denominator"
                )
            self.checked.add(node)
            stack.extend(node.args)

    def check_fraction(self, q: Fraction) -> None:
        if max(abs(q.numerator), q.denominator).bit_length() > _MAX_BITS:
            raise self.fail(
                "a sum or product of exact numbers would have more than "
                f"{MAX_DIGITS} digits in numerator or denominator; expected at most "
                f"{MAX_DIGITS}"
            )

    def sign(self, value: _Value) -> int | None:
        """-1, 0 or 1, or None when the interval cannot tell (numeric values only)."""
        expr, box = value.expr, value.box
        if expr.is_Rational:
            return int(expr.p > 0) - int(expr.p < 0)
        if (box > 0) is True:
            return 1
        if (box < 0) is True:
            return -1
        if (box.a == 0) is True and (box.b == 0) is True:
            return 0
        return None

    def within_unit(self, value: _Value) -> bool | None:
        """Whether the value is in [-1, 1]; None when the interval cannot tell."""
        if value.expr.is_Rational:
            return bool(abs(value.expr.p) <= value.expr.q)
        box = value.box
        if (box >= -1) is True and (box <= 1) is True:
            return True
        if (box > 1) is True or (box < -1) is True:
            return False
        return None

    def result(self, expr: sp.Expr, box) -> _Value:
        """The checked result of an operation: ``expr`` and an interval enclosing it."""
        if expr in (sp.zoo, sp.oo, -sp.oo, sp.nan):
            raise self.fail(
                "the value is not finite (a division by zero or a pole); expected a finite value"
            )
        self.check_numbers(expr)
        if expr.is_Rational:
            return self.number(expr)
        if box is None:  # symbolic operands; SymPy may still have cancelled the symbols
            return _Value(expr, None) if expr.free_symbols else self.rebuild(expr)
        if self.iv.isnan(box) or self.iv.isinf(box):
            raise self.fail("the value is not finite; expected a finite value")
        if (abs(box) > self.limit) is True:
            raise self.fail(
                f"an intermediate value of about {mpmath.nstr(_floats().mpf(box.mid), 3)} "
                f"is too large; expected values below 1e{MAX_DIGITS} on the way"
            )
        return _Value(expr, box)

    def finished(self, value: _Value) -> None:
        """Refuse a finished numeric value outside the limits of a mechanism's values.

        The limits are the decimal numbers 1e12 and 1e-100, exactly: a rational value is
        compared exactly, any other value by its interval (refused only when certainly
        outside).
        """
        expr = value.expr
        if expr == 0:
            return
        largest, smallest = _exact_limit(MAX_MAGNITUDE), _exact_limit(MIN_MAGNITUDE)
        if expr.is_Rational:
            too_large, too_small = abs(expr) > largest, abs(expr) < smallest
        else:
            magnitude = abs(value.box)  # type: ignore[arg-type]
            too_large = (magnitude > _rational_box(int(largest), 1)) is True
            too_small = (magnitude < _rational_box(1, int(1 / smallest))) is True
        if too_large:
            raise self.fail(
                f"the value {self.show(value)} is too large; expected a magnitude of at "
                f"most {MAX_MAGNITUDE:g}"
            )
        if too_small:
            raise self.fail(
                f"the value {self.show(value)} is too small; expected 0 or a magnitude of "
                f"at least {MIN_MAGNITUDE:g}"
            )

    # operations
    def add(self, terms: list[_Value]) -> _Value:
        sums: dict[sp.Basic, Fraction] = {}
        for term in terms:  # the coefficient sums SymPy will form, in its order
            for part in sp.Add.make_args(term.expr):
                coefficient, rest = part.as_coeff_Mul()
                if coefficient.is_Rational:
                    total = sums.get(rest, Fraction(0)) + _fraction(coefficient)
                    self.check_fraction(total)
                    sums[rest] = total
        boxes = [t.box for t in terms]
        box = None if any(b is None for b in boxes) else sum(boxes[1:], boxes[0])
        return self.result(sp.Add(*(t.expr for t in terms)), box)

    def negative(self, value: _Value) -> _Value:
        return self.multiply([self.number(sp.Integer(-1)), value])

    def multiply(self, factors: list[_Value]) -> _Value:
        coefficient = Fraction(1)
        exponents: dict[sp.Basic, float] = {}
        for factor in factors:  # what SymPy will multiply out, in its order
            for part in sp.Mul.make_args(factor.expr):
                if part.is_Rational:
                    coefficient *= _fraction(part)
                    self.check_fraction(coefficient)
                    continue
                base, exponent = part.as_base_exp()
                if exponent.is_Rational:
                    exponents[base] = exponents.get(base, 0.0) + float(exponent)
        weight = sum(_weight(b) * abs(e) for b, e in exponents.items())
        if weight > MAX_DIGITS:
            raise self.fail(
                f"a product of powers would have about {int(weight)} digits; expected at "
                f"most {MAX_DIGITS}"
            )
        box = None
        if all(f.box is not None for f in factors):
            box = factors[0].box
            for factor in factors[1:]:
                box = box * factor.box
        return self.result(sp.Mul(*(f.expr for f in factors)), box)

    def reciprocal(self, value: _Value) -> _Value:
        if value.box is not None:
            sign = self.sign(value)
            if sign == 0:
                raise self.fail("division by zero; expected a nonzero divisor")
            if sign is None:
                raise self.fail(
                    f"cannot decide whether a divisor is zero (it is zero {_UNDECIDED}); "
                    "expected an expression whose sign is clear; simplify it"
                )
        return self.power(value, self.number(sp.Integer(-1)))

    def power(self, base: _Value, exponent: _Value) -> _Value:
        if exponent.box is None:
            names = ", ".join(sorted(str(s) for s in exponent.expr.free_symbols))
            raise self.fail(f"an exponent depends on {names}; expected a number as exponent")
        if not exponent.expr.is_Rational:
            raise self.fail(
                f"the exponent {self.show(exponent)} is not a rational number; expected a "
                "rational exponent such as 2, -1, 1/2 or 0.5"
            )
        size = abs(exponent.expr)
        if size > MAX_EXPONENT:
            raise self.fail(
                f"the exponent {self.show(exponent)} is too large; expected an exponent of "
                f"magnitude at most {MAX_EXPONENT}"
            )
        weight = _weight(base.expr) * float(size)
        if weight > MAX_DIGITS:
            raise self.fail(
                f"a power would have about {int(weight)} digits; expected at most {MAX_DIGITS}"
            )
        box = None if base.box is None else self.power_box(base, exponent)
        return self.result(sp.Pow(base.expr, exponent.expr), box)

    def power_box(self, base: _Value, exponent: _Value):
        """The interval of a numeric power, once it is known to be defined and real."""
        sign = self.sign(base)
        if exponent.expr.is_Integer:
            n = int(exponent.expr)
            if n < 0 and sign == 0:
                raise self.fail(
                    "0 raised to a negative power (division by zero); expected a nonzero base"
                )
            if n < 0 and sign is None:
                raise self.fail(
                    f"cannot decide whether the base of a negative power is zero (it is zero "
                    f"{_UNDECIDED}); expected an expression whose sign is clear; simplify it"
                )
            return base.box**n
        if sign is None:
            raise self.fail(
                f"cannot decide the sign of the base of a fractional power (it is zero "
                f"{_UNDECIDED}); expected an expression whose sign is clear; simplify it"
            )
        if sign < 0:
            raise self.fail(
                f"a negative number ({self.show(base)}) raised to the non-integer power "
                f"{self.show(exponent)} is not real (principal value); expected a base >= 0 "
                "(for the real cube root of -8 write -(8^(1/3)))"
            )
        if sign > 0:
            return base.box**exponent.box
        if exponent.expr < 0:
            raise self.fail(
                "0 raised to a negative power (division by zero); expected a nonzero base"
            )
        return self.iv.mpf(0)

    def call(self, name: str, argument: _Value) -> _Value:
        if name == "sqrt":
            if argument.box is not None and self.sign(argument) == -1:
                raise self.fail(
                    f"the square root of a negative number ({self.show(argument)}) is not real; "
                    "expected an argument >= 0"
                )
            return self.power(argument, self.number(sp.Rational(1, 2)))
        box = None if argument.box is None else self.function_box(name, argument)
        return self.result(FUNCTIONS[name](argument.expr), box)

    def function_box(self, name: str, argument: _Value):
        """The interval of sin ... atan of a numeric argument, once it is defined."""
        iv, x = self.iv, argument.box
        if name in ("sin", "cos", "tan"):
            if (abs(x) > MAX_MAGNITUDE) is True:
                raise self.fail(
                    f"the argument {self.show(argument)} of {name} is too large; expected a "
                    f"magnitude of at most {MAX_MAGNITUDE:g} (radians)"
                )
            if name == "sin":
                return iv.sin(x)
            if name == "cos":
                return iv.cos(x)
            cosine = _Value(sp.cos(argument.expr), iv.cos(x))
            sign = self.sign(cosine)
            if sign == 0:
                raise self.fail("tan is infinite at odd multiples of pi/2; expected a finite value")
            if sign is None:
                raise self.fail(
                    "cannot decide whether tan is finite (its argument is an odd multiple of "
                    f"pi/2 {_UNDECIDED}); expected a clear argument; simplify it"
                )
            return iv.sin(x) / cosine.box
        if name == "atan":
            return iv.atan2(x, iv.mpf(1))
        inside = self.within_unit(argument)
        if inside is False:
            raise self.fail(
                f"{name}({self.show(argument)}) is not real; expected an argument in [-1, 1]"
            )
        if inside is None:
            raise self.fail(
                f"cannot decide whether the argument of {name} is in [-1, 1] (it is +-1 "
                f"{_UNDECIDED}); expected a clear argument; simplify it"
            )
        x = iv.mpf([max(x.a, iv.mpf(-1)), min(x.b, iv.mpf(1))])
        rest = 1 - x**2
        rest = iv.sqrt(iv.mpf([max(rest.a, iv.mpf(0)), rest.b]))
        return iv.atan2(x, rest) if name == "asin" else iv.atan2(rest, x)

    def absolute(self, value: _Value) -> _Value:
        box = None if value.box is None else abs(value.box)
        return self.result(sp.Abs(value.expr), box)

    # existing expressions
    def rebuild(self, expr: sp.Expr) -> _Value:
        """Build ``expr`` again through the checked operations, names replaced."""
        count = 0
        done: dict[sp.Basic, _Value] = {}
        stack: list[tuple[sp.Basic, bool]] = [(expr, False)]
        while stack:
            node, ready = stack.pop()
            if node in done:
                continue
            if not ready and node.args and not isinstance(node, sp.Symbol):
                count += len(node.args)
                if count > _MAX_NODES:
                    raise self.fail(
                        f"the expression has more than {_MAX_NODES} parts; expected fewer"
                    )
                stack.append((node, True))
                stack.extend((arg, False) for arg in node.args)
                continue
            done[node] = self.rebuild_node(node, [done[a] for a in node.args])
        return done[expr]

    def rebuild_node(self, node: sp.Basic, args: list[_Value]) -> _Value:
        """One node of `rebuild` from its arguments, already rebuilt."""
        leaf = self.rebuild_leaf(node)
        if leaf is not None:
            return leaf
        operation = self.rebuild_operation(node, args)
        if operation is not None:
            return operation
        raise self.rejection(node)

    def rebuild_leaf(self, node: sp.Basic) -> _Value | None:
        """A number, name or constant (pi, e) again; None for other nodes."""
        if node.is_Rational:
            return self.number(node)
        if isinstance(node, sp.Symbol):
            return self.name(node.name) if node.name in self.names else _Value(node, None)
        if node is sp.pi:
            return _Value(node, self.iv.pi)
        if node is sp.E:
            return _Value(node, self.iv.e)
        if isinstance(node, sp.Float):
            return _Value(node, self.number(sp.Rational(node)).box)
        return None

    def rebuild_operation(self, node: sp.Basic, args: list[_Value]) -> _Value | None:
        """A sum, product, power, abs or allowed function of rebuilt arguments; None for
        other nodes."""
        if node.is_Add:
            return self.add(args)
        if node.is_Mul:
            return self.multiply(args)
        if node.is_Pow:
            return self.power(*args)
        if isinstance(node, sp.Abs):
            return self.absolute(args[0])
        for name, function in FUNCTIONS.items():
            if name != "sqrt" and node.func == function:
                return self.call(name, args[0])
        return None

    def rejection(self, node: sp.Basic) -> InputError:
        """The error for a node that no value may contain (i, infinities, other parts)."""
        if node is sp.I:
            return self.fail(
                "the value is not real (it has an imaginary part); expected a real value"
            )
        if node in (sp.zoo, sp.oo, -sp.oo, sp.nan):
            return self.fail("the value is not finite; expected a finite value")
        return self.fail(f"unsupported part {type(node).__name__} (allowed: {_ALLOWED})")


def _fraction(q: sp.Expr) -> Fraction:
    return Fraction(int(q.p), int(q.q))


def _weight(expr: sp.Basic) -> float:
    """Decimal digits of the exact rationals SymPy would multiply out of ``expr``.

    A rational p/q weighs log10|p| + log10 q; a power of a rational weighs that times
    the exponent; a product the sum of its factors; anything else (sums, functions,
    symbols, pi) nothing, since SymPy leaves powers of those unexpanded.
    """
    if expr.is_Rational:
        return math.log10(abs(expr.p)) + math.log10(expr.q) if expr.p else 0.0
    if expr.is_Mul:
        return sum(_weight(a) for a in expr.args)
    if expr.is_Pow and expr.exp.is_Rational:
        return _weight(expr.base) * abs(float(expr.exp))
    return 0.0
