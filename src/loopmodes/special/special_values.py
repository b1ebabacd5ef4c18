"""The exact special values of a one-parameter family and the signature between them.

`special_values` proves what it lists, in three steps:

1. the family's curve (`family_curve`) and its exceptional set (`candidates`): outside
   the finitely many exceptional values, each member's configuration curve is smooth
   and absolutely irreducible, and the signature is constant on every interval between
   consecutive exceptional values (the argument is in `loopmodes.special.candidates`);
   for a spatial four-joint loop, its conditions (`rigid_family`): outside the
   exceptional values every member is rigid with the same number of real assemblies
   (the argument is in `loopmodes.special.rigid_family`); for any other loop, where a
   member gains mobility (`mobility_values`) and, where the family allows it, where a
   member has a configuration that is not a regular point of its loop map
   (`critical_values`: between those values the members' real configuration sets are
   diffeomorphic);
2. each exceptional value in the interval (an algebraic number, exact) is analysed by
   the exact core at that very value (`loopmodes.sweep.classify.general_signature`);
3. each open interval between them is analysed at one rational member; the answer must
   be the one the smoothness argument allows (one 1-DOF mode or none, no transitions,
   no isolated or singular configurations), which checks steps 1 and 3 against each
   other.

An exceptional value whose signature equals both neighbours' is a *candidate without
change* (listed in the proof, not among the special values); intervals it separates
are merged.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, replace

import sympy as sp

from loopmodes.algebra.parametric import NotTreated, SpatialLoop, U
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.special.candidates import (
    CHARTS,
    Exceptional,
    exceptional_set,
    irreducible_factors,
)
from loopmodes.special.critical_values import critical_values
from loopmodes.special.family_curve import FamilyCurve, family_curve
from loopmodes.special.member import (
    MEMBER_DEGREE,
    NOT_ANALYSED,
    Member,
    analyse_member,
    not_analysed,
)
from loopmodes.special.mobility_values import FamilyIdeal, family_ideal, mobility_values
from loopmodes.special.rigid_family import RigidFamily, rigid_exceptional, rigid_family
from loopmodes.special.roots import (
    RealRoot,
    compare,
    end_number,
    number,
    rational_between,
    real_roots,
)


@dataclass(frozen=True)
class SpecialValue:
    """An exceptional value of the family inside the interval, with its member.

    Attributes
    ----------
    polynomial : str
        Its minimal polynomial over Q in the family coordinate u (`FamilyCurve.describe`).
    member : Member
    changes : bool
        True when its signature differs from an open interval next to it (a special
        value); False for a candidate without change.
    """

    polynomial: str
    member: Member
    changes: bool

    def to_json(self) -> dict:
        """Plain data for JSON."""
        return {"polynomial_in_u": self.polynomial, "changes": self.changes,
                **self.member.to_json()}  # fmt: skip


@dataclass(frozen=True)
class Interval:
    """An open interval of parameter values on which the signature is constant.

    Attributes
    ----------
    low, high : str
        Its ends, exact.
    low_decimal, high_decimal : float
    member : Member
        The member analysed inside it.
    consistent : bool
        True when that member's answer is one the smoothness argument allows.
    """

    low: str
    high: str
    low_decimal: float
    high_decimal: float
    member: Member
    consistent: bool

    def to_json(self) -> dict:
        """Plain data for JSON."""
        return {"low": self.low, "high": self.high, "low_decimal": self.low_decimal,
                "high_decimal": self.high_decimal, "consistent": self.consistent,
                "sample": self.member.to_json()}  # fmt: skip


@dataclass(frozen=True)
class FamilyValues:
    """The exact special values of a one-parameter family over an interval.

    Attributes
    ----------
    family : str
        The family's name.
    parameter : str
    low, high : str
        The interval, exact (closed).
    fixed : tuple of (str, str)
        The other parameters and their values.
    curve : str
        How the family's curve was built (`FamilyCurve.describe`, `RigidFamily.describe`).
    exceptional : tuple of str
        The irreducible polynomials in u whose roots form the exceptional set.
    values : tuple of SpecialValue
        Every exceptional value in the closed interval, increasing (special ones have
        ``changes``).
    intervals : tuple of Interval
        The open intervals between consecutive special values (candidates without change
        merged), increasing.
    certified : bool
        True when every member's analysis is certified and every interval consistent.
    seconds : float
        Wall time of the whole analysis.
    """

    family: str
    parameter: str
    low: str
    high: str
    fixed: tuple[tuple[str, str], ...]
    curve: str
    exceptional: tuple[str, ...]
    values: tuple[SpecialValue, ...]
    intervals: tuple[Interval, ...]
    certified: bool
    seconds: float
    argument: str = "curve"
    """What proves the list: ``"curve"`` (`loopmodes.special.candidates`), ``"rigid"``
    (`loopmodes.special.rigid_family`), ``"regular"`` (`mobility_values` and
    `loopmodes.special.critical_values`: everything but which circuits share a mode; not
    certified) or ``"mobility"`` (`mobility_values` alone: only where mobility is
    gained; not certified)."""
    generic_dof: int | None = None
    """For the mobility and regular arguments: the DOF of the family's generic members."""
    not_regular: str = ""
    """For the mobility argument: why the argument by regular configurations did not
    apply."""
    regular_rank: int | None = None
    """For the regular argument: the loop Jacobian's rank at a regular configuration."""
    regular_engine: str = ""
    """For the regular argument: how the eliminants were computed."""

    @property
    def special(self) -> tuple[SpecialValue, ...]:
        """The exceptional values where the signature changes."""
        return tuple(v for v in self.values if v.changes)

    def proof(self) -> str:
        """What the lists prove and how, in a few sentences."""
        unchanged = [v.member.value for v in self.values if not v.changes]
        lines = self._argument()
        skipped = [v.member.value for v in self.values if v.member.route == NOT_ANALYSED]
        lines.append(
            "Each root in the interval was analysed exactly at its own value"
            + (
                f" (except {', '.join(skipped)}: algebraic numbers of degree 3 or more, "
                "which a mechanism's values are not written with; such a value may also "
                "be one of a conjugate family's, over the fixed values' other embeddings)"
                if skipped
                else ""
            )
            + ", and each interval at one rational member, by the exact core"
            + (
                "; every answer is certified."
                if all(v.member.certified for v in self.values)
                and all(i.member.certified for i in self.intervals)
                else "; NOT every answer is certified (see the routes)."
            )
        )
        if unchanged:
            lines.append(
                "Candidates where nothing changes (same signature on both sides): "
                + ", ".join(unchanged)
                + "."
            )
        if not all(i.consistent for i in self.intervals):
            lines.append(
                "WARNING: an interval's member does not have the answer the "
                + {"rigid": "rigidity", "regular": "regularity"}.get(self.argument, "smoothness")
                + " argument allows; the list is not proved."
            )
        return " ".join(lines)

    def _polynomials(self) -> str:
        """The exceptional polynomials for the proof, a long one by its degree (the JSON
        has it in full)."""
        out = []
        for text in self.exceptional or ("(none)",):
            if len(text) > LONG_POLYNOMIAL:
                degree = sp.Poly(sp.sympify(text), U).degree()
                text = f"a polynomial of degree {degree} (in full in the JSON)"
            out.append(text)
        return ", ".join(out)

    def _argument(self) -> list[str]:
        """The sentences of the argument that proves the list (`argument`)."""
        roots = (
            "The values listed include every root of "
            + self._polynomials()
            + " in the interval (those roots, and where the construction changes)"
        )
        if self.argument == "regular":
            return [
                f"The family's loop equations, with the family coordinate as one more "
                f"variable, define one variety W ({self.curve}). A configuration is "
                f"regular where the loop Jacobian has rank {self.regular_rank}, the most "
                "its rows that are not zero allow: there W is a smooth manifold, the "
                "projection to the parameter a submersion (constant rank theorem) and the "
                f"member {_dof(self.generic_dof)} near it. The configurations that are not regular "
                "(W with a left null vector of the Jacobian, on each chart of its "
                f"projective space; {self.regular_engine}) lie over the roots of a nonzero "
                "polynomial. " + roots + ": outside them every configuration "
                "of every member is regular, so between consecutive values the members' "
                "real configuration sets, compact smooth manifolds, are all "
                "diffeomorphic (Ehresmann): the same DOF and number of real circuits, no "
                "transition, singular or isolated configuration, no gain of mobility.",
                "NOT proved: which real circuits share a mode (modes may join or split "
                "at infinity, at a bond, without any configuration that is not "
                "regular); that was checked at one member per interval.",
            ]
        if self.argument == "mobility":
            d = self.generic_dof
            if d:
                generic = (f"onto some {_joints(d)} and the parameter is dense, onto no "
                           f"{d + 1} (generic members have {d} DOF). A member has a mode of "
                           f"more than {d} DOF exactly where W's projection onto some "
                           f"{d + 1} joints contains their whole torus over its value")  # fmt: skip
                rest = f"modes of at most {d} DOF"
            else:
                generic = ("onto any one joint and the parameter is not dense (generic "
                           "members are rigid). A member has a mode exactly where W's "
                           "projection onto some joint and the parameter contains that "
                           "joint's whole circle over its value")  # fmt: skip
                rest = "isolated assemblies"
            return [
                f"The family's loop equations, with the family coordinate as one more "
                f"variable, define one variety W ({self.curve}). Eliminating all joints "
                f"but a few (Singular's eliminate over Q, exact): W's projection {generic}: "
                "at the roots of the gcd of the coefficients of that elimination ideal "
                "(modulo the joints' circles).",
                roots + ": no other member gains mobility.",
                f"NOT proved: that nothing else changes between the values listed "
                f"({rest} that only some members have, modes that split or join, "
                "circuits, transitions); each interval was checked at one member only"
                + (f" (the argument by regular configurations: {self.not_regular})"
                   if self.not_regular else "") + ".",
            ]  # fmt: skip
        if self.argument == "rigid":
            return [
                f"The family's configuration sets are the common zeros W of four conditions "
                f"({self.curve}).",
                "Outside the real roots of "
                + self._polynomials()
                + " (the values over which a minimal prime of W lies, where a prime "
                "dominating the parameter is singular or tangent to a member, or two "
                "primes meet, on each of the charts "
                + ", ".join(CHARTS)
                + " of P1 x P1, computed by Singular's minAssGTZ and eliminate, and where "
                "the construction changes), W is a disjoint union of smooth curves, each a "
                "local graph over the parameter: every member is rigid, with the same "
                "number of real assemblies between consecutive roots.",
            ]
        return [
            f"The family's configuration curves are one polynomial G ({self.curve}).",
            "Outside the real roots of "
            + self._polynomials()
            + " (the values where G's curve is singular on one of the charts "
            + ", ".join(CHARTS)
            + " of P1 x P1, computed by Singular's eliminate, and where the construction "
            "changes), every member's curve is smooth, so absolutely irreducible, with "
            "no transitions, singular or isolated configurations, and its real circuits "
            "move by isotopy: the signature is constant between consecutive roots.",
        ]

    def to_json(self) -> dict:
        """Plain data for JSON."""
        return {
            "family": self.family,
            "parameter": self.parameter,
            "interval": [self.low, self.high],
            "fixed": dict(self.fixed),
            "curve": self.curve,
            "exceptional_polynomials_in_u": list(self.exceptional),
            "special_values": [v.to_json() for v in self.values if v.changes],
            "candidates_without_change": [v.to_json() for v in self.values if not v.changes],
            "intervals": [i.to_json() for i in self.intervals],
            "certified": self.certified,
            "argument": self.argument,
            "proof": self.proof(),
            "seconds": round(self.seconds, 3),
        }


