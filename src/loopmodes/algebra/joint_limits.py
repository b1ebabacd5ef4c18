"""Where a joint stops and turns back along a 1-DOF mode: its limit positions, exactly.

A 1-DOF component that the elimination route proves is a curve ``g = 0`` on the torus of
two kept joints a, b (`loopmodes.algebra.torus`; ``g`` the hypersurface equation, or the
two parts A, B of its exponential form), the two eliminated joints following from
polynomial lifts ``c_k = L_c, s_k = L_s``. Along the curve the kept joints move in the
direction ``v = (-dg/dtheta_b, dg/dtheta_a)`` (tangential derivatives,
`loopmodes.algebra.singular_locus`); a joint k is at a limit (a dead-centre position of
that joint, where it stops and turns back, or an inflection of its motion) exactly where
its velocity along v vanishes:

- kept joint a: ``-dg/dtheta_b = 0``; kept joint b: ``dg/dtheta_a = 0``;
- eliminated joint k: ``L_c * (grad L_s . v) - L_s * (grad L_c . v) = 0``.

With the component's prime these equations cut out the limit positions and the singular
points of the curve (where v = 0), which are listed apart. A joint without real limit
positions on the curve turns fully on every real circuit (a crank): on a closed circuit
its angle is a local diffeomorphism onto the circle.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from loopmodes.algebra.ring import Ring
from loopmodes.algebra.terms import polynomial_terms, scaled_to_integers, terms_text


def limit_equations(
    on_torus: Sequence[str],
    kept: tuple[int, int],
    lifts: Sequence[tuple[str, str]],
    joint: int,
    ring: Ring,
) -> tuple[str, ...]:
    """Equations whose common zeros on a 1-DOF component are the limit positions of one
    joint (and the component's singular points).

    Parameters
    ----------
    on_torus : sequence of str
        The curve's equations on the torus of the two kept joints.
    kept : (int, int)
        The kept joints a, b (1-based).
    lifts : sequence of (str, str)
        ``(variable, polynomial)`` for the eliminated joints' ``c_k, s_k`` in the kept
        joints' variables (`loopmodes.algebra.projection.Projection.lifts`).
    joint : int
        The joint (1-based).
    ring : Ring

    Returns
    -------
    tuple of str
        Non-zero equations, integer coefficients (empty if the joint's velocity vanishes
        identically: e.g. a joint held fixed by the mode).
    """
    import flint

    names = list(ring.variables) + ([] if ring.is_rational else [ring.parameter])
    context = flint.fmpq_mpoly_ctx.get(tuple(names), "degrevlex")
    gens = dict(zip(names, context.gens(), strict=True))

    def poly(text: str):
        terms = polynomial_terms(text, names)
        return context.from_dict(
            {e: flint.fmpq(c.numerator, c.denominator) for e, c in terms.items()}
        )

    def turning(p, k: int):  # d/dtheta_k = c_k d/ds_k - s_k d/dc_k
        c, s = f"c{k}", f"s{k}"
        return gens[c] * p.derivative(s) - gens[s] * p.derivative(c)

    a, b = kept
    lifted = dict(lifts)
    out: list[str] = []
    for text in on_torus:
        g = poly(text)
        va, vb = -turning(g, b), turning(g, a)  # the kept joints' velocity along the curve
        if joint == a:
            equation = va
        elif joint == b:
            equation = vb
        else:
            cosine, sine = poly(lifted[f"c{joint}"]), poly(lifted[f"s{joint}"])

            def along(p, va=va, vb=vb):
                return turning(p, a) * va + turning(p, b) * vb

            equation = cosine * along(sine) - sine * along(cosine)
        if not equation.is_zero():
            terms = {
                tuple(int(x) for x in e): Fraction(int(c.p), int(c.q))
                for e, c in equation.to_dict().items()
            }
            out.append(terms_text(scaled_to_integers(terms), names))
    return tuple(dict.fromkeys(out))
