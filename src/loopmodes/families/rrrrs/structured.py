"""The structured route: every component of an RRRRS configuration set, without Gröbner bases.

The loop closes when ``Rz(theta_3) w(theta_4) = l(theta_1, theta_2)``
(`subchain`). Hence:

1. The base polynomial B(u, T) (u = tan(theta_1/2), T = tan(theta_2/2)) vanishes at the
   projection of every configuration on (theta_1, theta_2). In general B is the QME
   cleared of denominators, ``(a_3 K1)^2 + (q_3 K2)^2 - (a_3 a_4 q_3)^2`` (proportional to
   `vanishing.exact_qme_polynomials`); when sin alpha_3 = 0 it is K1 (the QME is its
   square), when a_3 = 0 it is K2.
2. B is factored exactly over Q or the number field of the mechanism's values
   (`factoring`). Its
   content (factors in u alone) gives the *fibres*: input angles at which every theta_2
   closes the loop. The other factors are the base *curves*. Degree drops give
   theta_1 = pi and theta_2 = pi; the factors 1 + u^2 and 1 + T^2 come from the
   denominators and are dropped.
3. Over a base point the rest follows: in general theta_4 is unique (sin and cos from K1
   and K2) and theta_3 is the rotation carrying w onto l, so each base factor carries one
   component. When the projection is 2:1 (sin alpha_3 = 0 or a_3 = 0) the missing
   coordinate of theta_4 is a square root; the component splits in two exactly when the
   radicand is a square on the base, which is tested exactly (for bases that are
   rational curves: fibres, theta_2 constant, or of degree 1 in u or T; `sheets`).
4. Components with theta_1 and theta_2 fixed exist only where the sub-chain beyond joint
   2 has infinitely many solutions: w_xy = 0 = l_xy, S on the axis of joint 3. Then
   cos theta_4 = -a_3/a_4, and S = O_2 + h Z_2 gives one condition of degree 1 and one of
   degree 2 in theta_1, solved exactly; theta_2 follows, or is free as well (a 2-DOF
   surface) where O_2 lies at S. Where both conditions vanish identically S stays on the
   folded axis for every theta_1 (a 2-DOF *sweep*: theta_1, theta_3 free). Where
   sin theta_4 lies outside the field the conditions are eliminated exactly over it
   (`folded`).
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
Every piece is checked at random complex points to close the loop (`complex_points`); the
result types are in `decomposition`, the exact setting every step reads in `setting`.
"""

from __future__ import annotations

import dataclasses
import time

import mpmath

from loopmodes.algebra.fields import (
    MAX_FIELD_DEGREE,
    FieldValues,
    NotAlgebraicError,
    field_values,
)
from loopmodes.families.rrrrs.base_text import factored_text, theta2_text
from loopmodes.families.rrrrs.complex_points import verified
from loopmodes.families.rrrrs.decomposition import (
    Component,
    StructuredDecomposition,
    StructuredUnsupported,
    component_order,
    reindex,
)
from loopmodes.families.rrrrs.exact import exact_chain, halfangle, univariate
from loopmodes.families.rrrrs.factoring import content_in_u, irreducible_factors, is_circle
from loopmodes.families.rrrrs.fixed_angles import (
    U_INFINITY,
    angle_from_u,
    factor_roots,
    same_angle,
)
from loopmodes.families.rrrrs.folded import folded_components, in_torus_closure
from loopmodes.families.rrrrs.pieces import CurveBase, Piece, mp_values
from loopmodes.families.rrrrs.qme import chain_values
from loopmodes.families.rrrrs.setting import PRECISION, ExactSetting, exact_setting
from loopmodes.families.rrrrs.sheets import (
    conjugate_quadratic,
    conjugate_sheets,
    implicit_sheets,
    pair_sheets,
    rational_sheets,
    sheet_texts,
    torus_sheets,
)
from loopmodes.limits import Deadline, TimeLimitExceeded, run_limited
from loopmodes.model.mechanism import Mechanism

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
    components, dropped = verified(draft)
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
        setting = exact_setting(chain, case, values_mp, describe=describe)
        base_text, components = _components(setting)
    return StructuredDecomposition(
        mechanism=None,
        case=case,
        field=str(chain.domain),
        base=base_text,
        components=components,
        values=chain_values(mechanism),
        values_mp=values_mp,
        notes=chain.notes,
    )


def _components(setting: ExactSetting) -> tuple[str, tuple[Component, ...]]:
    """The base polynomial B as text, and every component, ordered and numbered."""
    base, k1deg, k2deg = _base_polynomial(setting)
    if base.is_zero:
        return _torus_components(setting)
    fibres, curves = _base_factors(setting, base, k1deg, k2deg)
    surfaces, points, sweeps = folded_components(setting)
    found: list[Component] = []
    for factor, power in fibres:
        found += fibre_components(setting, factor, power, surfaces)
    for factor, power in curves:
        found += curve_components(setting, factor, power)
    ordered = sorted(found + surfaces + sweeps + points, key=component_order)
    text = factored_text(fibres, curves, setting.poly_text)
    return text, tuple(reindex(c, k) for k, c in enumerate(ordered))


