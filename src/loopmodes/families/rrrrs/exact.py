"""Exact arithmetic for the structured route: the coefficient field and polynomial rings.

The mechanism's values (`loopmodes.algebra.fields.field_values`: exact where their field
is small, nearby rationals where not) are written once in a primitive element w of their
number field (`loopmodes.algebra.fields.number_field`) and converted into SymPy's algebraic
field Q(w); all further arithmetic runs in sparse polynomial rings over that field, which
is much faster than converting SymPy expressions.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.polys.rings import PolyRing

from loopmodes.algebra.fields import (
    FieldValues,
    NotAlgebraicError,
    field_values,
    number_field,
)
from loopmodes.families.rrrrs.qme import ChainValues, chain_values
from loopmodes.model.mechanism import Mechanism


@dataclass(frozen=True)
class ExactChain:
    """The chain's values as elements of the coefficient field K, and rings over K.

    Attributes
    ----------
    exact : ChainValues
        The same values as SymPy numbers (decimals read exactly, see
        `loopmodes.algebra.fields.mechanism_values`), after the replacements.
    domain : sympy domain
        ``QQ`` or ``QQ<w>``.
    values : ChainValues
        a_i, d_i, cos and sin of alpha_1..alpha_3 (alpha_4 is not needed: zero), S, in K.
    trig : PolyRing
        K[c1, s1, c2, s2].
    half : PolyRing
        K[u, T].
    replaced : tuple of loopmodes.algebra.fields.Replacement
        Values replaced by nearby rationals (not algebraic, or in too large a field).
    """

    exact: ChainValues
    domain: object
    values: ChainValues
    trig: PolyRing
    half: PolyRing
    replaced: tuple = ()

    @property
    def notes(self) -> tuple[str, ...]:
        """One sentence per replaced value."""
        return tuple(r.note() for r in self.replaced)

    def to_sympy(self, element) -> sp.Expr:
        """A field element as a SymPy number."""
        return self.domain.to_sympy(element)

    def from_sympy(self, value: sp.Expr):
        """A SymPy number of the field as an element (slow: only for a few values)."""
        return self.domain.from_sympy(value)


def exact_chain(mechanism: Mechanism, values: FieldValues | None = None) -> ExactChain:
    """Convert the mechanism's values into one number field.

    Parameters
    ----------
    mechanism : Mechanism
    values : FieldValues, optional
        The values to use (default: `loopmodes.algebra.fields.field_values` without a
        degree limit: every algebraic value exact).

    Raises
    ------
    NotAlgebraicError
        If a value is not algebraic.
    InputError
        If the mechanism is not an RRRRS.
    """
    chain_values(mechanism, exact=True)  # validates the RRRRS shape
    if values is None:
        values = field_values(mechanism)
    labelled = values.values
    nf = number_field(labelled, source=mechanism.source, max_degree=None)
    by_label = dict(labelled)
    if nf.root is None:
        domain = sp.QQ
        w = None
    else:
        domain = sp.QQ.algebraic_field(nf.root)
        w = domain.from_sympy(nf.root)
    symbol = sp.Symbol("w")

    def convert(value: sp.Expr):
        rep = nf.representation.get(sp.sympify(value))
        if rep is None:
            raise NotAlgebraicError(f"{mechanism.source}: internal error: {value} not converted")
        poly = sp.Poly(rep, symbol, domain=sp.QQ)
        out = domain.zero
        for (k,), c in poly.terms():
            out += domain.convert(c) * (w**k if k else domain.one)
        return out

    field = ChainValues(
        a=tuple(convert(by_label[f"a_{i}"]) for i in range(1, 5)),
        d=tuple(convert(by_label[f"d_{i}"]) for i in range(1, 5)),
        p=(*(convert(by_label[f"cos(alpha_{i})"]) for i in range(1, 4)), domain.zero),
        q=(*(convert(by_label[f"sin(alpha_{i})"]) for i in range(1, 4)), domain.zero),
        center=tuple(convert(by_label[f"S_{axis}"]) for axis in "xyz"),
    )
    trig = sp.ring("c1,s1,c2,s2", domain)[0]
    half = sp.ring("u,T", domain)[0]
    exact = ChainValues(
        a=tuple(by_label[f"a_{i}"] for i in range(1, 5)),
        d=tuple(by_label[f"d_{i}"] for i in range(1, 5)),
        p=(*(by_label[f"cos(alpha_{i})"] for i in range(1, 4)), sp.Integer(1)),
        q=(*(by_label[f"sin(alpha_{i})"] for i in range(1, 4)), sp.Integer(0)),
        center=tuple(by_label[f"S_{axis}"] for axis in "xyz"),
    )
    return ExactChain(
        exact=exact, domain=domain, values=field, trig=trig, half=half, replaced=values.replaced
    )


def values_in(values: ChainValues, ring: PolyRing) -> ChainValues:
    """The chain's field values as constants of a polynomial ring.

    Arithmetic between field elements of an algebraic field and ring elements works only
    with the ring element on the left; as ring constants every order works.
    """

    def conv(items):
        return tuple(ring.ground_new(x) for x in items)

    return ChainValues(
        a=conv(values.a), d=conv(values.d), p=conv(values.p), q=conv(values.q),
        center=conv(values.center),
    )  # fmt: skip


def halfangle(poly, pairs, target: PolyRing):
    """Multiply a trigonometric polynomial by (1 + t^2)^k per angle and write it in t.

    Parameters
    ----------
    poly : PolyElement
        In a ring whose generators include the cosine and sine of each pair.
    pairs : sequence of (i_cos, i_sin, i_target, k)
        Positions of the cosine and sine among ``poly.ring.gens``, of the half-angle
        tangent among ``target.gens``, and the degree k for that angle (at least the
        degree of ``poly`` in that angle).
    target : PolyRing
        Ring of the result, over the same domain.

    Returns
    -------
    PolyElement of ``target``
        Generators of ``poly`` not named in ``pairs`` must not occur.
    """
    one = target.one
    tables = []
    for _, _, it, k in pairs:
        t = target.gens[it]
        tables.append((_powers(one - t * t, k), _powers(2 * t, k), _powers(one + t * t, k), k))
    used = {i for i_c, i_s, _, _ in pairs for i in (i_c, i_s)}
    total = target.zero
    for monom, coeff in poly.terms():
        if any(e and i not in used for i, e in enumerate(monom)):
            raise ValueError("a generator outside the pairs occurs in the polynomial")
        term = one * coeff
        for (i_c, i_s, _, _), (cos_p, sin_p, den_p, k) in zip(pairs, tables, strict=True):
            i, j = monom[i_c], monom[i_s]
            if i + j > k:
                raise ValueError(f"degree {i + j} exceeds the declared degree {k}")
            term = term * cos_p[i] * sin_p[j] * den_p[k - i - j]
        total += term
    return total


def _powers(p, k: int) -> list:
    out = [p.ring.one]
    for _ in range(k):
        out.append(out[-1] * p)
    return out


def univariate(poly, ring: PolyRing, index: int):
    """A polynomial of a multivariate ring that involves only generator ``index``,
    moved into the univariate ring ``ring``."""
    out = ring.zero
    x = ring.gens[0]
    for monom, coeff in poly.terms():
        if any(e for i, e in enumerate(monom) if i != index):
            raise ValueError("the polynomial involves another generator")
        out += coeff * x ** monom[index]
    return out


def univariate_into(poly, ring, gen):
    """A univariate ring element as a polynomial in ``gen`` of another ring."""
    out = ring.zero
    for (j,), c in poly.terms():
        out += ring.ground_new(c) * power(gen, j)
    return out


def power(p, k: int):
    """p**k in a polynomial ring, with 0**0 = 1."""
    return p.ring.one if k == 0 else p**k
