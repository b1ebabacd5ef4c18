"""Where a family of loops gains mobility, exactly (any number of revolute joints).

With the family coordinate u (the free length itself, or tan(alpha/2) for a free twist) as
one more variable, the loop equations of every member together define one variety W in
(c_1, s_1, ..., c_n, s_n, u); a member's configuration set is the fibre of W over its
value. (Fixed values in a number field Q(w) enter with w as one more variable and its
minimal polynomial: W is then the union of the conjugate families, and what follows finds
the special values of all of them, a superset.)

W's components either dominate the u-line or lie over single values ("vertical"). Let d
be the generic DOF, the largest fibre dimension of the dominant components. For a set S
of joints, let J_S be W's elimination ideal onto (c_S, s_S, u) (Singular's ``eliminate``
over Q, exact) and call S *filled* when J_S is only the circles ``c^2 + s^2 = 1`` of S
(the projection of W onto the joints S and u is dense):

- a dominant component of dimension d + 1 fills some S of size d, and none fills a set of
  size d + 1 (its image would have dimension d + 2); so d is the largest size of a filled
  set, found level by level;
- for |S| = d + 1 a dominant component's fibres have dimension at most d, so the torus
  T^S x {u0} lies in V(J_S) only through vertical components: it does exactly when every
  generator of J_S, reduced modulo the circles, has all its coefficients (polynomials in
  u) vanish at u0, i.e. at the roots of their gcd;
- a vertical component of dimension m > d projects densely onto some m joints, hence onto
  every d + 1 of them.

So the roots of those gcds, over all sets of d + 1 joints, are exactly the values at which
a member has a mode of more than d DOF: a gain of mobility (a kinematotropic member, e.g.
the folded 2-DOF mode of a Sarrus linkage with equal links, the 2-DOF mode of the
perpendicular RRRRS at alpha_3 = pi/2). No primary decomposition is needed.

What this does *not* prove: that nothing else changes between those values. Modes of at
most d DOF that only some members have, modes that split or join (a four-bar's
parallelogram value), circuits and transitions change at values this argument does not
locate; the members between the values are analysed at one rational member per interval
only. The answer is therefore never called certified (`loopmodes.special.special_values`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import sympy as sp

from loopmodes.algebra.fields import PARAMETER
from loopmodes.algebra.parametric import NotTreated, OneParameter, U, family_data, u_numerators
from loopmodes.algebra.parse import parse_polynomial
from loopmodes.algebra.singular import BEGIN, END, SingularFailed, between_markers, run_singular
from loopmodes.kinematics.chain import dh_inverse, dh_matrix, product
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.special.candidates import Exceptional, irreducible_factors

_W = sp.Symbol(PARAMETER)
"""The primitive element of the fixed values' number field, as one more variable (its
minimal polynomial among the generators: the variety is then the union of the conjugate
families, and its vertical components lie over the special values of all of them)."""


@dataclass(frozen=True)
class FamilyIdeal(OneParameter):
    """The loop equations of a whole one-parameter family, u among the variables.

    Attributes
    ----------
    coordinates : tuple of Coordinate
        The free parameter and its coordinate u.
    variables : tuple of str
        The loop variables ``c1, s1, ..., cn, sn`` (then u).
    minpoly : str
        The minimal polynomial of w (Singular text) when the fixed values lie in a number
        field Q(w) (it is then among the generators, w among the variables), else "".
    generators : tuple of str
        Singular text over Q in ``variables`` and u, integer coefficients.
    exceptional : tuple of sympy.Poly
        Polynomials in u whose zeros are values where the equations were divided by zero
        (denominators of the twists' cosines and sines).
    geometry : str
        What kind of loop, for the proof.
    minpoly : str
        As above.
    table : tuple of tuple of sympy.Expr
        Per joint (cos alpha, sin alpha, a, d), polynomials over Q in `quantities` and w:
        a value that depends on u is one of the `quantities` (its `relations` give it).
    center : tuple of sympy.Expr or None
        The spherical joint's centre, likewise (None for a rigid closure).
    quantities : tuple of str
        The names of the values that depend on u (``q1``, ``q2``, ...).
    relations : tuple of str
        Singular text, one per quantity: ``D(u) q - N(u)`` for the quantity ``N / D``.
    """

    coordinates: tuple
    variables: tuple[str, ...]
    generators: tuple[str, ...]
    exceptional: tuple[sp.Poly, ...]
    geometry: str
    minpoly: str = ""
    table: tuple = ()
    center: tuple | None = None
    quantities: tuple[str, ...] = ()
    relations: tuple[str, ...] = ()

    @property
    def extra(self) -> tuple[str, ...]:
        """``("w",)`` over a number field, else empty."""
        return (str(_W),) if self.minpoly else ()

    @property
    def symbols(self) -> tuple[str, ...]:
        """The family coordinates' names: ``("u",)`` or ``("u", "v")``."""
        return tuple(str(c.symbol) for c in self.coordinates)

    def describe(self) -> str:
        """One sentence for the proof."""
        return (
            f"{self.geometry}; {'; '.join(c.text() for c in self.coordinates)}; the loop "
            f"equations in {', '.join(self.variables)} and {' and '.join(self.symbols)}"
        )


def family_ideal(mechanism: Mechanism, parameter) -> FamilyIdeal:
    """The family's loop equations with its coordinate u (and v, for two parameters: a
    tuple of two names) as variables.

    Raises
    ------
    loopmodes.algebra.parametric.NotTreated
        For a closure other than rigid or spherical, fixed values that are not algebraic
        numbers.
    """
    if mechanism.closure.type not in ("rigid", "spherical"):
        raise NotTreated(
            "the exact special values are computed for loops with a rigid or spherical "
            f"closure; this is a {mechanism.n_joints}-joint loop with a "
            f"{mechanism.closure.type} closure (use 'loopmodes sweep' for a grid of members)"
        )
    data = family_data(mechanism, parameter)
    closure = mechanism.closure
    if data.center is not None:
        closure = replace(closure, center=data.center)
    n = mechanism.n_joints
    cs = [(sp.Symbol(f"c{i}"), sp.Symbol(f"s{i}")) for i in range(1, n + 1)]
    rows = [(c, s, p, q, a, d) for (c, s), (p, q), (a, d)
            in zip(cs, data.cos_sin, data.lengths, strict=True)]  # fmt: skip
    # split as the loop ideal is (`loopmodes.algebra.polynomials.loop_ideal`)
    k = n // 2
    inverse_left = product([dh_inverse(*row) for row in rows[:k]][::-1])
    right = product([dh_matrix(*row) for row in rows[k:]])
    variables = tuple(name for pair in cs for name in map(str, pair))
    coordinates = [c.symbol for c in data.coordinates]
    symbols = [s for pair in cs for s in pair] + coordinates
    numerators, denominators = [], []
    for equation in closure.equations(inverse_left, right):
        numerator, denominator = sp.fraction(sp.together(sp.expand(equation)))
        denominators.append(denominator)
        numerators.append(sp.expand(numerator))
    table, quantities, relations = _table(
        data, closure.center if closure.type == "spherical" else None
    )
    extra = [sp.Symbol(q) for q in quantities]
    # one field for the loop equations and the table (`loopmodes.special.critical_values`
    # writes the loop's Jacobian from the table, beside these generators)
    flat = [e for row in table for e in row]
    field, written = _over_field([*numerators, *relations, *flat], [*symbols, *extra])
    numerators = written[: len(numerators)]
    relations = written[len(numerators) : len(numerators) + len(relations)]
    flat = written[len(numerators) + len(relations) :]
    table = [tuple(flat[k : k + 4]) for k in range(0, len(flat), 4)]
    center = tuple(table.pop()[:3]) if closure.type == "spherical" else None
    generators = [t for t in (_integer_text(e, [*symbols, _W]) for e in numerators) if t != "0"]
    generators += [f"c{i}^2+s{i}^2-1" for i in range(1, n + 1)]
    minpoly = "" if field.minpoly is None else _integer_text(field.minpoly.as_expr(), [_W])
    if minpoly:
        generators.append(minpoly)
    if len(coordinates) == 1:
        exceptional = u_numerators([*denominators, *data.denominators])
    else:  # two coordinates: the numerators that involve them, as polynomials in both
        exceptional = [sp.Poly(n, *coordinates, domain=sp.QQ) for n in
                       (sp.fraction(sp.together(q))[0] for q in
                        (*denominators, *data.denominators))
                       if n.has(*coordinates)]  # fmt: skip
    over = "Q" if field.minpoly is None else f"Q({field.root}), as the variable w"
    return FamilyIdeal(data.coordinates, variables, tuple(generators), tuple(exceptional),
                       f"{n}-joint loop of revolute joints, {closure.type} closure, fixed "
                       f"values in {over}", minpoly=minpoly, table=tuple(table),
                       center=center, quantities=quantities,
                       relations=tuple(_integer_text(e, [*extra, *coordinates, _W])
                                       for e in relations))  # fmt: skip


def _table(data, center) -> tuple[list[tuple], tuple[str, ...], list[sp.Expr]]:
    """The D-H table (cos alpha, sin alpha, a, d per joint, then the centre padded to four
    entries for a spherical closure) with every value that depends on the coordinates
    replaced by a quantity ``q_k``, the quantities' names and their relations
    ``D q_k - N``."""
    coordinates = [c.symbol for c in data.coordinates]
    rows = [(p, q, a, d) for (p, q), (a, d) in zip(data.cos_sin, data.lengths, strict=True)]
    if center is not None:
        rows.append((*center, sp.Integer(0)))
    names: list[str] = []
    relations: list[sp.Expr] = []
    table = []
    for row in rows:
        out = []
        for value in row:
            value = sp.sympify(value)
            if not value.has(*coordinates):
                out.append(value)
                continue
            numerator, denominator = sp.fraction(sp.together(value))
            names.append(f"q{len(names) + 1}")
            relations.append(sp.expand(denominator * sp.Symbol(names[-1]) - numerator))
            out.append(sp.Symbol(names[-1]))
        table.append(tuple(out))
    return table, tuple(names), relations


def _over_field(numerators: list, symbols: list):
    """The number field of the numerators' coefficients and the numerators with every
    coefficient written as a polynomial in its primitive element `_W` (rational
    coefficients).

    Raises
    ------
    NotTreated
        If a coefficient is not an algebraic number.
    """
    from loopmodes.algebra.fields import NotAlgebraicError, number_field

    terms = [sp.Poly(e, *symbols, domain="EX").terms() if e != 0 else [] for e in numerators]
    coefficients = {c: None for t in terms for _, c in t}
    try:
        field = number_field([(str(c), c) for c in coefficients], source="the family",
                             max_degree=None)  # fmt: skip
    except NotAlgebraicError as exc:
        raise NotTreated(f"the fixed values are not algebraic numbers ({exc})") from None
    if field.minpoly is None:
        return field, numerators
    out = [sp.Add(*(
        field.representation[c] * sp.Mul(*(x**k for x, k in zip(symbols, monomial, strict=True)))
        for monomial, c in t
    )) for t in terms]  # fmt: skip
    return field, out


@dataclass(frozen=True)
class MobilityValues:
    """Where the members of a family gain mobility (module docstring).

    Attributes
    ----------
    exceptional : Exceptional
        The irreducible factors over Q whose roots are those values, with the
        construction's exceptional polynomials.
    generic_dof : int
        d: the largest fibre dimension of W's components that dominate the u-line.
    """

    exceptional: Exceptional
    generic_dof: int


def mobility_values(family: FamilyIdeal, *, deadline: Deadline, cancel=None) -> MobilityValues:
    """The values at which a member gains mobility (module docstring), level by level:
    the sets of 1, 2, ... joints until no set of a level is filled.

    Parameters
    ----------
    family : FamilyIdeal
    deadline : loopmodes.limits.Deadline
        For all the Singular runs together.
    cancel : threading.Event, optional

    Raises
    ------
    SingularError
        From a Singular run (a time-out included).
    loopmodes.limits.TimeLimitExceeded
        When the deadline passes between two levels.
    """
    n = len(family.variables) // 2
    for size in range(1, n + 1):
        deadline.check(f"the eliminations onto {size} joint(s)")
        subsets = list(itertools.combinations(range(1, n + 1), size))
        run = run_singular(_script(family, subsets), timeout=deadline.remaining(), cancel=cancel)
        contents = _read(run.output, family, len(subsets))
        if any(g is None for g in contents):  # a filled set: generic members move more
            continue
        factors = irreducible_factors([*(g for g in contents if g.degree() > 0),
                                       *family.exceptional])  # fmt: skip
        return MobilityValues(Exceptional(factors=factors, singular=()), size - 1)
    raise SingularFailed("special values: the loop equations vanish for every value of "
                         "every joint", output="")  # fmt: skip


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


def _script(family: FamilyIdeal, subsets: list[tuple[int, ...]]) -> str:
    """For each set S of joints: W's elimination ideal onto (c_S, s_S, u) (and w), reduced
    modulo S's circles over Q(w), and the gcd of all its coefficients as polynomials in u
    (0: S filled; the script stops at the first filled set)."""
    joints = family.variables
    n = len(joints) // 2
    lines = ['LIB "elim.lib";', f"ring R=0,({','.join([*joints, *family.extra, 'u'])}),dp;",
             "short=0;", f"ideal I={','.join(family.generators)};", "ideal E;"]  # fmt: skip
    if family.minpoly:  # the tests run over Q(w): w a parameter of the second ring
        lines += [f"ring Rw=(0,w),({','.join([*joints, 'u'])}),dp;",
                  f"minpoly={family.minpoly};", "short=0;"]  # fmt: skip
    lines += ["ideal F; ideal C; matrix M; poly g; int i; int k;", f'print("{BEGIN}");']
    for subset in subsets:
        others = "*".join(f"c{j}*s{j}" for j in range(1, n + 1) if j not in subset)
        circles = ",".join(f"c{j}^2+s{j}^2-1" for j in subset)
        lines += [
            "setring R;",
            f"E=eliminate(I,{others});" if others else "E=I;",
            "setring Rw;" if family.minpoly else "",
            "F=imap(R,E);" if family.minpoly else "F=E;",
            f"C=std(ideal({circles})); F=reduce(F,C); g=0;",
            "for (i=1; i<=ncols(F); i++) { if (F[i]!=0) {",
            "  M=coef(F[i],{});".format("*".join(f"c{j}*s{j}" for j in subset)),
            "  for (k=1; k<=ncols(M); k++) { g=gcd(g,M[2,k]); }",
            "} }",
            'print("@@G "+string(g));',
            f'if (g==0) {{ print("{END}"); quit; }}',  # one filled set settles its level
        ]
    lines.append(f'print("{END}");')
    return "\n".join(line for line in lines if line)


def _read(output: str, family: FamilyIdeal, count: int) -> list[sp.Poly | None]:
    """The gcd of each set as a polynomial in u over Q (over Q(w): its norm, the
    resultant with w's minimal polynomial, whose roots include the conjugates'); None:
    the set is filled (the last one read when the script stopped there)."""
    body = between_markers(output, "special values")
    values = [line[4:].strip() for line in body if line.startswith("@@G ")]
    if not values or len(values) > count or (len(values) < count and values[-1] != "0"):
        raise SingularFailed("special values: incomplete Singular output", output=output)
    out: list[sp.Poly | None] = []
    for value in values:
        if value == "0":
            out.append(None)
            continue
        g = parse_polynomial(value, {"u": U, str(_W): _W})
        if family.minpoly:
            g = sp.resultant(g, parse_polynomial(family.minpoly, {str(_W): _W}), _W)
        out.append(sp.Poly(g, U, domain=sp.QQ))
    return out
