"""Exact factoring over the mechanism's field for the structured route: the base
polynomial's irreducible factors (with a cheap modular irreducibility test first), its
content in u, and square roots of field elements.
"""

from __future__ import annotations

import sympy as sp

from loopmodes.errors import AnalysisError
from loopmodes.families.rrrrs.exact import power


def irreducible_factors(primitive, ring_u) -> list:
    """Irreducible factors of the primitive part of B(u, T), with multiplicities.

    Generic mechanisms give an irreducible primitive part, and factoring a bivariate
    polynomial over a number field is slow; irreducibility is first tested cheaply. A
    factorization f = g h specializes to f(u0, T) = g(u0, T) h(u0, T), and reduces modulo
    a prime ideal (p, w - r) of the field to one over GF(p), with the T-degrees kept when
    the leading coefficient survives; so if f(u0, T) reduced mod (p, w - r) is
    irreducible of full degree, f is irreducible (f has no factor in u alone: that is the
    content, removed before). Only otherwise is f factored as a bivariate polynomial.
    """
    degree = primitive.degree(1)
    domain = primitive.ring.domain
    t_ring, t = sp.ring("T", domain)
    for u0 in (sp.Rational(3, 7), sp.Rational(-5, 11)):
        value = domain.convert(u0)
        coeffs = [domain.zero] * (degree + 1)
        for (j, k), c in primitive.terms():
            coeffs[k] += c * value**j
        special = t_ring.zero
        for k, c in enumerate(coeffs):
            special += t_ring.ground_new(c) * power(t, k)
        if not special.is_squarefree:
            break  # a repeated factor (e.g. the folded mode): factor properly
        if _irreducible_modulo_primes(coeffs, domain):
            return [(primitive, 1)]
    return primitive.factor_list()[1]


def _irreducible_modulo_primes(coeffs: list, domain, tries: int = 12) -> bool:
    """True if the polynomial sum coeffs[k] T^k over the field is shown irreducible by
    its reduction modulo some prime ideal (p, w - r) (irreducible of the same degree)."""
    if domain.is_QQ or domain.is_ZZ:
        modulus, reps = [1, 0], [[domain.to_sympy(c)] for c in coeffs]  # w unused
    else:
        modulus = [sp.Rational(x) for x in domain.mod.to_list()]
        reps = [[sp.Rational(x) for x in c.to_list()] for c in coeffs]
    count = 0
    for p in sp.primerange(1009, 20000):
        root = _root_mod(modulus, p) if len(modulus) > 2 else 0
        if root is None:
            continue
        reduced = [_reduce(rep, root, p) for rep in reps]
        if any(r is None for r in reduced) or reduced[-1] % p == 0:
            continue
        poly = sp.Poly(list(reversed(reduced)), sp.Symbol("T"), modulus=p)
        if poly.degree() == len(coeffs) - 1 and poly.is_irreducible:
            return True
        count += 1
        if count >= tries:
            return False
    return False


def _root_mod(modulus: list, p: int) -> int | None:
    """A root mod p of the minimal polynomial (coefficients, highest first), if any."""
    if any(sp.Rational(c).q % p == 0 for c in modulus):
        return None
    ints = [int(sp.Rational(c).p * pow(sp.Rational(c).q, -1, p)) % p for c in modulus]
    poly = sp.Poly(ints, sp.Symbol("w"), modulus=p)
    for factor, _ in poly.factor_list()[1]:
        if factor.degree() == 1:
            a, b = (int(x) % p for x in factor.all_coeffs())
            return (-b * pow(a, -1, p)) % p
    return None


def _reduce(rep: list, root: int, p: int) -> int | None:
    """A field element (coefficients in w, highest first) at w = root, mod p."""
    total = 0
    for c in rep:
        c = sp.Rational(c)
        if c.q % p == 0:
            return None
        total = (total * root + int(c.p) * pow(int(c.q), -1, p)) % p
    return total


def content_in_u(setting, base):
    """Content in u (gcd of the coefficients of the powers of T) and primitive part of a
    polynomial B(u, T) of the setting's ring ``chain.half``."""
    columns: dict[int, object] = {}
    u = setting.ring_u.gens[0]
    for (j, k), c in base.terms():
        columns[k] = columns.get(k, setting.ring_u.zero) + c * u**j
    gcd = None
    for poly in columns.values():
        gcd = poly if gcd is None else gcd.gcd(poly)
    gcd = gcd.monic()
    lifted = setting.chain.half.zero
    uu = setting.chain.half.gens[0]
    for (j,), c in gcd.terms():
        lifted += c * uu**j
    quotient, remainder = base.div(lifted)
    if not remainder.is_zero:
        raise AnalysisError("internal error: content does not divide the base polynomial")
    return gcd, quotient


def is_circle(factor) -> bool:
    """True for 1 + u^2 or 1 + T^2 (from the denominators; no point of the torus)."""
    degrees = [factor.degree(i) for i in range(factor.ring.ngens)]
    if sum(1 for d in degrees if d) != 1 or max(degrees) != 2:
        return False
    i = degrees.index(2)
    g = factor.ring.gens[i]
    return factor.monic() == g * g + factor.ring.one


def square_root(value, ring_x):
    """A square root of a field element in the field, or None."""
    x = ring_x.gens[0]
    for f, _ in (x * x - value).factor_list()[1]:
        if f.degree() == 1:
            return -f.monic().coeff(1) if f.monic().coeff(1) else ring_x.domain.zero
    return None


def is_square(value, ring_x) -> bool:
    return square_root(value, ring_x) is not None and bool(
        sp.sympify(ring_x.domain.to_sympy(value)).is_nonnegative
    )
