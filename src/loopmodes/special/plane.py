"""Two free parameters: the special curves in the parameter plane and the regions between.

The argument of `loopmodes.special.candidates` holds with two coordinates (u, v): where a
member's curve is smooth its signature is locally constant, so it is constant on each
connected component of the box minus the *exceptional set* E. Here E is the zero set of
the eliminants ``J = (G, G_x, G_y) ∩ Q[u, v]`` on the four charts of P^1 x P^1 and of
the construction's polynomials. Each eliminant ideal is checked to be principal up to
nothing: with g the gcd of its generators, ``J : g = (1)`` (Singular ``quotient``), so
E is exactly the curve of the product of the irreducible factors f_i of the g's and
the construction's polynomials (no isolated exceptional points; otherwise the method
refuses).

The regions are found by a cylindrical decomposition over u: the *critical* values of u
are the real roots of the leading coefficients in v, the discriminants in v and the
pairwise resultants in v of the f_i, of the f_i on the box's edges v = v_lo, v_hi, and
of the f_i that do not involve v. Over each open slab between consecutive critical
values the real roots in v of the f_i inside the box never meet, cross an edge or go to
infinity, so the box minus E is, slab by slab, a stack of open *cells* (sectors), each
connected and free of E: one rational member per cell decides its signature. Each
special curve is labelled by one member on it (checked there, not proved constant along
the curve: a point where it meets another curve can differ).
"""

from __future__ import annotations

import functools
import itertools
import time
from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.parametric import NotTreated, U, V
from loopmodes.algebra.parse import parse_polynomial
from loopmodes.algebra.singular import BEGIN, END, between_markers, run_singular
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.special.candidates import FLIPS, EverySingular, chart_text, irreducible_factors
from loopmodes.special.critical_values import critical_values
from loopmodes.special.family_curve import FamilyCurve, family_curve
from loopmodes.special.member import MEMBER_DEGREE, Member, analyse_member, not_analysed
from loopmodes.special.mobility_values import FamilyIdeal, family_ideal
from loopmodes.special.roots import RealRoot, compare, number, rational_between, real_roots


@dataclass(frozen=True)
class SpecialCurve:
    """One irreducible curve of the exceptional set, with a member on it.

    Attributes
    ----------
    polynomial : str
        ``f(u, v) = 0``, u and v as in `FamilyPlane.coordinates`.
    member : Member or None
        One member on the curve inside the box (None if the curve misses the box).
    """

    polynomial: str
    member: Member | None

    def to_json(self) -> dict:
        """Plain data for JSON."""
        return {"polynomial": self.polynomial,
                "member": None if self.member is None else self.member.to_json()}  # fmt: skip


@dataclass(frozen=True)
class Cell:
    """An open cell of the decomposition: a slab of u and a sector of v inside it.

    Attributes
    ----------
    slab : (float, float)
        The slab's u-range, as parameter values (decimals).
    point : (float, float)
        The member's two parameter values (decimals).
    index : int
        The sector's position from the bottom of the box in its slab (0-based).
    member : Member
        The member analysed inside it (its value is ``"u_value, v_value"``).
    """

    slab: tuple[float, float]
    point: tuple[float, float]
    index: int
    member: Member

    def to_json(self) -> dict:
        """Plain data for JSON."""
        return {"slab": list(self.slab), "sector": self.index, "point": list(self.point),
                "sample": self.member.to_json()}  # fmt: skip


