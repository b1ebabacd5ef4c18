"""The exact setting of one structured decomposition: the chain over its field, the case,
the rings, and the field's elements as high-precision numbers.

One `ExactSetting` is made per decomposition (`exact_setting`), and one more per
conjugate embedding of a field extended by a fixed angle (`loopmodes.families.rrrrs.sheets`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mpmath
import numpy as np
import sympy as sp

from loopmodes.families.rrrrs.base_text import poly_text, raw_text
from loopmodes.families.rrrrs.exact import ExactChain, values_in
from loopmodes.families.rrrrs.pieces import BinaryForm, CurveBase
from loopmodes.families.rrrrs.qme import ChainValues
from loopmodes.families.rrrrs.subchain import k_forms

PRECISION = 50
"""Decimal digits of the high-precision values kept with each piece."""


@dataclass(frozen=True)
class ExactSetting:
    """The exact data every step of a structured decomposition reads.

    Attributes
    ----------
    chain : ExactChain
        The chain's values over the coefficient field and the rings over it.
    case : {"quartic", "parallel34", "a3zero"}
        The projection onto (theta_1, theta_2): 1:1 (quartic), or 2:1 when joints 3 and 4
        are parallel or a_3 = 0.
    values_mp : ChainValues
        The chain's values at `PRECISION` digits.
    embedding : mpmath.mpc or None
        The value of the field's primitive element in the embedding used for numbers
        (None: the field's real embedding as given).
    describe : bool
        Whether polynomials in texts are factored for reading.
    ring_u, ring_x : PolyRing
        Univariate rings over the field (in u = tan(theta_1/2), and in a parameter x).
    k1, k2 : PolyElement
        K1 and K2 of the sub-chain (`loopmodes.families.rrrrs.subchain.k_forms`) in
        (c1, s1, c2, s2).
    """

    chain: ExactChain
    case: str
    values_mp: ChainValues
    embedding: object
    describe: bool
    ring_u: object
    ring_x: object
    k1: object
    k2: object

    @property
    def field(self):
        """The coefficient field K (a SymPy domain)."""
        return self.chain.domain

    @property
    def values(self) -> ChainValues:
        """The chain's values as elements of K."""
        return self.chain.values

    @property
    def poly_text(self) -> Callable[[object], str]:
        """How a polynomial is printed: factored for reading, or as it is."""
        return poly_text if self.describe else raw_text

    def known_theta4(self):
        """The coordinate of theta_4 known rationally over the base (c4, or s4 when joints
        3 and 4 are parallel), as a polynomial in (c1, s1, c2, s2) over the field, its name,
        and its degrees e1, e2 in (c1, s1) and (c2, s2)."""
        v, K = self.values, self.field
        a3, a4, q3 = v.a[2], v.a[3], v.q[2]
        if self.case == "parallel34":
            known, coordinate = self.k2 * (K.one / (a3 * a4)), "s4"
        else:
            known, coordinate = self.k1 * (K.one / (q3 * a4)), "c4"
        e1 = max((m[0] + m[1] for m in known.monoms()), default=0)
        e2 = max((m[2] + m[3] for m in known.monoms()), default=0)
        return known, coordinate, e1, e2

    def number(self, element) -> mpmath.mpc:
        """A field element as a number at `PRECISION` digits, in the setting's embedding
        (default: the field's real one; else the value `embedding` of the primitive
        element)."""
        if self.embedding is None:
            return mpmath.mpc(sp.N(self.field.to_sympy(element), PRECISION + 10))
        with mpmath.workdps(PRECISION):
            return value_at(element, self.embedding)

    def form(self, poly, degree: int) -> BinaryForm:
        """A univariate polynomial over the field as a binary form of the given degree."""
        with mpmath.workdps(PRECISION):
            coeffs = [mpmath.mpc(0)] * (degree + 1)
            for (j,), c in poly.terms():
                coeffs[j] = self.number(c)
            return BinaryForm(coefficients=tuple(complex(c) for c in coeffs), mp=tuple(coeffs))

    def curve_base(self, poly, du: int, dt: int, text: str) -> CurveBase:
        """A base curve poly(u, T) = 0 of bidegree (du, dt), with its coefficients as
        numbers (double and `PRECISION` digits)."""
        coeffs = np.zeros((du + 1, dt + 1), dtype=complex)
        mp = [[mpmath.mpc(0) for _ in range(dt + 1)] for _ in range(du + 1)]
        for (j, k), c in poly.terms():
            value = self.field.to_sympy(c)
            coeffs[j, k] = complex(sp.N(value, 20))
            mp[j][k] = mpmath.mpc(sp.N(value, PRECISION + 10))
        coeffs.setflags(write=False)
        return CurveBase(poly=poly, degree_u=du, degree_t=dt, coefficients=coeffs,
                         mp=tuple(tuple(r) for r in mp), text=text)  # fmt: skip


def exact_setting(
    chain: ExactChain, case: str, values_mp: ChainValues, embedding=None, describe: bool = True
) -> ExactSetting:
    """The setting of a decomposition of ``chain`` (see `ExactSetting`)."""
    c1, s1, c2, s2 = chain.trig.gens
    k1, k2 = k_forms(values_in(chain.values, chain.trig), c1, s1, c2, s2)
    return ExactSetting(
        chain=chain, case=case, values_mp=values_mp, embedding=embedding, describe=describe,
        ring_u=sp.ring("u", chain.domain)[0], ring_x=sp.ring("x", chain.domain)[0],
        k1=k1, k2=k2,
    )  # fmt: skip


def value_at(element, root):
    """An element of an algebraic field at a value of its primitive element."""
    total = mpmath.mpc(0)
    for c in element.to_list():  # highest power first
        total = total * root + mpmath.mpf(sp.Rational(c).p) / sp.Rational(c).q
    return total
