"""Solve the RRRRS loop for given theta_1: every real configuration, verified.

Candidates (`candidates`): theta_2 from every real or nearly real root of the QME (the
root T = infinity, i.e. theta_2 = pi, included: the half-angle variable is rotated when
the leading coefficient is small), theta_4 from the reduced forms K1, K2 (`qme`) and
theta_3 from the rotation that carries the sub-chain onto S. When a_3 = 0 or
sin(alpha_3) = 0 the quartic is the square of a lower-degree equation and the 2R
sub-chain has two elbow solutions; both cases are solved from the reduced forms
directly. Near those cases (sin alpha_3 or a_3 / length scale below `NEAR_DEGENERATE`)
the QME is ill-conditioned (it is Equation (8) multiplied by a_3 and sin alpha_3), so the
configurations of the degenerate case are added as seeds.

Every candidate whose loop residual exceeds 1e-11 x length scale is polished by Newton's
method on the full loop equations with theta_1 fixed (`polish`), which stay well
conditioned where the QME is not. Then every candidate is checked by forward kinematics
(`loopmodes.kinematics.forward`) and kept only if ``|O_4 - S| <= tolerance x length
scale``; coinciding candidates (double roots, or one configuration found by two
generators) are listed once.

Where every QME coefficient vanishes (to `NEGLIGIBLE_COEFFICIENT` of their largest value, which
rounding of an exactly vanishing angle such as radians(45) stays far below, or at an angle
of a given `VanishingSet`), theta_2 is tried on a grid:
where the loop closes for a range of theta_2, theta_2 is free and the result carries
verified sample configurations on that fibre (`Solutions.fibre_samples`) instead of
isolated ones. No exact (SymPy) work is done here, so `solve` takes the same time on any
mechanism.

Everything is vectorized over theta_1 and processed in chunks, so that memory stays
bounded and both cores are used.
"""

from __future__ import annotations

import dataclasses
import os
import queue
import sys
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numpy.typing import ArrayLike

from loopmodes.families.rrrrs.chunk_solve import POLISH_ABOVE, solve_chunk, with_fibres
from loopmodes.families.rrrrs.parallel_fill import CHUNK, fill_chunks, fill_forked, fill_range
from loopmodes.families.rrrrs.qme import (
    chain_values,
    quartic_from_trig,
    reduced_forms,
    trig_coefficients,
)
from loopmodes.families.rrrrs.reach import Reach, search_closure
from loopmodes.families.rrrrs.solutions import Solutions, SolverSetup, allocate
from loopmodes.families.rrrrs.vanishing import (
    VanishingSet,
    numeric_vanishing,
)
from loopmodes.kinematics.forward import end_position_joints
from loopmodes.limits import Deadline, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import (
    CLOSURE_TOLERANCE,
)

TOLERANCE = CLOSURE_TOLERANCE
"""Default closure tolerance, relative to the mechanism's length scale."""


NEAR_DEGENERATE = 0.05
"""Below this |sin alpha_3| (or |a_3| / length scale) the degenerate case adds seeds."""


REACH_SECONDS = 10.0
"""Default budget of `reach`, seconds."""


PROCESS_MIN = 1 << 18
"""From this many input angles on, `solve` uses forked processes instead of threads for
a mechanism near a degenerate case."""