def special_values(mechanism: Mechanism, parameter: str, low: sp.Expr, high: sp.Expr, *,
                   deadline: Deadline, family: str = "") -> FamilyValues:  # fmt: skip
    """The exact special values of ``parameter`` in ``[low, high]`` and the signatures.

    Parameters
    ----------
    mechanism : Mechanism
        A member of the family (the other parameters at their fixed values).
    parameter : str
    low, high : sympy.Expr
        The interval (exact, low < high).
    deadline : Deadline
        For the whole analysis (every member's analysis takes what is left).
    family : str, optional
        The family's name, for the result.

    Raises
    ------
    loopmodes.algebra.parametric.NotTreated, loopmodes.special.candidates.EverySingular
        When the method does not apply (the message says why).
    loopmodes.limits.TimeLimitExceeded
        When the deadline passes.
    """
    start = time.perf_counter()
    curve: FamilyCurve | RigidFamily | FamilyIdeal
    generic_dof = None
    not_regular, regular_rank, regular_engine = "", None, ""
    if mechanism.n_joints != 4 or mechanism.closure.type != "rigid":
        curve = family_ideal(mechanism, parameter)
        deadline.check("the family's loop equations")
        try:
            critical = critical_values(mechanism, curve, deadline=deadline)
        except NotTreated as exc:
            not_regular, argument = str(exc), "mobility"
            mobility = mobility_values(curve, deadline=deadline)
            exceptional, generic_dof = mobility.exceptional, mobility.generic_dof
        else:
            argument, regular_rank = "regular", critical.rank
            regular_engine = critical.engine
            generic_dof = mechanism.n_joints - critical.rank
            factors = irreducible_factors([*critical.factors, *curve.exceptional])
            exceptional = Exceptional(factors=factors, singular=())
    else:
        try:
            curve, argument = family_curve(mechanism, parameter), "curve"
            deadline.check("the family's curve")
            exceptional = exceptional_set(curve, timeout=deadline.remaining())
        except SpatialLoop:
            curve, argument = rigid_family(mechanism, parameter), "rigid"
            deadline.check("the family's conditions")
            exceptional = rigid_exceptional(curve, timeout=deadline.remaining())
    every = [r for f in exceptional.factors for r in real_roots(f)]
    lo, hi = (end_number(curve.coordinate(v), every) for v in (low, high))
    roots = _roots_between(every, lo, hi)
    at_roots = [_root_member(mechanism, curve, r, deadline) for r in roots]
    ends = [lo, *roots, hi]
    pieces = []
    for a, b in itertools.pairwise(ends):
        if compare(a, b) < 0:
            pieces.append((a, b, _member(mechanism, curve, rational_between(a, b), deadline)))
    values, intervals = _merge(curve, roots, at_roots, pieces, argument, generic_dof)
    # the interval's own ends as given (an end that is not algebraic, e.g. of a twist in
    # radians, is held by a nearby rational: `end_number`)
    if pieces and pieces[0][0] is lo:
        first = replace(intervals[0], low=str(low), low_decimal=float(sp.N(low, 20)))
        intervals = (first, *intervals[1:])
    if pieces and pieces[-1][1] is hi:
        last = replace(intervals[-1], high=str(high), high_decimal=float(sp.N(high, 20)))
        intervals = (*intervals[:-1], last)
    certified = (
        argument not in ("mobility", "regular")  # they leave part unproved (their notes)
        and all(v.member.certified for v in values)
        and all(i.member.certified and i.consistent for i in intervals)
    )
    fixed = tuple((k, str(v)) for k, v in mechanism.parameters.items() if k != parameter)
    return FamilyValues(
        family=family or mechanism.name,
        parameter=parameter,
        low=str(low),
        high=str(high),
        fixed=fixed,
        curve=curve.describe(),
        exceptional=tuple(str(f.as_expr()) for f in exceptional.factors),
        values=values,
        intervals=intervals,
        certified=certified,
        seconds=time.perf_counter() - start,
        argument=argument,
        generic_dof=generic_dof,
        not_regular=not_regular,
        regular_rank=regular_rank,
        regular_engine=regular_engine,
    )


