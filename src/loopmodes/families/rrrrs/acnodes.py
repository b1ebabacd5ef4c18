"""Isolated real points of the curve modes of an RRRRS (acnodes).

The structured route samples each curve piece f(u, T) = 0 (u = tan(theta_1/2),
T = tan(theta_2/2)) along its real branches, which never reach a real point of the curve
with no real motion through it. Such a point is a singular point of the real curve, so
it lies over a root of the discriminant of f in T (or of its leading coefficients: the
lines theta_1 = pi and theta_2 = pi), or where the lift to theta_3, theta_4 degenerates
(the sub-chain beyond joint 2 folded, at the angles theta_1 where every QME coefficient
vanishes). `acnodes` lifts every real point of the curve over those finitely many
candidates (roots at `DPS` digits) and keeps the configurations that close the loop and
that the local test (`loopmodes.analysis.local`) finds rigid (where the loop Jacobian has
full rank the configuration set is a smooth curve there, and the test is skipped). The
candidates are complete; the roots and the rigidity test are numerical, so the result is
not called certified.

Over Q the discriminant and the real roots come from python-flint (exact discriminant,
certified root isolation) instead of SymPy and mpmath (0.9 s to 0.1 s on the generic
RRRRS of the presets).
"""

from __future__ import annotations

import mpmath
import numpy as np
import sympy as sp

from loopmodes.analysis.local import local_mobility
from loopmodes.analysis.result import IsolatedConfiguration
from loopmodes.families.rrrrs.lift import DPS, closure, mp_angle
from loopmodes.families.rrrrs.pieces import Piece
from loopmodes.families.rrrrs.sampling import folded_pieces
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import first_order_dof
from loopmodes.kinematics.joint_space import wrap_angle
from loopmodes.tolerance import CLOSURE_TOLERANCE, DUPLICATE_SOLUTION

