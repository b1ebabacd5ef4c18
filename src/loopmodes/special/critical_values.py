"""Where a member of a family has a configuration that is not a regular point, exactly.

The members of a one-parameter family are the fibres W_u of one variety W in (joints, u)
(`loopmodes.special.mobility_values`). Write the loop as a map F(theta, u) into the group
of motions (a rigid closure) or into space (the centre of a spherical closure), W = F^-1
of the identity (of the centre's place). Its differential in the base frame is the loop
Jacobian J (a twist per joint, `loopmodes.algebra.twist_jacobian`) and one more column
eta for u (the twists of the D-H values that move with u: a slide along x_i for a_i,
along z_(i-1) for d_i, a turn about x_i for alpha_i). Let R be the number of rows of
[J | eta] that are not identically zero as polynomials, off the loop too (three for a
planar or spherical loop, six for a spatial one, three for a spherical closure), so that
rank [J | eta] <= R everywhere. Call a configuration *regular* when rank J = R there.

Near a regular configuration F has constant rank R (it cannot rise above R nor, near
it, drop), so by the constant rank theorem W is there a smooth manifold of dimension
n + 1 - R, and since J alone has the rank of [J | eta] the projection to u is a
submersion on it: the member is smooth of dimension d = n - R there. The configurations
that are not regular are those of W with a left null vector lambda of J's R rows
(lambda^T J = 0, lambda on each chart of the projective space of the rows); Singular
eliminates every joint and lambda from them (exact, over Q, the fixed values' primitive
element w among the variables, so the answer holds for all its conjugates), leaving a
polynomial e(u) (the product over the charts). If e is not zero, then for every real u
with e(u) != 0 every configuration of W_u, real or complex, is regular; its real ones
form a compact smooth manifold of dimension d (the joints are angles), so over an
interval free of roots of e the projection is a proper submersion and (Ehresmann) the
members' real configuration sets are all diffeomorphic: the same number of real
circuits, all of d DOF, and no transition, singular or isolated configuration (for
d = 0: the same number of real assemblies). A member that gains mobility has no regular
configuration, so its value is a root of e too.

What it does not give: which circuits share a mode (a complex component) may change
where components meet at infinity (a bond); that is checked at one member per interval.
When e = 0 (an overconstrained family such as the Sarrus linkage's, whose members all
have rank below R, or singular configurations that every member has) or R > n (rigid
members in space) the argument does not apply and says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.parametric import NotTreated
from loopmodes.algebra.parse import parse_polynomial
from loopmodes.algebra.singular import (
    BEGIN,
    END,
    SingularFailed,
    between_markers,
    run_singular_processor_limited,
)
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.special.candidates import irreducible_factors
from loopmodes.special.mobility_values import FamilyIdeal

_W = "w"
SINGULAR_SECONDS = 10.0
"""Processor seconds for Singular's exact elimination (at most `SHARE` of the time left)."""
SHARE = 0.25
"""msolve's processor time, when Singular did not finish: this share of the time left."""
SINGULAR = "Singular's eliminate over Q, exact"
MSOLVE = (
    "msolve's elimination over Q, multi-modular: exact arithmetic, correct with high "
    "probability but not checked (Singular did not finish)"
)
MULTIPLIERS = 6
"""Variables of a left null vector of the loop Jacobian (its rows at most)."""


@dataclass(frozen=True)
class CriticalValues:
    """The values over which a member has a configuration that is not regular.

    Attributes
    ----------
    factors : tuple of sympy.Poly
        The irreducible factors over Q (monic, in u) of the eliminant e(u).
    rank : int
        R, the rank of the loop Jacobian at a regular configuration (the generic
        members have n - R DOF).
    """

    factors: tuple[sp.Poly, ...]
    rank: int
    engine: str = SINGULAR
    """How the eliminants were computed (`SINGULAR` or `MSOLVE`), for the proof."""