@dataclass(frozen=True)
class FamilyPlane:
    """The special curves and regions of a two-parameter family over a box.

    Attributes
    ----------
    family : str
    parameters : (str, str)
    box : ((str, str), (str, str))
        The intervals of the two parameters, exact.
    coordinates : str
        What u and v are.
    curves : tuple of SpecialCurve
        The special curves that meet the box.
    cells : tuple of Cell
        Every cell, slab by slab from the left, sectors from the bottom.
    slabs : tuple of (float, float)
        The slabs' parameter ranges.
    certified : bool
    seconds : float
    curve : FamilyCurve
        The family's curve (for drawing: its factors and coordinates).
    factors : tuple of sympy.Poly
        The special curves' polynomials in u, v (same order as ``curves``).
    """

    family: str
    parameters: tuple[str, str]
    box: tuple[tuple[str, str], tuple[str, str]]
    coordinates: str
    curves: tuple[SpecialCurve, ...]
    cells: tuple[Cell, ...]
    slabs: tuple[tuple[float, float], ...]
    certified: bool
    seconds: float
    curve: FamilyCurve | FamilyIdeal
    factors: tuple[sp.Poly, ...]
    argument: str = "curve"
    """``"curve"`` (the members' curves, `loopmodes.special.candidates`) or ``"regular"``
    (`loopmodes.special.critical_values`)."""
    regular_rank: int | None = None
    """For the regular argument: the loop Jacobian's rank at a regular configuration."""
    regular_engine: str = ""
    """For the regular argument: how the eliminants were computed."""

    def regions(self) -> dict[str, int]:
        """Each signature met in a cell and how many cells have it."""
        out: dict[str, int] = {}
        for cell in self.cells:
            out[cell.member.signature] = out.get(cell.member.signature, 0) + 1
        return out

    def proof(self) -> str:
        """What the map proves, in a few sentences."""
        if self.argument == "regular":
            outside = (
                f"The family's loop equations define one variety W ({self.coordinates}). "
                "Outside the special curves (where some member has a configuration at which "
                f"the loop Jacobian's rank is below {self.regular_rank}, the most its rows "
                "that are not zero allow: W with a left null vector of the Jacobian, the "
                f"joints eliminated on each chart ({self.regular_engine}), each checked to "
                "have no isolated points; and the construction's polynomials) every "
                "configuration is regular, so the members' real configuration sets are "
                "diffeomorphic on each connected piece of the box without them (constant "
                "rank theorem, Ehresmann): same DOF and circuits, no transition, singular "
                "or isolated configuration. NOT proved: which circuits share a mode "
                "(checked at the cell's member). A cylindrical "
            )
        else:
            outside = (
                f"The members' curves are one polynomial G ({self.coordinates}). Outside the "
                "special curves (the zero sets of the eliminants of (G, G_x, G_y) on the four "
                "charts of P1 x P1, each checked to have no isolated points, and of the "
                "construction's polynomials) every member's curve is smooth, so the signature "
                "is constant on each connected piece of the box without them. A cylindrical "
            )
        return (
            outside
            + f"decomposition over {self.parameters[0]} (slabs between the critical values: "
            "leading coefficients, discriminants, resultants, edges) splits that set into "
            f"{len(self.cells)} connected cells; each was analysed at one rational member "
            "by the exact core"
            + (
                "; every answer is certified."
                if all(c.member.certified for c in self.cells)
                else "; NOT every answer is certified."
            )
            + " Each special curve's signature is that of one member on it."
        )

    def to_json(self) -> dict:
        """Plain data for JSON."""
        return {
            "family": self.family,
            "parameters": list(self.parameters),
            "box": [list(self.box[0]), list(self.box[1])],
            "coordinates": self.coordinates,
            "special_curves": [c.to_json() for c in self.curves],
            "cells": [c.to_json() for c in self.cells],
            "regions": self.regions(),
            "certified": self.certified,
            "proof": self.proof(),
            "seconds": round(self.seconds, 3),
        }


def special_curves(mechanism: Mechanism, parameters: tuple[str, str], box, *,
                   deadline: Deadline, family: str = "") -> FamilyPlane:  # fmt: skip
    """The special curves of two parameters over ``box`` and the signature of every cell.

    Parameters
    ----------
    mechanism : Mechanism
    parameters : (str, str)
    box : ((low, high), (low, high))
        Exact intervals of the two parameters (low < high).
    deadline : Deadline

    Raises
    ------
    loopmodes.algebra.parametric.NotTreated, loopmodes.special.candidates.EverySingular
        When the method does not apply.
    """
    start = time.perf_counter()
    curve, argument, factors, rank, engine = _special_set(mechanism, parameters, deadline)
    cu, cv = curve.coordinates
    (ulo, uhi), (vlo, vhi) = ((number(c.of(a)), number(c.of(b))) for c, (a, b) in
                              zip((cu, cv), box, strict=True))  # fmt: skip
    slab_ends = [ulo, *_critical(factors, ulo, uhi, vlo, vhi), uhi]
    cells, slabs, points = [], [], []
    for a, b in itertools.pairwise(slab_ends):
        if compare(a, b) >= 0:
            continue
        u = rational_between(a, b)
        slab = (float(sp.N(cu.value(a.expr()))), float(sp.N(cu.value(b.expr()))))
        slabs.append(slab)
        roots = _roots_at(factors, u, vlo, vhi)
        points.append((u, roots))
        ends = [vlo, *(r for _, r in roots), vhi]
        for index, (lo, hi) in enumerate(itertools.pairwise(ends)):
            v = rational_between(lo, hi)
            point = (float(sp.N(cu.value(u))), float(sp.N(cv.value(v))))
            cells.append(Cell(slab, point, index, _member(mechanism, curve, u, v, deadline)))
    curves, inside = [], []
    for k, f in enumerate(factors):
        on = _point_on(k, f, points, slab_ends, vlo, vhi)
        if on is not None:
            member = _curve_member(mechanism, curve, *on, deadline)
            curves.append(SpecialCurve(_text(f, curve), member))
            inside.append(f)
    certified = (
        argument == "curve"  # the regular argument leaves which circuits share a mode open
        and all(c.member.certified for c in cells)
        and all(c.member is None or c.member.certified for c in curves)
    )
    return FamilyPlane(
        family=family or mechanism.name,
        parameters=parameters,
        box=tuple((str(a), str(b)) for a, b in box),  # type: ignore[arg-type]
        coordinates=curve.describe(),
        curves=tuple(curves),
        cells=tuple(cells),
        slabs=tuple(slabs),
        certified=certified,
        seconds=time.perf_counter() - start,
        curve=curve,
        factors=tuple(inside),
        argument=argument,
        regular_rank=rank,
        regular_engine=engine,
    )


