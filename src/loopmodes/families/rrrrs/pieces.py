"""Pieces of an RRRRS configuration set: exact description and numerical evaluation.

A `Piece` is one irreducible component of {theta : O_4(theta) = S} over the complex
numbers, described through its projection on (theta_1, theta_2) (see
`structured`):

``curve``
    theta_1 and theta_2 move along a curve f(u, T) = 0 (u = tan(theta_1/2),
    T = tan(theta_2/2)); theta_3, theta_4 follow from them.
``fibre``
    theta_1 is fixed, theta_2 moves round its circle; theta_3, theta_4 follow.
``point``
    theta_1, theta_2, theta_4 are fixed and theta_3 is free (the sub-chain beyond joint 2
    is folded onto the axis of joint 3 through S).
``surface``
    theta_1 and theta_4 are fixed, theta_2 and theta_3 are free (2 DOF).
``sweep``
    theta_4 is fixed, theta_1 and theta_3 are free and theta_2 follows theta_1 along a
    curve (2 DOF): S stays on the axis of joint 3 with the sub-chain folded onto it for
    every theta_1.
``torus``
    theta_1 and theta_2 are both free, theta_3 and theta_4 follow (2 DOF): every
    (theta_1, theta_2) closes the loop (the base polynomial vanishes identically).

Where joints 3 and 4 are parallel (sin alpha_3 = 0) or a_3 = 0 the projection is 2 to 1:
cos theta_4 (or sin theta_4) follows from the base point and the other coordinate is a
square root; a `Sheet` says which sign belongs to the piece.

Numerical evaluation runs on NumPy (complex) arrays or on mpmath numbers (`Arith`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mpmath
import numpy as np
import sympy as sp

from loopmodes.families.rrrrs.qme import ChainValues
from loopmodes.families.rrrrs.subchain import (
    folded_theta2,
    frame2_point,
    k_forms,
    subchain_point,
    theta3_from,
)
from loopmodes.tolerance import EXACTLY_REAL

KINDS = ("torus", "surface", "sweep", "fibre", "point", "curve")
"""Piece kinds, in the order modes of equal DOF are listed."""
FOLDED_KINDS = ("point", "surface", "sweep")
"""Kinds along which the sub-chain is folded onto the axis of joint 3 (theta_3 free)."""
LIFTED_KINDS = ("curve", "fibre", "torus")
"""Kinds over whose base points theta_3 and theta_4 follow (`lift_cs`)."""


@dataclass(frozen=True)
class Angle:
    """A fixed joint angle, exactly where possible.

    Attributes
    ----------
    value : complex
        Radians (real part in (-pi, pi] for real angles).
    cos, sin : sympy.Expr or None
        Exact cosine and sine, None if only the numerical value is known.
    text : str
        Readable exact value (``"pi/4"``, ``"atan2(4/5, 3/5)"``) or a decimal.
    mp : tuple of 2 mpmath.mpc
        Cosine and sine to high precision.
    field : tuple of 2 field elements or None
        Cosine and sine in the coefficient field, when they lie in it.
    """

    value: complex
    cos: sp.Expr | None
    sin: sp.Expr | None
    text: str
    mp: tuple = field(repr=False, compare=False, default=())
    field: tuple | None = field(repr=False, compare=False, default=None)

    @property
    def is_real(self) -> bool:
        """True if the angle is real."""
        return abs(complex(self.value).imag) < EXACTLY_REAL

    @property
    def real(self) -> float:
        """The real value, radians."""
        return float(complex(self.value).real)


@dataclass(frozen=True)
class BinaryForm:
    """A univariate polynomial of formal degree d read as a form in (cos, sin)(angle/2).

    Attributes
    ----------
    coefficients : tuple of complex
        a_0..a_d (a_j multiplies t^j).
    mp : tuple of mpmath.mpc
        The same to high precision.
    """

    coefficients: tuple
    mp: tuple = field(repr=False, compare=False)

    def value(self, angle, arith) -> object:
        """``sum a_j sin(angle/2)^j cos(angle/2)^(d-j)``."""
        u0, u1 = arith.cos(angle / 2), arith.sin(angle / 2)
        coeffs = self.mp if arith.high else self.coefficients
        d = len(coeffs) - 1
        total = 0
        for j, a in enumerate(coeffs):
            total = total + a * u1**j * u0 ** (d - j)
        return total


@dataclass(frozen=True)
class Sheet:
    """Which square root a piece takes where the projection on (theta_1, theta_2) is 2:1.

    Attributes
    ----------
    coordinate : {"s4", "c4"}
        The coordinate given by the square root (s4 when sin alpha_3 = 0, c4 when a_3 = 0).
    kind : {"both", "split", "implicit", "zero"}
        ``both``: the two roots belong to one irreducible piece; ``split``: the piece is
        ``coordinate = sign * sqrt(lambda) * G / E`` (forms in `parameter`); ``implicit``:
        the piece is the root for which the polynomial `implicit` in (parameter, coordinate)
        vanishes; ``zero``: the coordinate vanishes identically.
    parameter : {"theta1", "theta2", "theta1,theta2"} or None
        Angle the forms G and E are written in (both angles over a torus piece: G and E
        are then `CurveBase` forms in (theta_1, theta_2)).
    numerator, denominator : BinaryForm, CurveBase or None
    scale : complex
        sign * sqrt(lambda).
    scale_mp : mpmath.mpc
    implicit : numpy.ndarray or None, shape (dx + 1, dy + 1)
        Coefficients a_jk of x^j Y^k (x the parameter's half-angle tangent, read as a form
        of degree dx; Y the coordinate).
    implicit_mp : tuple of tuples of mpmath.mpc
    text : str
        Exact description, e.g. ``"s4 = -(sqrt(2)/2)*(1 - T^2)/(1 + T^2)"``.
    """

    coordinate: str
    kind: str
    parameter: str | None = None
    numerator: BinaryForm | None = None
    denominator: BinaryForm | None = None
    scale: complex = 1.0
    scale_mp: object = field(default=None, repr=False, compare=False)
    implicit: np.ndarray | None = field(default=None, repr=False, compare=False)
    implicit_mp: tuple = field(default=(), repr=False, compare=False)
    text: str = ""

    def implicit_value(self, angle, y, arith):
        """The polynomial `implicit` at (half-angles of the parameter, coordinate y)."""
        u0, u1 = arith.cos(angle / 2), arith.sin(angle / 2)
        coeffs = self.implicit_mp if arith.high else self.implicit
        dx = len(coeffs) - 1
        total = 0
        for j, row in enumerate(coeffs):
            for k, a in enumerate(row):
                if a != 0:
                    total = total + a * u1**j * u0 ** (dx - j) * y**k
        return total


@dataclass(frozen=True)
class CurveBase:
    """A factor f(u, T) of the base polynomial as a form of bidegree (du, dT).

    Attributes
    ----------
    poly : sympy.Poly
        In (u, T) over the coefficient field; ``1`` with bidegree (0, 1) stands for
        theta_2 = pi (T = infinity).
    degree_u, degree_t : int
        Formal degrees.
    coefficients : numpy.ndarray, shape (du + 1, dT + 1)
        Complex coefficients a_jk of u^j T^k.
    mp : list of lists of mpmath.mpc
    text : str
    """

    poly: sp.Poly
    degree_u: int
    degree_t: int
    coefficients: np.ndarray = field(repr=False, compare=False)
    mp: tuple = field(repr=False, compare=False)
    text: str = ""

    def __reduce__(self):
        # SymPy's sparse ring elements do not pickle; their terms and ring do.
        # (nor does an algebraic field once used: its primitive element does)
        ring = self.poly.ring
        names = tuple(str(g) for g in ring.symbols)
        ext = None if ring.domain.is_QQ else ring.domain.ext
        terms = tuple(self.poly.terms())
        return (
            _curve_base,
            (names, ext, terms, self.degree_u, self.degree_t, self.coefficients, self.mp,
             self.text),
        )  # fmt: skip

    def value(self, theta1, theta2, arith):
        """Value of the bihomogeneous form at the half-angles."""
        u0, u1 = arith.cos(theta1 / 2), arith.sin(theta1 / 2)
        t0, t1 = arith.cos(theta2 / 2), arith.sin(theta2 / 2)
        du, dt = self.degree_u, self.degree_t
        coeffs = self.mp if arith.high else self.coefficients
        total = 0
        for j in range(du + 1):
            for k in range(dt + 1):
                a = coeffs[j][k]
                if a != 0:
                    total = total + a * u1**j * u0 ** (du - j) * t1**k * t0 ** (dt - k)
        return total

    def normalized(self, theta1, theta2) -> np.ndarray:
        """|f| at the half-angles over the sum of |coefficients| (scale-free residual)."""
        size = float(np.abs(self.coefficients).sum()) or 1.0
        return np.abs(self.value(np.asarray(theta1), np.asarray(theta2), NUMPY)) / size

    def theta2_polynomial(self, theta1, arith):
        """Coefficients (in T, constant first) of f at a given theta_1, as a form of degree dT.

        Returns the list b_0..b_dT with ``f = sum_k b_k T1^k T0^(dT - k)``.
        """
        u0, u1 = arith.cos(theta1 / 2), arith.sin(theta1 / 2)
        coeffs = self.mp if arith.high else self.coefficients
        out = []
        for k in range(self.degree_t + 1):
            total = 0
            for j in range(self.degree_u + 1):
                a = coeffs[j][k]
                if a != 0:
                    total = total + a * u1**j * u0 ** (self.degree_u - j)
            out.append(total)
        return out

    def theta1_polynomial(self, theta2, arith):
        """Coefficients (in u, constant first) of f at a given theta_2."""
        t0, t1 = arith.cos(theta2 / 2), arith.sin(theta2 / 2)
        coeffs = self.mp if arith.high else self.coefficients
        out = []
        for j in range(self.degree_u + 1):
            total = 0
            for k in range(self.degree_t + 1):
                a = coeffs[j][k]
                if a != 0:
                    total = total + a * t1**k * t0 ** (self.degree_t - k)
            out.append(total)
        return out


def _curve_base(names, ext, terms, du, dt, coefficients, mp, text) -> CurveBase:
    """Rebuild a pickled `CurveBase`."""
    domain = sp.QQ if ext is None else sp.QQ.algebraic_field(ext)
    ring = sp.ring(",".join(names), domain)[0]
    return CurveBase(ring.from_dict(dict(terms)), du, dt, coefficients, mp, text)


@dataclass(frozen=True)
class Piece:
    """One irreducible component of the configuration set (over the complex numbers).

    Attributes
    ----------
    kind : {"curve", "fibre", "point", "surface"}
    dimension : int
        1 or 2 (degrees of freedom).
    component : int
        Index of the component over the coefficient field this piece belongs to
        (conjugate pieces share it).
    curve : CurveBase or None
        The base curve (``curve`` and ``sweep`` pieces).
    theta1, theta2, theta4 : Angle or None
        Fixed angles: theta1 for fibres, points and surfaces; theta2 for points and for
        curves and sweeps on which theta_2 is constant; theta4 for points, surfaces and
        sweeps.
    sheet : Sheet or None
        For 2:1 projections (sin alpha_3 = 0 or a_3 = 0).
    description : str
        One line saying how the piece was found.
    """

    kind: str
    dimension: int
    component: int
    curve: CurveBase | None = None
    theta1: Angle | None = None
    theta2: Angle | None = None
    theta4: Angle | None = None
    sheet: Sheet | None = None
    description: str = ""

    @property
    def theta3_free(self) -> bool:
        """True if theta_3 turns freely along the piece (point, surface, sweep pieces)."""
        return self.kind in FOLDED_KINDS

    def fixed(self) -> dict[int, Angle]:
        """Fixed joints by index (0-based) and their angles."""
        out = {}
        for index, angle in ((0, self.theta1), (1, self.theta2), (3, self.theta4)):
            if angle is not None:
                out[index] = angle
        return out

    @property
    def is_real(self) -> bool:
        """False if a fixed angle is not real (the piece then has no real point)."""
        return all(a.is_real for a in self.fixed().values())


BOTH_ANGLES = "theta1,theta2"
"""`Sheet.parameter` of a sheet over a torus piece."""


# ----- arithmetic backends --------------------------------------------------------------
@dataclass(frozen=True)
class Arith:
    """Functions for one number type: NumPy complex arrays or mpmath numbers."""

    high: bool
    cos: object
    sin: object
    sqrt: object
    atan2: object


NUMPY = Arith(
    high=False,
    cos=np.cos,
    sin=np.sin,
    sqrt=np.lib.scimath.sqrt,
    atan2=lambda y, x: np.angle(x + 1j * y),
)
MPMATH = Arith(
    high=True,
    cos=mpmath.cos,
    sin=mpmath.sin,
    sqrt=mpmath.sqrt,
    atan2=lambda y, x: -1j * mpmath.log((x + 1j * y) / mpmath.sqrt(x * x + y * y)),
)


def mp_values(values: ChainValues) -> ChainValues:
    """`ChainValues` with mpmath numbers at the current mpmath precision."""

    def conv(x):
        return mpmath.mpf(sp.N(x, mpmath.mp.dps + 10)) if not isinstance(x, float) else x

    return ChainValues(
        a=tuple(conv(x) for x in values.a),
        d=tuple(conv(x) for x in values.d),
        p=tuple(conv(x) for x in values.p),
        q=tuple(conv(x) for x in values.q),
        center=tuple(conv(x) for x in values.center),
    )


# ----- the lift from (theta1, theta2) to the whole configuration -------------------------
def lift_cs(values: ChainValues, case: str, sheet: Sheet | None, theta1, theta2, arith):
    """Cosines and sines of theta_3 and theta_4 over base points (theta_1, theta_2).

    Parameters
    ----------
    values : ChainValues
        Floats (for NumPy) or mpmath numbers (for mpmath).
    case : {"quartic", "parallel34", "a3zero"}
    sheet : Sheet or None
        The square root to take for 2:1 projections; with ``kind == "both"`` the
        principal root is returned.
    theta1, theta2 : complex arrays or mpmath numbers

    Returns
    -------
    c3, s3, c4, s4
        theta_3 is 0/0 (NaN) where the sub-chain is folded.
    """
    c1, s1 = arith.cos(theta1), arith.sin(theta1)
    c2, s2 = arith.cos(theta2), arith.sin(theta2)
    k1, k2 = k_forms(values, c1, s1, c2, s2)
    a3, a4, q3 = values.a[2], values.a[3], values.q[2]
    if case == "quartic":
        c4, s4 = k2 / (a3 * a4), k1 / (q3 * a4)
    elif case == "parallel34":
        c4 = k2 / (a3 * a4)
        s4 = sheet_value(sheet, 1 - c4 * c4, theta1, theta2, arith)
    else:
        s4 = k1 / (q3 * a4)
        c4 = sheet_value(sheet, 1 - s4 * s4, theta1, theta2, arith)
    target = frame2_point(values, c1, s1, c2, s2)
    w = subchain_point(values, c4, s4)
    c3, s3 = theta3_from(target, w)
    return c3, s3, c4, s4


def sheet_value(sheet: Sheet | None, square, theta1, theta2, arith):
    """The square-root coordinate of theta_4 on a sheet (principal root for ``both``)."""
    if sheet is None or sheet.kind == "both":
        return arith.sqrt(square)
    if sheet.kind == "zero":
        return 0 * square
    scale = sheet.scale_mp if arith.high else sheet.scale
    if sheet.parameter == BOTH_ANGLES:
        numerator = sheet.numerator.value(theta1, theta2, arith)
        return scale * numerator / sheet.denominator.value(theta1, theta2, arith)
    angle = theta1 if sheet.parameter == "theta1" else theta2
    if sheet.kind == "implicit":
        root = arith.sqrt(square)
        plus = abs(sheet.implicit_value(angle, root, arith))
        minus = abs(sheet.implicit_value(angle, -root, arith))
        if arith.high:
            return root if plus <= minus else -root
        return np.where(plus <= minus, root, -root)
    return scale * sheet.numerator.value(angle, arith) / sheet.denominator.value(angle, arith)


def sheet_residual(values: ChainValues, case: str, sheet: Sheet, theta) -> np.ndarray:
    """|coordinate - value of the sheet| at real configurations theta (shape (..., 4))."""
    theta = np.asarray(theta, dtype=float)
    if sheet.kind == "both":
        return np.zeros(theta.shape[:-1])
    coordinate = np.sin(theta[..., 3]) if sheet.coordinate == "s4" else np.cos(theta[..., 3])
    if sheet.kind == "zero":
        return np.abs(coordinate)
    if sheet.parameter == BOTH_ANGLES:
        with np.errstate(divide="ignore", invalid="ignore"):
            value = sheet_value(sheet, None, theta[..., 0], theta[..., 1], NUMPY)
        out = np.abs(coordinate - value)
        return np.where(np.isfinite(out), out, 0.0)
    angle = theta[..., 0] if sheet.parameter == "theta1" else theta[..., 1]
    if sheet.kind == "implicit":
        size = float(np.abs(sheet.implicit).sum()) or 1.0
        return np.abs(sheet.implicit_value(angle, coordinate, NUMPY)) / size
    with np.errstate(divide="ignore", invalid="ignore"):
        value = sheet.scale * sheet.numerator.value(angle, NUMPY)
        value = value / sheet.denominator.value(angle, NUMPY)
    out = np.abs(coordinate - value)
    return np.where(np.isfinite(out), out, 0.0)


def configuration_cs(piece: Piece, values: ChainValues, case: str, params, arith):
    """Trigonometric coordinates of points of a piece from its parameters.

    Parameters
    ----------
    piece : Piece
    values : ChainValues
    case : str
    params : sequence of arrays
        ``curve``: (theta1, theta2) on the base curve; ``fibre``: (theta2,);
        ``point``: (theta3,); ``surface``: (theta2, theta3); ``sweep``: (theta1, theta3);
        ``torus``: (theta1, theta2).

    Returns
    -------
    list of 8 arrays
        c1, s1, c2, s2, c3, s3, c4, s4.
    """
    if piece.kind in LIFTED_KINDS:
        return _lifted_cs(piece, values, case, params, arith)
    return _folded_cs(piece, values, params, arith)


def _lifted_cs(piece: Piece, values: ChainValues, case: str, params, arith) -> list:
    """`configuration_cs` of a curve, fibre or torus piece: theta_3 and theta_4 from the
    lift over (theta_1, theta_2)."""
    if piece.kind == "fibre":
        theta1, theta2 = piece.theta1.value, params[0]
    else:
        theta1, theta2 = params
    if not arith.high:
        theta1 = np.asarray(theta1, dtype=complex)
        theta2 = np.asarray(theta2, dtype=complex)
        theta1, theta2 = np.broadcast_arrays(theta1, theta2)
    c3, s3, c4, s4 = lift_cs(values, case, piece.sheet, theta1, theta2, arith)
    return [arith.cos(theta1), arith.sin(theta1), arith.cos(theta2), arith.sin(theta2),
            c3, s3, c4, s4]  # fmt: skip


def _folded_cs(piece: Piece, values: ChainValues, params, arith) -> list:
    """`configuration_cs` of a point, surface or sweep piece: theta_3 free (the last
    parameter), the other angles fixed, free (a surface's theta_2) or swept (a sweep's
    theta_1 and theta_2)."""
    theta3 = params[-1]
    fixed = [piece.theta1, piece.theta2, None, piece.theta4]
    theta2 = swept = None
    if piece.kind == "surface":
        theta2 = params[0]
        fixed[1] = None
    elif piece.kind == "sweep":
        fixed[0] = None
        theta3, swept = _swept_cs(piece, values, params[0], theta3, arith)
    out = []
    for k, angle in enumerate(fixed):
        if k == 2:
            out += [arith.cos(theta3), arith.sin(theta3)]
        elif angle is None and swept is not None:
            out += swept[2 * k : 2 * k + 2]
        elif angle is None:
            out += [arith.cos(theta2), arith.sin(theta2)]
        else:
            out += _fixed_cs(angle, theta3, arith)
    return out


def _swept_cs(piece: Piece, values: ChainValues, theta1, theta3, arith):
    """theta_3 (broadcast against theta_1) and (c1, s1, c2, s2) along a sweep: theta_2
    follows theta_1 with S on the folded axis of joint 3."""
    if not arith.high:
        theta1, theta3 = np.broadcast_arrays(np.asarray(theta1, complex), theta3)
    c1, s1 = arith.cos(theta1), arith.sin(theta1)
    if arith.high:
        c4, s4 = piece.theta4.mp
    else:
        c4, s4 = np.cos(piece.theta4.value), np.sin(piece.theta4.value)
    return theta3, [c1, s1, *folded_theta2(values, c1, s1, subchain_point(values, c4, s4)[2])]


def _fixed_cs(angle: Angle, theta3, arith) -> list:
    """Cosine and sine of a fixed angle, at high precision, or as arrays shaped like
    theta_3."""
    if arith.high:
        return list(angle.mp)
    shape = np.shape(theta3)
    return [np.full(shape, np.cos(angle.value), dtype=complex),
            np.full(shape, np.sin(angle.value), dtype=complex)]  # fmt: skip
