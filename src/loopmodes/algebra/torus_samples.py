"""Real points of the elimination route's components, from their half-angle factors.

A component of `loopmodes.algebra.torus` is the closure of the zero set of an irreducible
polynomial f in the half-angle variables ``t_i = tan(theta_i / 2)`` of the kept joints,
or a torus ``theta_i = pi``, or the whole torus of the kept joints; the two eliminated
joints follow from the lift polynomials. So a slice is cheap: the kept joints but one
(``free``, one in which f has positive degree) are held at rational half-angles
(stratified over the circle like `loopmodes.algebra.realpoints`), which leaves a
polynomial in ``t_free`` alone; its real roots (mpmath at 50 digits, w at its real value
over Q(w)) give the real points of the slice. No Gröbner basis is needed, whatever the
size of the component's prime. Each configuration is moved onto the loop with the held
joints fixed and kept only if it closes the loop to the closure tolerance
(`loopmodes.algebra.realpoints.closed_configurations`).
"""

from __future__ import annotations

import mpmath
import numpy as np
import sympy as sp

from loopmodes.algebra.evaluate import numeric_polynomial
from loopmodes.algebra.projection import Projection
from loopmodes.algebra.proved import ProvedComponent
from loopmodes.algebra.realpoints import (
    RealSampling,
    closed_configurations,
    random_fixings,
    variable_name,
)
from loopmodes.algebra.terms import polynomial_terms, substitute
from loopmodes.model.mechanism import Mechanism

_DIGITS = 50
_REAL = mpmath.mpf(10) ** -30  # imaginary part (relative) below which a root is real


def sample_component(
    proved: ProvedComponent,
    projection: Projection,
    mechanism: Mechanism,
    *,
    slices: int,
    minimum: int,
    points: int,
    seed: int = 0,
) -> RealSampling:
    """Real configurations of a component of positive dimension (see the module docstring).

    Parameters
    ----------
    proved : ProvedComponent
        With ``factor`` or ``locked`` set, or the whole torus of the kept joints.
    slices, minimum, points : int
        At most ``slices`` slices; stop after ``points`` points once ``minimum`` slices
        are solved.
    seed : int

    Returns
    -------
    RealSampling
    """
    kept = list(projection.kept)
    kinds = mechanism.kinds
    free = _free_joint(proved, projection)
    held = [j for j in kept if j != free and j not in proved.locked]
    rng = np.random.default_rng(seed)
    order = [rng.permutation(slices) for _ in held]
    lifts = [(v, numeric_polynomial(p, projection.ring)) for v, p in projection.lifts]
    mask = np.zeros(mechanism.n_joints, dtype=bool)
    mask[[j - 1 for j in held]] = True
    mask[[j - 1 for j in proved.locked]] = True
    collected, residuals = [], []
    tried = 0
    with mpmath.workdps(_DIGITS):
        w = _parameter(projection)
        while tried < slices and (tried < minimum or sum(len(c) for c in collected) < points):
            stratum = [(int(o[tried]), slices) for o in order]
            fixed = random_fixings(kinds, held, rng, mechanism.length_scale, stratum)
            tried += 1
            angles = {j: float(np.arctan2(float(fixed[f"s{j}"]), float(fixed[f"c{j}"])))
                      for j in held}  # fmt: skip
            angles.update({j: np.pi for j in proved.locked})
            if free is None:
                candidates = [angles]
            else:
                halves = {f"t{j}": fixed[f"s{j}"] / (1 + fixed[f"c{j}"]) for j in held}
                roots = _real_roots(proved.factor, projection, free, halves, w)
                candidates = [{**angles, free: 2.0 * float(mpmath.atan(r))} for r in roots]
            theta = np.array([_configuration(a, kept, lifts, projection) for a in candidates])
            theta = theta.reshape(len(candidates), mechanism.n_joints)
            kept_points, res = closed_configurations(mechanism, theta, mask)
            collected.append(kept_points)
            residuals.append(res)
    all_points = np.concatenate(collected) if collected else np.zeros((0, mechanism.n_joints))
    all_residuals = np.concatenate(residuals) if residuals else np.zeros(0)
    inputs = tuple(variable_name(kinds, j) for j in sorted(held))
    how = (
        f"{tried} slice(s) with {', '.join(inputs) or 'no joint'} held at random rational "
        f"half-angles (stratified over {slices} arcs, seed {seed})"
        + (
            f" and theta{free} from the real roots of the component's half-angle polynomial"
            if free is not None
            else ""
        )
        + f", the eliminated joints from their lifts: {len(all_points)} real point(s)"
    )
    return RealSampling(all_points, all_residuals, inputs, tried, False, how)


