"""Read polynomials written in Singular syntax into SymPy, without ``eval``.

Singular prints a polynomial (with ``short=0``) as a sum of terms such as
``3*c1^2*s2``, ``(-w+1)*c1`` or ``1/2*s3``: numbers, names, ``+ - * / ^`` and
parentheses. The grammar read here is exactly that::

    sum     := ["+" | "-"] product (("+" | "-") product)*
    product := power (("*" | "/") power)*
    power   := atom ["^" integer]
    atom    := integer | name | "(" sum ")"

Long sums are built with one ``sympy.Add`` call, so that generators with thousands of
terms are read in linear time.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import sympy as sp

_TOKEN = re.compile(r"\s*(?:(\d+)|([A-Za-z_][A-Za-z_0-9]*)|(.))")


class PolynomialSyntaxError(ValueError):
    """A polynomial text does not follow the grammar above or uses an unknown name."""


def tokenize(text: str) -> list[tuple[str, str]]:
    """Split a polynomial text into (kind, value) tokens; kind is "int", "name" or "op".

    Raises
    ------
    PolynomialSyntaxError
        On a character other than digits, names, ``+-*/^()`` and white space.
    """
    tokens: list[tuple[str, str]] = []
    for match in _TOKEN.finditer(text.rstrip()):
        number, name, other = match.groups()
        if number is not None:
            tokens.append(("int", number))
        elif name is not None:
            tokens.append(("name", name))
        elif other in "+-*/^()":
            tokens.append(("op", other))
        else:
            raise PolynomialSyntaxError(f"unexpected character {other!r} in {_clip(text)!r}")
    return tokens


def parse_polynomial(text: str, names: Mapping[str, sp.Expr]) -> sp.Expr:
    """Parse one polynomial in Singular syntax.

    Parameters
    ----------
    text : str
        E.g. ``"c1^2+s1^2-1"`` or ``"(1/2*w)*c1*s2-3"``.
    names : mapping of str to sympy.Expr
        What each name stands for (ring variables and the parameter).

    Returns
    -------
    sympy.Expr

    Raises
    ------
    PolynomialSyntaxError
        If the text is empty, malformed or uses a name not in ``names``.
    """
    tokens = tokenize(text)
    if not tokens:
        raise PolynomialSyntaxError("empty polynomial text")
    parser = _Parser(tokens, names, text)
    result = parser.sum()
    if parser.position != len(tokens):
        raise PolynomialSyntaxError(f"unexpected {tokens[parser.position][1]!r} in {_clip(text)!r}")
    return result


class _Parser:
    def __init__(self, tokens: list[tuple[str, str]], names: Mapping[str, sp.Expr], text: str):
        self.tokens = tokens
        self.names = names
        self.text = text
        self.position = 0

    def peek(self) -> tuple[str, str] | None:
        return self.tokens[self.position] if self.position < len(self.tokens) else None

    def take(self) -> tuple[str, str]:
        token = self.peek()
        if token is None:
            raise PolynomialSyntaxError(f"unexpected end of {_clip(self.text)!r}")
        self.position += 1
        return token

    def sum(self) -> sp.Expr:
        terms = []
        sign = 1
        if self.peek() in (("op", "+"), ("op", "-")):
            sign = -1 if self.take()[1] == "-" else 1
        terms.append(sign * self.product())
        while self.peek() in (("op", "+"), ("op", "-")):
            sign = -1 if self.take()[1] == "-" else 1
            terms.append(sign * self.product())
        return sp.Add(*terms)

    def product(self) -> sp.Expr:
        factors = [self.power()]
        while self.peek() in (("op", "*"), ("op", "/")):
            operator = self.take()[1]
            factor = self.power()
            if operator == "/":
                if factor == 0:
                    raise PolynomialSyntaxError(f"division by zero in {_clip(self.text)!r}")
                factor = sp.Pow(factor, -1)
            factors.append(factor)
        return sp.Mul(*factors)

    def power(self) -> sp.Expr:
        base = self.atom()
        if self.peek() == ("op", "^"):
            self.take()
            kind, value = self.take()
            if kind != "int":
                raise PolynomialSyntaxError(
                    f"expected an integer exponent, got {value!r} in {_clip(self.text)!r}"
                )
            return sp.Pow(base, int(value))
        return base

    def atom(self) -> sp.Expr:
        kind, value = self.take()
        if kind == "int":
            return sp.Integer(value)
        if kind == "name":
            if value not in self.names:
                known = ", ".join(self.names)
                raise PolynomialSyntaxError(
                    f"unknown name {value!r} in {_clip(self.text)!r} (known: {known})"
                )
            return self.names[value]
        if value == "(":
            inner = self.sum()
            if self.peek() != ("op", ")"):
                raise PolynomialSyntaxError(f"missing ')' in {_clip(self.text)!r}")
            self.take()
            return inner
        raise PolynomialSyntaxError(f"unexpected {value!r} in {_clip(self.text)!r}")


def _clip(text: str, width: int = 60) -> str:
    return text if len(text) <= width else text[: width - 3] + "..."
