"""The loop equations of a closed chain as polynomials with exact coefficients.

A revolute joint i contributes the variables ``c_i = cos(theta_i)`` and
``s_i = sin(theta_i)`` and the circle equation ``c_i^2 + s_i^2 - 1``; a prismatic joint
contributes its offset ``d_i`` as a variable. With standard D-H transforms
``T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` (`loopmodes.kinematics.chain`) the
closure (`loopmodes.model.closures`) gives the equations. Two equivalent forms:

``"direct"``
    the closure of ``T_1 ... T_n`` against the base (degree n);
``"split"`` (default)
    the chain cut after joint k = n // 2: ``(T_1 ... T_k)^-1`` against
    ``T_{k+1} ... T_n``, every inverse written without division (``R^T`` and
    ``-R^T t = -Rx(alpha_i)^T (a_i, 0, d_i)``), so that each side has degree k or n - k.
    For a spherical closure: ``(T_1 ... T_k)^-1 S`` against ``T_{k+1} ... T_n o``; for a
    rigid one: all 12 entries of the two matrices.

Modulo the circle equations a rotation matrix times its transpose is the identity, so both
forms generate the same ideal together with the circle equations; the split form has lower
degree and is what Gröbner bases prefer.

Coefficients are exact: the numbers that enter (cos and sin of the twists, a_i, the
constant d_i or theta_i, and the coordinates of S; for a spherical closure alpha_n orients
the last frame only) must be algebraic. They are written in one primitive element w of the
number field they generate (`loopmodes.algebra.fields`), whose minimal polynomial Singular
takes as ``minpoly``; over
the rationals no parameter is used. Every generator is written with integer coefficients
(denominators cleared): Singular reads ``7*c4^2/2`` as ``7*c4^(2/2)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import flint
import numpy as np
import sympy as sp

from loopmodes.algebra.fields import (
    PARAMETER,
    FieldTooLargeError,
    NotAlgebraicError,
    mechanism_values,
    number_field,
)
from loopmodes.algebra.ring import Ideal, Ring
from loopmodes.algebra.terms import terms_text
from loopmodes.kinematics.chain import dh_inverse, dh_matrix, product
from loopmodes.model.mechanism import Mechanism

__all__ = [
    "FORMS",
    "PARAMETER",
    "FieldTooLargeError",
    "LoopIdeal",
    "NotAlgebraicError",
    "field_number_text",
    "joint_variables",
    "loop_ideal",
    "mechanism_values",
    "number_field",
    "trig_point",
    "trig_variables",
    "variable_point",
]

FORMS = ("split", "direct")


@dataclass(frozen=True)
class LoopIdeal(Ideal):
    """The loop ideal of a mechanism: closure equations and circle equations.

    Attributes
    ----------
    ring : Ring
        Variables ``c1, s1, ..., cn, sn``; over Q or Q(w).
    generators : tuple of str
        The closure equations (3 for a spherical, 12 for a rigid closure, fewer where
        some vanish identically), then one circle equation ``ci^2+si^2-1`` per revolute
        joint, in Singular syntax with integer coefficients.
    mechanism : str
        Name of the mechanism the ideal comes from.
    form : str
        ``"split"`` or ``"direct"`` (see the module docstring).
    values : tuple of (str, sympy.Expr)
        The exact numbers that enter the equations, by label (``"cos(alpha_1)"``, ``"a_2"``,
        ``"S_x"``, ...), before they are written in w.
    in_field : tuple of (str, sympy.Expr)
        The same values written as polynomials in w with rational coefficients (equal to
        ``values`` over Q), by label.
    closure_count : int
        Number of closure equations at the start of ``generators``.
    kinds : tuple of str
        Joint types, in order (``"revolute"``: variables ci, si; ``"prismatic"``: di).
    """

    mechanism: str = ""
    form: str = "split"
    values: tuple[tuple[str, sp.Expr], ...] = ()
    in_field: tuple[tuple[str, sp.Expr], ...] = ()
    closure_count: int = 3
    kinds: tuple[str, ...] = ()

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return len(self.kinds) if self.kinds else len(self.ring.variables) // 2

    @property
    def closure_generators(self) -> tuple[str, ...]:
        """The closure equations (without the circle equations)."""
        return self.generators[: self.closure_count]


def trig_variables(n: int) -> tuple[str, ...]:
    """Variable names ``("c1", "s1", ..., "cn", "sn")`` for n revolute joints."""
    return tuple(name for i in range(1, n + 1) for name in (f"c{i}", f"s{i}"))


def joint_variables(kinds) -> tuple[str, ...]:
    """Variable names of a chain: ``ci, si`` per revolute joint, ``di`` per prismatic one.

    Parameters
    ----------
    kinds : sequence of {"revolute", "prismatic"}
    """
    names: list[str] = []
    for i, kind in enumerate(kinds, start=1):
        names += [f"c{i}", f"s{i}"] if kind == "revolute" else [f"d{i}"]
    return tuple(names)


def variable_point(kinds, q) -> np.ndarray:
    """Values of `joint_variables` at joint variables q.

    Parameters
    ----------
    kinds : sequence of {"revolute", "prismatic"}
    q : array_like, shape (..., n)
        Joint variables (radians; length units at prismatic joints); may be complex.

    Returns
    -------
    numpy.ndarray, shape (..., v)
    """
    q = np.asarray(q)
    columns = []
    for i, kind in enumerate(kinds):
        if kind == "revolute":
            columns += [np.cos(q[..., i]), np.sin(q[..., i])]
        else:
            columns.append(q[..., i])
    return np.stack(columns, axis=-1)


def trig_point(theta) -> np.ndarray:
    """Values of the variables `trig_variables` at joint angles theta.

    Parameters
    ----------
    theta : array_like, shape (..., n)
        Joint angles, radians.

    Returns
    -------
    numpy.ndarray, shape (..., 2 n)
        ``cos(theta_1), sin(theta_1), ..., cos(theta_n), sin(theta_n)``.
    """
    theta = np.asarray(theta, dtype=float)
    out = np.empty((*theta.shape[:-1], 2 * theta.shape[-1]))
    out[..., 0::2] = np.cos(theta)
    out[..., 1::2] = np.sin(theta)
    return out


@dataclass(frozen=True)
class ExactChain:
    """The D-H transforms of a mechanism as python-flint polynomial matrices over (joint
    variables, w), the numbers written in the field's primitive element w (reduce its
    powers with `reduce_parameter` when writing them out).

    Attributes
    ----------
    values : tuple of (str, sympy.Expr)
        The labelled exact values used.
    field : NumberField
    context : flint.fmpq_mpoly_ctx
        Variables: ``names`` then ``w``.
    names : tuple of str
        The joint variables (`joint_variables`).
    forward, inverse : list of 4 x 4 lists of polynomials
        ``T_i`` and ``T_i^-1`` (without division), i = 1..n.
    number : callable
        Label of a value (``"a_2"``, ``"cos(alpha_3)"``) -> its polynomial in w.
    """

    values: tuple
    field: object
    context: object
    names: tuple[str, ...]
    forward: list
    inverse: list
    number: object


def exact_chain(mechanism: Mechanism, *, values=None) -> ExactChain:
    """The exact D-H transforms of a mechanism (see `ExactChain`; for a spherical closure
    alpha_n is taken as 0: it enters no position equation).

    Raises
    ------
    NotAlgebraicError, FieldTooLargeError
        As `loop_ideal`.
    """
    values = tuple(mechanism_values(mechanism) if values is None else values)
    field = number_field(values, source=mechanism.source)
    w = sp.Symbol(PARAMETER)
    by_label = dict(values)

    def exact(label: str) -> sp.Expr:
        return field.representation[sp.sympify(by_label[label])]

    rows = mechanism.exact_joints()
    n = len(rows)
    names = joint_variables(mechanism.kinds)
    # the products in python-flint polynomials over (joint variables, w): SymPy took most of
    # the time over number fields; w's powers are reduced by its minimal polynomial at the end
    context = flint.fmpq_mpoly_ctx.get((*names, PARAMETER), "degrevlex")
    symbol = dict(zip(names, context.gens()[: len(names)], strict=True))
    w_gen = context.gens()[-1]
    one, zero = context.constant(1), context.constant(0)

    def number(label: str):
        value = sp.Poly(exact(label), w, domain=sp.QQ)
        out = zero
        for (e,), c in value.terms():
            q = sp.Rational(c)
            out += context.constant(flint.fmpq(int(q.p), int(q.q))) * w_gen**e
        return out

    spherical = mechanism.closure.type == "spherical"
    forward, inverse = [], []
    for i, row in enumerate(rows, start=1):
        if i < n or not spherical:
            p, q = number(f"cos(alpha_{i})"), number(f"sin(alpha_{i})")
        else:
            p, q = one, zero  # alpha_n enters no position equation
        a = number(f"a_{i}")
        if row.revolute:
            c, s, d = symbol[f"c{i}"], symbol[f"s{i}"], number(f"d_{i}")
        else:
            c, s, d = number(f"cos(theta_{i})"), number(f"sin(theta_{i})"), symbol[f"d{i}"]
        forward.append(dh_matrix(c, s, p, q, a, d, zero=zero, one=one))
        inverse.append(dh_inverse(c, s, p, q, a, d, zero=zero, one=one))
    return ExactChain(values, field, context, tuple(names), forward, inverse, number)


def loop_ideal(mechanism: Mechanism, *, form: str = "split", values=None) -> LoopIdeal:
    """The loop ideal of a closed chain of revolute and prismatic joints.

    Parameters
    ----------
    mechanism : Mechanism
        3 to 7 joints, any closure.
    form : {"split", "direct"}
        How the closure equations are written (see the module docstring); both give the
        same ideal.
    values : tuple of (str, sympy.Expr), optional
        The labelled exact values to use instead of `mechanism_values` (e.g. rational
        approximations of values of a huge number field).

    Returns
    -------
    LoopIdeal
        In the variables `joint_variables`; over Q(w) if a value is irrational.

    Raises
    ------
    NotAlgebraicError
        If a value entering the equations is not an algebraic number.
    FieldTooLargeError
        If the values generate a field of degree above
        `loopmodes.algebra.fields.LOOP_IDEAL_MAX_DEGREE` (a subclass of NotAlgebraicError).
    ValueError
        If ``form`` is unknown.
    """
    if form not in FORMS:
        raise ValueError(f"form must be one of {', '.join(FORMS)}, got {form!r}")
    chain = exact_chain(mechanism, values=values)
    values, field, context = chain.values, chain.field, chain.context
    names, kinds, n = chain.names, mechanism.kinds, len(chain.forward)
    forward, inverse, number = chain.forward, chain.inverse, chain.number
    spherical = mechanism.closure.type == "spherical"
    one, zero = context.constant(1), context.constant(0)
    w = sp.Symbol(PARAMETER)

    def exact(label: str) -> sp.Expr:
        return field.representation[sp.sympify(dict(values)[label])]

    identity = [[one if r == k else zero for k in range(4)] for r in range(4)]
    if form == "direct":
        left, right = identity, product(forward)
    else:
        k = n // 2
        left, right = product(inverse[:k][::-1]), product(forward[k:])
    closure = mechanism.closure
    if spherical:
        closure = type(closure)(center=(number("S_x"), number("S_y"), number("S_z")))
    equations = closure.equations(left, right)

    minpoly = field.minpoly
    generators = [generator_text(e, names, minpoly) for e in equations]
    generators = [g for g in generators if g != "0"]
    closure_count = len(generators)
    generators += [f"c{i}^2+s{i}^2-1" for i, kind in enumerate(kinds, 1) if kind == "revolute"]
    if minpoly is None:
        ring = Ring(variables=names)
    else:
        ring = Ring(
            variables=names,
            minpoly=_singular_text(minpoly.as_expr(), [w], None, None),
            parameter=PARAMETER,
            parameter_value=field.root_value,
            parameter_expr=field.root,
        )
    return LoopIdeal(
        ring=ring,
        generators=tuple(generators),
        mechanism=mechanism.name,
        form=form,
        values=tuple(values),
        in_field=tuple((label, exact(label)) for label, _ in values),
        closure_count=closure_count,
        kinds=kinds,
    )


def _singular_text(expr: sp.Expr, symbols, w: sp.Symbol | None, minpoly: sp.Poly | None) -> str:
    """Write a polynomial with coefficients in Q[w] / (minpoly) in Singular syntax, scaled
    to integer coefficients (the zero set is the same; Singular misreads ``a*x^2/2``)."""
    reduced_terms = _reduced_terms(expr, symbols, w, minpoly)
    denominators = [
        sp.Rational(c).q
        for _, value in reduced_terms
        for c in (value.all_coeffs() if isinstance(value, sp.Poly) else [value])
    ]
    scale = math.lcm(*denominators) if denominators else 1
    if not reduced_terms:
        return "0"
    names = [str(s) for s in symbols]
    pieces = []
    for monomial, value in reduced_terms:
        if isinstance(value, sp.Poly):
            coefficient_text = _coefficient_text(value * scale)
        else:
            coefficient_text = _rational_text(value * scale)
        pieces.append(_term_text(monomial, coefficient_text, names))
    text = pieces[0]
    for piece in pieces[1:]:
        text += piece if piece.startswith("-") else "+" + piece
    return text


def _reduced_terms(
    expr: sp.Expr, symbols, w: sp.Symbol | None, minpoly: sp.Poly | None
) -> list[tuple[tuple[int, ...], object]]:
    """The terms (monomial in ``symbols``, coefficient) of a polynomial: coefficients are
    rationals, or polynomials in w reduced modulo ``minpoly`` (zero ones dropped)."""
    poly = sp.Poly(sp.expand(expr), *symbols, domain=sp.QQ[w] if w is not None else sp.QQ)
    reduced_terms: list[tuple[tuple[int, ...], object]] = []
    for monomial, coefficient in poly.terms():
        if w is None:
            reduced_terms.append((monomial, sp.Rational(coefficient)))
            continue
        reduced = sp.Poly(coefficient.as_expr(), w, domain=sp.QQ)
        if minpoly is not None:
            reduced = reduced.rem(sp.Poly(minpoly, w, domain=sp.QQ))
        if not reduced.is_zero:
            reduced_terms.append((monomial, reduced))
    return reduced_terms


def _term_text(monomial: tuple[int, ...], coefficient_text: str, names: list[str]) -> str:
    """One term in Singular syntax (``3*c1^2*s2``), a coefficient of 1 or -1 left out."""
    factors = [
        name if power == 1 else f"{name}^{power}"
        for name, power in zip(names, monomial, strict=True)
        if power
    ]
    if not factors:
        return coefficient_text
    if coefficient_text == "1":
        return "*".join(factors)
    if coefficient_text == "-1":
        return "-" + "*".join(factors)
    return coefficient_text + "*" + "*".join(factors)


def generator_text(poly, names, minpoly: sp.Poly | None) -> str:
    """A python-flint polynomial over (names..., w) as a generator: w's powers reduced by
    its minimal polynomial, integer coefficients (`loopmodes.algebra.terms.terms_text`)."""
    terms = {
        tuple(int(x) for x in monomial): Fraction(int(c.p), int(c.q))
        for monomial, c in poly.to_dict().items()
    }
    if minpoly is not None:
        terms = reduce_parameter(terms, minpoly)
    else:
        terms = {m[:-1]: c for m, c in terms.items()}
    if not terms:
        return "0"
    out_names = list(names) + ([] if minpoly is None else [PARAMETER])
    return terms_text(terms, out_names)


def reduce_parameter(terms: dict, minpoly: sp.Poly) -> dict:
    """Terms over (names..., w) with every power of w below the degree of its minimal
    polynomial (``w^D = -(m_0 + ... + m_{D-1} w^{D-1}) / m_D``)."""
    coefficients = [Fraction(int(c)) for c in minpoly.all_coeffs()]  # highest first
    degree = len(coefficients) - 1
    lead = coefficients[0]
    lower = [-c / lead for c in coefficients[1:]]  # w^D = sum lower[k] w^(D-1-k)
    out: dict = {}
    todo = dict(terms)
    while todo:
        monomial, value = todo.popitem()
        if not value:
            continue
        e = monomial[-1]
        if e < degree:
            out[monomial] = out.get(monomial, Fraction(0)) + value
            if not out[monomial]:
                del out[monomial]
            continue
        for k, c in enumerate(lower):
            if c:
                key = (*monomial[:-1], e - 1 - k)
                todo[key] = todo.get(key, Fraction(0)) + value * c
    return out


def field_number_text(value: sp.Expr, parameter: str = PARAMETER) -> str:
    """An element of Q(w), given as a polynomial in w with rational coefficients, as
    Singular text that keeps its value: ``((3/5)+(-1/2)*w^2)``.

    Unlike generators (scaled to integer coefficients, which keeps their zero set), a
    number must not be scaled; every rational is in parentheses, so that Singular never
    reads ``1/2*w^2`` as ``1/(2*w^2)``.
    """
    w = sp.Symbol(parameter)
    poly = sp.Poly(sp.sympify(value), w, domain=sp.QQ)
    pieces = []
    for (exponent,), coefficient in poly.terms():
        q = sp.Rational(coefficient)
        number = f"({q.p}/{q.q})" if q.q != 1 else f"({q.p})"
        pieces.append(number if not exponent else f"{number}*{parameter}^{exponent}")
    return "(" + "+".join(pieces or ["(0)"]) + ")"


def _coefficient_text(poly: sp.Poly) -> str:
    """A polynomial in w as a coefficient: a bare rational, or ``(...)`` around a sum."""
    if poly.degree() <= 0:
        return _rational_text(sp.Rational(poly.LC()))
    w = poly.gens[0]
    inner = _singular_text(poly.as_expr(), [w], None, None)
    return f"({inner})"


def _rational_text(value: sp.Rational) -> str:
    return str(value.p) if value.q == 1 else f"{value.p}/{value.q}"