REAL = mpmath.mpf(10) ** (-DPS // 2)
"""Imaginary parts below this count as real roots of a square-free polynomial (exact
coefficients, roots at `DPS` digits)."""
NEARLY_REAL = 1e-10
"""The same for the roots T over a candidate theta_1, where the point sought is a multiple
root (a candidate that is not real fails the closure test after its lift)."""
SINGULAR = 1e-12
"""Both derivatives below this, relative to f's terms, make a point singular (its roots are
known to about `DPS` / 2 digits)."""
NOTE = (
    "an isolated real point of a 1-DOF component (no real motion through it): a singular "
    "point of its curve, found over the roots of the curve's discriminant"
)
CERTIFICATE = (
    "candidates complete (the roots of the discriminant and leading coefficients of the "
    "curve in tan(theta2/2), the folded angles); the roots (at "
    f"{DPS} digits) and the local rigidity test are numerical"
)


def acnodes(decomposition, curves: list[Piece], start: int) -> tuple[IsolatedConfiguration, ...]:
    """The rigid real configurations on the curve pieces ``curves`` (module docstring).

    Parameters
    ----------
    decomposition : StructuredDecomposition
    curves : list of Piece
        The curve pieces (with real points) of the modes.
    start : int
        Id of the first configuration found.

    Returns
    -------
    tuple of IsolatedConfiguration
        Each with ``dimension`` 1, ``certified`` False.
    """
    mechanism = decomposition.mechanism
    limit = CLOSURE_TOLERANCE * mechanism.length_scale
    folded = [mp_angle(p.theta1) for p in folded_pieces(decomposition)]
    tested: list[np.ndarray] = []  # one candidate can come from several sources
    found: list[tuple[np.ndarray, object, Piece]] = []
    with mpmath.workdps(DPS):
        for piece in curves:
            for theta1, theta2 in _candidates(piece.curve.poly, folded):
                for config in closure(decomposition, piece, theta1, theta2):
                    theta = wrap_angle(np.array([float(x) for x in config], dtype=float))
                    if not loop_residual(mechanism, theta) <= limit:
                        continue
                    if any(
                        np.max(np.abs(wrap_angle(theta - t))) < DUPLICATE_SOLUTION for t in tested
                    ):
                        continue
                    tested.append(theta)
                    if first_order_dof(mechanism, theta) <= piece.dimension:  # smooth: moves
                        continue
                    test = local_mobility(mechanism, theta)
                    if test.local_dof == 0:
                        found.append((theta, test, piece))
    return tuple(
        IsolatedConfiguration(
            id=start + k,
            theta=tuple(float(x) for x in theta),
            residual=float(loop_residual(mechanism, theta)),
            first_order_dof=test.first_order_dof,
            local_dof=0,
            classification=test.classification,
            component=piece.component,
            dimension=1,
            note=NOTE,
            certified=False,
            certificate=CERTIFICATE,
        )
        for k, (theta, test, piece) in enumerate(found)
    )


def _candidates(f, folded: list) -> list[tuple[mpmath.mpf, mpmath.mpf]]:
    """Base points (theta_1, theta_2) of the real points of f(u, T) = 0 (a polynomial of
    SymPy's sparse ring over the coefficient field) over the candidate angles theta_1
    (module docstring), theta = pi included."""
    field = f.ring.domain
    u, t = (sp.Symbol(str(s)) for s in f.ring.symbols)
    expr = f.as_expr()
    in_t = [sp.Poly(c, u, domain=field) for c in sp.Poly(expr, t).all_coeffs()]  # T^d first
    mp_in_t = [[_mp(c) for c in p.all_coeffs()] for p in in_t]
    out = []
    # over the discriminant's roots only the singular points of f (both derivatives zero):
    # a regular point of the plane curve lifts to a regular point of the mode
    for r in _discriminant_roots(f, expr, t, field):
        at = [mpmath.polyval(c, r) for c in mp_in_t]
        out += [(2 * mpmath.atan(r), 2 * mpmath.atan(t0))
                for t0 in _real_roots_mp(at, NEARLY_REAL) if _singular(mp_in_t, r, t0)]  # fmt: skip
    # where the degree in T drops (theta_2 = pi on the curve) and where the lift folds: all
    angles = [2 * mpmath.atan(r) for r in _real_roots(in_t[0])] + list(folded)
    for theta1 in angles:
        at = [mpmath.polyval(c, mpmath.tan(theta1 / 2)) for c in mp_in_t]
        out += [(theta1, 2 * mpmath.atan(r)) for r in _real_roots_mp(at, NEARLY_REAL)]
        if abs(at[0]) < REAL:  # the line theta_2 = pi meets the curve here
            out.append((theta1, mpmath.pi))
    # theta_1 = pi (u = oo): the real roots T of the leading coefficient in u
    lead_u = sp.Poly(sp.Poly(expr, u).LC(), t, domain=field)
    out += [(mpmath.pi, 2 * mpmath.atan(r)) for r in _real_roots(lead_u)]
    out.append((mpmath.pi, mpmath.pi))
    return out


def _discriminant_roots(f, expr, t, field) -> list:
    """Real roots u of the discriminant of f in T, at `DPS` digits (over Q by python-flint:
    exact discriminant, certified isolation; else SymPy and mpmath)."""
    u = sp.Symbol(str(f.ring.symbols[0]))
    if field == sp.QQ:
        import flint

        context = flint.fmpq_mpoly_ctx.get(("u", "T"), "lex")
        poly = context.from_dict({tuple(int(e) for e in monomial): flint.fmpq(int(c.numerator),
                                  int(c.denominator)) for monomial, c in f.terms()})  # fmt: skip
        discriminant = poly.discriminant("T")
        coefficients: dict[int, object] = {}
        for monomial, c in discriminant.to_dict().items():
            coefficients[int(monomial[0])] = c
        degree = max(coefficients, default=0)
        return _real_roots_flint(flint.fmpq_poly([coefficients.get(k, 0) for k in
                                                  range(degree + 1)]))  # fmt: skip
    by_t = sp.Poly(expr, t, domain=field[u])
    return _real_roots(sp.Poly(field[u].to_sympy(by_t.discriminant()), u, domain=field))


def _real_roots_flint(p) -> list:
    """Real roots of a nonzero univariate polynomial over Q (python-flint ``fmpq_poly``),
    isolated by arb (real roots come with an exactly zero imaginary part), at `DPS`
    digits."""
    import flint

    if p.degree() < 1:
        return []
    saved = flint.ctx.dps
    flint.ctx.dps = DPS + 10
    try:
        roots = p.complex_roots()
        return [mpmath.mpf(r.real.mid().str(DPS + 5, radius=False))
                for r, _ in roots if r.imag == 0]  # fmt: skip
    finally:
        flint.ctx.dps = saved


def _singular(coefficients: list, u0, t0) -> bool:
    """Whether f (coefficients: polynomials in u of T^d, ..., T^0, at `DPS` digits) has
    both derivatives zero at (u0, t0), relative to the size of its terms there."""
    d = len(coefficients) - 1
    values = [mpmath.polyval(c, u0) for c in coefficients]
    slopes = [mpmath.polyval([a * (len(c) - 1 - i) for i, a in enumerate(c[:-1])], u0)
              if len(c) > 1 else 0 for c in coefficients]  # fmt: skip
    size = sum(abs(v) * abs(t0) ** (d - k) for k, v in enumerate(values)) or 1
    f_t = sum((d - k) * v * t0 ** (d - k - 1) for k, v in enumerate(values) if k < d)
    f_u = sum(w * t0 ** (d - k) for k, w in enumerate(slopes))
    return abs(f_t) + abs(f_u) < SINGULAR * size


def _mp(value) -> mpmath.mpc:
    """A SymPy number at `DPS` digits."""
    real, imag = sp.N(value, DPS).as_real_imag()
    return mpmath.mpc(mpmath.mpf(str(real)), mpmath.mpf(str(imag)))


def _real_roots(p: sp.Poly) -> list:
    """Real roots of a univariate polynomial with algebraic coefficients, at `DPS` digits
    (of its square-free factors, whose roots are simple; over Q by python-flint)."""
    if p.is_zero or p.degree() < 1:
        return []
    if p.domain == sp.QQ:
        import flint

        coefficients = [flint.fmpq(int(c.numerator), int(c.denominator))
                        for c in reversed(p.rep.to_list())]  # fmt: skip
        return _real_roots_flint(flint.fmpq_poly(coefficients))
    return [r for factor, _ in p.sqf_list()[1]
            for r in _real_roots_mp([_mp(c) for c in factor.all_coeffs()], REAL)]  # fmt: skip


def _real_roots_mp(coefficients: list, imaginary) -> list:
    """Real roots (imaginary part below ``imaginary``) of sum c_k x^(d-k), leading zeros
    dropped, at `DPS` digits."""
    while coefficients and abs(coefficients[0]) < REAL:
        coefficients = coefficients[1:]
    if len(coefficients) < 2:
        return []
    roots = mpmath.polyroots(coefficients, maxsteps=400, extraprec=4 * DPS)
    return [mpmath.re(r) for r in roots if abs(mpmath.im(r)) < imaginary]
