"""The number field of a mechanism's values, a cheap bound on its degree, approximations.

The exact engines work over Q or one number field Q(w) that contains every value entering
the loop equations (cos and sin of alpha_1..alpha_{n-1}, a_i, d_i, the centre S).
`mechanism_values` lists those values, `number_field` finds one primitive element w and
writes each value as a polynomial in w.

Arithmetic over Q(w) slows down steeply with the degree of w: a twist of 90.5 degrees has
cos(181 pi/360) of degree 96, and SymPy's field arithmetic then runs for hours. Before any
minimal polynomial is computed, `degree_bound` bounds the degree from the expressions
alone (radicals, cos and sin of rational multiples of pi); `field_values` keeps the values
exact while that bound stays at most ``max_degree`` and replaces the others by nearby
rationals: a twist by the angle with the nearest rational tan(alpha/2) (so that
cos^2 + sin^2 = 1 holds exactly), a length by the rational its double-precision value
prints as. Values that are not algebraic at all (cos(1 rad)) are replaced the same way.
Each replacement is recorded (`Replacement`) so that the output can say which values the
exact work used.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.polys.polyerrors import IsomorphismFailed, NotAlgebraic, PolynomialError

from loopmodes.errors import AnalysisError
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import EXACTLY_REAL

PARAMETER = "w"
"""Name of the primitive element of the coefficient field in Singular scripts."""

MAX_FIELD_DEGREE = 8
"""Largest a-priori degree bound of the field the structured route computes in exactly."""

LOOP_IDEAL_MAX_DEGREE = 24
"""Largest a-priori degree bound of a field written for Singular (`number_field`)."""

_CONSISTENCY = 1e-9  # relative agreement of w-representations with the float values

_SAME_COSINE = 1e-12
"""Cosines this close are one value (a cosine of a rational multiple of pi)."""


class NotAlgebraicError(AnalysisError):
    """A mechanism value is not an algebraic number, so the exact route cannot be used."""


class FieldTooLargeError(NotAlgebraicError):
    """The values generate a number field too large for exact computation.

    Attributes
    ----------
    bound : float
        The a-priori bound on its degree (`degree_bound`).
    limit : int
        The largest degree accepted.
    """

    def __init__(self, message: str, bound: float, limit: int):
        super().__init__(message)
        self.bound = bound
        self.limit = limit


# ----- the values ---------------------------------------------------------------------
@dataclass(frozen=True)
class Replacement:
    """A value of the mechanism replaced by a nearby rational one for exact work.

    Attributes
    ----------
    label : str
        ``"alpha_3"`` (its cosine and sine are replaced together), ``"a_2"``, ``"S_x"``...
    written : sympy.Expr
        The value as given.
    used : sympy.Expr
        The value used: for a twist ``2*atan(t)`` (or ``pi - 2*atan(t)`` near pi) with
        rational t, for a length a rational.
    exact : tuple of sympy.Rational
        The numbers that enter the equations instead: (cos, sin) of the twist, or the
        length.
    reason : {"not algebraic", "degree", "fallback"}
        Why: transcendental; part of a field whose degree bound exceeds the limit; or the
        exact route over the field did not finish in time.
    change : float
        |used - written| (radians for twists, length units otherwise).
    degree : float
        The a-priori degree bound of the written value (``inf`` if not algebraic).
    field_degree : float
        The bound for the field of all values kept exact up to then, this one included.
    """

    label: str
    written: sp.Expr
    used: sp.Expr
    exact: tuple[sp.Expr, ...]
    reason: str
    change: float
    degree: float = math.inf
    field_degree: float = math.inf

    def note(self, limit: int = MAX_FIELD_DEGREE) -> str:
        """One sentence for the output."""
        twist = _is_angle(self.label)
        subject = (
            f"cos and sin of {self.label} = {self.written}"
            if twist
            else (f"{self.label} = {self.written}")
        )
        plural = twist
        why = {
            "not algebraic": "are not algebraic" if plural else "is not algebraic",
            "degree": (
                f"generate{'' if plural else 's'} a number field of degree up to "
                f"{_degree_text(self.degree)}"
                + (
                    f" ({_degree_text(self.field_degree)} with the other values)"
                    if self.field_degree > self.degree
                    else ""
                )
                + f", more than {limit}: too large for exact arithmetic"
                if math.isfinite(self.degree)
                else f"generate{'' if plural else 's'} a number field whose degree could "
                "not be bounded"
            ),
            "fallback": (
                f"lie{'' if plural else 's'} in a field where the exact route did not "
                "finish in time"
            ),
        }[self.reason]
        kind = (
            "the twist with the nearest rational tan(alpha/2)"
            if twist
            else "its double-precision value as an exact rational"
        )
        return (
            f"{subject} {why}; the exact route uses {self.label} = {self.used} ({kind}, a "
            f"change of {self.change:.1e})"
        )


@dataclass(frozen=True)
class FieldValues:
    """The values the exact work uses, with the replacements made.

    Attributes
    ----------
    values : tuple of (str, sympy.Expr)
        As `mechanism_values`.
    replaced : tuple of Replacement
    degree_bound : float
        `degree_bound` of the values used.
    """

    values: tuple[tuple[str, sp.Expr], ...]
    replaced: tuple[Replacement, ...]
    degree_bound: float

    @property
    def notes(self) -> tuple[str, ...]:
        """One sentence per replacement."""
        return tuple(r.note() for r in self.replaced)


def mechanism_values(
    mechanism: Mechanism, *, approximate: bool = False
) -> tuple[tuple[str, sp.Expr], ...]:
    """The exact numbers that enter the loop equations, with labels.

    Floats are read as the exact decimals they print as. With ``approximate``, a value
    that is not algebraic is replaced as in `field_values`; without it such a value stays
    as it is and `number_field` refuses it.

    Returns
    -------
    tuple of (str, sympy.Expr)
        ``cos(alpha_i)``, ``sin(alpha_i)`` (for a spherical closure not of the last
        joint), ``a_i``, and ``d_i`` (revolute) or ``cos(theta_i)``, ``sin(theta_i)``
        (prismatic) for every joint, then ``S_x``, ``S_y``, ``S_z`` (spherical closure).
    """
    if approximate:
        return field_values(mechanism).values
    return _assemble(_groups(mechanism), {})


def field_values(
    mechanism: Mechanism, *, max_degree: int | None = None, rationalize: bool = False
) -> FieldValues:
    """The values for exact work: exact where the field stays small, else rational.

    Parameters
    ----------
    mechanism : Mechanism
    max_degree : int, optional
        Replace values (largest degree bound first) until `degree_bound` of the rest is at
        most this; None: keep every algebraic value.
    rationalize : bool, optional
        Replace every irrational value (the route of last resort: exact work over Q).

    Returns
    -------
    FieldValues
    """
    groups = _groups(mechanism)
    replaced: dict[str, Replacement] = {}
    bounds = {label: degree_bound(exprs) for label, (_, exprs) in groups.items()}
    for label, (written, exprs) in groups.items():
        if any(_maybe_transcendental(e) for e in exprs):
            replaced[label] = _replacement(label, written, "not algebraic", math.inf)
        elif rationalize and bounds[label] > 1:
            replaced[label] = _replacement(label, written, "fallback", bounds[label])
    if max_degree is not None:
        while True:
            kept = [e for label, (_, exprs) in groups.items() if label not in replaced
                    for e in exprs]  # fmt: skip
            total = degree_bound(kept)
            if total <= max_degree:
                break
            label = max(
                (x for x in groups if x not in replaced and bounds[x] > 1),
                key=lambda x: bounds[x],
            )
            replaced[label] = dataclasses.replace(
                _replacement(label, groups[label][0], "degree", bounds[label]),
                field_degree=total,
            )
    values = _assemble(groups, replaced)
    order = {label: k for k, label in enumerate(groups)}
    return FieldValues(
        values=values,
        replaced=tuple(sorted(replaced.values(), key=lambda r: order[r.label])),
        degree_bound=degree_bound(v for _, v in values),
    )


def _groups(mechanism: Mechanism) -> dict[str, tuple[sp.Expr, tuple[sp.Expr, ...]]]:
    """Label to (written value, exact numbers it contributes), in equation order.

    Angles (``alpha_i``; ``theta_i`` of a prismatic joint) contribute their cosine and
    sine; for a spherical closure alpha_n orients the last frame only and is left out.
    """
    rows = mechanism.exact_joints()
    n = len(rows)
    spherical = mechanism.closure.type == "spherical"
    out: dict[str, tuple[sp.Expr, tuple[sp.Expr, ...]]] = {}
    for i, row in enumerate(rows, start=1):
        if i < n or not spherical:
            alpha = sp.sympify(row.alpha)
            out[f"alpha_{i}"] = (alpha, exact_cos_sin(alpha))
        out[f"a_{i}"] = (sp.sympify(row.a), (_exact_number(row.a),))
        if row.revolute:
            out[f"d_{i}"] = (sp.sympify(row.d), (_exact_number(row.d),))
        else:
            theta = sp.sympify(row.theta)
            out[f"theta_{i}"] = (theta, exact_cos_sin(theta))
    if spherical:
        for axis, value in zip("xyz", mechanism.exact_center(), strict=True):
            out[f"S_{axis}"] = (sp.sympify(value), (_exact_number(value),))
    return out


def _is_angle(label: str) -> bool:
    return label.startswith(("alpha", "theta"))


def _assemble(groups, replaced: dict) -> tuple[tuple[str, sp.Expr], ...]:
    out: list[tuple[str, sp.Expr]] = []
    for label, (_, exprs) in groups.items():
        if label in replaced:
            exprs = replaced[label].exact
        if _is_angle(label):
            out += [(f"cos({label})", exprs[0]), (f"sin({label})", exprs[1])]
        else:
            out.append((label, exprs[0]))
    return tuple(out)


def _replacement(label: str, written: sp.Expr, reason: str, degree: float) -> Replacement:
    value = float(sp.N(written, 30))
    if not _is_angle(label):
        used = sp.Rational(repr(value))
        return Replacement(label, written, used, (used,), reason, _distance(used, written), degree)
    if abs(value) < 3.1:
        t = sp.Rational(repr(float(np.tan(value / 2))))
        used = 2 * sp.atan(t)
        exact = ((1 - t * t) / (1 + t * t), 2 * t / (1 + t * t))
    else:  # near +-pi: +-pi minus an angle with a rational tangent, cot(alpha/2)
        t = sp.Rational(repr(float(1 / np.tan(value / 2))))
        used = sp.pi * (1 if value > 0 else -1) - 2 * sp.atan(t)
        exact = (-(1 - t * t) / (1 + t * t), 2 * t / (1 + t * t))
    return Replacement(label, written, used, exact, reason, _distance(used, written), degree)


def _distance(a: sp.Expr, b: sp.Expr) -> float:
    """|a - b| to 30 digits (b may be transcendental)."""
    return abs(float(sp.N(a - b, 30)))


_TRANSCENDENTAL = (sp.sin, sp.cos, sp.tan, sp.exp, sp.log, sp.asin, sp.acos, sp.atan)


def _exact_number(value) -> sp.Expr:
    value = sp.sympify(value)
    if value.has(sp.Float):
        value = value.xreplace({f: sp.Rational(str(f)) for f in value.atoms(sp.Float)})
    return value


def _maybe_transcendental(value: sp.Expr) -> bool:
    """True if value contains a function that is algebraic only at special arguments,
    at an argument where it is not (e.g. cos(1)); cos(pi/5) or acos(3/5) inside cos are
    fine (SymPy simplifies them or minimal_polynomial handles them)."""
    for f in value.atoms(*_TRANSCENDENTAL):
        argument = f.args[0]
        if isinstance(f, (sp.sin, sp.cos, sp.tan)) and (argument / sp.pi).is_rational:
            continue
        if isinstance(f, (sp.asin, sp.acos, sp.atan)) and argument.is_algebraic:
            if not value.has(sp.sin, sp.cos, sp.tan):
                return True  # an angle itself (e.g. acos(1/3)) is transcendental
            continue
        return True
    return bool(value.has(sp.E))


def exact_cos_sin(alpha) -> tuple[sp.Expr, sp.Expr]:
    """Exact cos and sin of a twist (multiple angles of acos, asin, atan expanded)."""
    alpha = sp.sympify(alpha)
    if alpha.has(sp.Float):
        alpha = alpha.xreplace({f: sp.Rational(str(f)) for f in alpha.atoms(sp.Float)})
    cos, sin = sp.cos(alpha), sp.sin(alpha)
    if not (alpha / sp.pi).is_rational and (cos.has(sp.cos) or sin.has(sp.sin)):
        cos, sin = sp.expand_trig(cos), sp.expand_trig(sin)
    return cos, sin


# ----- a cheap degree bound -------------------------------------------------------------
def degree_bound(values: Iterable[sp.Expr]) -> float:
    """An upper bound on the degree over Q of the field generated by the values.

    Read from the expressions alone, so that it costs nothing even where minimal
    polynomials would take hours: each radical ``x^(p/q)`` multiplies the bound by q
    (nested ones too); cos, sin and tan of rational multiples of pi all lie in one real
    cyclotomic field Q(zeta_M)^+ of degree phi(M)/2, M the least common multiple of their
    orders; other functions (not recognisably algebraic) give ``inf``.

    Parameters
    ----------
    values : iterable of sympy.Expr

    Returns
    -------
    float
        1 for rationals; ``inf`` if no bound is known.
    """
    found = _radicals_and_orders(values)
    if found is None:
        return math.inf
    radicals, orders = found
    bound = 1
    for _, q in radicals:
        bound *= q
    if orders:
        bound *= _real_cyclotomic_degree(orders)
    folded = _folded_order(radicals, orders)
    if folded is not None:
        bound = min(bound, _real_cyclotomic_degree([folded]))
    return float(bound)


def real_cyclotomic_order(values: Iterable[sp.Expr]) -> int | None:
    """An M with every value in Q(zeta_M)^+, if that field is no larger than the degree
    bound of the values otherwise (so 2 cos(2 pi / M) is a good primitive element).

    Parameters
    ----------
    values : iterable of sympy.Expr

    Returns
    -------
    int or None
        None if some value is not made of cos, sin, tan of rational multiples of pi and
        square roots of positive rationals, or no angle occurs.
    """
    found = _radicals_and_orders(values)
    if found is None:
        return None
    radicals, orders = found
    if not orders or any(q != 2 for _, q in radicals):
        return None
    order = _folded_order(radicals, orders) if radicals else math.lcm(*orders)
    if order is None or order <= 2:
        return None
    product = 2 ** len(radicals) * _real_cyclotomic_degree(orders)
    return order if _real_cyclotomic_degree([order]) <= product else None


def _radicals_and_orders(values) -> tuple[set[tuple[sp.Expr, int]], list[int]] | None:
    """Radicals (base, q) of ``base^(p/q)`` and orders M of the ``cos(2 pi k / M)`` the
    values are made of; None if some part is not recognisably algebraic."""
    radicals: set[tuple[sp.Expr, int]] = set()
    orders: list[int] = []
    for value in values:
        value = sp.sympify(value)
        if value.is_Rational:
            continue
        value_radicals = _radicals_in(value)
        if value_radicals is None:
            return None
        value_orders = _angle_orders_in(value)
        if value_orders is None or _has_non_algebraic_parts(value):
            return None
        radicals |= value_radicals
        orders += value_orders
    return radicals, orders


def _radicals_in(value: sp.Expr) -> set[tuple[sp.Expr, int]] | None:
    """Radicals (base, q) of the powers ``base^(p/q)`` in a value; None if some power has
    an exponent that is not rational."""
    radicals: set[tuple[sp.Expr, int]] = set()
    for power in value.atoms(sp.Pow):
        exponent = power.exp
        if exponent.is_Rational and not exponent.is_Integer:
            radicals.add((power.base, int(exponent.q)))
        elif not exponent.is_Integer:
            return None
    return radicals


def _angle_orders_in(value: sp.Expr) -> list[int] | None:
    """Orders M of the ``cos(2 pi k / M)`` that the cos, sin and tan in a value are made
    of; None if another function occurs or an argument is not a rational multiple of pi."""
    orders: list[int] = []
    for f in value.atoms(sp.Function):
        if not isinstance(f, (sp.cos, sp.sin, sp.tan)):
            return None
        ratio = f.args[0] / sp.pi
        if not ratio.is_Rational:
            return None
        half = sp.Rational(ratio / 2)  # cos(r pi) = cos(2 pi r / 2)
        if not isinstance(f, sp.sin):
            orders.append(int(half.q))
        if not isinstance(f, sp.cos):  # sin(r pi) = cos(2 pi (1/4 - r / 2))
            orders.append(int((sp.Rational(1, 4) - half).q))
    return orders


def _has_non_algebraic_parts(value: sp.Expr) -> bool:
    """Whether pi, e, i or a free symbol occurs in a value outside its functions'
    arguments."""
    stripped = value.xreplace({f: sp.Dummy() for f in value.atoms(sp.Function)})
    return stripped.has(sp.pi, sp.E, sp.I) or any(
        not isinstance(x, sp.Dummy) for x in stripped.atoms(sp.Symbol)
    )


def _folded_order(radicals, orders: list[int]) -> int | None:
    """The order M of a real cyclotomic field holding the angles and the square roots of
    positive rationals (sqrt(m) lies in Q(zeta_4m)^+: with cos(pi/18), sqrt(3) adds
    nothing); None if a radical is not such a square root or no angle occurs."""
    if not orders or not radicals or any(q != 2 for _, q in radicals):
        return None
    roots = [_square_root_order(base) for base, _ in radicals]
    if None in roots:
        return None
    return math.lcm(*orders, *roots)


def _real_cyclotomic_degree(orders: list[int]) -> int:
    """Degree phi(M)/2 of Q(zeta_M)^+, M the least common multiple of the orders."""
    m = math.lcm(*orders)
    return max(1, int(sp.totient(m)) // 2) if m > 2 else 1


def _square_root_order(base: sp.Expr) -> int | None:
    """An M with sqrt(base) in Q(zeta_M)^+ for a positive rational base, else None."""
    if not (base.is_Rational and base > 0) or base.p * base.q > 10**12:
        return None  # (large numbers: factoring could take long; no folding then)
    squarefree = 1
    for prime, power in sp.factorint(base.p * base.q).items():
        if power % 2:
            squarefree *= prime
    return 4 * squarefree if squarefree > 1 else 1


def _degree_text(degree: float) -> str:
    return "infinity" if math.isinf(degree) else str(int(degree))


# ----- the field ----------------------------------------------------------------------
@dataclass(frozen=True)
class NumberField:
    """Q(w) for one primitive element w, with every value written as a polynomial in w.

    Attributes
    ----------
    minpoly : sympy.Poly or None
        Minimal polynomial of w with coprime integer coefficients; None if every value is
        rational.
    root : sympy.Expr or None
        The exact w (e.g. ``sqrt(2)``).
    root_value : float or None
        The real root of ``minpoly`` equal to ``root``.
    representation : dict of sympy.Expr to sympy.Expr
        Each value mapped to a polynomial in the symbol w with rational coefficients.
    """

    minpoly: sp.Poly | None
    root: sp.Expr | None
    root_value: float | None
    representation: dict

    @property
    def degree(self) -> int:
        """[Q(w) : Q]."""
        return 1 if self.minpoly is None else self.minpoly.degree()


def number_field(
    values, *, source: str = "<mechanism>", max_degree: int | None = LOOP_IDEAL_MAX_DEGREE
) -> NumberField:
    """Find one primitive element for a set of algebraic numbers.

    Parameters
    ----------
    values : sequence of (str, sympy.Expr)
        Labelled exact numbers (labels are used in messages).
    source : str
        Where the numbers come from, for messages.
    max_degree : int or None, optional
        Refuse (before any minimal polynomial is computed) values whose `degree_bound`
        exceeds this; None: no limit.

    Returns
    -------
    NumberField

    Raises
    ------
    FieldTooLargeError
        If the degree bound exceeds ``max_degree``.
    NotAlgebraicError
        If a value is not (recognisably) an algebraic number.
    """
    values = [(label, sp.sympify(value)) for label, value in values]
    if max_degree is not None:
        _refuse_large_field(values, source, max_degree)
    w = sp.Symbol(PARAMETER)
    direct = _cyclotomic_directly(values, w)
    if direct is not None:
        _check_representation(values, direct, source)
        return direct
    rational, irrational = _minimal_polynomials(values, source)
    if not irrational:
        return NumberField(minpoly=None, root=None, root_value=None, representation=rational)
    order = real_cyclotomic_order(irrational)
    if order is not None:
        cyclotomic = _cyclotomic_field(order, rational, irrational, w)
        if cyclotomic is not None:
            _check_representation(values, cyclotomic, source)
            return cyclotomic
    field = _primitive_element_field(rational, irrational, w, source)
    _check_representation(values, field, source)
    return field


def _refuse_large_field(values, source: str, max_degree: int) -> None:
    """Raise `FieldTooLargeError` if the `degree_bound` of the (possibly algebraic)
    values exceeds ``max_degree``; an unknown (infinite) bound passes."""
    bound = degree_bound(v for _, v in values if not _maybe_transcendental(v))
    if max_degree < bound < math.inf:  # inf: unknown, minimal_polynomial decides
        raise FieldTooLargeError(
            f"{source}: the values generate a number field of degree up to "
            f"{_degree_text(bound)} (more than {max_degree}); exact arithmetic over it "
            "would not finish",
            bound,
            max_degree,
        )


def _minimal_polynomials(values, source: str) -> tuple[dict, dict]:
    """The values split into rational ones (each mapped to itself as a rational) and
    irrational ones (each mapped to its minimal polynomial).

    Raises
    ------
    NotAlgebraicError
        If a value has no minimal polynomial.
    """
    rational: dict[sp.Expr, sp.Expr] = {}
    irrational: dict[sp.Expr, sp.Poly] = {}
    for label, value in values:
        if value.is_Rational:
            rational[value] = value
            continue
        poly = _minimal_polynomial(label, value, source)
        if poly.degree() == 1:
            coefficients = poly.all_coeffs()
            rational[value] = sp.Rational(-coefficients[1], coefficients[0])
        else:
            irrational[value] = poly
    return rational, irrational


def _primitive_element_field(rational: dict, irrational: dict, w, source: str) -> NumberField:
    """Q(w) from SymPy's `primitive_element` of the irrational values' cores.

    Raises
    ------
    NotAlgebraicError
        If SymPy finds no primitive element.
    """
    # Q(q0 + q1 * core) = Q(core): build the field from the cores, which gives nicer
    # primitive elements (sqrt(2) rather than sqrt(2)/2).
    cores: dict[sp.Expr, int] = {}
    affine: dict[sp.Expr, tuple[sp.Expr, sp.Expr, sp.Expr]] = {}
    for value, poly in irrational.items():
        offset, rest = value.as_coeff_Add()
        scale, core = rest.as_coeff_Mul()
        cores.setdefault(core, poly.degree())
        affine[value] = (offset, scale, core)
    generators = sorted(cores, key=lambda c: (cores[c], sp.default_sort_key(c)))
    try:
        minpoly_expr, weights, digits = sp.primitive_element(generators, w, ex=True)
    except (NotAlgebraic, NotImplementedError, PolynomialError) as exc:
        raise NotAlgebraicError(
            f"{source}: no primitive element found for {', '.join(map(str, generators))} ({exc})"
        ) from None
    root = sp.Add(*(sp.Integer(k) * g for k, g in zip(weights, generators, strict=True)))
    minpoly = sp.Poly(minpoly_expr, w)
    minpoly = sp.Poly(minpoly.clear_denoms()[1], w, domain=sp.ZZ).primitive()[1]
    root_value = _real_root(minpoly, root, source)

    in_w = {
        g: sp.Poly([sp.Rational(c) for c in rep] or [0], w).as_expr()
        for g, rep in zip(generators, digits, strict=True)
    }
    representation = dict(rational)
    for value, (offset, scale, core) in affine.items():
        representation[value] = sp.expand(offset + scale * in_w[core])
    return NumberField(
        minpoly=minpoly, root=root, root_value=float(root_value), representation=representation
    )


def _cyclotomic_directly(values, w) -> NumberField | None:
    """Q(2 cos(2 pi / M)) without SymPy's number-field machinery, for values that are
    rationals, rationals times cos or sin of rational multiples of pi (twists in degrees),
    or cosines of such angles that SymPy wrote with square roots (``sqrt(3)/2``): with
    ``w = 2 cos(2 pi / M)``, ``2 cos(2 pi j / M) = V_j(w)`` (Vieta-Lucas polynomials
    ``V_0 = 2, V_1 = w, V_{j+1} = w V_j - V_{j-1}``) reduced modulo w's minimal polynomial.
    A value written with roots is placed at the j where cos(2 pi j / M) equals it
    numerically, and kept only if its own minimal polynomial vanishes there exactly.
    None when a value has another form."""
    order = real_cyclotomic_order([v for _, v in values if not v.is_Rational])
    if order is None:
        return None
    root = 2 * sp.cos(2 * sp.pi / order)
    minpoly = sp.Poly(sp.minimal_polynomial(root, w), w, domain=sp.ZZ).primitive()[1]
    lucas = [sp.Poly(2, w, domain=sp.QQ), sp.Poly(w, w, domain=sp.QQ)]
    for _ in range(order - 1):
        lucas.append((sp.Poly(w, w, domain=sp.QQ) * lucas[-1] - lucas[-2]).rem(minpoly))
    cosines = [math.cos(2 * math.pi * j / order) for j in range(order)]
    representation: dict = {}
    for _, value in values:
        value = sp.sympify(value)
        if value.is_Rational or value in representation:
            representation.setdefault(value, value)
            continue
        scale, f = value.as_coeff_Mul()
        if isinstance(f, (sp.cos, sp.sin)) and (f.args[0] / sp.pi).is_Rational:
            half = sp.Rational(f.args[0] / sp.pi) / 2  # cos(r pi) = cos(2 pi r / 2)
            turn = half if isinstance(f, sp.cos) else sp.Rational(1, 4) - half
            if (turn * order).q != 1:
                return None
            j, scale = int(turn * order) % order, sp.Rational(scale)
        else:  # a cosine SymPy wrote with roots: place it, then check it exactly
            target = float(sp.N(value, 30))
            j = min(range(order), key=lambda k: abs(cosines[k] - target))
            if abs(cosines[j] - target) > _SAME_COSINE:
                return None
            own = sp.Poly(sp.minimal_polynomial(value, w), w, domain=sp.QQ)
            if not own.compose(lucas[j].mul_ground(sp.Rational(1, 2))).rem(minpoly).is_zero:
                return None
            scale = sp.Integer(1)
        representation[value] = sp.expand(lucas[j].mul_ground(scale / 2).rem(minpoly).as_expr())
    return NumberField(
        minpoly=minpoly, root=root, root_value=float(sp.N(root, 30)),
        representation=representation,
    )  # fmt: skip


def _cyclotomic_field(order: int, rational: dict, irrational: dict, w) -> NumberField | None:
    """Q(2 cos(2 pi / order)) with every value as a polynomial in it (small integer minimal
    polynomial, unlike a sum of generators); None if SymPy cannot place a value in it."""
    root = 2 * sp.cos(2 * sp.pi / order)
    try:
        minpoly = sp.Poly(sp.minimal_polynomial(root, w), w, domain=sp.ZZ).primitive()[1]
        representation = dict(rational)
        for value in irrational:
            coefficients = sp.to_number_field(value, root).coeffs()
            representation[value] = sp.expand(sp.Poly(coefficients, w).as_expr())
    except (NotAlgebraic, NotImplementedError, PolynomialError, ValueError, IsomorphismFailed):
        return None
    return NumberField(
        minpoly=minpoly,
        root=root,
        root_value=float(sp.N(root, 30)),
        representation=representation,
    )


def _check_representation(values, field: NumberField, source: str) -> None:
    """Every value, written in w, equals itself numerically (else an internal error)."""
    w = sp.Symbol(PARAMETER)
    root = sp.N(field.root, 60)  # not the float: representations reach degree 23, 1e58
    for label, value in values:
        written = float(sp.N(field.representation[value].subs(w, root), 30))
        expected = float(sp.N(value, 30))
        if abs(written - expected) > _CONSISTENCY * max(1.0, abs(expected)):
            raise AnalysisError(
                f"{source}: internal error: {label} = {value} written as "
                f"{field.representation[value]} in w = {field.root} does not match its value"
            )


def _minimal_polynomial(label: str, value: sp.Expr, source: str) -> sp.Poly:
    x = sp.Symbol("x")
    hint = (
        "the exact decomposition needs algebraic values (rationals, square roots, cos and "
        "sin of rational multiples of pi); use the numerical route, or give e.g. "
        "alpha = 'pi/3' or 'acos(3/5)'"
    )
    try:
        poly = sp.minimal_polynomial(value, x, polys=True)
    except NotAlgebraic:
        raise NotAlgebraicError(
            f"{source}: {label} = {value} is not an algebraic number; {hint}"
        ) from None
    except (NotImplementedError, PolynomialError, ValueError) as exc:
        raise NotAlgebraicError(
            f"{source}: {label} = {value} could not be identified as an algebraic number "
            f"({exc}); {hint}"
        ) from None
    return poly


def _real_root(minpoly: sp.Poly, root: sp.Expr, source: str) -> sp.Float:
    """The real root of ``minpoly`` nearest to ``root``, to 30 digits."""
    target = complex(sp.N(root, 30))
    real = [r for r in minpoly.nroots(n=30, maxsteps=200) if r.is_real]
    if abs(target.imag) > EXACTLY_REAL or not real:
        raise AnalysisError(f"{source}: internal error: primitive element {root} is not real")
    return min(real, key=lambda r: abs(float(r) - target.real))