def _special_set(mechanism: Mechanism, parameters, deadline: Deadline):
    """The family's construction, the argument (``"curve"`` for a four-bar, else
    ``"regular"``), the special curves' irreducible polynomials in u, v and, for the
    regular argument, the regular rank and how the eliminants were computed.

    Raises
    ------
    NotTreated, EverySingular
        When neither argument applies.
    """
    curve: FamilyCurve | FamilyIdeal
    if mechanism.n_joints == 4 and mechanism.closure.type == "rigid":
        try:
            curve = family_curve(mechanism, parameters)
        except NotTreated as exc:  # the one-parameter route treats more loops: say which
            raise NotTreated(f"with two free parameters, {exc}") from None
    else:
        curve = family_ideal(mechanism, parameters)
    if curve.minpoly:
        raise NotTreated(
            "two free parameters are computed for rational fixed values only (this family's "
            "fixed values need a number field)"
        )
    deadline.check("the family's curve")
    if isinstance(curve, FamilyCurve):
        return curve, "curve", exceptional_curves(curve, deadline), None, ""
    try:
        critical = critical_values(mechanism, curve, deadline=deadline)
    except NotTreated as exc:
        raise NotTreated(f"with two free parameters, {exc}") from None
    factors = irreducible_factors([*critical.factors, *curve.exceptional], (U, V))
    return curve, "regular", list(factors), critical.rank, critical.engine


def exceptional_curves(curve: FamilyCurve, deadline: Deadline) -> list[sp.Poly]:
    """The irreducible polynomials in u, v whose zero sets form the exceptional set.

    Raises
    ------
    EverySingular, NotTreated
        Every member singular; isolated exceptional points.
    """
    run = run_singular(_script(curve), timeout=deadline.remaining())
    body = between_markers(run.output, "special curves")
    pieces = [f.as_expr() for f in curve.exceptional]
    names = {"u": U, "v": V}
    for line in body:
        tag, _, text = line.partition(" ")
        if tag == "@@G":
            g = parse_polynomial(text, names)
            if g == 0:
                raise EverySingular(
                    "every member's curve is singular, so the smoothness argument for the "
                    "special curves does not apply"
                )
            pieces.append(g)
        elif tag == "@@POINTS" and text != "0":
            raise NotTreated(
                "the exceptional set has isolated points besides its curves; the special "
                "curves of this family are not computed"
            )
    return list(irreducible_factors(pieces, (U, V)))


def _script(curve: FamilyCurve) -> str:
    lines = ["ring R=0,(x,y,u,v),dp;", "short=0;", "option(redSB);",
             "poly g; poly h; ideal E; ideal K; int j;", f'print("{BEGIN}");']  # fmt: skip
    for flip in FLIPS:
        lines.append(f"g={chart_text(curve.polynomial, curve.bidegree, flip, (U, V))};")
        lines.append("E=eliminate(ideal(g,diff(g,x),diff(g,y)),x*y);")
        lines.append("h=0; for (j=1; j<=ncols(E); j++) { h=gcd(h,E[j]); }")
        lines.append('print("@@G "+string(h));')
        lines.append('if (h!=0) { K=std(quotient(E,h)); print("@@POINTS "+string(K[1]!=1)); }')
    lines.append(f'print("{END}");')
    return "\n".join(lines)


def _critical(factors, ulo, uhi, vlo, vhi) -> list[RealRoot]:
    """The critical values of u strictly inside the box, increasing."""
    values: list[RealRoot] = []
    for piece in _critical_polynomials(factors, vlo, vhi):
        values += _roots_between(piece, ulo, uhi)
    values.sort(key=functools.cmp_to_key(compare))
    out: list[RealRoot] = []
    for r in values:
        if not out or compare(out[-1], r) != 0:
            out.append(r)
    return out


