"""Real points of a component of a configuration set, by exact slices.

A component of dimension k is cut by fixing k input joints, chosen from a largest set of
loop variables independent modulo its ideal (`loopmodes.algebra.msolve.
independent_set_mod_p`), at seeded random rational values: a revolute joint at a
rational point of the circle, ``c = (1 - t^2) / (1 + t^2)``, ``s = 2 t / (1 + t^2)`` with
t = tan(q / 2) a rational near the tangent of a uniformly drawn angle q; a prismatic joint
at a rational offset (Cauchy-distributed about 0 with the mechanism's length scale, so
every scale is tried). Each slice is zero-dimensional for all but finitely many values;
msolve isolates its real solutions exactly. Every point is moved onto the loop by
`loopmodes.kinematics.projection.project_to_loop` (the inputs held) and kept only if it
closes the loop to ``CLOSURE_TOLERANCE * length_scale``. Slices are drawn until enough
points are found, the number of slices is spent, or the time share is.

A component on which no slice finds a real point is reported *without real points*,
with the search that was made (`RealSampling.search`): this is evidence, not proof,
except for a zero-dimensional component, whose real points msolve lists completely.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from loopmodes.algebra.msolve import (
    MsolveFailed,
    MsolveTimeout,
    RealSolutions,
    independent_set,
    ring_real_solutions,
    ring_system,
)
from loopmodes.algebra.ring import Ring
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.limits import SHORTEST_WAIT, Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, ON_LOOP_MOVE

SLICES = 12
"""Slices tried at most per component."""
POINTS = 8
"""Real points wanted per component."""
WORKERS = min(2, os.cpu_count() or 1)
"""msolve runs at once (slices are independent; each msolve uses one thread)."""
_DENOMINATOR = 64  # largest denominator of a random half-angle tangent
SLICING = {
    1: {"slices": 6, "minimum": 6, "points": 1},
    2: {"slices": 8, "minimum": 8, "points": 1},
    3: {"slices": 16, "minimum": 8, "points": 24},
}
"""Slices per component by dimension, for the analysis (1-DOF modes are then traced,
2-DOF modes traced along fibres, so few slices are needed; stratified so they cover the
circle); dimensions above 3 use the entry of 3."""


@dataclass(frozen=True)
class RealSampling:
    """Real points found on a component, and how they were searched for.

    Attributes
    ----------
    points : numpy.ndarray, shape (N, n)
        Joint variables (radians; length units at prismatic joints), each closing the
        loop to ``CLOSURE_TOLERANCE * length_scale``.
    residuals : numpy.ndarray, shape (N,)
        Loop residuals, length units.
    inputs : tuple of str
        Joint variables fixed in the slices (``"theta2"``, ``"d3"``).
    slices : int
        Slices solved.
    complete : bool
        True when the points are every real point (a zero-dimensional component).
    search : str
        The search, in words, for outputs.
    isolated : bool
        True when the points are isolated real points of a component of positive
        dimension (its real part has dimension 0: found off every generic slice, each
        confirmed rigid by the local test).
    every_circuit : bool
        True when the points include one on every compact real circuit of a 1-dimensional
        component (`loopmodes.analysis.cranks.reach_every_circuit`).
    """

    points: np.ndarray
    residuals: np.ndarray
    inputs: tuple[str, ...]
    slices: int
    complete: bool
    search: str
    isolated: bool = False
    every_circuit: bool = False

    @property
    def count(self) -> int:
        """Number of points."""
        return len(self.points)


def joint_values(kinds, variables, point) -> np.ndarray:
    """Joint variables from values of the loop variables.

    Parameters
    ----------
    kinds : sequence of str
    variables : sequence of str
        Loop variable names (`loopmodes.algebra.polynomials.joint_variables`).
    point : array_like, shape (..., v)

    Returns
    -------
    numpy.ndarray, shape (..., n)
        theta_i = atan2(s_i, c_i) at revolute joints, d_i at prismatic ones.
    """
    point = np.asarray(point, dtype=float)
    index = {name: k for k, name in enumerate(variables)}
    out = []
    for i, kind in enumerate(kinds, start=1):
        if kind == "revolute":
            out.append(np.arctan2(point[..., index[f"s{i}"]], point[..., index[f"c{i}"]]))
        else:
            out.append(point[..., index[f"d{i}"]])
    return np.stack(out, axis=-1)


def joint_of(variable: str) -> int:
    """1-based joint of a loop variable (``"c3"``, ``"s3"``, ``"d3"`` -> 3)."""
    return int(variable[1:])


def variable_name(kinds, joint: int) -> str:
    """Name of a joint variable: ``"theta<i>"`` or ``"d<i>"`` (1-based joint)."""
    return f"theta{joint}" if kinds[joint - 1] == "revolute" else f"d{joint}"


def random_fixings(kinds, joints, rng, length_scale: float, stratum=None) -> dict[str, Fraction]:
    """Rational values of the loop variables of some joints (see the module docstring).

    Parameters
    ----------
    stratum : sequence of (int, int), optional
        Per joint (k, K): draw the angle in the k-th of K equal arcs of the circle
        (stratified slices cover the circle evenly); uniform on the circle if omitted.
    """
    fixed: dict[str, Fraction] = {}
    for position, j in enumerate(joints):
        if kinds[j - 1] == "revolute":
            if stratum is None:
                angle = rng.uniform(-math.pi, math.pi)
            else:
                k, count = stratum[position]
                angle = -math.pi + 2 * math.pi * (k + rng.uniform()) / count
            c, s = circle_point(math.tan(angle / 2), _DENOMINATOR)
            fixed[f"c{j}"], fixed[f"s{j}"] = c, s
        else:
            value = length_scale * math.tan(rng.uniform(-1.4, 1.4))
            fixed[f"d{j}"] = Fraction(value).limit_denominator(_DENOMINATOR)
    return fixed


def circle_point(t: float, denominator: int) -> tuple[Fraction, Fraction]:
    """The rational point ((1 - t^2) / (1 + t^2), 2 t / (1 + t^2)) of the unit circle
    for the rational nearest to t with at most the given denominator."""
    r = Fraction(t).limit_denominator(denominator)
    return (1 - r * r) / (1 + r * r), 2 * r / (1 + r * r)


def sample_real_points(
    generators,
    ring: Ring,
    dimension: int,
    mechanism: Mechanism,
    *,
    deadline: Deadline,
    points: int = POINTS,
    slices: int = SLICES,
    minimum: int = 0,
    seed: int = 0,
) -> RealSampling:
    """Real points of a component (see the module docstring).

    Parameters
    ----------
    generators : sequence of str
        Exact generators of the component over ``ring`` (Q or Q(w)).
    ring : Ring
        In the loop variables of ``mechanism``.
    dimension : int
        The component's dimension (0: every real point is listed).
    mechanism : Mechanism
    deadline : Deadline
        The share of the budget for this component.
    points, slices : int
        Stop after this many points (once ``minimum`` slices are solved) or slices.
    minimum : int
        Slices solved at least (stratified over the inputs, so that e.g. every circuit of
        a curve whose input sweeps more than 2 pi / minimum is hit).
    seed : int

    Returns
    -------
    RealSampling

    Raises
    ------
    MsolveFailed
        If msolve does not confirm the component's dimension (no slices to search on).
    """
    kinds = mechanism.kinds
    generators = tuple(generators)
    if dimension == 0:
        solutions = ring_real_solutions(generators, ring, timeout=_seconds(deadline))
        return every_real_point(solutions, ring, mechanism)
    independent = _independent_variables(generators, ring, dimension, deadline)
    joints = sorted({joint_of(v) for v in independent})
    inputs = tuple(variable_name(kinds, j) for j in joints)
    mask = np.zeros(len(kinds), dtype=bool)
    mask[[j - 1 for j in joints]] = True
    rng = np.random.default_rng(seed)
    # Latin hypercube over the inputs: slice k lies in stratum order[j][k] of input j.
    order = [rng.permutation(slices) for _ in joints]
    collected: list[np.ndarray] = []
    residuals: list[np.ndarray] = []
    tried = degenerate = 0
    timed_out = False
    fixings = [
        random_fixings(kinds, joints, rng, mechanism.length_scale,
                       [(int(o[k]), slices) for o in order])
        for k in range(slices)
    ]  # fmt: skip

    def solve(fixed):
        return ring_real_solutions(generators, ring, fixed=fixed, timeout=_seconds(deadline))

    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        while tried < slices and (tried < minimum or sum(len(c) for c in collected) < points):
            if deadline.expired():
                timed_out = True
                break
            batch = fixings[tried : tried + WORKERS]
            tried += len(batch)
            try:
                answers = list(pool.map(solve, batch))
            except MsolveTimeout:
                timed_out = True
                break
            for solutions in answers:
                if solutions.status == "positive-dimensional":
                    degenerate += 1
                    continue
                found = joint_values(kinds, ring.variables, solutions.points)
                kept, res = closed_configurations(mechanism, found, mask)
                collected.append(kept)
                residuals.append(res)
    all_points = np.concatenate(collected) if collected else np.zeros((0, len(kinds)))
    all_residuals = np.concatenate(residuals) if residuals else np.zeros(0)
    search = (
        f"{tried} slice(s) with {', '.join(inputs)} fixed at random rational values "
        f"(stratified over {slices} arcs, seed {seed}; msolve on each), {len(all_points)} "
        "real point(s) found"
    )
    if degenerate:
        search += f"; {degenerate} slice(s) not zero-dimensional (skipped)"
    if timed_out:
        search += "; stopped by the time limit"
    return RealSampling(all_points, all_residuals, inputs, tried, False, search)


def _independent_variables(
    generators, ring: Ring, dimension: int, deadline: Deadline
) -> tuple[str, ...]:
    """A set of ``dimension`` variables independent modulo the component (msolve): the
    inputs its slices fix.

    Raises
    ------
    MsolveFailed
        If msolve finds the unit ideal or another dimension.
    """
    independent = independent_set(
        ring_system(generators, ring), timeout=_seconds(deadline), expected=dimension
    )
    if independent is None or len(independent) != dimension:
        # the engines disagree (e.g. a modular prime lifted to Q, of dimension 1 by
        # Singular, that msolve finds to be the unit ideal modulo its primes)
        found = "the unit ideal" if independent is None else f"of dimension {len(independent)}"
        raise MsolveFailed(
            f"msolve finds this component {found} (modulo primes), not of dimension "
            f"{dimension}: no slices to search its real points on"
        )
    return independent


def every_real_point(solutions: RealSolutions, ring: Ring, mechanism: Mechanism) -> RealSampling:
    """The `RealSampling` of a zero-dimensional system from msolve's real solutions."""
    found = joint_values(mechanism.kinds, ring.variables, solutions.points)
    kept, residuals = closed_configurations(
        mechanism, found, np.zeros(mechanism.n_joints, dtype=bool)
    )
    search = (
        f"all {len(kept)} real point(s) of a zero-dimensional set (msolve, certified boxes "
        f"of width <= {solutions.width:.1e})"
    )
    return RealSampling(kept, residuals, (), 1, True, search)


def closed_configurations(mechanism: Mechanism, theta: np.ndarray, fixed: np.ndarray):
    """The configurations that close the loop after projection (``fixed`` joints held).

    Returns
    -------
    theta : numpy.ndarray, shape (K, n)
    residuals : numpy.ndarray, shape (K,)
    """
    if not len(theta):
        return np.zeros((0, mechanism.n_joints)), np.zeros(0)
    projected = project_to_loop(mechanism, theta, fixed=fixed)
    keep = projected.closed & (projected.moved < ON_LOOP_MOVE)
    return np.array(projected.theta[keep]), np.array(projected.residual[keep])


def _seconds(deadline: Deadline) -> float:
    left = deadline.remaining()
    return 600.0 if math.isinf(left) else max(left, SHORTEST_WAIT)


def closure_limit_text(mechanism: Mechanism) -> str:
    """The closure tolerance in words, for outputs."""
    return (
        f"loop residual <= {CLOSURE_TOLERANCE:g} x length scale "
        f"({CLOSURE_TOLERANCE * mechanism.length_scale:.2e} length units)"
    )
