"""A polynomial that vanishes on a loop's curve and not on its isolated configurations.

The Noether-position check (`loopmodes.algebra.noether`) splits the torsion of a curve's
coordinate ring off with a polynomial h in the linear form X: every configuration off
``V(I : h^infinity)`` lies over a root of h. In a block order h comes from the Gröbner
basis itself; in a degree order (often much faster, e.g. the line-symmetric Bricard: 3.5
s against 15 s) it does not, and this module gives what finds it: a polynomial f on the
torus of the first two kept joints that vanishes on the projection of every curve of the
configuration set. Then ``Z = I : f^infinity`` holds the isolated configurations whose
projection is off ``f = 0``, and h is the eliminant of X in Z.

f is only a hint: the proof never trusts it. If it missed a curve, Z is not finite; if it
vanished at an isolated configuration, the torsion there is not split off and the module
is not free. Either way the check declines.

f is found as the gcd of the elimination ideal onto the two joints (msolve over Q, whose
lift to Q is probabilistic: hence only a hint) written in half-angle coordinates
``t = tan(theta / 2)``: the curves' projection is a curve there, the isolated
configurations' projection finitely many points, so the gcd is the curves' equation.
"""

from __future__ import annotations

from dataclasses import dataclass

from loopmodes.algebra.msolve import MsolveError, MsolveSystem, elimination_basis
from loopmodes.algebra.projection import Projection
from loopmodes.algebra.terms import Terms, polynomial_terms
from loopmodes.algebra.torus_prime import torus_prime


@dataclass(frozen=True)
class CurveHint:
    """The curves' equation on the first two kept joints (not proved: a hint).

    Attributes
    ----------
    joints : (int, int)
        The two kept joints (1-based).
    half_angle : str
        Its square-free part in their half-angle variables (Singular text, over Q).
    torus : tuple of str
        Its exponential form on the torus (`loopmodes.algebra.torus_prime.torus_prime`:
        one or two polynomials in the two joints' cosines and sines); ``torus[0]`` is f.
    """

    joints: tuple[int, int]
    half_angle: str
    torus: tuple[str, ...]


def curve_hint(
    projection: Projection, *, timeout: float, joints: tuple[int, int] | None = None
) -> CurveHint | None:
    """f (see the module docstring) and its half-angle form, or None.

    Parameters
    ----------
    projection : Projection
        Over Q, with at least three kept joints.
    timeout : float
        Seconds for msolve.
    joints : (int, int), optional
        The two kept joints (1-based) to project onto; the first two if omitted.

    Returns
    -------
    CurveHint or None
        None if the curves do not project to a curve on those two joints (constant
        joints) or msolve did not answer.
    """
    import flint

    kept = list(projection.kept)
    first, second = joints or (kept[0], kept[1])
    pair = [f"c{first}", f"s{first}", f"c{second}", f"s{second}"]
    y = list(projection.kept_variables)
    order = (*(v for v in y if v not in pair), *pair)
    polynomials = tuple(
        polynomial_terms(p, order) for p in (*projection.conditions, *projection.kept_circles)
    )
    try:
        basis = elimination_basis(MsolveSystem(order, polynomials), len(y) - 4, timeout=timeout)
    except MsolveError:
        return None
    names = (f"t{first}", f"t{second}")
    context = flint.fmpq_mpoly_ctx.get(names, "degrevlex")
    gcd = None
    for terms in basis:
        half = _half_angle(terms, context)
        if half != 0:
            gcd = half if gcd is None else gcd.gcd(half)
    if gcd is None:
        return None
    for circle in (1 + context.gens()[0] ** 2, 1 + context.gens()[1] ** 2):
        while gcd.total_degree() > 0:
            quotient, remainder = divmod(gcd, circle)
            if remainder != 0:
                break
            gcd = quotient
    if gcd.total_degree() < 1:
        return None
    half_angle = str(gcd).replace("**", "^")
    return CurveHint((first, second), half_angle, torus_prime(half_angle, projection))


def _half_angle(terms: Terms, context):
    """A polynomial in ``c1, s1, c2, s2`` (exponent tuples of length 4) in half-angle
    coordinates, its denominators ``(1 + t_i^2)^(d_i)`` cleared (flint polynomial)."""
    import flint

    t1, t2 = context.gens()
    d1 = max(e[0] + e[1] for e in terms)
    d2 = max(e[2] + e[3] for e in terms)
    out = context.from_dict({})
    for (a1, b1, a2, b2), c in terms.items():
        out += (
            flint.fmpq(c.numerator, c.denominator)
            * (1 - t1**2) ** a1 * (2 * t1) ** b1 * (1 + t1**2) ** (d1 - a1 - b1)
            * (1 - t2**2) ** a2 * (2 * t2) ** b2 * (1 + t2**2) ** (d2 - a2 - b2)
        )  # fmt: skip
    return out