def _dof(dof: int | None) -> str:
    return "is rigid" if not dof else f"moves with {dof} DOF"


def _joints(count: int) -> str:
    return "one joint" if count == 1 else f"{count} joints"


def _roots_between(every: list[RealRoot], lo: RealRoot, hi: RealRoot) -> list[RealRoot]:
    """The roots in [lo, hi], increasing."""
    import functools

    inside = [r for r in every if compare(r, lo) >= 0 and compare(r, hi) <= 0]
    return sorted(inside, key=functools.cmp_to_key(compare))


LONG_POLYNOMIAL = 200
"""An exceptional polynomial whose text is longer than this is named by its degree in the
proof."""


def _root_member(mechanism: Mechanism, curve, root: RealRoot, deadline: Deadline) -> Member:
    """The exact analysis at a root, or a member marked not analysed when the root's
    degree exceeds `MEMBER_DEGREE`."""
    degree = root.polynomial.degree()
    if degree > MEMBER_DEGREE:
        return not_analysed(_text(curve, root), _decimal(curve, root),
                            f"an algebraic number of degree {degree}")  # fmt: skip
    return _member(mechanism, curve, root.expr(), deadline)


def _member(mechanism: Mechanism, curve, u: sp.Expr, deadline: Deadline) -> Member:
    """The exact analysis of the member at family coordinate u."""
    value = sp.simplify(curve.parameter_value(u))
    return analyse_member(mechanism, {curve.parameter: value}, deadline)


