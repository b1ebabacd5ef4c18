"""Where a component is itself singular: the equations of its singular locus, exactly.

A component C of the configuration set of a revolute loop that the elimination route
(`loopmodes.algebra.torus`) proves is, up to an isomorphism (the two eliminated joints
follow polynomially from the others), the zero set on the torus T of the kept joints of
a few equations g_1, ..., g_r that generate a radical ideal of codimension 1 there (the
hypersurface equation itself, or the two parts A, B of its exponential-coordinate form).
T is smooth, so by the Jacobian criterion a point of C is singular exactly where the
rank of the tangential Jacobian of the g_j drops below 1, i.e. where every derivative

    d g_j / d theta_k = c_k * dg_j/ds_k - s_k * dg_j/dc_k   (k a kept joint)

vanishes. Added to C's prime, these equations cut out its singular locus: the crossings
of two branches of one mode (a change-point four-bar at its flat configuration), cusps,
and the isolated real points of a curve (acnodes). The isomorphism keeps singular points
singular, so they are those of the mode in every joint variable.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from loopmodes.algebra.ring import Ring
from loopmodes.algebra.terms import Terms, polynomial_terms, scaled_to_integers, terms_text


def tangential_derivative(terms: Terms, cosine: int, sine: int) -> Terms:
    """``c * d/ds - s * d/dc`` of a polynomial: its derivative along the circle of one
    joint (``c = cos theta``, ``s = sin theta`` at positions ``cosine`` and ``sine`` of
    the exponent tuples).

    Parameters
    ----------
    terms : Terms
        Exponent tuple -> coefficient.
    cosine, sine : int
        Positions of the joint's c and s in the exponent tuples.

    Returns
    -------
    Terms
    """
    out: dict[tuple[int, ...], Fraction] = {}

    def add(exponent: list[int], value: Fraction) -> None:
        key = tuple(exponent)
        total = out.get(key, Fraction(0)) + value
        if total:
            out[key] = total
        else:
            out.pop(key, None)

    for exponent, coefficient in terms.items():
        if exponent[sine]:  # c * d/ds
            e = list(exponent)
            e[sine] -= 1
            e[cosine] += 1
            add(e, coefficient * exponent[sine])
        if exponent[cosine]:  # - s * d/dc
            e = list(exponent)
            e[cosine] -= 1
            e[sine] += 1
            add(e, -coefficient * exponent[cosine])
    return out


def singular_equations(on_torus: Sequence[str], kept: Sequence[int], ring: Ring) -> tuple[str, ...]:
    """The tangential derivatives of a component's torus equations (see the module
    docstring): with the component's generators they define its singular locus.

    Parameters
    ----------
    on_torus : sequence of str
        The equations g_j of the component on the torus of the kept joints (Singular
        text over ``ring``).
    kept : sequence of int
        The kept joints (1-based).
    ring : Ring
        Ring of the equations (variables ``c_i``, ``s_i``; and ``w`` over Q(w)).

    Returns
    -------
    tuple of str
        The non-zero derivatives, integer coefficients.
    """
    names = list(ring.variables) + ([] if ring.is_rational else [ring.parameter])
    out: list[str] = []
    for text in on_torus:
        terms = polynomial_terms(text, names)
        for joint in kept:
            derivative = tangential_derivative(
                terms, names.index(f"c{joint}"), names.index(f"s{joint}")
            )
            if derivative:
                out.append(terms_text(scaled_to_integers(derivative), names))
    return tuple(dict.fromkeys(out))