def critical_values(mechanism: Mechanism, family: FamilyIdeal, *,
                    deadline: Deadline) -> CriticalValues:  # fmt: skip
    """The eliminant of the configurations that are not regular (module docstring).

    Parameters
    ----------
    mechanism : Mechanism
        A member (for its closure and joint kinds).
    family : FamilyIdeal
        The family's loop equations and D-H table.
    deadline : Deadline

    Raises
    ------
    loopmodes.algebra.parametric.NotTreated
        When the argument does not apply (e = 0) or the elimination did not finish in its
        processor time (`SHARE` of the time left); the message says which.
    SingularError
        From the Singular run (a wall-clock time-out included).
    """
    from loopmodes.algebra.polynomials import generator_text
    from loopmodes.algebra.twist_jacobian import loop_columns

    chain, names, minpoly = _chain(mechanism, family)
    rows = _rows(mechanism, chain, family)
    rank = len(rows)
    if rank > len(family.variables) // 2:
        raise NotTreated(
            f"the loop Jacobian has {rank} rows that are not zero and fewer columns: its "
            "members are rigid and the argument by regular configurations is not made "
            "for them"
        )
    columns = loop_columns(mechanism, chain)
    multipliers = chain.context.gens()[len(names) - MULTIPLIERS : len(names)]
    charts = []
    for chart in range(rank):  # lambda_k = 0 before the chart's, 1 at it, free after
        weights = [chain.context.constant(0)] * chart + [chain.context.constant(1)]
        weights += list(multipliers[chart + 1 : rank])
        deadline.check("the loop Jacobian's left null vectors")
        charts.append([generator_text(sum((w * col[r] for w, r in zip(weights, rows,
                                                                        strict=True)),
                                          chain.context.constant(0)), names, minpoly)
                       for col in columns])  # fmt: skip
    eliminants, isolated, engine = _eliminate(family, charts, deadline)
    if isolated:
        raise NotTreated(
            "the values over which a configuration is not regular include isolated points "
            "of the parameter plane besides curves; the special curves of this family are "
            "not computed"
        )
    if any(e == 0 for e in eliminants):
        raise NotTreated(
            f"the configurations where the loop Jacobian's rank is below {rank} (its rows "
            "that are not zero) lie over every value of the parameter, complex ones "
            "perhaps (an overconstrained loop, or singular configurations every member "
            "has): the argument by regular configurations does not apply"
        )
    symbols = tuple(c.symbol for c in family.coordinates)
    return CriticalValues(irreducible_factors(eliminants, symbols), rank, engine)


def _eliminate(family: FamilyIdeal, charts: list[list[str]], deadline: Deadline):
    """Each chart's eliminant and whether isolated points are left (two coordinates), by
    Singular (exact) within `SINGULAR_SECONDS` of processor time, else by msolve's
    multi-modular elimination (probabilistic) within `SHARE` of the time left; and which
    of the two answered (the text for the proof).

    Raises
    ------
    NotTreated
        When neither finishes in its processor time.
    """
    from loopmodes.algebra.msolve import MsolveError, MsolveSystem, elimination_basis
    from loopmodes.algebra.singular import SingularProcessorLimit
    from loopmodes.algebra.terms import polynomial_terms, terms_text
    from loopmodes.limits import ProcessorAllowance

    first = min(SINGULAR_SECONDS, SHARE * deadline.remaining())
    try:
        run = run_singular_processor_limited(
            _script(family, charts), processor_seconds=first, timeout=deadline.remaining()
        )
    except SingularProcessorLimit:
        pass
    else:
        eliminants, isolated = _read(run.output, len(charts), family.symbols)
        return eliminants, isolated, SINGULAR
    names = _eliminated(family)
    order = (*names, *family.symbols)
    seconds = SHARE * deadline.remaining()
    allowance = ProcessorAllowance(seconds, deadline)
    symbols = {name: sp.Symbol(name) for name in family.symbols}
    eliminants, isolated = [], False
    try:
        for equations in charts:
            polynomials = tuple(polynomial_terms(p, order) for p in
                                (*family.generators, *family.relations, *equations))  # fmt: skip
            system = MsolveSystem(order, polynomials)
            basis = elimination_basis(system, len(names), timeout=deadline.remaining(),
                                      allowance=allowance)  # fmt: skip
            parts = [sp.expand(parse_polynomial(terms_text(b, family.symbols), symbols))
                     if b else sp.Integer(0) for b in basis]  # fmt: skip
            eliminants.append(sp.gcd_list(parts) if len(parts) > 1 else parts[0])
            isolated |= len(family.symbols) == 2 and len(parts) > 1
    except MsolveError as exc:
        raise NotTreated(
            f"the configurations that are not regular were not eliminated: Singular not "
            f"within {first:.0f} s of processor time, msolve not within {seconds:.0f} s "
            f"(a quarter of the time left; {exc})"
        ) from None
    return eliminants, isolated, MSOLVE


def _chain(mechanism: Mechanism, family: FamilyIdeal):
    """The family's D-H transforms as python-flint polynomials over (joints, quantities,
    w), the ring's names without w, and w's minimal polynomial (None over Q)."""
    import flint

    from loopmodes.algebra.polynomials import ExactChain
    from loopmodes.kinematics.chain import dh_inverse, dh_matrix

    names = (*family.variables, *family.quantities, *_multipliers())
    context = flint.fmpq_mpoly_ctx.get((*names, _W), "degrevlex")
    gens = dict(zip((*names, _W), context.gens(), strict=True))
    one, zero = context.constant(1), context.constant(0)

    def flint_of(value: sp.Expr):
        text = str(sp.expand(value)).replace("**", "^")
        return flint.fmpq_mpoly(text, context) if text != "0" else zero

    forward, inverse, lengths = [], [], {}
    for i, (p, q, a, d) in enumerate(family.table, start=1):
        c, s = gens[f"c{i}"], gens[f"s{i}"]
        p, q, a, d = (flint_of(x) for x in (p, q, a, d))
        lengths[f"a_{i}"], lengths[f"d_{i}"] = a, d
        forward.append(dh_matrix(c, s, p, q, a, d, zero=zero, one=one))
        inverse.append(dh_inverse(c, s, p, q, a, d, zero=zero, one=one))
    for axis, x in zip("xyz", family.center or (), strict=False):  # a spherical closure
        lengths[f"S_{axis}"] = flint_of(x)

    def number(label: str):
        return lengths[label]

    chain = ExactChain((), None, context, names, forward, inverse, number)
    minpoly = None
    if family.minpoly:
        w = sp.Symbol(_W)
        minpoly = sp.Poly(parse_polynomial(family.minpoly, {_W: w}), w, domain=sp.QQ)
    return chain, names, minpoly