def _consistent(member: Member, argument: str, generic_dof: int | None) -> bool:
    """The answer the argument allows: a smooth, absolutely irreducible curve (one 1-DOF
    mode or none), a rigid member (no mode), or for the mobility argument modes of at most
    the generic DOF."""
    if argument == "mobility":
        return max(member.dofs, default=0) <= generic_dof
    if argument == "regular":  # smooth compact members of the generic DOF
        return (
            all(d == generic_dof for d in member.dofs)
            and (member.isolated == 0 or generic_dof == 0)
            and member.transitions == 0
            and not member.singular
        )
    return (
        member.dofs in (((),) if argument == "rigid" else ((), (1,)))
        and (member.isolated == 0 or argument == "rigid")
        and member.transitions == 0
        and not member.singular
    )


def _merge(curve, roots, at_roots, pieces, argument: str, generic_dof: int | None):
    """Special values (signature differs from a neighbouring interval) and the intervals
    between them, merged across candidates without change."""
    values = []
    for root, member in zip(roots, at_roots, strict=True):
        left = [p for p in pieces if compare(p[1], root) == 0]
        right = [p for p in pieces if compare(p[0], root) == 0]
        neighbours = [p[2].signature for p in left + right]
        # a value not analysed is listed: what happens there is not known
        changes = (
            member.route == NOT_ANALYSED
            or any(s != member.signature for s in neighbours)
            or not neighbours
        )
        values.append(SpecialValue(str(root.polynomial.as_expr()), member, changes))
    intervals: list[Interval] = []
    for a, b, member in pieces:
        consistent = _consistent(member, argument, generic_dof)
        if (
            intervals
            and intervals[-1].member.signature == member.signature
            and not any(
                v.changes and compare(r, a) == 0 for r, v in zip(roots, values, strict=True)
            )
        ):
            last = intervals[-1]
            intervals[-1] = replace(last, high=_text(curve, b), high_decimal=_decimal(curve, b),
                                    consistent=last.consistent and consistent)  # fmt: skip
            continue
        intervals.append(Interval(_text(curve, a), _text(curve, b), _decimal(curve, a),
                                  _decimal(curve, b), member, consistent))  # fmt: skip
    return tuple(values), tuple(intervals)


