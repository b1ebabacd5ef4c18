"""Top-dimensional components by a witness slice: fast, probabilistic, not certified.

A configuration set V of dimension d meets d random hyperplanes (rational, small integer
coefficients) in finitely many points, deg V of them: a witness set. msolve's rational
parametrisation of that slice has a square-free eliminant whose irreducible factors over
Q (python-flint) group the points by the Q-irreducible component of V they lie on: by
Hilbert's irreducibility theorem a random rational slice of an irreducible variety stays
irreducible, except for a thin set of slices. So the number of factors is the number of
top-dimensional components (over Q; over Q(w) each factor is a component together with
its conjugates, of degree [Q(w):Q] times the component's), and their degrees are the
components' degrees. A slice can only split a component, never merge two, so of several
slices the one with the fewest factors is kept.

Components of lower dimension do not meet a generic slice and are not seen: the outline
says so. A rigid real configuration found otherwise is placed by `on_positive_dimensional`:
an isolated real point of a complex curve, or a point that is isolated over C too.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from loopmodes.algebra.evaluate import numeric_polynomial
from loopmodes.algebra.msolve import independent_set, ring_system, solve_system
from loopmodes.algebra.ring import Ideal, Ring
from loopmodes.algebra.terms import linear_terms, polynomial_terms
from loopmodes.tolerance import DIVISOR_FLOOR

SLICES = 2
"""Witness slices tried (the fewest factors win)."""

_PSEUDO_INVERSE_CUTOFF = 1e-12
"""Singular values below this times the largest are dropped from a probe's Newton step."""


@dataclass(frozen=True)
class WitnessOutline:
    """The top-dimensional components seen by witness slices.

    Attributes
    ----------
    dimension : int
        Dimension of the configuration set (modular leading ideal).
    degrees : tuple of int
        Degree of each top-dimensional component over the ring's field, largest first.
    points : int
        Distinct complex points of the kept slice (the degree of V over Q(w)'s embedding
        count included).
    slices : int
        Slices solved.
    """

    dimension: int
    degrees: tuple[int, ...]
    points: int
    slices: int

    @property
    def count(self) -> int:
        """Number of top-dimensional components."""
        return len(self.degrees)


