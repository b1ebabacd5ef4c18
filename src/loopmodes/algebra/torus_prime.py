"""The prime ideal on a torus of the component of an irreducible half-angle factor.

A curve or hypersurface of a revolute loop found in half-angle coordinates
``t_i = tan(theta_i / 2)`` (a factor over the mechanism's field) is written back on the
torus of the joints' cosines and sines through exponential coordinates (`torus_prime`),
reduced modulo the circle equations (`modulo_circles`).
"""

from __future__ import annotations

from fractions import Fraction

from loopmodes.algebra.projection import Projection
from loopmodes.algebra.terms import polynomial_terms, terms_text


def torus_prime(factor: str, projection: Projection) -> tuple[str, ...]:
    """The prime ideal on the torus of the component of an irreducible half-angle factor.

    With ``z_i = c_i + i s_i = exp(i theta_i)``, ``t_i = -i (z_i - 1) / (z_i + 1)``; so
    ``g(z) = prod (z_i + 1)^(d_i) f(t(z))`` (d_i the degree of f in t_i) is a polynomial
    whose zero set on the torus is the closure of f's zero set: at ``z_i = -1``
    (``theta_i = pi``) g is ``(2 i)^(d_i)`` times f's leading coefficient in t_i, not
    identically zero, so g has no component there. Over Q(w)(i) the torus ring is the
    Laurent ring in the z_i, a unique factorisation domain, and (g) is the radical ideal
    of the component (g is square-free as f is). Writing ``g(c + i s) = A + i B`` with A
    and B over the mechanism's field: since f has real coefficients,
    ``A - i B = z^(-d) g`` on the torus, so ``(A, B) = (g)`` there, and
    ``(A, B, circle equations)`` is the prime (the contraction of a radical ideal whose
    primes are conjugate).

    Parameters
    ----------
    factor : str
        An irreducible polynomial in the half-angle variables (Singular text), not a
        constant and not ``1 + t_i^2``.
    projection : Projection

    Returns
    -------
    tuple of str
        A and B (those not zero), reduced modulo the circle equations, in the
        mechanism's ring (integer coefficients).
    """
    import flint

    half = projection.half_angle
    rational = half.is_rational
    names = list(half.variables) + ([] if rational else [half.parameter])
    terms = polynomial_terms(factor, names)
    kept = projection.kept
    m = len(kept)
    degrees = [max((e[k] for e in terms), default=0) for k in range(m)]
    ring = projection.ring
    out_names = list(ring.variables) + ([] if rational else [ring.parameter])
    context = flint.fmpq_mpoly_ctx.get((*out_names, "I"), "degrevlex")
    gens = dict(zip((*out_names, "I"), context.gens(), strict=True))
    unit = gens["I"]
    pieces = []
    for k, joint in enumerate(kept):
        z = gens[f"c{joint}"] + unit * gens[f"s{joint}"]
        d = degrees[k]
        pieces.append([(-unit) ** a * (z - 1) ** a * (z + 1) ** (d - a) for a in range(d + 1)])
    g = context.from_dict({})
    for exponent, coefficient in terms.items():
        term = context.constant(flint.fmpq(coefficient.numerator, coefficient.denominator))
        if not rational:
            term *= gens[half.parameter] ** exponent[m]
        for k in range(m):
            term *= pieces[k][exponent[k]]
        g += term
    real: dict[tuple[int, ...], Fraction] = {}
    imaginary: dict[tuple[int, ...], Fraction] = {}
    for monomial, value in g.to_dict().items():
        *rest, e = (int(x) for x in monomial)
        sign = -1 if e % 4 in (2, 3) else 1
        target = real if e % 2 == 0 else imaginary
        key = tuple(rest)
        target[key] = target.get(key, Fraction(0)) + sign * Fraction(int(value.p), int(value.q))
    out = []
    for part in (real, imaginary):
        reduced = modulo_circles(part, out_names, kept)
        if reduced:
            out.append(terms_text(reduced, out_names))
    return tuple(out)


def modulo_circles(terms: dict, names: list[str], joints) -> dict:
    """The normal form modulo the circle equations: every ``c_i^2`` replaced by
    ``1 - s_i^2`` until no c_i has exponent 2 or more."""
    index = {name: k for k, name in enumerate(names)}
    todo = dict(terms)
    for joint in joints:
        c, s = index[f"c{joint}"], index[f"s{joint}"]
        done: dict[tuple[int, ...], Fraction] = {}
        while todo:
            monomial, value = todo.popitem()
            if not value:
                continue
            if monomial[c] < 2:
                done[monomial] = done.get(monomial, Fraction(0)) + value
                continue
            lower = list(monomial)
            lower[c] -= 2
            plain = tuple(lower)
            lower[s] += 2
            shifted = tuple(lower)
            todo[plain] = todo.get(plain, Fraction(0)) + value
            todo[shifted] = todo.get(shifted, Fraction(0)) - value
        todo = done
    return {k: v for k, v in todo.items() if v}