def _base_polynomial(setting: ExactSetting):
    """B(u, T) of the case (see the module's step 1), with the degrees of K1 and K2 in
    (theta_1, theta_2) that its half-angle form was cleared with."""
    v = setting.values
    a3, a4, q3 = v.a[2], v.a[3], v.q[2]
    if setting.case == "quartic":
        base_trig = (a3 * setting.k1) ** 2 + (q3 * setting.k2) ** 2 - (a3 * a4 * q3) ** 2
        k1deg, k2deg = 4, 2
    elif setting.case == "parallel34":
        base_trig, k1deg, k2deg = setting.k1, 1, 1
    else:
        base_trig, k1deg, k2deg = setting.k2, 2, 1
    base = halfangle(base_trig, [(0, 1, 0, k1deg), (2, 3, 1, k2deg)], setting.chain.half)
    return base, k1deg, k2deg


def _base_factors(setting: ExactSetting, base, k1deg: int, k2deg: int):
    """The fibres and the curves of B, each a list of (factor, multiplicity).

    Fibres are the factors of B's content in u, and None (theta_1 = pi) where B loses
    degree in u; curves are the factors that involve T, and None (theta_2 = pi) where B
    loses degree in T. The circles 1 + u^2 and 1 + T^2 come from the denominators and are
    dropped.
    """
    content, primitive = content_in_u(setting, base)
    fibres, curves = [], []
    if content.degree() > 0:
        fibres += [(f, k) for f, k in content.factor_list()[1] if not is_circle(f)]
    degree_u = max(m[0] for m in base.monoms())
    degree_t = max(m[1] for m in base.monoms())
    if 2 * k1deg - degree_u > 0:
        fibres.append((None, 2 * k1deg - degree_u))
    if degree_t > 0:
        curves += [
            (f, k)
            for f, k in irreducible_factors(primitive, setting.ring_u)
            if f.degree(1) > 0 and not is_circle(f)
        ]
    if 2 * k2deg - degree_t > 0:
        curves.append((None, 2 * k2deg - degree_t))
    return fibres, curves


def _torus_components(setting: ExactSetting) -> tuple[str, tuple[Component, ...]]:
    """Components when the base polynomial vanishes identically.

    Over every (theta_1, theta_2) theta_4 follows (uniquely, or as the two roots of a
    square root) and theta_3 by rotation: the closure of that graph is one 2-DOF piece
    per sheet. theta_3-free components are added as elsewhere, except folded points
    whose circle lies in the closure of the torus (its theta_3 limits depend on the
    direction of approach, so they fill the circle).
    """
    surfaces, points, sweeps = folded_components(setting)
    groups = [(None,)] if setting.case == "quartic" else torus_sheets(setting)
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
    points = [c for c in points if not any(in_torus_closure(setting, c, t) for t in tori)]
    ordered = sorted(tori + surfaces + sweeps + points, key=component_order)
    text = "0 (every (theta1, theta2) closes the loop)"
    return text, tuple(reindex(c, k) for k, c in enumerate(ordered))


def fibre_components(
    setting: ExactSetting, factor, power: int, surfaces: list[Component]
) -> list[Component]:
    """The components over the roots of a fibre factor of B (None: theta_1 = pi): theta_1
    fixed, theta_2 free; none where the fibre lies on a folded surface."""
    roots = [U_INFINITY] if factor is None else factor_roots(setting.field, factor)
    angles = [angle_from_u(setting.field, r) for r in roots]
    text = "theta1 = pi" if factor is None else f"{setting.poly_text(factor)} = 0"
    on_surface = [any(same_angle(a, s.pieces[0].theta1) for s in surfaces) for a in angles]
    if all(on_surface):
        return []  # the sub-chain stays folded for every theta_2: a surface (found exactly)
    if any(on_surface):
        raise StructuredUnsupported(
            "conjugate input angles of one fibre factor behave differently; "
            "the structured route does not treat this architecture"
        )
    label = f"theta1 = {angles[0].text}" if len(angles) == 1 else text
    if setting.case == "quartic":
        pieces = tuple(
            Piece(kind="fibre", dimension=1, component=-1, theta1=a, description=text)
            for a in angles
        )
        return [Component(-1, 1, "fibre", pieces, (label, "theta2 free"), power)]
    if len(angles) == 1 and angles[0].field is not None:
        c, s = angles[0].field
        ground = setting.ring_x.ground_new
        paired = pair_sheets(
            angles, rational_sheets(setting, "theta2", (ground(c), ground(s), setting.ring_x.one))
        )
    else:
        paired = (
            conjugate_sheets(setting, angles, "theta2") if conjugate_quadratic(angles) else None
        )
        if paired is None:
            paired = pair_sheets(angles, implicit_sheets(setting, factor, "fibre"))
    components = []
    for group in paired:
        pieces = tuple(
            Piece(kind="fibre", dimension=1, component=-1, theta1=a, sheet=sh,
                  description=text)
            for a, sh in group
        )  # fmt: skip
        equations = (label, "theta2 free", *sheet_texts(group, len(angles)))
        components.append(Component(-1, 1, "fibre", pieces, equations, power))
    return components


