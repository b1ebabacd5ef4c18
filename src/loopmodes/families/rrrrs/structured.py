"""The structured route: every component of an RRRRS configuration set, without Gröbner bases.

The loop closes when ``Rz(theta_3) w(theta_4) = l(theta_1, theta_2)``
(`subchain`). Hence:

1. The base polynomial B(u, T) (u = tan(theta_1/2), T = tan(theta_2/2)) vanishes at the
   projection of every configuration on (theta_1, theta_2). In general B is the QME
   cleared of denominators, ``(a_3 K1)^2 + (q_3 K2)^2 - (a_3 a_4 q_3)^2`` (proportional to
   `vanishing.exact_qme_polynomials`); when sin alpha_3 = 0 it is K1 (the QME is its
   square), when a_3 = 0 it is K2.
2. B is factored exactly over Q or the number field of the mechanism's values. Its
   content (factors in u alone) gives the *fibres*: input angles at which every theta_2
   closes the loop. The other factors are the base *curves*. Degree drops give
   theta_1 = pi and theta_2 = pi; the factors 1 + u^2 and 1 + T^2 come from the
   denominators and are dropped.
3. Over a base point the rest follows: in general theta_4 is unique (sin and cos from K1
   and K2) and theta_3 is the rotation carrying w onto l, so each base factor carries one
   component. When the projection is 2:1 (sin alpha_3 = 0 or a_3 = 0) the missing
   coordinate of theta_4 is a square root; the component splits in two exactly when the
   radicand is a square on the base, which is tested exactly (for bases that are
   rational curves: fibres, theta_2 constant, or of degree 1 in u or T).
4. Components with theta_1 and theta_2 fixed exist only where the sub-chain beyond joint
   2 has infinitely many solutions: w_xy = 0 = l_xy, S on the axis of joint 3. Then
   cos theta_4 = -a_3/a_4, and S = O_2 + h Z_2 gives one condition of degree 1 and one of
   degree 2 in theta_1, solved exactly; theta_2 follows, or is free as well (a 2-DOF
   surface) where O_2 lies at S. Where both conditions vanish identically S stays on the
   folded axis for every theta_1 (a 2-DOF *sweep*: theta_1, theta_3 free). Where
   sin theta_4 lies outside the field the conditions are eliminated exactly over it.
5. Where B vanishes identically every (theta_1, theta_2) closes: one 2-DOF *torus*
   piece per sheet of theta_4 over it.
6. Conjugate fixed angles (roots of an irreducible quadratic) of a 2:1 projection: the
   sheets are computed over the field extended by the angle and read in each embedding,
   so elbows that are separate curves are separate pieces.

The pieces are components over the complex numbers; conjugate pieces (roots of one
irreducible factor over the coefficient field) form one component over that field, which
is what a decomposition into minimal primes over the same field (Singular) returns; the
pieces themselves are Singular's absolutely irreducible components (`agreement`).

Values whose number field is too large are replaced by nearby rationals first, and the
exact work runs under a deadline with a rational fall-back (`structured_decomposition`).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import mpmath
import numpy as np
import sympy as sp

from loopmodes.algebra.angles import exact_angle_text
from loopmodes.algebra.fields import (
    MAX_FIELD_DEGREE,
    FieldValues,
    NotAlgebraicError,
    field_values,
)
from loopmodes.analysis.family import RouteDeclined
from loopmodes.errors import AnalysisError
from loopmodes.families.rrrrs.exact import ExactChain, exact_chain, halfangle, univariate, values_in
from loopmodes.families.rrrrs.pieces import (
    BOTH_ANGLES,
    KINDS,
    LIFTED_KINDS,
    MPMATH,
    NUMPY,
    Angle,
    BinaryForm,
    CurveBase,
    Piece,
    Sheet,
    configuration_cs,
    lift_cs,
    mp_values,
)
from loopmodes.families.rrrrs.qme import ChainValues, chain_values, s_in_frame1
from loopmodes.families.rrrrs.subchain import (
    folded_theta2,
    folded_theta2_numerators,
    frame2_point,
    k_forms,
    subchain_point,
    theta3_from,
)
from loopmodes.limits import Deadline, TimeLimitExceeded, run_limited
from loopmodes.model.mechanism import Mechanism

PRECISION = 50
"""Decimal digits of the high-precision values kept with each piece."""

_U_INFINITY = "oo"
_NAMES = {"theta1": ("u", "cos(theta1)", "sin(theta1)"), "theta2": ("T", "cos(theta2)",
          "sin(theta2)")}  # fmt: skip


class StructuredUnsupported(RouteDeclined):
    """The structured route does not cover this architecture (the general core answers)."""


@dataclass(frozen=True)
class Component:
    """One irreducible component over the coefficient field: conjugate pieces together.

    Attributes
    ----------
    index : int
    dimension : int
        Degrees of freedom (complex dimension).
    kind : str
        Kind of its pieces (see `pieces`).
    pieces : tuple of Piece
        Its components over the complex numbers (several when the defining factor has
        several roots).
    equations : tuple of str
        How it is defined, exactly (base factor, fixed angles, sheet).
    multiplicity : int
        Multiplicity of its factor in the base polynomial (0 for theta_3-free pieces).
    """

    index: int
    dimension: int
    kind: str
    pieces: tuple[Piece, ...]
    equations: tuple[str, ...]
    multiplicity: int = 1

    def __str__(self) -> str:
        return f"dim {self.dimension} {self.kind}: " + "; ".join(self.equations)


@dataclass(frozen=True)
class StructuredDecomposition:
    """Result of the structured route.

    Attributes
    ----------
    mechanism : Mechanism
    case : {"quartic", "parallel34", "a3zero"}
    field : str
        The coefficient field, e.g. ``"QQ"`` or ``"QQ<sqrt(2)>"``.
    base : str
        The base polynomial B(u, T) as a product of its factors (without 1 + u^2, 1 + T^2).
    components : tuple of Component
        Sorted by decreasing dimension.
    values : ChainValues
        Float values of the chain.
    values_mp : ChainValues
        The same at `PRECISION` digits.
    elapsed : float
        Seconds.
    notes : tuple of str
        Values replaced by nearby rational ones (see `loopmodes.algebra.fields`), time
        limits met, pieces dropped.
    route : {"exact", "rational approximation"}
        ``exact``: every value as given; else some values were replaced by nearby
        rationals (listed in `notes`) and the pieces are those of that nearby mechanism,
        every real configuration reported being checked against the given one.
    route_fell_back : bool
        True if the exact work did not finish in time and every irrational value was
        replaced.
    """

    mechanism: Mechanism
    case: str
    field: str
    base: str
    components: tuple[Component, ...]
    values: ChainValues = field(repr=False)
    values_mp: ChainValues = field(repr=False)
    elapsed: float = 0.0
    notes: tuple[str, ...] = ()
    route: str = "exact"
    route_fell_back: bool = False

    @property
    def pieces(self) -> tuple[Piece, ...]:
        """Every piece of every component."""
        return tuple(p for c in self.components for p in c.pieces)

    def sample(self, piece: Piece, rng: np.random.Generator, count: int = 8) -> np.ndarray:
        """Random complex points of a piece in trigonometric coordinates.

        Returns
        -------
        numpy.ndarray, shape (count, 8)
            c1, s1, ..., c4, s4 (complex); c_i^2 + s_i^2 = 1.
        """
        return sample_piece(self, piece, rng, count)

    def __repr__(self) -> str:
        dims = ", ".join(f"{c.dimension}" for c in self.components)
        return (
            f"StructuredDecomposition({self.mechanism.name}: {len(self.components)} components "
            f"of dimensions [{dims}] over {self.field}, {self.case}, {self.elapsed:.2f} s)"
        )


# ----- the route ----------------------------------------------------------------------
ROUTES = ("exact", "rational approximation")
EXACT_SHARE = 0.5
"""Share of the time left that the exact route may take before the fall-back starts."""


def structured_decomposition(
    mechanism: Mechanism,
    *,
    deadline: Deadline | None = None,
    max_degree: int = MAX_FIELD_DEGREE,
    describe: bool = True,
) -> StructuredDecomposition:
    """Decompose the configuration set of an RRRRS loop by the structured route.

    The values are used exactly while their number field is small (a-priori degree bound
    at most ``max_degree``, `loopmodes.algebra.fields.field_values`); larger ones and
    transcendental ones are replaced by nearby rationals first. The exact work runs in a
    child process that dies at its share of the deadline; if it does not finish, every
    irrational value is replaced by a rational and the work repeats over Q. Either way
    the notes and `StructuredDecomposition.route` say which values the answer used.

    Parameters
    ----------
    mechanism : Mechanism
        Four revolute joints and a spherical closure.
    deadline : loopmodes.limits.Deadline, optional
        Time budget (default: none).
    describe : bool, optional
        False: polynomials in the texts (base, equations) are printed as they are, not
        factored for reading (that takes most of the time on generic mechanisms; sweeps
        need no text). The components are the same.
    max_degree : int, optional
        Largest degree bound of the field kept exact.

    Returns
    -------
    StructuredDecomposition

    Raises
    ------
    InputError
        If the mechanism is not an RRRRS (see `qme.check_rrrrs`).
    StructuredUnsupported
        If the architecture needs a case this route does not treat (the message says
        which); the Singular engine may still work.
    TimeLimitExceeded
        If even the rational fall-back does not finish by the deadline.
    """
    start = time.perf_counter()
    deadline = Deadline.none() if deadline is None else deadline
    chain_values(mechanism, exact=True)  # validates the RRRRS shape (InputError)
    values = field_values(mechanism, max_degree=max_degree)
    notes: list[str] = []
    try:
        portable = run_limited(
            _decompose, mechanism, values, describe,
            deadline=deadline.share(EXACT_SHARE), stage="structured route (exact)",
        )  # fmt: skip
    except TimeLimitExceeded as exc:
        values = field_values(mechanism, rationalize=True)
        if not values.replaced:
            raise
        notes.append(
            f"the structured route over the mechanism's number field did not finish within "
            f"{exc.seconds:.3g} s; it answered on rational approximations of the irrational "
            "values instead (a special architecture that needs the exact values may look "
            "generic there)"
        )
        portable = run_limited(
            _decompose, mechanism, values, describe, deadline=deadline,
            stage="structured route (rational approximations)",
        )  # fmt: skip
    draft = dataclasses.replace(portable, mechanism=mechanism)
    components, dropped = _verified(draft)
    return dataclasses.replace(
        draft,
        components=components,
        elapsed=time.perf_counter() - start,
        notes=(*notes, *draft.notes, *dropped),
        route="rational approximation" if values.replaced else "exact",
        route_fell_back=bool(notes),
    )


def _decompose(
    mechanism: Mechanism, values: FieldValues, describe: bool = True
) -> StructuredDecomposition:
    """The unverified decomposition with the given values, without the mechanism (so
    that it can travel back from a child process: `loopmodes.limits.run_limited`)."""
    try:
        chain = exact_chain(mechanism, values)
    except NotAlgebraicError as exc:
        raise StructuredUnsupported(str(exc)) from None
    zero = chain.domain.zero
    q3, a3 = chain.values.q[2], chain.values.a[2]
    case = "parallel34" if q3 == zero else "a3zero" if a3 == zero else "quartic"
    with mpmath.workdps(PRECISION):
        values_mp = mp_values(chain.exact)
        builder = _Builder(chain, case, values_mp, describe=describe)
        components = builder.run()
    return StructuredDecomposition(
        mechanism=None,
        case=case,
        field=str(chain.domain),
        base=builder.base_text,
        components=components,
        values=chain_values(mechanism),
        values_mp=values_mp,
        notes=chain.notes,
    )


VERIFY_SAMPLES = 4
"""Random complex points per piece at which each piece is checked to close the loop."""


def _verified(draft: StructuredDecomposition) -> tuple[tuple[Component, ...], tuple[str, ...]]:
    """Keep the pieces whose random complex points close the loop (forward kinematics).

    A base point can satisfy the necessary conditions while its lift is empty over the
    complex numbers: where S seen from frame 2 is at O_2 and the sub-chain would need an
    isotropic vector (w_x^2 + w_y^2 = 0, w != 0) to reach it. Such pieces are dropped.
    So are lifted pieces along which the sub-chain stays folded (w_x = w_y = 0 at every
    point): theta_3 is free there, and a theta_3-free component (a sweep) contains them.
    """
    rng = np.random.default_rng(20181)
    scale = draft.mechanism.length_scale
    limit = 1e-6 * scale
    kept, notes = [], []
    for component in draft.components:
        pieces, folded = [], 0
        for piece in component.pieces:
            cs = draft.sample(piece, rng, VERIFY_SAMPLES)
            with np.errstate(all="ignore"):
                residual = closure_residual(draft.mechanism, cs)
                w = subchain_point(draft.values, cs[:, 6], cs[:, 7])
                arm = np.abs(w[0] * w[0] + w[1] * w[1])
            if piece.kind in LIFTED_KINDS and np.all(arm <= 1e-9 * scale * scale):
                folded += 1
            elif np.all(np.isfinite(residual)) and residual.max() <= limit:
                pieces.append(piece)
        if folded and not pieces:
            notes.append(
                f"left out {component}: the sub-chain stays folded onto the axis of joint 3 "
                "along it, so theta3 is free there and a theta3-free component contains it"
            )
            continue
        if len(pieces) == len(component.pieces):
            kept.append(component)
        elif pieces:
            raise AnalysisError(
                "internal error: conjugate pieces of one component differ in closing the loop"
            )
        else:
            notes.append(
                f"dropped {component}: its base points satisfy the necessary conditions but "
                "no configuration lies over them (checked at random complex points)"
            )
    return tuple(_reindex(c, k) for k, c in enumerate(kept)), tuple(notes)


class _Builder:
    """Working state of one decomposition (not exported)."""

    def __init__(
        self, chain: ExactChain, case: str, values_mp: ChainValues, embedding=None, describe=True
    ):
        self.embedding = embedding
        self.describe = describe
        self.text = _text if describe else _raw_text
        self.chain = chain
        self.K = chain.domain
        self.v = chain.values
        self.case = case
        self.values_mp = values_mp
        self.ring_u = sp.ring("u", self.K)[0]
        self.ring_x = sp.ring("x", self.K)[0]
        c1, s1, c2, s2 = chain.trig.gens
        self.k1, self.k2 = k_forms(values_in(self.v, chain.trig), c1, s1, c2, s2)
        self.components: list[Component] = []
        self.base_text = ""

    # ----- base polynomial ------------------------------------------------------------
    def run(self) -> tuple[Component, ...]:
        v = self.v
        a3, a4, q3 = v.a[2], v.a[3], v.q[2]
        if self.case == "quartic":
            base_trig = (a3 * self.k1) ** 2 + (q3 * self.k2) ** 2 - (a3 * a4 * q3) ** 2
            k1deg, k2deg = 4, 2
        elif self.case == "parallel34":
            base_trig, k1deg, k2deg = self.k1, 1, 1
        else:
            base_trig, k1deg, k2deg = self.k2, 2, 1
        base = halfangle(base_trig, [(0, 1, 0, k1deg), (2, 3, 1, k2deg)], self.chain.half)
        if base.is_zero:
            return self.run_torus()
        content, primitive = self.content(base)
        fibres, curves = [], []
        if content.degree() > 0:
            for factor, power in content.factor_list()[1]:
                if not _is_circle(factor):
                    fibres.append((factor, power))
        degree_u = max(m[0] for m in base.monoms())
        degree_t = max(m[1] for m in base.monoms())
        if 2 * k1deg - degree_u > 0:
            fibres.append((None, 2 * k1deg - degree_u))
        if degree_t > 0:
            for factor, power in _factor(primitive, self.ring_u):
                if factor.degree(1) > 0 and not _is_circle(factor):
                    curves.append((factor, power))
        if 2 * k2deg - degree_t > 0:
            curves.append((None, 2 * k2deg - degree_t))
        self.base_text = _factored_text(fibres, curves, self.text)

        surfaces, points, sweeps = self.folded_components()
        for factor, power in fibres:
            self.add_fibres(factor, power, surfaces)
        for factor, power in curves:
            self.add_curves(factor, power)
        self.components += surfaces + sweeps + points
        ordered = sorted(self.components, key=_component_order)
        return tuple(_reindex(c, k) for k, c in enumerate(ordered))

    # ----- every (theta1, theta2) closes: a torus -----------------------------------------
    def run_torus(self) -> tuple[Component, ...]:
        """Components when the base polynomial vanishes identically.

        Over every (theta_1, theta_2) theta_4 follows (uniquely, or as the two roots of a
        square root) and theta_3 by rotation: the closure of that graph is one 2-DOF piece
        per sheet. theta_3-free components are added as elsewhere, except folded points
        whose circle lies in the closure of the torus (its theta_3 limits depend on the
        direction of approach, so they fill the circle).
        """
        self.base_text = "0 (every (theta1, theta2) closes the loop)"
        surfaces, points, sweeps = self.folded_components()
        if self.case == "quartic":
            groups = [(None,)]
        else:
            groups = self.torus_sheets()
        tori = []
        for sheets in groups:
            pieces = tuple(
                Piece(kind="torus", dimension=2, component=-1, sheet=sh,
                      description="every (theta1, theta2) closes the loop")
                for sh in sheets
            )  # fmt: skip
            texts = [sh.text for sh in sheets if sh is not None and sh.text]
            equations = ("theta1, theta2 free", *texts[: len(sheets) == 1])
            tori.append(Component(-1, 2, "torus", pieces, equations, 1))
        points = [c for c in points if not any(self.in_torus(c, t) for t in tori)]
        self.components += tori + surfaces + sweeps + points
        ordered = sorted(self.components, key=_component_order)
        return tuple(_reindex(c, k) for k, c in enumerate(ordered))

    def _known_theta4(self):
        """The coordinate of theta_4 known rationally over the base (c4, or s4 when joints
        3 and 4 are parallel), as a polynomial in (c1, s1, c2, s2) over the field, its name,
        and its degrees e1, e2 in (c1, s1) and (c2, s2)."""
        v, K = self.v, self.K
        a3, a4, q3 = v.a[2], v.a[3], v.q[2]
        if self.case == "parallel34":
            known, coordinate = self.k2 * (K.one / (a3 * a4)), "s4"
        else:
            known, coordinate = self.k1 * (K.one / (q3 * a4)), "c4"
        e1 = max((m[0] + m[1] for m in known.monoms()), default=0)
        e2 = max((m[2] + m[3] for m in known.monoms()), default=0)
        return known, coordinate, e1, e2

    def torus_sheets(self) -> list[tuple[Sheet, ...]]:
        """Sheets of the 2:1 projection over the whole torus, grouped by component.

        The known coordinate of theta_4 is P / D (D = (1 + u^2)^e1 (1 + T^2)^e2); the other
        is sqrt(D^2 - P^2) / D, which splits into two sheets exactly when D^2 - P^2 is a
        constant lambda times a square G^2 in K[u, T] (two components if sqrt(lambda) is
        in K, else one of two conjugate pieces).
        """
        K = self.K
        known, coordinate, e1, e2 = self._known_theta4()
        half = self.chain.half
        u, t = half.gens
        numerator = halfangle(known, [(0, 1, 0, e1), (2, 3, 1, e2)], half)
        denominator = _pow(half.one + u * u, e1) * _pow(half.one + t * t, e2)
        radicand = denominator * denominator - numerator * numerator
        if radicand.is_zero:
            return [(Sheet(coordinate=coordinate, kind="zero", text=f"{coordinate} = 0"),)]
        lead, factors = radicand.sqf_list()
        if any(k % 2 and (f.degree(0) > 0 or f.degree(1) > 0) for f, k in factors):
            return [(Sheet(coordinate=coordinate, kind="both"),)]
        root = half.one
        for f, k in factors:
            root = root * f ** (k // 2)
        mu = sp.sqrtdenest(sp.sqrt(K.to_sympy(lead)))
        num_form = self.curve_base(root, e1, e2, "")
        den_form = self.curve_base(denominator, e1, e2, "")
        sheets = []
        for sign in (1, -1):
            scale = sign * mu
            text = (f"{coordinate} = {scale}*({_text(root)})/((1 + u^2)^{e1}*(1 + T^2)^{e2})"
                    f" (u = tan(theta1/2), T = tan(theta2/2))")  # fmt: skip
            sheets.append(
                Sheet(coordinate=coordinate, kind="split", parameter=BOTH_ANGLES,
                      numerator=num_form, denominator=den_form,
                      scale=complex(sp.N(scale, 20)),
                      scale_mp=mpmath.mpc(sp.N(scale, PRECISION + 10)), text=text)
            )  # fmt: skip
        if _is_square(lead, self.ring_x):
            return [(sheets[0],), (sheets[1],)]
        return [tuple(sheets)]

    def in_torus(self, point: Component, torus: Component) -> bool:
        """True if the theta_3 circle of a folded point lies in the closure of a torus:
        the limits of theta_3 along random complex directions of approach differ."""
        rng = np.random.default_rng(7)
        with mpmath.workdps(PRECISION):
            eps = mpmath.mpf(10) ** (-PRECISION // 3)
            for p in point.pieces:
                t1, t2 = (mpmath.mpc(complex(a.value)) for a in (p.theta1, p.theta2))
                z4 = mpmath.exp(1j * mpmath.mpc(complex(p.theta4.value)))
                for piece in torus.pieces:
                    limits = []
                    for d1, d2 in rng.normal(size=(3, 2)) + 1j * rng.normal(size=(3, 2)):
                        a, b = t1 + eps * mpmath.mpc(d1), t2 + eps * mpmath.mpc(d2)
                        for sign in (1, -1) if piece.sheet is not None else (1,):
                            c3, s3, c4, s4 = lift_cs(self.values_mp, self.case, piece.sheet,
                                                     a, b, MPMATH)  # fmt: skip
                            if sign < 0:
                                if piece.sheet.coordinate == "s4":
                                    s4 = -s4
                                else:
                                    c4 = -c4
                                w = subchain_point(self.values_mp, c4, s4)
                                target = frame2_point(self.values_mp, mpmath.cos(a),
                                                      mpmath.sin(a), mpmath.cos(b),
                                                      mpmath.sin(b))  # fmt: skip
                                c3, s3 = theta3_from(target, w)
                            if abs(c4 + 1j * s4 - z4) < 1e-6:
                                limits.append(complex(c3 + 1j * s3))
                    if len(limits) >= 2 and max(abs(x - limits[0]) for x in limits) > 1e-6:
                        return True
        return False

    def content(self, base):
        """Content in u (gcd of the coefficients of the powers of T) and primitive part."""
        columns: dict[int, object] = {}
        u = self.ring_u.gens[0]
        for (j, k), c in base.terms():
            columns[k] = columns.get(k, self.ring_u.zero) + c * u**j
        gcd = None
        for poly in columns.values():
            gcd = poly if gcd is None else gcd.gcd(poly)
        gcd = gcd.monic()
        lifted = self.chain.half.zero
        uu = self.chain.half.gens[0]
        for (j,), c in gcd.terms():
            lifted += c * uu**j
        quotient, remainder = base.div(lifted)
        if not remainder.is_zero:
            raise AnalysisError("internal error: content does not divide the base polynomial")
        return gcd, quotient

    # ----- fibres ------------------------------------------------------------------------
    def add_fibres(self, factor, power: int, surfaces: list[Component]) -> None:
        roots = [_U_INFINITY] if factor is None else self.roots(factor)
        angles = [self.angle_from_u(r) for r in roots]
        text = "theta1 = pi" if factor is None else f"{self.text(factor)} = 0"
        on_surface = [any(_same_angle(a, s.pieces[0].theta1) for s in surfaces) for a in angles]
        if all(on_surface):
            return  # the sub-chain stays folded for every theta_2: a surface (found exactly)
        if any(on_surface):
            raise StructuredUnsupported(
                "conjugate input angles of one fibre factor behave differently; "
                "the structured route does not treat this architecture"
            )
        label = f"theta1 = {angles[0].text}" if len(angles) == 1 else text
        if self.case == "quartic":
            pieces = tuple(
                Piece(kind="fibre", dimension=1, component=-1, theta1=a, description=text)
                for a in angles
            )
            self.components.append(Component(-1, 1, "fibre", pieces, (label, "theta2 free"), power))
            return
        if len(angles) == 1 and angles[0].field is not None:
            c, s = angles[0].field
            ground = self.ring_x.ground_new
            paired = _pair(angles, self.sheets("theta2", (ground(c), ground(s), self.ring_x.one)))
        else:
            paired = self.conjugate_sheets(angles, "theta2") if _quadratic(angles) else None
            if paired is None:
                paired = _pair(angles, self.implicit_sheets(factor, "fibre"))
        for group in paired:
            pieces = tuple(
                Piece(kind="fibre", dimension=1, component=-1, theta1=a, sheet=sh,
                      description=text)
                for a, sh in group
            )  # fmt: skip
            equations = (label, "theta2 free", *_sheet_texts(group, len(angles)))
            self.components.append(Component(-1, 1, "fibre", pieces, equations, power))

    # ----- curves ------------------------------------------------------------------------
    def add_curves(self, factor, power: int) -> None:
        half = self.chain.half
        if factor is None:
            base = self.curve_base(half.one, 0, 1, "theta2 = pi")
            fixed = [self.angle_from_u(_U_INFINITY)]
        else:
            du, dt = factor.degree(0), factor.degree(1)
            base = self.curve_base(factor, du, dt, f"{self.text(factor)} = 0")
            fixed = None
            if du == 0:
                fixed = [
                    self.angle_from_u(r) for r in self.roots(univariate(factor, self.ring_u, 1))
                ]
                base = CurveBase(**{**base.__dict__, "text": _theta2_text(fixed, base.text)})
        if self.case == "quartic":
            if fixed is not None:
                pieces = tuple(
                    Piece(kind="curve", dimension=1, component=-1, curve=base, theta2=a,
                          description=base.text)
                    for a in fixed
                )  # fmt: skip
            else:
                pieces = (Piece(kind="curve", dimension=1, component=-1, curve=base,
                                description=base.text),)  # fmt: skip
            self.components.append(Component(-1, 1, "curve", pieces, (base.text,), power))
            return
        # 2:1 projection: the radicand on the base curve, which must be rational.
        x = self.ring_x.gens[0]
        theta2s = [None]
        paired = None
        if fixed is not None and len(fixed) == 1 and fixed[0].field is not None:
            c, s = fixed[0].field
            ground = self.ring_x.ground_new
            groups = self.sheets("theta1", (ground(c), ground(s), self.ring_x.one))
            theta2s = fixed
        elif fixed is not None:
            paired = self.conjugate_sheets(fixed, "theta1") if _quadratic(fixed) else None
            if paired is None:
                groups = self.implicit_sheets(factor, "curve")
            theta2s = fixed
        elif factor.degree(1) == 1 or factor.degree(0) == 1:
            param = "theta1" if factor.degree(1) == 1 else "theta2"
            solve_for = 1 if param == "theta1" else 0
            f1 = self.ring_x.zero
            f0 = self.ring_x.zero
            for monom, coeff in factor.terms():
                term = self.ring_x.ground_new(coeff) * x ** monom[1 - solve_for]
                if monom[solve_for] == 1:
                    f1 += term
                else:
                    f0 += term
            # t = -f0 / f1: cos = (f1^2 - f0^2) / (f1^2 + f0^2), sin = -2 f0 f1 / (...)
            groups = self.sheets(param, (f1 * f1 - f0 * f0, -2 * f0 * f1, f1 * f1 + f0 * f0))
        else:
            groups = self.implicit_sheets(factor, "curve")
        if paired is None:
            paired = _pair(theta2s, groups)
        for group in paired:
            pieces = tuple(
                Piece(kind="curve", dimension=1, component=-1, curve=base, theta2=theta2,
                      sheet=sh, description=base.text)
                for theta2, sh in group
            )  # fmt: skip
            equations = (base.text, *_sheet_texts(group, len(theta2s)))
            self.components.append(Component(-1, 1, "curve", pieces, equations, power))

    def curve_base(self, poly, du: int, dt: int, text: str) -> CurveBase:
        coeffs = np.zeros((du + 1, dt + 1), dtype=complex)
        mp = [[mpmath.mpc(0) for _ in range(dt + 1)] for _ in range(du + 1)]
        for (j, k), c in poly.terms():
            value = self.K.to_sympy(c)
            coeffs[j, k] = complex(sp.N(value, 20))
            mp[j][k] = mpmath.mpc(sp.N(value, PRECISION + 10))
        coeffs.setflags(write=False)
        return CurveBase(poly=poly, degree_u=du, degree_t=dt, coefficients=coeffs,
                         mp=tuple(tuple(r) for r in mp), text=text)  # fmt: skip

    # ----- 2:1 projections ---------------------------------------------------------------
    def sheets(self, parameter: str, other: tuple) -> list[tuple[Sheet, ...]]:
        """Sheets over a rational base, grouped: one group per component over the field.

        ``parameter`` is the angle that moves along the base (its half-angle tangent is x);
        ``other`` = (P, Q, D) gives the other angle's cosine P/D and sine Q/D as
        polynomials in x.
        """
        v = self.v
        a3, a4, q3 = v.a[2], v.a[3], v.q[2]
        if self.case == "parallel34":
            known, coordinate = self.k2 * (self.K.one / (a3 * a4)), "s4"
        else:
            known, coordinate = self.k1 * (self.K.one / (q3 * a4)), "c4"
        numerator, denominator = self.on_base(known, parameter, other)
        radicand = denominator * denominator - numerator * numerator
        if radicand.is_zero:
            return [(Sheet(coordinate=coordinate, kind="zero", text=f"{coordinate} = 0"),)]
        lead, factors = radicand.sqf_list()
        if any(k % 2 and f.degree() > 0 for f, k in factors):
            return [(Sheet(coordinate=coordinate, kind="both"),)]
        root = self.ring_x.one
        for f, k in factors:
            root = root * f ** (k // 2)
        sqrt_lead = _square_root(lead, self.ring_x)
        if self.embedding is None:
            mu = (sp.sqrtdenest(sp.sqrt(self.K.to_sympy(lead))) if sqrt_lead is None
                  else self.K.to_sympy(sqrt_lead))  # fmt: skip
            mu_mp = mpmath.mpc(sp.N(mu, PRECISION + 10))
        else:  # a conjugate embedding: the same element, evaluated there
            mu = None
            with mpmath.workdps(PRECISION):
                mu_mp = (mpmath.sqrt(self.number(lead)) if sqrt_lead is None
                         else self.number(sqrt_lead))  # fmt: skip
        degree = max(root.degree(), denominator.degree(), 0)
        numerator_form = self.form(root, degree)
        denominator_form = self.form(denominator, degree)
        sheets = []
        for sign in (1, -1):
            if mu is None:
                text = f"{coordinate} = {complex(sign * mu_mp):.12g} * G/E (conjugate piece)"
            else:
                text = self.sheet_text(coordinate, sign * mu, root, denominator, parameter, other)
            sheets.append(
                Sheet(
                    coordinate=coordinate,
                    kind="split",
                    parameter=parameter,
                    numerator=numerator_form,
                    denominator=denominator_form,
                    scale=complex(sign * mu_mp),
                    scale_mp=sign * mu_mp,
                    text=text,
                )
            )
        if sqrt_lead is not None:
            return [(sheets[0],), (sheets[1],)]
        return [tuple(sheets)]

    def implicit_sheets(self, factor, kind: str) -> list[tuple[Sheet, ...]]:
        """Sheets over any base, as factors of the projection of the lift.

        The lift over the base {F = 0} is {F = 0, Q^2 Y^2 = Q^2 - P^2}, where
        Y is the square-root coordinate of theta_4 and P / Q the known one. Eliminating the
        dependent base variable (T on a curve, u on a fibre) by a resultant gives its
        image in (parameter, Y); the image of each component of the lift is one
        irreducible factor involving Y, so the factors over the field are the sheets.
        """
        K = self.K
        known, coordinate, e1, e2 = self._known_theta4()
        p_ut = halfangle(known, [(0, 1, 0, e1), (2, 3, 1, e2)], self.chain.half)
        eliminate = "T" if kind == "curve" else "u"
        keep = "u" if kind == "curve" else "T"
        ring, z, x, y = sp.ring(f"{eliminate},{keep},Y", K)
        u, t = (x, z) if kind == "curve" else (z, x)

        def lift(poly):
            out = ring.zero
            for (j, k), c in poly.terms():
                out += ring.ground_new(c) * u**j * t**k
            return out

        p = lift(p_ut)
        q = _pow(1 + u * u, e1) * _pow(1 + t * t, e2)
        phi = q * q * y * y - (q * q - p * p)
        base = lift(factor) if kind == "curve" else _univariate_into(factor, ring, z)
        image = base.resultant(phi)
        factors = [f for f, _ in image.factor_list()[1] if f.degree(f.ring.gens[1]) > 0]
        parameter = "theta1" if kind == "curve" else "theta2"
        if not factors:
            return [(Sheet(coordinate=coordinate, kind="zero", text=f"{coordinate} = 0"),)]
        if len(factors) == 1:
            return [(Sheet(coordinate=coordinate, kind="both"),)]
        out = []
        name = "u" if kind == "curve" else "T"
        for f in factors:
            dx, dy = f.degree(f.ring.gens[0]), f.degree(f.ring.gens[1])
            coeffs = np.zeros((dx + 1, dy + 1), dtype=complex)
            mp = [[mpmath.mpc(0)] * (dy + 1) for _ in range(dx + 1)]
            for (j, k), c in f.terms():
                value = K.to_sympy(c)
                coeffs[j, k] = complex(sp.N(value, 20))
                mp[j][k] = mpmath.mpc(sp.N(value, PRECISION + 10))
            coeffs.setflags(write=False)
            expr = f.as_expr()
            text = (
                f"{coordinate} with {str(expr).replace('**', '^').replace('Y', coordinate)} "
                f"= 0 ({name} = tan({parameter}/2))"
            )
            out.append(
                (
                    Sheet(
                        coordinate=coordinate,
                        kind="implicit",
                        parameter=parameter,
                        implicit=coeffs,
                        implicit_mp=tuple(tuple(r) for r in mp),
                        text=text,
                    ),
                )
            )
        return out

    def on_base(self, known, parameter: str, other: tuple):
        """A polynomial in (c1, s1, c2, s2) on a rational base, as numerator / denominator
        polynomials in x (the parameter's half-angle tangent)."""
        p_other, q_other, d_other = other
        i_param = (0, 1) if parameter == "theta1" else (2, 3)
        i_other = (2, 3) if parameter == "theta1" else (0, 1)
        e_param = max((m[i_param[0]] + m[i_param[1]] for m in known.monoms()), default=0)
        e_other = max((m[i_other[0]] + m[i_other[1]] for m in known.monoms()), default=0)
        x = self.ring_x.gens[0]
        one = self.ring_x.one
        cos_x, sin_x, den_x = one - x * x, 2 * x, one + x * x
        total = self.ring_x.zero
        for m, coeff in known.terms():
            i, j = m[i_other[0]], m[i_other[1]]
            a, b = m[i_param[0]], m[i_param[1]]
            total += (
                self.ring_x.ground_new(coeff)
                * _pow(p_other, i)
                * _pow(q_other, j)
                * _pow(d_other, e_other - i - j)
                * _pow(cos_x, a)
                * _pow(sin_x, b)
                * _pow(den_x, e_param - a - b)
            )
        return total, _pow(d_other, e_other) * _pow(den_x, e_param)

    def form(self, poly, degree: int) -> BinaryForm:
        with mpmath.workdps(PRECISION):
            coeffs = [mpmath.mpc(0)] * (degree + 1)
            for (j,), c in poly.terms():
                coeffs[j] = self.number(c)
            return BinaryForm(coefficients=tuple(complex(c) for c in coeffs), mp=tuple(coeffs))

    def number(self, element) -> mpmath.mpc:
        """A field element as a number at `PRECISION` digits, in the builder's embedding
        (default: the field's real one; else the value `embedding` of the primitive
        element)."""
        if self.embedding is None:
            return mpmath.mpc(sp.N(self.K.to_sympy(element), PRECISION + 10))
        with mpmath.workdps(PRECISION):
            return _at(element, self.embedding)

    # ----- conjugate base points outside the field ----------------------------------------
    def conjugate_sheets(self, angles: list[Angle], parameter: str):
        """Sheets over the conjugate fixed angles of an irreducible quadratic factor.

        The sheets over one fixed angle r are computed exactly over L = K(cos r, sin r)
        (`sheets`, with the other angle moving); those over the conjugate angle are the
        same elements of L read in the embedding of L that maps r to it. Group j of each
        embedding forms one component over K (the Galois conjugation maps one onto the
        other). Returns a list of groups of (angle, sheet) pairs, or None if L is too
        large (the caller falls back to `implicit_sheets`).
        """
        first = angles[0]
        gens = [] if self.K.is_QQ else [self.K.ext.as_expr()]
        gens += [first.cos, first.sin]
        field = sp.QQ.algebraic_field(*gens)
        if len(field.mod.to_list()) - 1 > 2 * MAX_FIELD_DEGREE:
            return None
        values = _convert_values(self.v, self.K, field)
        chain = ExactChain(exact=self.chain.exact, domain=field, values=values,
                           trig=sp.ring("c1,s1,c2,s2", field)[0],
                           half=sp.ring("u,T", field)[0])  # fmt: skip
        c, s = field.from_sympy(first.cos), field.from_sympy(first.sin)
        embeddings = _embeddings(field, self.K, self.values_mp, angles, first)
        out: list[list] = []
        for angle, embedding in zip(angles, embeddings, strict=True):
            builder = _Builder(
                chain, self.case, self.values_mp, embedding=embedding, describe=self.describe
            )
            ground = builder.ring_x.ground_new
            groups = builder.sheets(parameter, (ground(c), ground(s), builder.ring_x.one))
            for j, sheets in enumerate(groups):
                if len(out) <= j:
                    out.append([])
                out[j] += [(angle, sh) for sh in sheets]
        return out

    def sheet_text(self, coordinate, scale, root, denominator, parameter, other) -> str:
        name, cos_name, sin_name = _NAMES[parameter]
        x = sp.Symbol("x")
        num = _expr(root, x)
        den = _expr(denominator, x)
        if other[2] == self.ring_x.one:
            # constant base: the ratio is a trigonometric polynomial in the parameter
            c, s = sp.Symbol(cos_name), sp.Symbol(sin_name)
            e = denominator.degree() // 2
            value = sp.factor_terms(sp.expand(scale * _from_halfangle(sp.Poly(num, x), e, c, s)))
            return f"{coordinate} = {value}".replace("**", "^")
        t = sp.Symbol(name)
        value = sp.factor_terms(scale * num.subs(x, t) / den.subs(x, t))
        return f"{coordinate} = {value}".replace("**", "^")

    # ----- folded sub-chain: theta_3 free ---------------------------------------------
    def folded_components(self) -> tuple[list[Component], list[Component], list[Component]]:
        """Surfaces, point components and sweeps (theta_3 free).

        The sub-chain folds onto the axis of joint 3 (w_x = w_y = 0) at cos theta_4 =
        -a_3 / a_4 with p_3 a_4 sin theta_4 = q_3 d_4; S must then lie on that axis at the
        height h = w_z: E1 = m_z - d_2 - p_2 h = 0 and E2 = |m_xy|^2 - a_2^2 - q_2^2 h^2 = 0
        (m = S relative to O_1 in frame 1), trigonometric polynomials in theta_1. Their
        common roots give points (theta_2 follows) or surfaces (theta_2 free too, where S
        is at O_2); where both vanish identically S stays on the axis for every theta_1: a
        sweep.
        """
        K, v = self.K, self.v
        a3, a4, d4, p3, q3 = v.a[2], v.a[3], v.d[3], v.p[2], v.q[2]
        c4 = -a3 / a4
        if p3 != K.zero:
            s4 = q3 * d4 / (p3 * a4)
            if c4 * c4 + s4 * s4 != K.one:
                return [], [], []
            candidates = [s4]
        else:
            if d4 != K.zero:
                return [], [], []
            rest = K.one - c4 * c4
            if rest == K.zero:
                candidates = [K.zero]
            else:
                root = _square_root(rest, self.ring_x)
                if root is None:
                    return self.folded_outside_field(c4, rest)
                candidates = [root, -root]
        surfaces: list[Component] = []
        points: list[Component] = []
        sweeps: list[Component] = []
        for s4 in candidates:
            theta4 = self.angle_from_field(c4, s4)
            h = v.d[2] + q3 * a4 * s4 + p3 * d4
            polys = self.fold_conditions(h)
            if not polys:
                sweeps.append(self.sweep(theta4, h))
                continue
            for text, roots in self.common_roots(polys):
                entries = [(self.angle_from_u(root), theta4, h, None) for root in roots]
                self.add_folded(text, entries, surfaces, points)
        points = [p for p in points if not _inside_surface(p, surfaces)]
        return surfaces, points, sweeps

    def fold_conditions(self, h) -> list[tuple[object, int]]:
        """E1, E2 (see `folded_components`) at a height h in the field, as polynomials in
        u with their formal degrees; the identically zero ones are left out."""
        K, v = self.K, self.v
        ring = sp.ring("c1,s1", K)[0]
        c1, s1 = ring.gens
        mx, my, mz = s_in_frame1(values_in(v, ring), c1, s1)
        one = ring.one
        a2, d2, p2, q2 = v.a[1], v.d[1], v.p[1], v.q[1]
        e1 = mz - one * (d2 + p2 * h)
        e2 = mx * mx + my * my - one * (a2 * a2 + q2 * q2 * h * h)
        return self.in_u([(e1, 1), (e2, 2)])

    def in_u(self, trig: list) -> list[tuple[object, int]]:
        """Trigonometric polynomials in theta_1 (with their degrees k) as polynomials in u
        of formal degree 2 k; zero ones dropped."""
        out = []
        for expr, k in trig:
            if not expr.is_zero:
                out.append((univariate(halfangle(expr, [(0, 1, 0, k)], self.chain.half),
                                       self.ring_u, 0), 2 * k))  # fmt: skip
        return out

    def common_roots(self, polys: list[tuple[object, int]]) -> list[tuple[str, list]]:
        """Common roots of polynomials in u, grouped by irreducible factor of their gcd
        (with theta_1 = pi where every one loses degree): (text, roots) pairs."""
        common = polys[0][0]
        for pol, _ in polys[1:]:
            common = common.gcd(pol)
        groups = []
        if common.degree() > 0:
            for factor, _ in common.factor_list()[1]:
                if not _is_circle(factor):  # 1 + u^2: from the denominators
                    groups.append((f"{self.text(factor)} = 0", self.roots(factor)))
        if all(pol.degree() < deg for pol, deg in polys):
            groups.append(("theta1 = pi", [_U_INFINITY]))
        return groups

    def add_folded(self, text: str, entries: list, surfaces: list, points: list) -> None:
        """Point and surface components of one group of conjugate folded base points.

        ``entries``: (theta1, theta4, h in the field or None, h as mpmath number or None).
        """
        found: dict[str, list[Piece]] = {"point": [], "surface": []}
        for theta1, theta4, h, h_mp in entries:
            piece = self.folded_piece(theta1, theta4, h, text, h_mp)
            if piece is not None:
                found[piece.kind].append(piece)
        for kind, pieces in found.items():
            if not pieces:
                continue
            first = pieces[0]
            if len(pieces) == 1:
                eq = [f"theta1 = {first.theta1.text}"]
                if kind == "point":
                    eq.append(f"theta2 = {first.theta2.text}")
            else:
                eq = [text]
            fourth = {p.theta4.text for p in pieces}
            eq += [f"theta4 = {fourth.pop()}" if len(fourth) == 1 else
                   f"cos(theta4) = {first.theta4.cos}", "theta3 free"]  # fmt: skip
            if kind == "surface":
                eq.insert(-1, "theta2 free")
            target = surfaces if kind == "surface" else points
            target.append(
                Component(-1, 2 if kind == "surface" else 1, kind, tuple(pieces), tuple(eq), 0)
            )

    def sweep(self, theta4: Angle, h) -> Component:
        """The 2-DOF component where S stays on the folded axis of joint 3 for every
        theta_1: theta_4 fixed, theta_2 = g(theta_1) (`subchain.folded_theta2`), theta_1
        and theta_3 free. Its base curve is T (N + N cos theta_2) - N sin theta_2 = 0 with
        N = a_2^2 + q_2^2 h^2."""
        K, v = self.K, self.v
        a2, q2 = v.a[1], v.q[1]
        norm = a2 * a2 + q2 * q2 * h * h
        if norm == K.zero:
            raise StructuredUnsupported(
                "S stays at O_2 with the sub-chain folded for every theta1 and theta2 (a "
                "3-DOF component); the structured route does not treat this architecture"
            )
        ring = sp.ring("c1,s1", K)[0]
        c1, s1 = ring.gens
        ground = ring.ground_new
        c2n, s2n, _ = folded_theta2_numerators(values_in(v, ring), c1, s1, ground(h))
        half = self.chain.half
        t = half.gens[1]
        in_u = [halfangle(x, [(0, 1, 0, 1)], half) for x in (ground(norm) + c2n, s2n)]
        poly = in_u[0] * t - in_u[1]
        theta2 = None
        if all(m == (0, 0) for x in (c2n, s2n) for m in x.monoms()):
            c2 = dict(c2n.terms()).get((0, 0), K.zero) / norm
            s2 = dict(s2n.terms()).get((0, 0), K.zero) / norm
            theta2 = self.angle_from_field(c2, s2)
            text = f"theta2 = {theta2.text}"
        else:
            _, primitive = self.content(poly)
            text = f"{_text(primitive)} = 0"
        base = self.curve_base(poly, 2, 1, text)
        piece = Piece(kind="sweep", dimension=2, component=-1, curve=base, theta2=theta2,
                      theta4=theta4, description="S on the folded axis of joint 3 for every "
                      "theta1")  # fmt: skip
        equations = (f"theta4 = {theta4.text}", text, "theta1 free", "theta3 free")
        return Component(-1, 2, "sweep", (piece,), equations, 0)

    def folded_outside_field(self, c4, rest) -> tuple[list, list, list]:
        """Folded components when sin theta_4 = +-sqrt(rest) lies outside the field.

        With s the square root, h = h0 + h1 s, so E1 = A1 + B1 s and E2 = A2 + B2 s
        (s^2 = rest), B1, B2 constants. Their common zeros satisfy A1^2 - rest B1^2 =
        A2^2 - rest B2^2 = A1 B2 - A2 B1 = 0, polynomials over the field; at each common
        root the signs of s for which E1 = E2 = 0 are kept (checked at high precision).
        The conjugates of one factor form one component.
        """
        K, v = self.K, self.v
        a2, d2, p2, q2 = v.a[1], v.d[1], v.p[1], v.q[1]
        h0 = v.d[2] + v.p[2] * v.d[3]
        h1 = v.q[2] * v.a[3]
        ring = sp.ring("c1,s1", K)[0]
        c1, s1 = ring.gens
        one = ring.one
        mx, my, mz = s_in_frame1(values_in(v, ring), c1, s1)
        a1_ = mz - one * (d2 + p2 * h0)
        b1_ = -(p2 * h1)
        a2_ = mx * mx + my * my - one * (a2 * a2 + q2 * q2 * (h0 * h0 + h1 * h1 * rest))
        b2_ = -(2 * q2 * q2 * h0 * h1)
        polys = self.in_u([(a1_ * a1_ - one * (rest * b1_ * b1_), 2),
                           (a2_ * a2_ - one * (rest * b2_ * b2_), 4),
                           (a1_ * b2_ - a2_ * b1_, 2)])  # fmt: skip
        if not polys:
            raise StructuredUnsupported(
                "S stays on the folded axis of joint 3 for every theta1 with sin(theta4) "
                "outside the coefficient field; the structured route does not treat this case"
            )
        surfaces: list[Component] = []
        points: list[Component] = []
        root_rest = sp.sqrtdenest(sp.sqrt(K.to_sympy(rest)))
        cos4 = K.to_sympy(c4)
        with mpmath.workdps(PRECISION):
            vm = self.values_mp
            s_mp = mpmath.sqrt(mpmath.mpf(sp.N(K.to_sympy(rest), PRECISION + 10)))
            scale = 1 + sum(abs(x) for x in (*vm.a, *vm.d, *vm.center))
            for text, roots in self.common_roots(polys):
                entries = []
                for root in roots:
                    theta1 = self.angle_from_u(root)
                    for sign in (1, -1):
                        h_mp = vm.d[2] + vm.p[2] * vm.d[3] + vm.q[2] * vm.a[3] * sign * s_mp
                        defect = self._folded_defect(vm, theta1, h_mp)
                        if defect > mpmath.mpf(10) ** (-PRECISION // 2) * scale**2:
                            continue
                        cm = mpmath.mpf(sp.N(cos4, PRECISION + 10))
                        theta4 = _numeric_angle(mpmath.mpc(cm), mpmath.mpc(sign * s_mp),
                                                exact=(cos4, sign * root_rest))  # fmt: skip
                        entries.append((theta1, theta4, None, h_mp))
                self.add_folded(text, entries, surfaces, points)
        points = [p for p in points if not _inside_surface(p, surfaces)]
        return surfaces, points, []

    @staticmethod
    def _folded_defect(vm: ChainValues, theta1: Angle, h):
        """|E1| + |E2| at a (possibly complex) input angle, high precision."""
        mx, my, mz = s_in_frame1(vm, *theta1.mp)
        e1 = mz - vm.d[1] - vm.p[1] * h
        e2 = mx * mx + my * my - vm.a[1] ** 2 - vm.q[1] ** 2 * h * h
        return abs(e1) + abs(e2)

    def folded_piece(self, theta1: Angle, theta4: Angle, h, text: str, h_mp=None) -> Piece | None:
        """The theta_3-free piece over a folded base point: a point (theta_2 follows) or a
        surface (S at O_2: theta_2 free), or None where the lift is empty."""
        K, v = self.K, self.v
        a2, q2 = v.a[1], v.q[1]
        if theta1.field is not None and h is not None:
            mx, my, _ = s_in_frame1(v, *theta1.field)
            if mx * mx + my * my == K.zero:
                if a2 == K.zero and q2 * h == K.zero:
                    return Piece(kind="surface", dimension=2, component=-1, theta1=theta1,
                                 theta4=theta4, description=text)  # fmt: skip
                return None
            norm = a2 * a2 + q2 * q2 * h * h
            c2 = (mx * a2 - my * q2 * h) / norm
            s2 = (my * a2 + mx * q2 * h) / norm
            theta2 = self.angle_from_field(c2, s2)
        else:
            with mpmath.workdps(PRECISION):
                vm = self.values_mp
                hm = h_mp if h is None else mpmath.mpf(sp.N(self.K.to_sympy(h), PRECISION + 10))
                mx, my, _ = s_in_frame1(vm, *theta1.mp)
                tiny = mpmath.mpf(10) ** (-PRECISION // 2)
                if abs(mx * mx + my * my) < tiny:
                    # S on the axis of joint 2 at an input angle outside the field: a
                    # surface if S is at O_2 (a_2 = 0, q_2 h = 0), else nothing lies over it
                    if a2 == K.zero and abs(vm.q[1] * hm) < tiny:
                        return Piece(kind="surface", dimension=2, component=-1,
                                     theta1=theta1, theta4=theta4, description=text)  # fmt: skip
                    return None
                c2, s2 = folded_theta2(vm, *theta1.mp, hm)
                theta2 = _numeric_angle(c2, s2)
        return Piece(kind="point", dimension=1, component=-1, theta1=theta1, theta2=theta2,
                     theta4=theta4, description=text)  # fmt: skip

    # ----- roots and angles -----------------------------------------------------------
    def roots(self, factor) -> list:
        """Roots of an irreducible univariate factor: field elements if linear, SymPy
        numbers if quadratic, else complex numbers."""
        coeffs = [self.K.zero] * (factor.degree() + 1)
        for (j,), c in factor.terms():
            coeffs[j] = c
        if factor.degree() == 1:
            return [("field", -coeffs[0] / coeffs[1])]
        sym = [self.K.to_sympy(c) for c in coeffs]
        if factor.degree() == 2:
            a, b, c = sym[2], sym[1], sym[0]
            disc = sp.sqrtdenest(sp.sqrt(_tidy(b * b - 4 * a * c)))
            return [("exact", _tidy((-b + sign * disc) / (2 * a))) for sign in (1, -1)]
        with mpmath.workdps(PRECISION):
            numeric = mpmath.polyroots(
                [mpmath.mpc(sp.N(c, PRECISION + 10)) for c in reversed(sym)],
                maxsteps=200,
                extraprec=200,
            )
        return [("numeric", mpmath.mpc(r)) for r in numeric]

    def angle_from_u(self, root) -> Angle:
        """The angle 2 atan(u) of a root of a factor (``"oo"``: pi)."""
        K = self.K
        if isinstance(root, str):
            return self.angle_from_field(-K.one, K.zero)
        kind, value = root
        if kind == "field":
            d = K.one + value * value
            return self.angle_from_field((K.one - value * value) / d, 2 * value / d)
        if kind == "exact":
            c = _tidy((1 - value**2) / (1 + value**2))
            s = _tidy(2 * value / (1 + value**2))
            with mpmath.workdps(PRECISION):
                cm, sm = mpmath.mpc(sp.N(c, PRECISION + 10)), mpmath.mpc(sp.N(s, PRECISION + 10))
                return _numeric_angle(cm, sm, exact=(c, s))
        with mpmath.workdps(PRECISION):
            u = value
            return _numeric_angle((1 - u * u) / (1 + u * u), 2 * u / (1 + u * u))

    def angle_from_field(self, c, s) -> Angle:
        K = self.K
        cs, ss = K.to_sympy(c), K.to_sympy(s)
        with mpmath.workdps(PRECISION):
            cm, sm = mpmath.mpc(sp.N(cs, PRECISION + 10)), mpmath.mpc(sp.N(ss, PRECISION + 10))
            angle = _numeric_angle(cm, sm, exact=(cs, ss))
        return Angle(value=angle.value, cos=cs, sin=ss, text=angle.text, mp=angle.mp,
                     field=(c, s))  # fmt: skip


# ----- helpers ------------------------------------------------------------------------
def _pair(angles: list, groups: list) -> list[list]:
    """Sheet groups over the field as groups of (fixed angle, sheet) pairs: every sheet of
    a group over every conjugate angle."""
    return [[(a, sh) for a in angles for sh in sheets] for sheets in groups]


def _quadratic(angles: list) -> bool:
    """Two conjugate fixed angles known exactly (roots of an irreducible quadratic)."""
    return len(angles) == 2 and all(a.cos is not None and a.field is None for a in angles)


def _sheet_texts(group: list, angles: int) -> list[str]:
    """The sheet of a component as text, when it has one sheet per fixed angle."""
    sheet = group[0][1]
    if len(group) != angles or sheet is None or not sheet.text:
        return []
    return [sheet.text]


def _convert_values(values: ChainValues, source, target) -> ChainValues:
    """Chain values of one field as elements of a larger one."""

    def conv(items):
        return tuple(target.from_sympy(source.to_sympy(x)) for x in items)

    return ChainValues(a=conv(values.a), d=conv(values.d), p=conv(values.p), q=conv(values.q),
                       center=conv(values.center))  # fmt: skip


def _embeddings(field, base, values_mp: ChainValues, angles: list[Angle], first: Angle) -> list:
    """For each angle, the value of the primitive element of ``field`` in the embedding
    that keeps the base field real as given and maps (cos, sin) of ``first`` to those
    of the angle (high precision)."""
    with mpmath.workdps(PRECISION):
        coeffs = [mpmath.mpf(sp.Rational(c).p) / sp.Rational(c).q for c in field.mod.to_list()]
        roots = mpmath.polyroots(coeffs, maxsteps=400, extraprec=400)
        checks = []  # (element of field, its value in base's embedding or None for angle)
        if not base.is_QQ:
            w = base.ext.as_expr()
            checks.append((field.from_sympy(w), mpmath.mpc(sp.N(w, PRECISION + 10))))
        c_el, s_el = field.from_sympy(first.cos), field.from_sympy(first.sin)
        out = []
        for angle in angles:
            wanted = [*checks, (c_el, angle.mp[0]), (s_el, angle.mp[1])]
            best, error = None, None
            for root in roots:
                e = max(abs(_at(el, root) - value) for el, value in wanted)
                if error is None or e < error:
                    best, error = root, e
            if error > mpmath.mpf(10) ** (-PRECISION // 3):
                raise AnalysisError("internal error: no embedding maps the fixed angle")
            out.append(best)
        return out


def _at(element, root):
    """An element of an algebraic field at a value of its primitive element."""
    total = mpmath.mpc(0)
    for c in element.to_list():  # highest power first
        total = total * root + mpmath.mpf(sp.Rational(c).p) / sp.Rational(c).q
    return total


def _tidy(value: sp.Expr) -> sp.Expr:
    """An exact algebraic number with rational denominators, expanded. (Not nsimplify:
    with large integers under a square root it can return a different number, even 0.)"""
    numerator, denominator = sp.fraction(sp.together(value))
    return sp.expand(sp.radsimp(sp.expand(numerator) / sp.expand(denominator)))


def _numeric_angle(cm, sm, exact=None) -> Angle:
    value = complex(-1j * mpmath.log(cm + 1j * sm))
    if abs(value.imag) < 1e-12:
        real = value.real
        if real <= -np.pi + 1e-15:
            real = float(np.pi)
        value = complex(real)
        text = exact_angle_text(cm.real, sm.real, real, exact)
    else:
        text = f"{value.real:.12g}{value.imag:+.12g}j"
    return Angle(value=value, cos=exact[0] if exact else None,
                 sin=exact[1] if exact else None, text=text, mp=(cm, sm))  # fmt: skip


def _factor(primitive, ring_u) -> list:
    """Irreducible factors of the primitive part of B(u, T), with multiplicities.

    Generic mechanisms give an irreducible primitive part, and factoring a bivariate
    polynomial over a number field is slow; irreducibility is first tested cheaply. A
    factorization f = g h specializes to f(u0, T) = g(u0, T) h(u0, T), and reduces modulo
    a prime ideal (p, w - r) of the field to one over GF(p), with the T-degrees kept when
    the leading coefficient survives; so if f(u0, T) reduced mod (p, w - r) is
    irreducible of full degree, f is irreducible (f has no factor in u alone: that is the
    content, removed before). Only otherwise is f factored as a bivariate polynomial.
    """
    degree = primitive.degree(1)
    domain = primitive.ring.domain
    t_ring, t = sp.ring("T", domain)
    for u0 in (sp.Rational(3, 7), sp.Rational(-5, 11)):
        value = domain.convert(u0)
        coeffs = [domain.zero] * (degree + 1)
        for (j, k), c in primitive.terms():
            coeffs[k] += c * value**j
        special = t_ring.zero
        for k, c in enumerate(coeffs):
            special += t_ring.ground_new(c) * _pow(t, k)
        if not special.is_squarefree:
            break  # a repeated factor (e.g. the folded mode): factor properly
        if _irreducible_modulo_primes(coeffs, domain):
            return [(primitive, 1)]
    return primitive.factor_list()[1]


def _irreducible_modulo_primes(coeffs: list, domain, tries: int = 12) -> bool:
    """True if the polynomial sum coeffs[k] T^k over the field is shown irreducible by
    its reduction modulo some prime ideal (p, w - r) (irreducible of the same degree)."""
    if domain.is_QQ or domain.is_ZZ:
        modulus, reps = [1, 0], [[domain.to_sympy(c)] for c in coeffs]  # w unused
    else:
        modulus = [sp.Rational(x) for x in domain.mod.to_list()]
        reps = [[sp.Rational(x) for x in c.to_list()] for c in coeffs]
    count = 0
    for p in sp.primerange(1009, 20000):
        root = _root_mod(modulus, p) if len(modulus) > 2 else 0
        if root is None:
            continue
        reduced = [_reduce(rep, root, p) for rep in reps]
        if any(r is None for r in reduced) or reduced[-1] % p == 0:
            continue
        poly = sp.Poly(list(reversed(reduced)), sp.Symbol("T"), modulus=p)
        if poly.degree() == len(coeffs) - 1 and poly.is_irreducible:
            return True
        count += 1
        if count >= tries:
            return False
    return False


def _root_mod(modulus: list, p: int) -> int | None:
    """A root mod p of the minimal polynomial (coefficients, highest first), if any."""
    if any(sp.Rational(c).q % p == 0 for c in modulus):
        return None
    ints = [int(sp.Rational(c).p * pow(sp.Rational(c).q, -1, p)) % p for c in modulus]
    poly = sp.Poly(ints, sp.Symbol("w"), modulus=p)
    for factor, _ in poly.factor_list()[1]:
        if factor.degree() == 1:
            a, b = (int(x) % p for x in factor.all_coeffs())
            return (-b * pow(a, -1, p)) % p
    return None


def _reduce(rep: list, root: int, p: int) -> int | None:
    """A field element (coefficients in w, highest first) at w = root, mod p."""
    total = 0
    for c in rep:
        c = sp.Rational(c)
        if c.q % p == 0:
            return None
        total = (total * root + int(c.p) * pow(int(c.q), -1, p)) % p
    return total


def _univariate_into(poly, ring, gen):
    """A univariate ring element as a polynomial in ``gen`` of another ring."""
    out = ring.zero
    for (j,), c in poly.terms():
        out += ring.ground_new(c) * _pow(gen, j)
    return out


def _pow(p, k: int):
    """p**k in a polynomial ring, with 0**0 = 1."""
    return p.ring.one if k == 0 else p**k


def _is_circle(factor) -> bool:
    """True for 1 + u^2 or 1 + T^2 (from the denominators; no point of the torus)."""
    degrees = [factor.degree(i) for i in range(factor.ring.ngens)]
    if sum(1 for d in degrees if d) != 1 or max(degrees) != 2:
        return False
    i = degrees.index(2)
    g = factor.ring.gens[i]
    return factor.monic() == g * g + factor.ring.one


def _square_root(value, ring_x):
    """A square root of a field element in the field, or None."""
    x = ring_x.gens[0]
    for f, _ in (x * x - value).factor_list()[1]:
        if f.degree() == 1:
            return -f.monic().coeff(1) if f.monic().coeff(1) else ring_x.domain.zero
    return None


def _is_square(value, ring_x) -> bool:
    return _square_root(value, ring_x) is not None and bool(
        sp.sympify(ring_x.domain.to_sympy(value)).is_nonnegative
    )


def _same_angle(a: Angle, b: Angle) -> bool:
    return abs(np.exp(1j * complex(a.value)) - np.exp(1j * complex(b.value))) < 1e-9


def _inside_surface(points: Component, surfaces: list[Component]) -> bool:
    for surface in surfaces:
        for s in surface.pieces:
            for p in points.pieces:
                if _same_angle(p.theta1, s.theta1) and _same_angle(p.theta4, s.theta4):
                    return True
    return False


def _component_order(c: Component):
    first = c.pieces[0]
    theta1 = first.theta1.real if first.theta1 is not None else 9.0
    return (-c.dimension, KINDS.index(c.kind), theta1, c.equations)


def _reindex(component: Component, index: int) -> Component:
    pieces = tuple(
        Piece(kind=p.kind, dimension=p.dimension, component=index, curve=p.curve,
              theta1=p.theta1, theta2=p.theta2, theta4=p.theta4, sheet=p.sheet,
              description=p.description)
        for p in component.pieces
    )  # fmt: skip
    return Component(index, component.dimension, component.kind, pieces, component.equations,
                     component.multiplicity)  # fmt: skip


def _expr(poly, symbol) -> sp.Expr:
    """A univariate ring element as a SymPy expression in ``symbol``."""
    return sum(
        (poly.ring.domain.to_sympy(c) * symbol**j for (j,), c in poly.terms()), sp.Integer(0)
    )


def _from_halfangle(poly: sp.Poly, e: int, c: sp.Symbol, s: sp.Symbol) -> sp.Expr:
    """P(x) / (1 + x^2)^e as a polynomial in cos and sin (x = tan(angle / 2))."""
    total = sp.Integer(0)
    for (j,), coeff in poly.as_dict(native=False).items() if poly.gens else []:
        m = j // 2
        if j % 2 == 0:
            term = (1 - c) ** m * (1 + c) ** (e - m)
        else:
            term = s * (1 - c) ** m * (1 + c) ** (e - m - 1)
        total += coeff * term / 2**e
    return sp.expand(total)


def _text(poly) -> str:
    return str(sp.factor_terms(poly.as_expr())).replace("**", "^")


def _theta2_text(angles: list[Angle], fallback: str) -> str:
    if len(angles) == 1:
        return f"theta2 = {angles[0].text}"
    return fallback


def _raw_text(poly) -> str:
    return str(poly).replace("**", "^")


def _factored_text(fibres, curves, show=_text) -> str:
    parts = []
    for factor, power in fibres + curves:
        if factor is None:
            continue
        text = f"({show(factor)})"
        parts.append(text if power == 1 else f"{text}^{power}")
    return " * ".join(parts) or "1"


# ----- sampling -----------------------------------------------------------------------
def sample_piece(
    decomposition: StructuredDecomposition, piece: Piece, rng: np.random.Generator, count: int
) -> np.ndarray:
    """Random complex points of a piece, trigonometric coordinates, shape (count, 8)."""
    with np.errstate(divide="ignore", invalid="ignore"):  # a folded point gives NaN
        return _sample_piece(decomposition, piece, rng, count)


def _sample_piece(decomposition, piece: Piece, rng, count: int) -> np.ndarray:
    values, case = decomposition.values, decomposition.case
    # imaginary parts of moderate size keep |cos|, |sin| (and rounding errors) small
    z = rng.normal(size=(count, 2)) + 0.5j * rng.normal(size=(count, 2))
    if piece.kind == "curve":
        rows = []
        for t1 in z[:, 0]:
            if piece.theta2 is not None:
                t2 = piece.theta2.value
            elif piece.curve.degree_t == 0:
                raise AnalysisError("internal error: curve without theta2")
            else:
                t2 = _some_root(piece.curve.theta2_polynomial(t1, NUMPY), rng)
            rows.append(
                [complex(x) for x in configuration_cs(piece, values, case, (t1, t2), NUMPY)]
            )
        return np.array(rows)
    if piece.kind in ("fibre", "point"):
        cs = configuration_cs(piece, values, case, (z[:, 1],), NUMPY)
    else:
        cs = configuration_cs(piece, values, case, (z[:, 0], z[:, 1]), NUMPY)
    return np.stack([np.broadcast_to(np.asarray(x, dtype=complex), (count,)) for x in cs], axis=-1)


def _some_root(coeffs, rng) -> complex:
    """theta_2 of a random root of the form sum b_k T1^k T0^(d-k) (T = oo: pi)."""
    coeffs = np.asarray(coeffs, dtype=complex)
    nonzero = np.flatnonzero(np.abs(coeffs) > 1e-300)
    top = int(nonzero.max()) if len(nonzero) else 0
    if top == 0:
        return complex(np.pi)
    roots = np.roots(coeffs[: top + 1][::-1])
    return complex(2 * np.arctan(roots[rng.integers(len(roots))]))


def closure_residual(mechanism: Mechanism, cs: np.ndarray) -> np.ndarray:
    """|O_4 - S| at points in trigonometric coordinates (complex allowed), shape (...).

    Computed from the D-H table directly (complex conjugate modulus), independently of the
    structured formulas.
    """
    dh = mechanism.dh
    c = [cs[..., 2 * i] for i in range(4)]
    s = [cs[..., 2 * i + 1] for i in range(4)]
    x = y = z = 0
    for i in range(3, -1, -1):
        p, q = dh.cos_alpha[i], dh.sin_alpha[i]
        y, z = p * y - q * z, q * y + p * z + dh.d[i]
        x = x + dh.a[i]
        x, y = c[i] * x - s[i] * y, s[i] * x + c[i] * y
    dx, dy, dz = x - dh.center[0], y - dh.center[1], z - dh.center[2]
    return np.sqrt(np.abs(dx) ** 2 + np.abs(dy) ** 2 + np.abs(dz) ** 2)