def witness_outline(ideal: Ideal, *, timeout: float, seed: int = 0) -> WitnessOutline | None:
    """Count and degrees of the top-dimensional components of V(ideal).

    Returns
    -------
    WitnessOutline or None
        None when V is empty or zero-dimensional (nothing to slice).
    """
    ring = ideal.ring
    names = list(ring.variables) + ([] if ring.is_rational else [ring.parameter])
    independent = independent_set(ring_system(ideal.generators, ring), timeout=timeout)
    if not independent:
        return None
    dimension = len(independent)
    field_degree = 1
    if not ring.is_rational:
        field_degree = max(m[0] for m in polynomial_terms(ring.minpoly, [ring.parameter]))
    rng = np.random.default_rng(seed)
    best: tuple[int, ...] | None = None
    points = 0
    solved = 0
    for _ in range(3 * SLICES):
        if solved >= SLICES:
            break
        hyperplanes = [
            linear_terms(
                {v: Fraction(int(rng.integers(-9, 10))) for v in ring.variables},
                Fraction(int(rng.integers(-9, 10)), int(rng.integers(1, 10))),
                names,
            )
            for _ in range(dimension)
        ]
        base = ring_system(ideal.generators, ring)
        system = type(base)(base.variables, base.polynomials + tuple(hyperplanes))
        answer = solve_system(system, timeout=timeout, parametrize=True)
        if not answer.zero_dimensional or answer.parametrization is None:
            continue
        solved += 1
        degrees = tuple(d // field_degree for d in answer.parametrization.factor_degrees())
        if best is None or len(degrees) < len(best):
            best, points = degrees, answer.parametrization.distinct
    if best is None:
        return None
    return WitnessOutline(dimension=dimension, degrees=best, points=points, slices=solved)


PROBES = 24
"""Complex starts of `on_positive_dimensional`."""
PROBE_RADIUS = 1e-3
"""Their distance from the point, in the loop variables."""
_CONVERGED = 1e-13  # relative residual of a converged probe
_NEARBY = (0.02, 5.0)  # distance of a point of a curve through p, in probe radii


def on_positive_dimensional(
    generators,
    ring: Ring,
    points,
    *,
    probes: int = PROBES,
    radius: float = PROBE_RADIUS,
    seed: int = 0,
) -> np.ndarray:
    """Which points of V(generators) lie on a complex component of positive dimension.

    A real configuration can be rigid (no real motion through it) and still lie on a
    complex curve: an isolated real point of a complex component (e.g. the flat planar
    four-bar with lengths 1, 1, 1, 3). Random complex starts at distance ``radius`` from
    the point are pulled onto V by minimum-norm Gauss-Newton in the loop variables: near
    a point that is isolated over C as well they all return to it (at distance << radius),
    while through a complex curve they reach points of the curve at a distance comparable
    to the radius. Numerical evidence (not a proof).

    Parameters
    ----------
    generators : sequence of str
        Exact generators over ``ring`` (Q or Q(w)).
    points : array_like, shape (P, v) or (v,)
        Real points in the ring's variables.
    probes : int
        Complex starts per point.
    radius : float
    seed : int

    Returns
    -------
    numpy.ndarray of bool, shape (P,)
        True where at least a quarter of the converged probes (and 3) end on V near the
        point but not at it.
    """
    evaluate = _stacked([numeric_polynomial(g, ring) for g in generators])
    x0 = np.atleast_2d(np.asarray(points, dtype=float)).astype(complex)  # (P, v)
    count, width = x0.shape
    rng = np.random.default_rng(seed)
    step = rng.normal(size=(count, probes, width)) + 1j * rng.normal(size=(count, probes, width))
    centre = np.repeat(x0, probes, axis=0)  # (P * probes, v)
    x = centre + radius * (step / np.linalg.norm(step, axis=-1, keepdims=True)).reshape(-1, width)
    for _ in range(60):
        values, jacobian = evaluate(x)
        if np.abs(values).max() < _CONVERGED:
            break
        x = x - np.einsum(
            "bvm,bm->bv", np.linalg.pinv(jacobian, rcond=_PSEUDO_INVERSE_CUTOFF), values
        )
    values, _ = evaluate(x)
    converged = (np.abs(values).max(axis=-1) < _CONVERGED).reshape(count, probes)
    ratio = (np.linalg.norm(x - centre, axis=-1) / radius).reshape(count, probes)
    nearby = (converged & (ratio > _NEARBY[0]) & (ratio < _NEARBY[1])).sum(axis=1)
    return (nearby >= 3) & (nearby >= 0.25 * converged.sum(axis=1))


def _stacked(polynomials):
    """Values and Jacobians of polynomials (each scaled by its coefficients' absolute
    sum) at complex points, all terms at once: a function of x, shape (B, v), returning
    values (B, m) and Jacobians (B, m, v)."""
    exponents = np.concatenate([p.exponents for p in polynomials])
    coefficients = np.concatenate(
        [
            p.coefficients / max(float(np.abs(p.coefficients).sum()), DIVISOR_FLOOR)
            for p in polynomials
        ]
    )
    scatter = np.zeros((len(polynomials), len(coefficients)))
    owner = np.concatenate([np.full(len(p.coefficients), k) for k, p in enumerate(polynomials)])
    scatter[owner, np.arange(len(owner))] = 1.0
    top = int(exponents.max()) if exponents.size else 0
    columns = np.arange(exponents.shape[1])

    def evaluate(x):
        powers = x[..., None] ** np.arange(top + 1)  # (B, v, top + 1)
        factors = powers[:, columns, exponents]  # (B, T, v)
        lowered = powers[:, columns, np.maximum(exponents - 1, 0)] * exponents
        ones = np.ones((len(x), len(owner), 1))
        before = np.cumprod(np.concatenate([ones, factors[..., :-1]], axis=-1), axis=-1)
        after = np.cumprod(np.concatenate([ones, factors[..., :0:-1]], axis=-1), axis=-1)
        others = before * after[..., ::-1]
        values = (coefficients * before[..., -1] * factors[..., -1]) @ scatter.T
        jacobian = np.einsum("mt,btv->bmv", scatter, coefficients[:, None] * lowered * others)
        return values, jacobian

    return evaluate