def _free_joint(proved: ProvedComponent, projection: Projection) -> int | None:
    """The kept joint solved for on each slice: one of highest degree in the factor."""
    if proved.factor is None:
        return None
    half = projection.half_angle
    names = list(half.variables) + ([] if half.is_rational else [half.parameter])
    terms = polynomial_terms(proved.factor, names)
    degrees = [max(e[k] for e in terms) for k in range(len(projection.kept))]
    best = int(np.argmax(degrees))
    return projection.kept[best] if degrees[best] > 0 else None


def _parameter(projection: Projection):
    ring = projection.ring
    if ring.is_rational:
        return None
    if ring.parameter_expr is not None:
        return mpmath.mpf(str(sp.N(ring.parameter_expr, _DIGITS + 10)))
    return mpmath.mpf(ring.parameter_value)


def _real_roots(factor: str, projection: Projection, free: int, halves, w) -> list:
    """Real roots in t_free of the factor with the other kept joints' t fixed."""
    half = projection.half_angle
    names = list(half.variables) + ([] if half.is_rational else [half.parameter])
    terms = substitute(polynomial_terms(factor, names), names, halves)
    k = names.index(f"t{free}")
    coefficients: dict[int, object] = {}
    for exponent, value in terms.items():
        term = mpmath.mpf(value.numerator) / value.denominator
        if w is not None:
            term *= w ** exponent[-1]
        coefficients[exponent[k]] = coefficients.get(exponent[k], 0) + term
    degree = max((d for d, c in coefficients.items() if c != 0), default=0)
    if degree == 0:
        return []
    polynomial = [coefficients.get(d, 0) for d in range(degree, -1, -1)]
    try:
        roots = mpmath.polyroots(polynomial, maxsteps=200, extraprec=2 * _DIGITS)
    except mpmath.libmp.NoConvergence:
        return []
    return [r.real for r in (mpmath.mpc(x) for x in roots)
            if abs(r.imag) <= _REAL * max(1, abs(r))]  # fmt: skip


def lifted_configuration(angles: dict, projection: Projection) -> np.ndarray:
    """All joint angles (radians, shape (n,)) from those of the kept joints (a dict
    joint -> angle): the eliminated joints by their lifts."""
    lifts = [(v, numeric_polynomial(p, projection.ring)) for v, p in projection.lifts]
    return _configuration(angles, projection.kept, lifts, projection)


def _configuration(angles: dict, kept, lifts, projection: Projection) -> np.ndarray:
    """All joint angles from the kept ones: the eliminated joints by their lifts."""
    ring = projection.ring
    values = np.zeros(len(ring.variables))
    index = {v: k for k, v in enumerate(ring.variables)}
    for j in kept:
        values[index[f"c{j}"]] = np.cos(angles[j])
        values[index[f"s{j}"]] = np.sin(angles[j])
    lifted = {v: float(p(values)) for v, p in lifts}
    n = len(ring.variables) // 2
    theta = np.zeros(n)
    for j in range(1, n + 1):
        if j in angles:
            theta[j - 1] = angles[j]
        else:
            theta[j - 1] = np.arctan2(lifted[f"s{j}"], lifted[f"c{j}"])
    return theta