def _rows(mechanism: Mechanism, chain, family: FamilyIdeal) -> tuple[int, ...]:
    """The rows of [J | eta] (forward frames, off the loop too) that are not identically
    zero: all three for a spherical closure."""
    from loopmodes.algebra.twist_jacobian import loop_columns
    from loopmodes.kinematics.chain import dh_matrix, product

    if mechanism.closure.type == "spherical":
        return tuple(range(3))
    columns = loop_columns(mechanism, chain, forward=True)
    context = chain.context
    one, zero = context.constant(1), context.constant(0)
    moving = set(family.quantities)
    for i, row in enumerate(family.table):
        before = product(chain.forward[:i]) if i else None
        p, q, a, d = (str(x) in moving for x in row)
        c, s = chain.forward[i][0][0], chain.forward[i][1][0]
        a_i, d_i = chain.number(f"a_{i + 1}"), chain.number(f"d_{i + 1}")
        if p or q:  # alpha_i: a turn about x_i through O_i
            at = _frame(before, dh_matrix(c, s, one, zero, a_i, d_i, zero=zero, one=one))
            columns.append(_turn(at, 0))
        if a:  # a_i: a slide along x_i
            at = _frame(before, dh_matrix(c, s, one, zero, zero, d_i, zero=zero, one=one))
            columns.append([zero, zero, zero, *(at[r][0] for r in range(3))])
        if d:  # d_i: a slide along z_(i-1)
            z = [before[r][2] for r in range(3)] if before else [zero, zero, one]
            columns.append([zero, zero, zero, *z])
    return tuple(r for r in range(6) if any(col[r] != 0 for col in columns))


def _frame(before, transform):
    """``before * transform`` (``before`` None: the base frame)."""
    from loopmodes.kinematics.chain import multiply

    return transform if before is None else multiply(before, transform)


def _turn(frame, axis: int) -> list:
    """The twist of a turn about a frame's axis (0: x) through its origin."""
    z = [frame[r][axis] for r in range(3)]
    p = [frame[r][3] for r in range(3)]
    return [*z, p[1] * z[2] - p[2] * z[1], p[2] * z[0] - p[0] * z[2], p[0] * z[1] - p[1] * z[0]]


def _multipliers() -> tuple[str, ...]:
    """The names of a left null vector's entries."""
    return tuple(f"l{k}" for k in range(1, MULTIPLIERS + 1))


def _eliminated(family: FamilyIdeal) -> tuple[str, ...]:
    """The variables eliminated: joints, quantities, w, the null vector's entries."""
    return (*family.variables, *family.quantities, *family.extra, *_multipliers())


def _script(family: FamilyIdeal, charts: list[list[str]]) -> str:
    """Per chart, eliminate every variable but u from W, the quantities' relations and
    lambda^T J = 0, and print the gcd of what is left."""
    names = _eliminated(family)
    lines = [f"ring R=0,({','.join([*names, *family.symbols])}),dp;", "short=0;",
             f"ideal W={','.join([*family.generators, *family.relations])};",
             "ideal E; ideal K; poly g; int i;", f'print("{BEGIN}");']  # fmt: skip
    for equations in charts:
        lines += [
            f"E=eliminate(W+ideal({','.join(equations)}),{'*'.join(names)});",
            "g=0; for (i=1; i<=ncols(E); i++) { g=gcd(g,E[i]); }",
            'print("@@G "+string(g));',
        ]
        if len(family.symbols) == 2:  # E = (g): no isolated points off the curve g = 0
            lines.append('if (g!=0) { K=std(quotient(E,g)); print("@@POINTS "+string(K[1]!=1)); }')
    lines += [f'print("{END}");', "quit;"]
    return "\n".join(lines)


def _read(output: str, count: int, symbols: tuple[str, ...]) -> tuple[list[sp.Expr], bool]:
    """Each chart's gcd, a polynomial in the coordinates over Q, and whether some chart's
    elimination ideal has isolated points off its curve (two coordinates)."""
    body = between_markers(output, "critical values")
    values = [line[4:].strip() for line in body if line.startswith("@@G ")]
    if len(values) != count:
        raise SingularFailed("critical values: incomplete Singular output", output=output)
    names = {name: sp.Symbol(name) for name in symbols}
    isolated = any(line == "@@POINTS 1" for line in body)
    return [sp.expand(parse_polynomial(v, names)) for v in values], isolated