def _critical_polynomials(factors, vlo, vhi) -> list[sp.Expr]:
    """Polynomials in u whose roots include every critical value of the curves: the
    factors free of v, and for the others their leading coefficient in v, their
    discriminant, their values on the box's edges v = vlo, vhi and their resultants with
    the later factors."""
    pieces = []
    for k, f in enumerate(factors):
        if sp.degree(f, V) == 0:
            pieces.append(f.as_expr())
            continue
        pieces.append(sp.Poly(f, V).LC())
        if sp.degree(f, V) >= 2:
            pieces.append(sp.discriminant(f.as_expr(), V))
        for edge in (vlo, vhi):
            pieces.append(_at_v(f, edge))
        for g in factors[k + 1 :]:
            if sp.degree(g, V) > 0:
                pieces.append(sp.resultant(f.as_expr(), g.as_expr(), V))
    return pieces


def _roots_between(piece: sp.Expr, ulo, uhi) -> list[RealRoot]:
    """The real roots of a polynomial in u strictly between ulo and uhi (none if it is
    zero or constant)."""
    piece = sp.expand(piece)
    if piece == 0 or not piece.has(U):
        return []
    values: list[RealRoot] = []
    for factor, _ in sp.factor_list(piece, U)[1]:
        if factor.has(U):
            values += [r for r in real_roots(sp.Poly(factor, U))
                       if compare(r, ulo) > 0 and compare(r, uhi) < 0]  # fmt: skip
    return values


def _at_v(f: sp.Poly, edge: RealRoot) -> sp.Expr:
    """f(u, edge) as a polynomial in u over Q (the norm when the edge is irrational)."""
    if edge.rational:
        return f.as_expr().subs(V, edge.interval[0])
    return sp.resultant(f.as_expr(), edge.polynomial.as_expr().subs(U, V), V)


def _roots_at(factors, u: sp.Rational, vlo, vhi) -> list[tuple[int, RealRoot]]:
    """The real roots in v of the factors at u inside (vlo, vhi): (factor index, root),
    increasing."""
    out = []
    for k, f in enumerate(factors):
        if sp.degree(f, V) == 0:
            continue
        at = sp.expand(f.as_expr().subs(U, u))
        for factor, _ in sp.factor_list(at, V)[1]:
            if factor.has(V):
                poly = sp.Poly(factor.subs(V, U), U)
                out += [(k, r) for r in real_roots(poly)
                        if compare(r, vlo) > 0 and compare(r, vhi) < 0]  # fmt: skip
    out.sort(key=functools.cmp_to_key(lambda a, b: compare(a[1], b[1])))
    return out


def _point_on(k, f, points, slab_ends, vlo, vhi):
    """(u, v) exact on curve k inside the box, or None."""
    if sp.degree(f, V) == 0:
        for r in real_roots(sp.Poly(f.as_expr(), U)):
            if compare(r, slab_ends[0]) > 0 and compare(r, slab_ends[-1]) < 0:
                return r, number(rational_between(vlo, vhi))
        return None
    for u, roots in points:
        for index, r in roots:
            if index == k:
                return number(u), r
    return None


def _curve_member(mechanism: Mechanism, curve, u: RealRoot, v: RealRoot,
                  deadline: Deadline) -> Member:  # fmt: skip
    """The member at a point of a special curve, or one marked not analysed when a
    coordinate is an algebraic number of a degree above `MEMBER_DEGREE`."""
    degree = max(u.polynomial.degree(), v.polynomial.degree())
    if degree <= MEMBER_DEGREE:
        return _member(mechanism, curve, u.expr(), v.expr(), deadline)
    cu, cv = curve.coordinates
    a, b = (float(sp.N(c.value(sp.Rational(r.refined(sp.Rational(1, 10**16)).interval[0])), 15))
            for c, r in ((cu, u), (cv, v)))  # fmt: skip
    return not_analysed(f"{cu.parameter} = {a:.10g}, {cv.parameter} = {b:.10g}", a,
                        f"an algebraic number of degree {degree}")  # fmt: skip


def _member(mechanism: Mechanism, curve: FamilyCurve, u, v, deadline: Deadline) -> Member:
    cu, cv = curve.coordinates
    values = {cu.parameter: sp.simplify(cu.value(u)), cv.parameter: sp.simplify(cv.value(v))}
    return analyse_member(mechanism, values, deadline)


def _text(f: sp.Poly, curve: FamilyCurve) -> str:
    """``p + q - 7 = 0`` (a length coordinate by its parameter's name)."""
    names = {c.symbol: sp.Symbol(c.parameter) for c in curve.coordinates if c.kind == "length"}
    return f"{sp.expand(f.as_expr().xreplace(names))} = 0"
