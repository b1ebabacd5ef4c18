"""The real circuits of a curve on the torus of two joints, counted exactly.

A 1-DOF component of a four-joint loop is isomorphic to a curve on the torus of two of
its joints (`loopmodes.algebra.projection`): in half-angle coordinates
``x = tan(theta_i / 2)``, ``y = tan(theta_j / 2)`` the zero set of one irreducible
polynomial ``F(x, y)`` over Q, of degrees ``(dx, dy)``. The torus is ``RP^1 x RP^1``
(``theta = pi`` is ``t = oo``), and the real mode is the zero set there of the
bihomogeneous form of ``F`` of bidegree ``(dx, dy)``. Its connected pieces (circuits,
and isolated real points) follow from the projection onto the circle of ``theta_i``
when ``dy <= 2`` (every four-joint loop's input-output curve is at most biquadratic):

- ``dy = 0``: ``F = f(x)``, one circle ``theta_i = const`` per real root of the binary
  form ``f`` (``oo`` included);
- ``dy = 1``: ``F = a(x) y + b(x)`` with ``a, b`` coprime (``F`` is irreducible), so
  every fibre is exactly one point of ``RP^1``: the curve is a graph over the circle,
  one circuit;
- ``dy = 2``: ``F = a y^2 + b y + c``. The fibre over ``x`` has two real points where
  the discriminant form ``D = b^2 - 4 a c`` (degree ``2 dx``, a sign on ``RP^1``) is
  positive, one (a double point) where it vanishes, none where it is negative; ``D`` is
  not identically zero (``F`` is square-free). Over an arc of the circle between two
  consecutive roots of ``D`` where ``D > 0`` both sheets run from the point above one
  end to the point above the other (each root carries exactly one real point, and every
  sheet converges to it), so the circuits are the maximal chains of positive arcs
  joined at roots, and a root with negative arcs on both sides is an isolated real
  point. Without roots and ``D > 0`` everywhere, the two sheets ``(-b +- sqrt D) / 2a``
  come back swapped after one turn of ``theta_i`` exactly when ``dx`` is odd (``a, b, c``
  are forms of degree ``dx`` and change sign with the turn): one circuit if ``dx`` is
  odd, two if it is even.

Every step is exact: roots of ``D`` by SymPy's real-root isolation over Q (rational
isolating intervals), their multiplicities from its square-free factorisation, signs at
rational points between them. Fields other than Q are not treated (the caller then
counts circuits by tracing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from loopmodes.algebra.real_field import FieldError, RealField

MAX_FIBRE_DEGREE = 2
"""Curves whose degree in one of the two variables is at most this are treated."""


class NotCounted(ValueError):
    """The curve is outside what this module counts exactly (say why)."""


@dataclass(frozen=True)
class Circuit:
    """One connected piece of the real curve.

    Attributes
    ----------
    arcs : tuple of (float, float)
        Arcs of ``theta_x`` (radians, increasing, the second end may exceed pi when the
        arc passes through pi) over which the circuit lies; ``((-pi, pi),)`` when it
        covers the whole circle; ``((t, t),)`` for a circle ``theta_x = t`` or an
        isolated point.
    sample : (float, float)
        A point of the circuit, ``(theta_x, theta_y)`` in radians.
    isolated : bool
        True for an isolated real point (an acnode: a configuration that cannot move).
    turns_fully : bool
        True if ``theta_x`` takes every value on the circuit.
    """

    arcs: tuple[tuple[float, float], ...]
    sample: tuple[float, float]
    isolated: bool
    turns_fully: bool


@dataclass(frozen=True)
class CurveCircuits:
    """The connected pieces of a real curve on the torus of two joints.

    Attributes
    ----------
    circuits : tuple of Circuit
        Every connected piece, isolated real points included (``isolated``).
    projection : str
        The variable projected onto (``x``); the other is the fibre.
    proof : str
        One sentence: how the count was obtained.
    swapped : bool
        True when the count projected onto the second variable (the arcs are of
        ``theta_y``); samples are ``(theta_x, theta_y)`` either way.
    sheets : (sympy.Poly, sympy.Poly) or None
        ``(a, b)`` of ``F = a y^2 + b y + c`` when two circuits both cover the circle:
        the circuit of a point is then the sign of ``2 a y + b`` (+ first).
    """

    circuits: tuple[Circuit, ...]
    projection: str
    proof: str
    swapped: bool = False
    sheets: tuple[object, object] | None = None

    def locate(self, theta_x: float, theta_y: float) -> int | None:
        """Index in `circuits` of the circuit through a real point of the curve (given
        in radians, e.g. a traced configuration), None if no circuit is near."""
        if self.swapped:
            theta_x, theta_y = theta_y, theta_x
        if self.sheets is not None:
            a, b = self.sheets
            x, y = math.tan(theta_x / 2.0), math.tan(theta_y / 2.0)
            value = 2.0 * float(np.polyval(a, x)) * y + float(np.polyval(b, x))
            return 0 if value > 0 else 1
        best, where = math.inf, None
        for k, circuit in enumerate(self.circuits):
            for lo, hi in circuit.arcs:
                distance = _arc_distance(theta_x, lo, hi)
                if distance < best:
                    best, where = distance, k
        return where

    @property
    def count(self) -> int:
        """Number of circuits that move (isolated real points not counted)."""
        return sum(1 for c in self.circuits if not c.isolated)

    @property
    def isolated(self) -> int:
        """Number of isolated real points."""
        return sum(1 for c in self.circuits if c.isolated)


def count_circuits(polynomial: str, variables: tuple[str, str], *,
                   degrees: tuple[int, int] | None = None,
                   field: RealField | None = None) -> CurveCircuits:  # fmt: skip
    """Count the real circuits of ``F(x, y) = 0`` on ``RP^1 x RP^1``, exactly.

    Parameters
    ----------
    polynomial : str
        ``F`` in Singular or Python syntax, rational coefficients, irreducible over Q.
    variables : (str, str)
        Names of the two half-angle variables ``(x, y)``.
    degrees : (int, int), optional
        Bidegree of the form (default: the degrees of ``F``); larger values add the
        lines at ``oo`` (``theta = pi``), e.g. ``"1"`` with ``(1, 0)`` is the circle
        ``theta_x = pi``.
    field : RealField, optional
        The coefficients' field (default Q); over Q(w) the polynomial text names w.

    Returns
    -------
    CurveCircuits

    Raises
    ------
    NotCounted
        If a coefficient is not in the field or both degrees exceed `MAX_FIBRE_DEGREE`.
    """
    field = field if field is not None else RealField.rational()
    x, y = sp.symbols(variables)
    names = {str(x): x, str(y): y}
    if field.parameter is not None:
        names[field.parameter] = sp.Symbol(field.parameter)
    try:
        expr = sp.sympify(polynomial.replace("^", "**"), locals=names)
        poly = field.poly(expr, x, y)
    except (sp.SympifyError, sp.PolynomialError, sp.CoercionFailed, TypeError) as exc:
        raise NotCounted(f"not a polynomial over {field.text} in {variables}: {exc}") from None
    dx, dy = degrees if degrees is not None else (poly.degree(x), poly.degree(y))
    if dy > MAX_FIBRE_DEGREE and dx <= MAX_FIBRE_DEGREE:
        swapped = count_circuits(polynomial, (variables[1], variables[0]), degrees=(dy, dx),
                                 field=field)  # fmt: skip
        return _swap(swapped)
    if dy > MAX_FIBRE_DEGREE:
        raise NotCounted(f"degrees {dx}, {dy}: both exceed {MAX_FIBRE_DEGREE}")
    by_power: list[dict] = [{} for _ in range(dy + 1)]
    for (i, k), coefficient in poly.rep.to_dict().items():
        by_power[k][(i,)] = coefficient
    coefficients = [field.from_dict(d, x) for d in by_power]
    name = _joint_label(str(x))
    if dy == 0:
        return _vertical(coefficients[0], dx, name, field)
    if dy == 1:
        return _graph(coefficients, dx, name, field)
    return _double_cover(coefficients, dx, name, field)


# ----- the three cases --------------------------------------------------------------
def _vertical(f: sp.Poly, dx: int, name: str, field: RealField) -> CurveCircuits:
    roots = _form_roots(f, dx, field)
    circuits = tuple(
        Circuit(arcs=((a, a),), sample=(a, 0.0), isolated=False, turns_fully=False)
        for a in (_angle(r) for r in roots)
    )
    return CurveCircuits(
        circuits, name,
        f"the curve does not involve the other joint: one circle theta = const per real "
        f"root of a form of degree {dx} in {name} ({len(circuits)} real root(s), isolated "
        f"exactly over {field.text})",
    )  # fmt: skip


def _graph(coefficients, dx: int, name: str, field: RealField) -> CurveCircuits:
    b, a = coefficients
    x0 = sp.Rational(1, 3)
    sample = (_angle_of(x0), _fibre_angle(*(field.value(field.at(p, x0)) for p in (a, b))))
    circuit = Circuit(arcs=((-math.pi, math.pi),), sample=sample, isolated=False,
                      turns_fully=True)  # fmt: skip
    return CurveCircuits(
        (circuit,),
        name,
        f"the curve is linear in the other joint's half-angle with coprime coefficients "
        f"(it is irreducible), so it is a graph over the circle of {name}: one circuit",
    )


def _double_cover(coefficients, dx: int, name: str, field: RealField) -> CurveCircuits:
    c, b, a = coefficients
    disc = b * b - 4 * a * c
    if disc.is_zero:
        raise NotCounted("the discriminant vanishes identically (the polynomial is a square)")
    roots = _form_roots(disc, 2 * dx, field)
    numeric = [_floats(p, field) for p in (a, b, c)]
    how = (
        f"exact count on the projection to {name}: the fibre degree is 2, the "
        f"discriminant (a form of degree {2 * dx}) has {len(roots)} real root(s) on the "
        f"circle, isolated over {field.text}"
    )
    if not roots:
        if _sign(disc, 0, field) < 0:
            return CurveCircuits((), name, how + ", and is negative: no real point")
        sheets = 1 if dx % 2 else 2
        circuits = tuple(
            Circuit(arcs=((-math.pi, math.pi),), sample=(0.0, s), isolated=False, turns_fully=True)
            for s in _fibre_angles(numeric, 0.0)[:sheets]
        )
        parity = "odd" if dx % 2 else "even"
        return CurveCircuits(
            circuits,
            name,
            how + f", and is positive: the two sheets {'swap' if dx % 2 else 'do not swap'} "
            f"after a turn (degree {dx} in {name} is {parity}), so {sheets} circuit(s)",
            sheets=(tuple(numeric[0]), tuple(numeric[1])) if sheets == 2 else None,
        )
    # arcs between consecutive roots on the circle (cyclic; oo is the largest root)
    points = roots
    m = len(points)
    positive = [_sign(disc, _between(points[k], points[(k + 1) % m]), field) > 0
                for k in range(m)]  # fmt: skip
    group = list(range(m))

    def root(k: int) -> int:
        while group[k] != k:
            k = group[k]
        return k

    for k in range(m):
        if positive[k]:
            group[root(k)] = root((k + 1) % m)
    circuits = []
    for head in sorted({root(k) for k in range(m)}):
        members = [k for k in range(m) if root(k) == head]
        arcs = [k for k in members if positive[k]]
        if not any(positive[k] or positive[k - 1] for k in members):
            r = points[members[0]]
            sample = (_angle(r), _double_root_angle(numeric, r, dx))
            circuits.append(Circuit(arcs=((sample[0], sample[0]),), sample=sample,
                                    isolated=True, turns_fully=False))  # fmt: skip
            continue
        spans = tuple(_arc(points[k], points[(k + 1) % m]) for k in arcs)
        x0 = _between(points[arcs[0]], points[(arcs[0] + 1) % m])
        sample = (_angle_of(x0), _fibre_angles(numeric, float(x0))[0])
        circuits.append(Circuit(arcs=spans, sample=sample, isolated=False,
                                turns_fully=len(arcs) == m))  # fmt: skip
    moving = sum(1 for c in circuits if not c.isolated)
    return CurveCircuits(
        tuple(circuits), name,
        how + f"; the arcs where it is positive join at its roots into {moving} circuit(s)"
        + (f", and {len(circuits) - moving} root(s) with negative arcs on both sides are "
           "isolated real points" if moving < len(circuits) else ""),
    )  # fmt: skip


# ----- exact roots and signs --------------------------------------------------------
INFINITY = sp.oo


@dataclass(frozen=True)
class _Root:
    """A real root on RP^1: an isolating interval ``[lo, hi]`` of rationals (``lo = hi``
    for a rational root; ``oo`` for the point at infinity) and its multiplicity."""

    lo: object
    hi: object
    multiplicity: int

    @property
    def value(self) -> float:
        return math.inf if self.lo == INFINITY else float((self.lo + self.hi) / 2)


def _form_roots(f: sp.Poly, degree: int, field: RealField) -> list[_Root]:
    """Real roots on RP^1 of the binary form of ``degree`` whose affine part is ``f``,
    increasing, ``oo`` last, with multiplicities, as disjoint rational isolating
    intervals (exact, `RealField.real_roots`)."""
    try:
        out = [_Root(lo, hi, m) for lo, hi, m in field.real_roots(f)]
    except FieldError as exc:
        raise NotCounted(str(exc)) from None
    at_infinity = degree - max(f.degree(), 0)
    if at_infinity > 0:
        out.append(_Root(INFINITY, INFINITY, at_infinity))
    return out


def _between(lo: _Root, hi: _Root) -> sp.Rational:
    """A rational point on the arc of RP^1 from root ``lo`` to root ``hi`` (increasing,
    through oo when ``hi`` is not above ``lo``)."""
    if lo.lo == INFINITY:
        return sp.Integer(0) if hi.lo == INFINITY else sp.floor(hi.lo) - 1
    if hi.lo == INFINITY or hi.lo <= lo.lo:  # up to oo, or through it
        return sp.ceiling(lo.hi) + 1
    return (lo.hi + hi.lo) / 2


def _sign(p: sp.Poly, x0, field: RealField) -> int:
    """Sign of a polynomial at a rational point (exact)."""
    return field.sign(field.at(p, x0))


def _floats(p: sp.Poly, field: RealField) -> list[float]:
    """The coefficients of a polynomial as floats, highest power first (numpy order)."""
    return [field.value(c) for c in field.coefficients(p)]


# ----- angles of points -------------------------------------------------------------
def _angle_of(t) -> float:
    """theta = 2 atan(t) of a rational half-angle value, radians."""
    return 2.0 * math.atan(float(t))


def _angle(r: _Root) -> float:
    """theta of a root (pi for oo), radians."""
    return math.pi if r.lo == INFINITY else _angle_of(r.value)


def _arc(lo: _Root, hi: _Root) -> tuple[float, float]:
    """The arc of theta from root ``lo`` to root ``hi`` (increasing)."""
    a = -math.pi if lo.lo == INFINITY else _angle(lo)
    b = _angle(hi)
    if b <= a:
        b += 2.0 * math.pi
    return (a, b)


def _fibre_angle(a, b) -> float:
    """theta_y of the root of ``a y + b`` on RP^1."""
    a, b = float(a), float(b)
    return math.pi if a == 0 else 2.0 * math.atan(-b / a)


def _fibre_angles(numeric, x0: float) -> list[float]:
    """theta_y of the two real roots of ``a y^2 + b y + c`` at ``x0`` (discriminant
    positive; ``numeric`` the float coefficients of a, b, c), in a fixed order:
    ``(-b + sqrt D) / 2a`` first."""
    av, bv, cv = (float(np.polyval(p, x0)) for p in numeric)
    root = math.sqrt(max(bv * bv - 4 * av * cv, 0.0))
    out = []
    for sign in (1.0, -1.0):
        numerator = -bv + sign * root
        # y = (-b + s sqrt D) / 2a = 2c / (-b - s sqrt D): the better conditioned form
        other = -bv - sign * root
        if abs(numerator) >= abs(other) and av != 0:
            out.append(2.0 * math.atan(numerator / (2 * av)))
        elif other != 0:
            out.append(2.0 * math.atan(2 * cv / other))
        else:
            out.append(math.pi)
    return out


def _double_root_angle(numeric, r: _Root, dx: int) -> float:
    """theta_y of the double root ``-b / 2a`` over a root r of the discriminant (at
    ``x = oo`` from the coefficients of ``x^dx``)."""
    a, b, _ = numeric
    if r.lo == INFINITY:
        la = a[-dx - 1] if len(a) > dx else 0.0
        lb = b[-dx - 1] if len(b) > dx else 0.0
        return _fibre_angle(2 * la, lb)
    x0 = float(r.lo + r.hi) / 2
    return _fibre_angle(2 * np.polyval(a, x0), np.polyval(b, x0))


def _joint_label(variable: str) -> str:
    """``theta3`` for the half-angle variable ``t3``, for proofs."""
    return f"theta{variable[1:]}" if variable[:1] == "t" and variable[1:].isdigit() else variable


def _arc_distance(theta: float, lo: float, hi: float) -> float:
    """Distance (radians) from an angle to the arc ``[lo, hi]`` of the circle."""
    offset = (theta - lo) % (2.0 * math.pi)
    if offset <= hi - lo:
        return 0.0
    return min(offset - (hi - lo), 2.0 * math.pi - offset)


def _swap(result: CurveCircuits) -> CurveCircuits:
    """A count made with the roles of x and y exchanged, with samples as (x, y)."""
    return CurveCircuits(
        tuple(
            Circuit(
                arcs=c.arcs,
                sample=(c.sample[1], c.sample[0]),
                isolated=c.isolated,
                turns_fully=c.turns_fully,
            )
            for c in result.circuits
        ),
        result.projection,
        result.proof,
        swapped=True,
        sheets=result.sheets,
    )