def curve_components(setting: ExactSetting, factor, power: int) -> list[Component]:
    """The components over a curve factor of B (None: theta_2 = pi): one per sheet group
    (one in the quartic case, where theta_4 is unique over the base)."""
    base, fixed = _curve_base(setting, factor)
    if setting.case == "quartic":
        if fixed is not None:
            pieces = tuple(
                Piece(kind="curve", dimension=1, component=-1, curve=base, theta2=a,
                      description=base.text)
                for a in fixed
            )  # fmt: skip
        else:
            pieces = (Piece(kind="curve", dimension=1, component=-1, curve=base,
                            description=base.text),)  # fmt: skip
        return [Component(-1, 1, "curve", pieces, (base.text,), power)]
    theta2s = [None] if fixed is None else fixed
    components = []
    for group in _curve_sheets(setting, factor, fixed):
        pieces = tuple(
            Piece(kind="curve", dimension=1, component=-1, curve=base, theta2=theta2,
                  sheet=sh, description=base.text)
            for theta2, sh in group
        )  # fmt: skip
        equations = (base.text, *sheet_texts(group, len(theta2s)))
        components.append(Component(-1, 1, "curve", pieces, equations, power))
    return components


def _curve_base(setting: ExactSetting, factor) -> tuple[CurveBase, list | None]:
    """The base curve of a curve factor, and its fixed theta_2 angles where the factor
    is in T alone (theta_2 = pi for None), else None."""
    if factor is None:
        base = setting.curve_base(setting.chain.half.one, 0, 1, "theta2 = pi")
        return base, [angle_from_u(setting.field, U_INFINITY)]
    du, dt = factor.degree(0), factor.degree(1)
    base = setting.curve_base(factor, du, dt, f"{setting.poly_text(factor)} = 0")
    if du != 0:
        return base, None
    roots = factor_roots(setting.field, univariate(factor, setting.ring_u, 1))
    fixed = [angle_from_u(setting.field, r) for r in roots]
    return CurveBase(**{**base.__dict__, "text": theta2_text(fixed, base.text)}), fixed


def _curve_sheets(setting: ExactSetting, factor, fixed: list | None) -> list[list]:
    """The sheet groups of a 2:1 projection over a curve factor, as groups of (theta_2,
    sheet) pairs: over a rational base exactly (a fixed angle in the field, or a factor
    of degree 1 in u or T), over conjugate fixed angles in the extended field, else as
    factors of the lift's projection."""
    theta2s = [None] if fixed is None else fixed
    if fixed is not None and len(fixed) == 1 and fixed[0].field is not None:
        c, s = fixed[0].field
        ground = setting.ring_x.ground_new
        other = (ground(c), ground(s), setting.ring_x.one)
        return pair_sheets(theta2s, rational_sheets(setting, "theta1", other))
    if fixed is not None:
        paired = conjugate_sheets(setting, fixed, "theta1") if conjugate_quadratic(fixed) else None
        if paired is not None:
            return paired
        return pair_sheets(theta2s, implicit_sheets(setting, factor, "curve"))
    if factor.degree(1) == 1 or factor.degree(0) == 1:
        return pair_sheets(theta2s, _linear_base_sheets(setting, factor))
    return pair_sheets(theta2s, implicit_sheets(setting, factor, "curve"))


def _linear_base_sheets(setting: ExactSetting, factor):
    """The sheets over a base curve of degree 1 in T (or in u), parameterised by the other
    angle's half-angle tangent x: T = -f0(x) / f1(x)."""
    x = setting.ring_x.gens[0]
    param = "theta1" if factor.degree(1) == 1 else "theta2"
    solve_for = 1 if param == "theta1" else 0
    f1 = setting.ring_x.zero
    f0 = setting.ring_x.zero
    for monom, coeff in factor.terms():
        term = setting.ring_x.ground_new(coeff) * x ** monom[1 - solve_for]
        if monom[solve_for] == 1:
            f1 += term
        else:
            f0 += term
    # t = -f0 / f1: cos = (f1^2 - f0^2) / (f1^2 + f0^2), sin = -2 f0 f1 / (...)
    return rational_sheets(setting, param, (f1 * f1 - f0 * f0, -2 * f0 * f1, f1 * f1 + f0 * f0))