def solve(
    mechanism: Mechanism,
    theta1: ArrayLike,
    *,
    tolerance: float = TOLERANCE,
    vanishing: VanishingSet | None = None,
    workers: int | None = None,
    deadline: Deadline | None = None,
) -> Solutions:
    """Every real configuration of an RRRRS loop at each input angle.

    Parameters
    ----------
    mechanism : Mechanism
        An RRRRS loop (4 revolute joints, spherical closure).
    theta1 : array_like, shape (N,) or scalar
        Input angles, radians.
    tolerance : float, optional
        Closure tolerance relative to the mechanism's length scale.
    vanishing : VanishingSet, optional
        Angles where the QME is known to vanish (`vanishing.find_vanishing`); not needed:
        each input angle is tested numerically as well.
    workers : int, optional
        Threads (forked processes for large batches near a degenerate case); default:
        the number of CPUs.
    deadline : Deadline, optional
        Checked between chunks of input angles.

    Returns
    -------
    Solutions

    Raises
    ------
    TimeLimitExceeded
        If the deadline passes first.
    """
    theta1 = np.atleast_1d(np.asarray(theta1, dtype=float)).ravel()
    deadline = deadline or Deadline.none()
    setup = prepare(mechanism, tolerance, vanishing)
    n = len(theta1)
    workers = min(workers or os.cpu_count() or 1, -(-n // CHUNK) or 1)
    if workers == 1:
        out = allocate(theta1, setup)
        fill_range(setup, theta1, out, 0, n, deadline)
    elif n >= PROCESS_MIN and len(setup.generators) > 1 and sys.platform == "linux":
        # Large batches near a degenerate case: most candidates are Newton-polished, in
        # many small steps that hold the GIL, so threads do not scale there; forked
        # workers (writing into shared memory) do.
        out = allocate(theta1, setup, shared=True)
        fill_forked(setup, theta1, out, workers, deadline)
    else:
        # Threads write into private output arrays: the chunks' numpy work releases the
        # GIL, and a shared mapping costs a page fault per 4 KiB written (several
        # microseconds each on a virtual machine, for about 200 bytes per input angle).
        out = allocate(theta1, setup)
        chunks: queue.SimpleQueue[tuple[int, int]] = queue.SimpleQueue()
        for start in range(0, n, CHUNK):
            chunks.put((start, min(start + CHUNK, n)))
        with ThreadPoolExecutor(max_workers=workers) as pool:
            tasks = [
                pool.submit(fill_chunks, setup, theta1, out, chunks, deadline)
                for _ in range(workers)
            ]
            for task in tasks:
                task.result()
    return with_fibres(setup, out)


def solve_prepared(setup: SolverSetup, theta1) -> Solutions:
    """`solve` for a `prepare`d mechanism, in this thread (for many small calls).

    Parameters
    ----------
    setup : SolverSetup
    theta1 : array_like, shape (N,)
        Input angles, radians.

    Returns
    -------
    Solutions
    """
    theta1 = np.atleast_1d(np.asarray(theta1, dtype=float)).ravel()
    return with_fibres(setup, solve_chunk(setup, theta1))


def solve_chunks(
    mechanism: Mechanism,
    theta1,
    *,
    tolerance: float = TOLERANCE,
    vanishing: VanishingSet | None = None,
    workers: int | None = None,
    chunk: int = CHUNK,
    deadline: Deadline | None = None,
) -> Iterator[Solutions]:
    """Like `solve`, but yields one `Solutions` per chunk of input angles, in order.

    Memory stays bounded by the chunk size whatever the number of samples.
    """
    setup = prepare(mechanism, tolerance, vanishing)
    deadline = deadline or Deadline.none()
    theta1 = np.atleast_1d(np.asarray(theta1, dtype=float)).ravel()
    starts = range(0, len(theta1), chunk)
    workers = workers or os.cpu_count() or 1

    def run(start: int) -> Solutions:
        deadline.check("solve")
        return with_fibres(setup, solve_chunk(setup, theta1[start : start + chunk]))

    if workers == 1 or len(theta1) <= chunk:
        for start in starts:
            yield run(start)
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending = []
        for start in starts:
            pending.append(pool.submit(run, start))
            if len(pending) > 2 * workers:
                yield pending.pop(0).result()
        for future in pending:
            yield future.result()


def prepare(
    mechanism: Mechanism, tolerance: float = TOLERANCE, vanishing: VanishingSet | None = None
) -> SolverSetup:
    """Everything `solve` computes once per mechanism.

    Parameters
    ----------
    mechanism : Mechanism
    tolerance : float, optional
        Closure tolerance relative to the length scale.
    vanishing : VanishingSet, optional
        Known vanishing angles (none by default; each input angle is tested numerically).

    Raises
    ------
    InputError
        If the mechanism is not an RRRRS the QME method can treat.
    """
    values = chain_values(mechanism)  # validates the RRRRS shape
    dh = mechanism.dh
    scale = mechanism.length_scale
    q3, a3 = abs(float(dh.sin_alpha[2])), abs(float(dh.a[2])) / scale
    generators: tuple[str, ...]
    if q3 == 0:
        case, generators = "parallel34", ("parallel34",)
    elif a3 == 0:
        case, generators = "a3zero", ("a3zero",)
    else:
        case = "quartic"
        near = [("parallel34", q3), ("a3zero", a3)]
        generators = ("quartic", *(name for name, size in near if size < NEAR_DEGENERATE))
    grid = np.linspace(-np.pi, np.pi, 65)
    phi = quartic_from_trig(
        *trig_coefficients(values, reduced_forms(values, np.cos(grid), np.sin(grid)))
    )
    phi_scale = float(max(np.max(np.abs(x)) for x in phi)) or 1.0
    return SolverSetup(
        values=values,
        phi_scale=phi_scale,
        dh=dh,
        case=case,
        generators=generators,
        vanishing=vanishing if vanishing is not None else _NO_VANISHING,
        tolerance=float(tolerance),
        length_scale=scale,
        route=_route_text(case, generators, q3, a3),
    )


_NO_VANISHING = VanishingSet(points=(), everywhere=False, method="none")


_GENERATOR_TEXT = {
    "quartic": "the QME roots (Ferrari)",
    "parallel34": "the sin(alpha_3) = 0 case (K1 = 0, two elbows)",
    "a3zero": "the a_3 = 0 case (K2 = 0, two elbows)",
}


def _route_text(case: str, generators: tuple[str, ...], q3: float, a3: float) -> str:
    if case != "quartic":
        text = f"exact formulas of {_GENERATOR_TEXT[case]}"
    else:
        text = _GENERATOR_TEXT["quartic"]
        seeds = [_GENERATOR_TEXT[g] for g in generators[1:]]
        if seeds:
            size = f"|sin(alpha_3)| = {q3:.3g}, |a_3| / length scale = {a3:.3g}"
            text += f" and, near a degenerate case ({size}), seeds from {' and '.join(seeds)}"
    return (
        f"candidates from {text}; Newton-polished on the loop equations where the residual "
        f"exceeds {POLISH_ABOVE:g} x length scale; each verified by forward kinematics"
    )


def complete(
    mechanism: Mechanism,
    theta1,
    theta2,
    *,
    tolerance: float = TOLERANCE,
) -> Solutions:
    """Complete given (theta_1, theta_2) pairs to configurations, without the QME.

    theta_4 and theta_3 follow as in `solve` (two elbow solutions when a_3 = 0 or
    sin(alpha_3) = 0, seeds of both kinds near those cases), polished with theta_1 and
    theta_2 fixed; a pair that does not close the loop gives none. Used at input angles
    where every theta_2 closes the loop (`Solutions.theta2_free`).

    Parameters
    ----------
    mechanism : Mechanism
    theta1, theta2 : array_like, shape (N,)
        Radians.

    Returns
    -------
    Solutions
        ``theta2_free`` is False throughout; configurations are verified as in `solve`.
    """
    theta1 = np.atleast_1d(np.asarray(theta1, dtype=float)).ravel()
    theta2 = np.broadcast_to(np.asarray(theta2, dtype=float), theta1.shape)
    return solve_chunk(prepare(mechanism, tolerance), theta1, theta2)


def reach(
    mechanism: Mechanism,
    *,
    samples: int = 4096,
    tolerance: float = TOLERANCE,
    deadline: Deadline | None = None,
) -> Reach:
    """Whether the loop closes for some theta_1, with the evidence.

    First `solve` on a grid of input angles (plus the angles where the QME vanishes
    numerically); if nothing closes there, `reach.search_closure` either finds a closing
    configuration between the grid nodes or proves that none exists (a positive lower
    bound of |O_4 - S| over all joint angles), or says that it could not decide in time.

    Parameters
    ----------
    mechanism : Mechanism
    samples : int, optional
        Grid nodes on the theta_1 circle.
    tolerance : float, optional
        Closure tolerance relative to the length scale.
    deadline : Deadline, optional
        Default: `REACH_SECONDS` from now.

    Returns
    -------
    Reach
    """
    deadline = deadline or Deadline.after(REACH_SECONDS)
    setup = prepare(mechanism, tolerance)
    grid = -np.pi + 2 * np.pi * (np.arange(samples) + 0.5) / samples
    theta1 = np.concatenate([grid, numeric_vanishing(mechanism).theta1])
    try:
        found = solve(mechanism, theta1, tolerance=tolerance, deadline=deadline)
    except TimeLimitExceeded:
        found = None
    if found is not None:
        configurations = found.all_configurations()
        if len(configurations):
            residual = np.concatenate(
                [
                    found.residual[~np.isnan(found.residual)],
                    found.fibre_residual[~np.isnan(found.fibre_residual)],
                ]
            )
            return Reach(
                closes=True,
                configuration=configurations[0],
                distance=float(residual[0]),
                route=f"solve on {samples} input angles found {len(configurations)} configurations",
            )
    result = search_closure(
        setup.values,
        tolerance=tolerance * setup.length_scale,
        length_scale=setup.length_scale,
        deadline=deadline,
    )
    if result.closes and result.configuration is not None:
        # verified by forward kinematics like every configuration `solve` reports
        theta = result.configuration
        x, y, z = end_position_joints(setup.dh, list(np.cos(theta)), list(np.sin(theta)))
        distance = float(np.linalg.norm(np.array([x, y, z]) - setup.dh.center))
        if distance > tolerance * setup.length_scale:
            return Reach(
                None, None, distance, result.route + "; not confirmed by forward kinematics"
            )
        result = dataclasses.replace(result, distance=distance)
    return result


def closes_somewhere(
    mechanism: Mechanism, samples: int = 4096, *, deadline: Deadline | None = None
) -> bool:
    """False only if the loop certainly closes for no theta_1 (see `reach`).

    True when a closing configuration was found, and also when `reach` could not decide
    within its budget: a reachable centre is never called unreachable.
    """
    return reach(mechanism, samples=samples, deadline=deadline).closes is not False
