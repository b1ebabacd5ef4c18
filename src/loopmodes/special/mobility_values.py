"""Where a family of loops gains a motion it has nowhere else, exactly (any number of joints).

With the family coordinate u (the free length itself, or tan(alpha/2) for a free twist) as
one more variable, the loop equations of every member together define one variety W in
(c_1, s_1, ..., c_n, s_n, u); a member's configuration set is the fibre of W over its
value. Singular's ``minAssGTZ`` over Q gives W's irreducible components P:

- a component with ``P ∩ Q[u] != 0`` lies over the roots of that polynomial only: a mode
  (or an assembly) that those members have and no other member has, e.g. the folded
  2-DOF mode of a Sarrus linkage with equal links;
- a component with ``P ∩ Q[u] = 0`` exists for all but finitely many values, and its
  fibre over any value is of pure dimension ``dim P - 1`` (a proper hypersurface section
  of an irreducible variety): it can never give a member a mode of more DOF.

So the roots of the first kind are exactly the values at which a member has a component
that the members around it do not have (a gain of mobility, a kinematotropic member).

What this does *not* prove: that nothing else changes between those values. Inside the
components that exist for every value, modes can split or join (a four-bar's parallelogram
value) and circuits or transitions change, at values this argument does not locate; the
members between the values are analysed at one rational member per interval only. The
answer is therefore never called certified (`loopmodes.special.special_values`).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.parametric import NotTreated, OneParameter, U, family_data, u_numerators
from loopmodes.algebra.parse import parse_polynomial
from loopmodes.algebra.singular import SingularFailed, run_singular
from loopmodes.kinematics.chain import dh_inverse, dh_matrix, product
from loopmodes.model.mechanism import Mechanism
from loopmodes.special.candidates import Exceptional, irreducible_factors

_BEGIN, _END = "@@BEGIN", "@@END"


@dataclass(frozen=True)
class FamilyIdeal(OneParameter):
    """The loop equations of a whole one-parameter family, u among the variables.

    Attributes
    ----------
    coordinates : tuple of Coordinate
        The free parameter and its coordinate u.
    variables : tuple of str
        The loop variables ``c1, s1, ..., cn, sn`` (then u).
    generators : tuple of str
        Singular text over Q in ``variables`` and u, integer coefficients.
    exceptional : tuple of sympy.Poly
        Polynomials in u whose zeros are values where the equations were divided by zero
        (denominators of the twists' cosines and sines).
    geometry : str
        What kind of loop, for the proof.
    """

    coordinates: tuple
    variables: tuple[str, ...]
    generators: tuple[str, ...]
    exceptional: tuple[sp.Poly, ...]
    geometry: str

    def describe(self) -> str:
        """One sentence for the proof."""
        return (
            f"{self.geometry}; {self.coordinates[0].text()}; the loop equations in "
            f"{', '.join(self.variables)} and u"
        )


def family_ideal(mechanism: Mechanism, parameter: str) -> FamilyIdeal:
    """The family's loop equations with its coordinate u as a variable.

    Raises
    ------
    loopmodes.algebra.parametric.NotTreated
        For two parameters, a closure other than rigid, fixed values outside Q.
    """
    if not isinstance(parameter, str):
        raise NotTreated("special curves of two parameters are computed for four-bars only")
    if mechanism.closure.type != "rigid":
        raise NotTreated(
            "the exact special values are computed for loops with a rigid closure; this "
            f"is a {mechanism.n_joints}-joint loop with a {mechanism.closure.type} closure "
            "(use 'loopmodes sweep' for a grid of members)"
        )
    data = family_data(mechanism, parameter)
    n = mechanism.n_joints
    cs = [(sp.Symbol(f"c{i}"), sp.Symbol(f"s{i}")) for i in range(1, n + 1)]
    rows = [(c, s, p, q, a, d) for (c, s), (p, q), (a, d)
            in zip(cs, data.cos_sin, data.lengths, strict=True)]  # fmt: skip
    # split as the loop ideal is (`loopmodes.algebra.polynomials.loop_ideal`)
    k = n // 2
    inverse_left = product([dh_inverse(*row) for row in rows[:k]][::-1])
    right = product([dh_matrix(*row) for row in rows[k:]])
    variables = tuple(name for pair in cs for name in map(str, pair))
    symbols = [s for pair in cs for s in pair] + [U]
    generators, denominators = [], []
    for equation in mechanism.closure.equations(inverse_left, right):
        numerator, denominator = sp.fraction(sp.together(sp.expand(equation)))
        denominators.append(denominator)
        text = _integer_text(sp.expand(numerator), symbols)
        if text != "0":
            generators.append(text)
    generators += [f"c{i}^2+s{i}^2-1" for i in range(1, n + 1)]
    exceptional = u_numerators([*denominators, *data.denominators])
    return FamilyIdeal(data.coordinates, variables, tuple(generators), tuple(exceptional),
                       f"{n}-joint loop of revolute joints, rigid closure")  # fmt: skip


def mobility_exceptional(family: FamilyIdeal, *, timeout: float, cancel=None) -> Exceptional:
    """The values over which a component of the family's variety lies (module docstring),
    as irreducible factors over Q, with the construction's exceptional polynomials.

    Raises
    ------
    SingularError
        From the Singular run (a time-out included).
    """
    run = run_singular(_script(family), timeout=timeout, cancel=cancel)
    vertical = _read(run.output)
    return Exceptional(factors=irreducible_factors([*vertical, *family.exceptional]), singular=())


def _integer_text(expr: sp.Expr, symbols) -> str:
    """A polynomial over Q as Singular text with integer coefficients (its denominators
    cleared: Singular misreads ``x/2``)."""
    if expr == 0:
        return "0"
    try:
        poly = sp.Poly(expr, *symbols, domain=sp.QQ)
    except (sp.PolynomialError, sp.CoercionFailed):
        raise NotTreated("the special values of this family are computed for fixed values in "
                         "Q (cos and sin of the twists included)") from None  # fmt: skip
    _, poly = poly.clear_denoms()
    return str(poly.as_expr()).replace("**", "^")


def _script(family: FamilyIdeal) -> str:
    variables = ",".join([*family.variables, "u"])
    product = "*".join(family.variables)
    return "\n".join([
        'LIB "primdec.lib";', f"ring R=0,({variables}),dp;", "short=0;",
        f"ideal I={','.join(family.generators)};", "list L=minAssGTZ(I);", "ideal E; int i;",
        f'print("{_BEGIN}");',
        "for (i=1; i<=size(L); i++) {",
        f"  E=eliminate(L[i],{product});",
        '  if (E[1]!=0) { print("@@V "+string(E)); }',
        "}",
        f'print("{_END}");',
    ])  # fmt: skip


def _read(output: str) -> list[sp.Poly]:
    lines = [line.strip() for line in output.splitlines()]
    try:
        body = lines[lines.index(_BEGIN) + 1 : lines.index(_END)]
    except ValueError:
        raise SingularFailed("special values: incomplete Singular output", output=output) from None
    out = []
    for line in body:
        if line.startswith("@@V "):
            g = sp.Integer(0)
            for generator in line[4:].split(","):
                g = sp.gcd(g, parse_polynomial(generator, {"u": U}))
            out.append(sp.Poly(g, U, domain=sp.QQ))
    return out