def _text(curve, root: RealRoot) -> str:
    """The parameter value at a root, exactly (in decimals, as a root of its polynomial,
    above `MEMBER_DEGREE`)."""
    if root.polynomial.degree() > MEMBER_DEGREE:
        return f"{_decimal(curve, root):.10g} (a root of degree {root.polynomial.degree()})"
    return str(sp.simplify(curve.parameter_value(root.expr())))


def _decimal(curve, root: RealRoot) -> float:
    """The parameter value at a root, in decimals."""
    if root.polynomial.degree() > MEMBER_DEGREE:
        u = sp.Rational(*root.refined(sp.Rational(1, 10**16)).interval[:1])
        return float(sp.N(curve.parameter_value(u), 20))
    return float(sp.N(curve.parameter_value(root.expr()), 20))


def family_special_values(path, *, deadline: Deadline):
    """`special_values` of a family file whose one free parameter is a range, a list or a
    uniform distribution: its interval is from ``from`` to ``to`` (a list: its smallest
    to its largest value); with two free parameters `loopmodes.special.plane.special_curves`
    over the box of their intervals.

    Returns
    -------
    FamilyValues or loopmodes.special.plane.FamilyPlane

    Raises
    ------
    InputError
        For a family with no free parameter or more than two, an empty interval, or a
        parameter that does not enter the loop's D-H table (naming the file and field).
    """
    from loopmodes.algebra.parametric import ParameterUnused
    from loopmodes.errors import InputError
    from loopmodes.sweep.family import load_family

    family = load_family(path)
    source = str(path)
    if len(family.axes) > 2:
        raise InputError(
            "the exact special values need one or two free parameters (ranges, lists or "
            f"uniform distributions); this family has {len(family.axes)}",
            source=source,
            field="parameters",
        )
    box = []
    for axis in family.axes:
        field = f"parameters.{axis.name}"
        if axis.kind == "normal":
            raise InputError("a normal distribution is unbounded; give the interval as a "
                             "range (from, to, count)", source=source, field=field)  # fmt: skip
        low, high = _bounds(axis)
        if compare(number(low), number(high)) == 0:
            raise InputError(f"the interval is empty ({low} to {low}); give from < to",
                             source=source, field=field)  # fmt: skip
        box.append((low, high) if compare(number(low), number(high)) < 0 else (high, low))
    names = tuple(axis.name for axis in family.axes)
    values = {name: low for name, (low, _) in zip(names, box, strict=True)}
    mechanism = replace(family.mechanism, parameters={**family.mechanism.parameters, **values})
    try:
        if len(names) == 2:
            from loopmodes.special.plane import special_curves

            return special_curves(mechanism, names, tuple(box), deadline=deadline,
                                  family=family.name)  # fmt: skip
        [(low, high)] = box
        return special_values(mechanism, names[0], low, high, deadline=deadline,
                              family=family.name)  # fmt: skip
    except ParameterUnused as exc:
        raise InputError(str(exc), source=source) from None


def _bounds(axis) -> tuple[sp.Expr, sp.Expr]:
    """The closed interval an axis spans, exact."""
    if axis.kind == "range":
        return axis.start, axis.stop
    if axis.kind == "values":
        import functools

        ordered = sorted(axis.values, key=functools.cmp_to_key(
            lambda a, b: compare(number(a), number(b))))  # fmt: skip
        return ordered[0], ordered[-1]
    if axis.kind == "uniform":
        return tuple(sp.nsimplify(v, rational=True) for v in axis.distribution)
    raise ValueError(f"a {axis.kind} axis has no interval")
