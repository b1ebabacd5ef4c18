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

import ctypes
import dataclasses
import itertools
import mmap
import multiprocessing
import os
import queue
import sys
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from loopmodes.errors import AnalysisError
from loopmodes.families.rrrrs.candidates import (
    largest_magnitude,
    theta2_from_quartic,
    theta2_theta4_planar,
    theta3_rotation,
    theta4_from_forms,
    theta4_planar,
)
from loopmodes.families.rrrrs.polish import newton_polish
from loopmodes.families.rrrrs.qme import (
    ChainValues,
    ReducedForms,
    chain_values,
    quartic_from_trig,
    reduced_forms,
    s_in_frame1,
    trig_coefficients,
)
from loopmodes.families.rrrrs.reach import Reach, search_closure
from loopmodes.families.rrrrs.vanishing import (
    VanishingSet,
    numeric_vanishing,
    wrap_angle,
)
from loopmodes.kinematics.forward import end_position_joints
from loopmodes.lifetime import die_with_parent
from loopmodes.limits import Deadline, TimeLimitExceeded
from loopmodes.model.mechanism import DHTable, Mechanism
from loopmodes.tolerance import (
    CLOSURE_TOLERANCE,
    DUPLICATE_SOLUTION,
    NEGLIGIBLE_COEFFICIENT,
    POLISH_GOAL,
)

TOLERANCE = CLOSURE_TOLERANCE
"""Default closure tolerance, relative to the mechanism's length scale."""

MAX_SOLUTIONS = 4
FIBRE_SAMPLES = 8
"""theta_2 values listed on a free fibre (each completed to its configurations)."""
FIBRE_SLOTS = 2 * FIBRE_SAMPLES
"""Configurations stored per free fibre: two elbows per theta_2 in the degenerate cases."""
NEAR_DEGENERATE = 0.05
"""Below this |sin alpha_3| (or |a_3| / length scale) the degenerate case adds seeds."""
REACH_SECONDS = 10.0
"""Default budget of `reach`, seconds."""
CHUNK = 32768
"""Input angles per chunk: large enough that the per-chunk Python steps (which hold the
GIL) are a small part of the work, small enough for bounded memory (about 20 MB)."""
PROCESS_MIN = 1 << 18
"""From this many input angles on, `solve` uses forked processes instead of threads for
a mechanism near a degenerate case."""
_POLISH_ABOVE = 1e-11  # relative residual above which a candidate is polished
_FIBRE_GRID = 64  # theta_2 values tried where the QME vanishes
_ROW_LAYOUT = {
    "theta": ((MAX_SOLUTIONS, 4), np.float64),
    "residual": ((MAX_SOLUTIONS,), np.float64),
    "count": ((), np.int64),
    "theta2_free": ((), np.bool_),
    "theta3_free": ((MAX_SOLUTIONS,), np.bool_),
    "coefficients": ((5,), np.float64),
}
"""The per-input-angle arrays of `Solutions`: shape after the first axis, dtype."""
_ROW_FIELDS = tuple(_ROW_LAYOUT)
_DEFER_AT_MOST = 16  # polishing is deferred for at most one input angle in this many

_NEAR_VANISHING = 1e-8
"""|sin(theta_1 - value)| at most this: theta_1 is at a vanishing angle."""


@dataclass(frozen=True)
class Solutions:
    """Configurations of an RRRRS loop for a batch of input angles.

    Attributes
    ----------
    theta1 : numpy.ndarray, shape (N,)
        Input angles, radians.
    theta : numpy.ndarray, shape (N, 4, 4)
        ``theta[n, k]`` is the k-th configuration (theta_1..theta_4, radians in (-pi, pi])
        at ``theta1[n]``; rows beyond ``count[n]`` are NaN.
    residual : numpy.ndarray, shape (N, 4)
        Loop residual |O_4 - S| of each configuration, length units; NaN for padding.
    count : numpy.ndarray of int, shape (N,)
        Number of isolated configurations found.
    theta2_free : numpy.ndarray of bool, shape (N,)
        All QME coefficients vanish and the loop closes for a range of theta_2: theta_2
        is free; no isolated configurations are listed, `fibre_samples` holds samples.
    theta3_free : numpy.ndarray of bool, shape (N, 4)
        The sub-chain beyond joint 2 is folded onto S: theta_3 is arbitrary (0 is given).
    coefficients : numpy.ndarray, shape (N, 5)
        phi_0..phi_4 at each input angle.
    tolerance : float
        A configuration is kept if ``residual <= tolerance * length_scale``.
    length_scale : float
        The mechanism's largest length.
    route : str
        How the configurations were found (candidate generators, polishing).
    fibre_rows : numpy.ndarray of int, shape (M,)
        The samples n with ``theta2_free[n]``, in increasing order.
    fibre_samples : numpy.ndarray, shape (M, FIBRE_SLOTS, 4)
        Verified configurations on the free fibre at ``theta1[fibre_rows[m]]``, at up to
        `FIBRE_SAMPLES` theta_2 spread over the closing range (two elbows each in the
        degenerate cases); NaN beyond ``fibre_count[m]``.
    fibre_residual : numpy.ndarray, shape (M, FIBRE_SLOTS)
        Their loop residuals, length units; NaN for padding.
    fibre_count : numpy.ndarray of int, shape (M,)
        Number of fibre samples stored.
    fibre_theta3_free : numpy.ndarray of bool, shape (M, FIBRE_SLOTS)
        theta_3 is arbitrary at that sample too (0 is given).
    """

    theta1: np.ndarray
    theta: np.ndarray
    residual: np.ndarray
    count: np.ndarray
    theta2_free: np.ndarray
    theta3_free: np.ndarray
    coefficients: np.ndarray
    tolerance: float
    length_scale: float
    route: str = ""
    fibre_rows: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    fibre_samples: np.ndarray = field(default_factory=lambda: np.zeros((0, FIBRE_SLOTS, 4)))
    fibre_residual: np.ndarray = field(default_factory=lambda: np.zeros((0, FIBRE_SLOTS)))
    fibre_count: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    fibre_theta3_free: np.ndarray = field(
        default_factory=lambda: np.zeros((0, FIBRE_SLOTS), dtype=bool)
    )

    def __len__(self) -> int:
        return len(self.theta1)

    def configurations(self, n: int) -> np.ndarray:
        """The isolated configurations found at sample ``n``, shape (count[n], 4)."""
        return self.theta[n, : self.count[n]]

    def fibre_configurations(self, n: int) -> np.ndarray:
        """The fibre samples at sample ``n``, shape (k, 4); k = 0 unless theta2_free[n]."""
        (where,) = np.nonzero(self.fibre_rows == n)
        if not len(where):
            return np.zeros((0, 4))
        m = where[0]
        return self.fibre_samples[m, : self.fibre_count[m]]

    def all_configurations(self) -> np.ndarray:
        """Every configuration: the isolated ones of every sample, then the fibre samples.

        Returns
        -------
        numpy.ndarray, shape (sum(count) + sum(fibre_count), 4)
        """
        valid = np.arange(MAX_SOLUTIONS)[None, :] < self.count[:, None]
        on_fibres = np.arange(FIBRE_SLOTS)[None, :] < self.fibre_count[:, None]
        return np.concatenate([self.theta[valid], self.fibre_samples[on_fibres]])

    def __repr__(self) -> str:
        return (
            f"Solutions({len(self)} samples, {int(self.count.sum())} configurations, "
            f"{int(self.theta2_free.sum())} with theta2 free "
            f"({int(self.fibre_count.sum())} fibre samples), "
            f"max residual {np.nanmax(self.residual, initial=0.0):.1e}, "
            f"tolerance {self.tolerance:g} x {self.length_scale:g})"
        )


@dataclass(frozen=True)
class SolverSetup:
    """What the chunk solver needs, computed once per mechanism (`prepare`).

    Attributes
    ----------
    values : ChainValues
        Float values of the chain.
    phi_scale : float
        Largest |phi_i| over the theta_1 circle.
    dh : DHTable
    case : str
        ``"quartic"``, ``"parallel34"`` (sin alpha_3 = 0) or ``"a3zero"``.
    generators : tuple of str
        Candidate generators used: ``"quartic"`` and/or the degenerate cases.
    vanishing : VanishingSet
        Angles known to make every QME coefficient vanish (may be empty: the numeric test
        at each input angle finds them too).
    tolerance : float
    length_scale : float
    route : str
        Text for `Solutions.route`.
    """

    values: ChainValues
    phi_scale: float
    dh: DHTable
    case: str
    generators: tuple[str, ...]
    vanishing: VanishingSet
    tolerance: float
    length_scale: float
    route: str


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
        out = _allocate(theta1, setup)
        _fill_range(setup, theta1, out, 0, n, deadline)
    elif n >= PROCESS_MIN and len(setup.generators) > 1 and sys.platform == "linux":
        # Large batches near a degenerate case: most candidates are Newton-polished, in
        # many small steps that hold the GIL, so threads do not scale there; forked
        # workers (writing into shared memory) do.
        out = _allocate(theta1, setup, shared=True)
        _fill_forked(setup, theta1, out, workers, deadline)
    else:
        # Threads write into private output arrays: the chunks' numpy work releases the
        # GIL, and a shared mapping costs a page fault per 4 KiB written (several
        # microseconds each on a virtual machine, for about 200 bytes per input angle).
        out = _allocate(theta1, setup)
        chunks: queue.SimpleQueue[tuple[int, int]] = queue.SimpleQueue()
        for start in range(0, n, CHUNK):
            chunks.put((start, min(start + CHUNK, n)))
        with ThreadPoolExecutor(max_workers=workers) as pool:
            tasks = [
                pool.submit(_fill_chunks, setup, theta1, out, chunks, deadline)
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
    return with_fibres(setup, _solve_chunk(setup, theta1))


def _fill_forked(
    setup: SolverSetup, theta1: np.ndarray, out: Solutions, workers: int, deadline: Deadline
) -> None:
    """Solve contiguous parts of ``theta1`` in forked processes writing into ``out``.

    This process only waits: the workers tune their own memory allocator (`_keep_heap`),
    which this process, the caller's, must not.
    """
    bounds = np.linspace(0, len(theta1), workers + 1).astype(int)
    context = multiprocessing.get_context("fork")
    children = [
        context.Process(
            target=_fill_range_child,
            args=(os.getpid(), setup, theta1, out, lo, hi, deadline),
            daemon=True,
        )
        for lo, hi in itertools.pairwise(bounds)
    ]
    try:
        for child in children:
            child.start()
    finally:
        for child in children:
            if child.pid is not None:
                child.join()
    deadline.check("solve")
    failed = [c.exitcode for c in children if c.exitcode != 0]
    if failed:
        raise AnalysisError(f"a solver worker process failed (exit codes {failed})")


def _fill_range_child(parent: int, *args) -> None:
    """`_fill_range` in a forked worker that dies with its parent (process id ``parent``)."""
    die_with_parent(parent)
    _keep_heap()
    _fill_range(*args)


_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # glibc's mallopt parameters


def _keep_heap() -> None:
    """In a forked worker (a process of our own that ends with its job): let the C
    allocator keep freed memory for reuse instead of returning it to the system.

    Each chunk allocates and frees tens of megabytes of temporaries; by default glibc
    gives arrays of 128 KiB and more their own mappings and trims the heap as they are
    freed, so every chunk faults its memory in again (in a forked worker, after
    copy-on-write faults on the heap it inherited). This tripled the page faults of a
    worker (79,000 instead of 29,600 for 500,000 input angles, a third of its time on a
    virtual machine). Without glibc (no mallopt) nothing is changed.
    """
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return
    mallopt(_M_MMAP_THRESHOLD, 32 << 20)  # glibc's largest: arrays below it share the heap
    mallopt(_M_TRIM_THRESHOLD, 1 << 30)


def _fill_range(
    setup: SolverSetup, theta1: np.ndarray, out: Solutions, lo: int, hi: int, deadline: Deadline
) -> None:
    """Solve ``theta1[lo:hi]`` into ``out``, chunk by chunk (`_fill_chunks`)."""
    chunks: queue.SimpleQueue[tuple[int, int]] = queue.SimpleQueue()
    for start in range(lo, hi, CHUNK):
        chunks.put((start, min(start + CHUNK, hi)))
    _fill_chunks(setup, theta1, out, chunks, deadline)


def _fill_chunks(
    setup: SolverSetup,
    theta1: np.ndarray,
    out: Solutions,
    chunks: queue.SimpleQueue,
    deadline: Deadline,
) -> None:
    """Solve chunks ``theta1[start:stop]`` into ``out``, taking ``(start, stop)`` from
    ``chunks`` until it is empty (threads share one queue, so that a thread slowed down
    by other work takes fewer chunks).

    The few input angles whose candidates need Newton polishing (near folds, a handful per
    chunk on a typical mechanism) are set aside and solved again together at the end:
    polishing costs mostly per call (its iterations on small arrays), so one call for all
    the chunks instead of one per chunk. Each input angle is solved on its own values
    only, so the answer does not depend on which chunk it is solved in.
    """
    later: list[np.ndarray] = []
    while True:
        try:
            start, stop = chunks.get_nowait()
        except queue.Empty:
            break
        deadline.check("solve")
        deferred: list[np.ndarray] = []
        _solve_chunk(setup, theta1[start:stop], out=_slice(out, start, stop), defer=deferred)
        later += [start + rows for rows in deferred]
    rows = np.concatenate(later) if later else np.zeros(0, dtype=np.int64)
    for start in range(0, len(rows), CHUNK):
        deadline.check("solve")
        part = rows[start : start + CHUNK]
        again = _solve_chunk(setup, theta1[part])
        for name in _ROW_FIELDS:
            getattr(out, name)[part] = getattr(again, name)


def _allocate(theta1: np.ndarray, setup: SolverSetup, shared: bool = False) -> Solutions:
    """Uninitialised output arrays for the input angles ``theta1``, shape (n, ...).

    With ``shared`` they live in one anonymous shared mapping, so that forked worker
    processes can write into them; the arrays keep the mapping alive.
    """
    n = len(theta1)
    layout = [(name, (n, *shape), dtype) for name, (shape, dtype) in _ROW_LAYOUT.items()]
    arrays: dict[str, np.ndarray] = {}
    if shared:
        sizes = [int(np.prod(shape)) * np.dtype(dtype).itemsize for _, shape, dtype in layout]
        padded = [(size + 63) // 64 * 64 for size in sizes]
        buffer = mmap.mmap(-1, max(sum(padded), 1))
        offset = 0
        for (name, shape, dtype), size in zip(layout, padded, strict=True):
            count = int(np.prod(shape))
            arrays[name] = np.frombuffer(buffer, dtype, count, offset).reshape(shape)
            offset += size
    else:
        arrays = {name: np.empty(shape, dtype) for name, shape, dtype in layout}
    return Solutions(
        theta1=theta1,
        tolerance=setup.tolerance,
        length_scale=setup.length_scale,
        route=setup.route,
        **arrays,
    )


def _slice(solutions: Solutions, start: int, stop: int) -> Solutions:
    """A view of rows start:stop of every array (for chunk workers to write into)."""
    rows = {name: getattr(solutions, name)[start:stop] for name in ("theta1", *_ROW_FIELDS)}
    return Solutions(
        tolerance=solutions.tolerance,
        length_scale=solutions.length_scale,
        route=solutions.route,
        **rows,
    )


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
        return with_fibres(setup, _solve_chunk(setup, theta1[start : start + chunk]))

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
        f"exceeds {_POLISH_ABOVE:g} x length scale; each verified by forward kinematics"
    )


def _setup(mechanism: Mechanism, tolerance: float, vanishing: VanishingSet | None) -> SolverSetup:
    """Deprecated name of `prepare` (kept for callers not yet moved)."""
    return prepare(mechanism, tolerance, vanishing)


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
    return _solve_chunk(prepare(mechanism, tolerance), theta1, theta2)


# ----- one chunk ----------------------------------------------------------------------
# Each generator gives up to 4 candidates k per input angle j; only the valid ones are
# kept, as flat arrays of shape (m,) listed by k, then by j (`_Candidates`): theta_4,
# theta_3, forward kinematics and the angles cost most per candidate, and about half of
# the four candidates are not real.


@dataclass
class _Candidates:
    """The valid candidates of one chunk of n input angles, listed by k, then by j.

    Attributes
    ----------
    kind : numpy.ndarray of int, shape (m,)
        Candidate number k (0 <= k < C: 4 per generator), non-decreasing.
    row : numpy.ndarray of int, shape (m,)
        Input angle j of each candidate (0 <= j < n), increasing within each k.
    c1, s1, c2, s2, c3, s3, c4, s4 : numpy.ndarray, shape (m,)
        Cosines and sines of the joint angles (theta_3 filled by `_complete`).
    folded : numpy.ndarray of bool, shape (m,)
        theta_3 is free (filled by `_complete`).
    residual : numpy.ndarray, shape (m,)
        Forward-kinematics residual |O_4 - S|, length units (filled by `_complete`).
    """

    kind: np.ndarray
    row: np.ndarray
    c1: np.ndarray
    s1: np.ndarray
    c2: np.ndarray
    s2: np.ndarray
    c4: np.ndarray
    s4: np.ndarray
    c3: np.ndarray = field(default_factory=lambda: np.zeros(0))
    s3: np.ndarray = field(default_factory=lambda: np.zeros(0))
    folded: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    residual: np.ndarray = field(default_factory=lambda: np.zeros(0))


def _solve_chunk(
    setup: SolverSetup,
    theta1: np.ndarray,
    theta2: np.ndarray | None = None,
    out: Solutions | None = None,
    defer: list[np.ndarray] | None = None,
) -> Solutions:
    """Solve one chunk of input angles (or complete given theta_2 pairs).

    With ``defer`` (a list), input angles with candidates to polish are not polished when
    they are few (at most one in `_DEFER_AT_MOST` of the chunk): their row indices are
    appended to ``defer`` and their rows are left unpolished, for the caller to solve
    them again together with those of other chunks (`_fill_range`).
    """
    v = setup.values
    n = len(theta1)
    c1, s1 = np.cos(theta1), np.sin(theta1)
    forms = ReducedForms(*(_column(x, n) for x in vars(reduced_forms(v, c1, s1)).values()))
    trig = [_column(x, n) for x in trig_coefficients(v, forms)]
    phi = [_column(x, n) for x in quartic_from_trig(*trig)]
    scale = largest_magnitude(phi)
    blocks = [
        _candidates(setup, generator, forms, trig, phi, scale, theta2)
        for generator in setup.generators
    ]
    cand = _collect(blocks, c1, s1)
    cand.c3, cand.s3, cand.folded, cand.residual = _complete(
        setup, cand.c1, cand.s1, cand.c2, cand.s2, cand.c4, cand.s4
    )
    polished = ~(cand.residual <= _POLISH_ABOVE * setup.length_scale)
    if polished.any() and defer is not None:
        rows = np.unique(cand.row[polished])
        if len(rows) * _DEFER_AT_MOST <= n:
            defer.append(rows)
            polished[:] = False
    if polished.any():
        _polish(setup, theta1, theta2 is None, np.flatnonzero(polished), cand)
    valid = cand.residual <= setup.tolerance * setup.length_scale
    if len(blocks) == 1:
        rows = np.zeros(n, dtype=bool)
        rows[cand.row[polished]] = True
    else:
        rows = np.ones(n, dtype=bool)
    if rows.any():
        _drop_duplicates(valid, rows, cand, 4 * len(blocks), setup.length_scale)
    free = np.zeros(n, dtype=bool)
    if theta2 is None:
        vanish = _vanishes(setup, theta1, c1, s1) | (
            scale <= NEGLIGIBLE_COEFFICIENT * setup.phi_scale
        )
        if vanish.any():
            rows = np.flatnonzero(vanish)
            closing = _fibre_grid(setup, theta1[rows])[1].count.reshape(len(rows), -1)
            free[rows] = (closing > 0).sum(axis=1) >= 2
            valid &= ~free[cand.row]
    return _pack(setup, theta1, cand, valid, free, phi, 4 * len(blocks), out)


def _column(x, n: int) -> np.ndarray:
    """``x`` (an array of shape (n,) or a number) as an array of shape (n,)."""
    if isinstance(x, np.ndarray) and x.shape == (n,):
        return x
    return np.broadcast_to(x, (n,))


def _candidates(setup: SolverSetup, generator: str, forms, trig, phi, scale, theta2):
    """The valid candidates of one generator at n input angles.

    Returns
    -------
    kind, row : numpy.ndarray of int, shape (m,)
        Candidate number (0..3) and input angle of each, listed by kind, then by row.
    c2, s2, c4, s4 : numpy.ndarray, shape (m,)
    """
    v = setup.values
    n = len(trig[0])
    seeds = generator != setup.case
    if generator == "quartic":
        if theta2 is None:
            kind, row, c2, s2 = theta2_from_quartic(trig, phi, setup.phi_scale, scale)
            forms = ReducedForms(*(x[row] for x in vars(forms).values()))
        else:
            kind, row = np.zeros(n, dtype=np.intp), np.arange(n)
            c2, s2 = np.cos(theta2), np.sin(theta2)
        c4, s4 = theta4_from_forms(v, forms, c2, s2)
        return kind, row, c2, s2, c4, s4
    if theta2 is None:
        c2, s2, c4, s4, valid = theta2_theta4_planar(v, forms, generator, seeds=seeds)
    else:
        c2 = np.broadcast_to(np.cos(theta2), (4, n))
        s2 = np.broadcast_to(np.sin(theta2), (4, n))
        c4, s4, valid = theta4_planar(v, forms, generator, c2, s2, seeds=seeds)
        valid[2:] = False
    rows = [np.flatnonzero(valid[k]) for k in range(4)]
    kind = np.repeat(np.arange(4), [len(x) for x in rows])
    values = [np.concatenate([x[k, j] for k, j in enumerate(rows)]) for x in (c2, s2, c4, s4)]
    return kind, np.concatenate(rows), *values


def _collect(blocks, c1: np.ndarray, s1: np.ndarray) -> _Candidates:
    """The candidates of all generators (`_candidates`) as one `_Candidates`; those of
    generator b are numbered 4 b to 4 b + 3. theta_1's cosine and sine of each, from the
    (n,) arrays ``c1``, ``s1``."""
    if len(blocks) == 1:
        kind, row, c2, s2, c4, s4 = blocks[0]
    else:
        parts = [(b[0] + 4 * number, *b[1:]) for number, b in enumerate(blocks)]
        kind, row, c2, s2, c4, s4 = (np.concatenate(x) for x in zip(*parts, strict=True))
    return _Candidates(kind, row, c1[row], s1[row], c2, s2, c4, s4)


def _complete(setup: SolverSetup, c1, s1, c2, s2, c4, s4):
    """theta_3 by rotation and the forward-kinematics residual.

    Parameters
    ----------
    setup : SolverSetup
    c1, s1, c2, s2, c4, s4 : numpy.ndarray, shape (m,)
        Cosines and sines of theta_1, theta_2 and theta_4 of m candidates.

    Returns
    -------
    c3, s3 : numpy.ndarray, shape (m,)
    folded : numpy.ndarray of bool, shape (m,)
        theta_3 is free (0 is given).
    residual : numpy.ndarray, shape (m,)
        |O_4 - S| by forward kinematics, length units.
    """
    v = setup.values
    xt, yt, zt = s_in_frame1(v, c1, s1)
    c3, s3, folded = theta3_rotation(v, xt, yt, zt, c2, s2, c4, s4, setup.length_scale)
    position = end_position_joints(setup.dh, [c1, c2, c3, c4], [s1, s2, s3, s4])
    x, y, z = (position[k] - setup.dh.center[k] for k in range(3))
    return c3, s3, folded, np.sqrt(x * x + y * y + z * z)


def _polish(setup, theta1, theta2_moves, where, cand: _Candidates) -> None:
    """Newton-polish the candidates ``where`` (indices into ``cand``), in place."""
    theta = np.stack(
        [
            theta1[cand.row[where]],
            np.arctan2(cand.s2[where], cand.c2[where]),
            np.arctan2(cand.s3[where], cand.c3[where]),
            np.arctan2(cand.s4[where], cand.c4[where]),
        ]
    )
    theta, _ = newton_polish(
        setup.values,
        theta,
        free=(False, theta2_moves, True, True),
        target=_POLISH_ABOVE * setup.length_scale,
        good_enough=POLISH_GOAL * setup.tolerance * setup.length_scale,
    )
    cos, sin = np.cos(theta), np.sin(theta)
    # theta_3 again by rotation: the best theta_3 for the polished theta_2 and theta_4.
    done = _complete(setup, cos[0], sin[0], cos[1], sin[1], cos[3], sin[3])
    cand.c2[where], cand.s2[where] = cos[1], sin[1]
    cand.c4[where], cand.s4[where] = cos[3], sin[3]
    cand.c3[where], cand.s3[where], cand.folded[where], cand.residual[where] = done


def _drop_duplicates(valid, rows, cand: _Candidates, count: int, length_scale: float):
    """Keep one of the valid candidates that are one configuration (``valid`` in place).

    Two candidates are one when every joint agrees to `DUPLICATE_SOLUTION` rad, or to ten times
    their spread: at a double root a residual r leaves the angles uncertain by about
    sqrt(r / length scale). Of coinciding candidates the one with the lowest candidate
    number k is kept.

    Parameters
    ----------
    valid : numpy.ndarray of bool, shape (m,)
    rows : numpy.ndarray of bool, shape (n,)
        Input angles to check.
    cand : _Candidates
    count : int
        Candidates per input angle, C.
    length_scale : float
    """
    where = np.flatnonzero(rows[cand.row] & valid)
    column = (np.cumsum(rows) - 1)[cand.row[where]]
    width = int(rows.sum())
    # the candidates of those rows as (C, width) tables
    flat = cand.kind[where] * width + column
    ok = np.zeros((count, width), dtype=bool)
    ok.ravel()[flat] = True

    def table(values, empty=0.0):
        out = np.full((count, width), empty, dtype=values.dtype)
        out.ravel()[flat] = values[where]
        return out

    fold = table(cand.folded, False)
    spread = table(np.sqrt(cand.residual / length_scale))
    cs = [(table(cand.c2), table(cand.s2)), (table(cand.c3), table(cand.s3))]
    cs.append((table(cand.c4), table(cand.s4)))
    for a in range(count):
        for b in range(a + 1, count):
            both = ok[a] & ok[b]
            if not both.any():
                continue
            same = both
            limit = np.maximum(DUPLICATE_SOLUTION, 10 * np.maximum(spread[a], spread[b])) ** 2
            for joint, (c, s) in enumerate(cs):
                chord = (c[a] - c[b]) ** 2 + (s[a] - s[b]) ** 2 <= limit
                if joint == 1:  # theta_3: arbitrary where folded
                    chord |= fold[a] & fold[b]
                same = same & chord
            ok[b] &= ~same
    valid[where] = ok.ravel()[flat]


def _vanishes(setup: SolverSetup, theta1, c1, s1) -> np.ndarray:
    """``setup.vanishing.contains(theta1)``, tested only near the vanishing angles.

    |sin(theta_1 - value)| <= 1e-8 holds wherever theta_1 is within 1e-9 rad of
    ``value`` (the default tolerance of `contains`), so the exact test (with a remainder,
    several times as costly) is run only on those input angles.

    Parameters
    ----------
    setup : SolverSetup
    theta1, c1, s1 : numpy.ndarray, shape (n,)
        Input angles and their cosines and sines.

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
    """
    vanishing = setup.vanishing
    if vanishing.everywhere or not vanishing.points:
        return vanishing.contains(theta1)
    near = np.zeros(len(theta1), dtype=bool)
    for value in vanishing.theta1:
        near |= np.abs(s1 * np.cos(value) - c1 * np.sin(value)) <= _NEAR_VANISHING
    where = np.flatnonzero(near)
    mask = np.zeros(len(theta1), dtype=bool)
    mask[where] = vanishing.contains(theta1[where])
    return mask


def _fibre_grid(setup: SolverSetup, theta1: np.ndarray) -> tuple[np.ndarray, Solutions]:
    """Complete a grid of theta_2 at each input angle (where theta_2 may be free).

    Returns
    -------
    grid : numpy.ndarray, shape (G,)
        theta_2 values, radians.
    solutions : Solutions
        Of the M * G pairs, input angle major.
    """
    grid = -np.pi + 2 * np.pi * (np.arange(_FIBRE_GRID) + 0.5) / _FIBRE_GRID
    pairs1 = np.repeat(theta1, len(grid))
    pairs2 = np.tile(grid, len(theta1))
    return grid, _solve_chunk(setup, pairs1, pairs2)


def with_fibres(setup: SolverSetup, solutions: Solutions) -> Solutions:
    """``solutions`` with verified sample configurations on every free fibre.

    At each sample with ``theta2_free``, up to `FIBRE_SAMPLES` theta_2 spread evenly
    over those of a grid where the loop closes are completed (`complete`).
    """
    rows = np.flatnonzero(solutions.theta2_free)
    if not len(rows):
        return solutions
    grid, done = _fibre_grid(setup, solutions.theta1[rows])
    samples = np.full((len(rows), FIBRE_SLOTS, 4), np.nan)
    residual = np.full((len(rows), FIBRE_SLOTS), np.nan)
    folded = np.zeros((len(rows), FIBRE_SLOTS), dtype=bool)
    counts = np.zeros(len(rows), dtype=np.int64)
    for m in range(len(rows)):
        closing = np.flatnonzero(done.count[m * len(grid) : (m + 1) * len(grid)])
        if not len(closing):
            continue
        spread = np.unique(np.linspace(0, len(closing) - 1, FIBRE_SAMPLES).round().astype(int))
        for g in closing[spread]:
            row = m * len(grid) + g
            take = min(int(done.count[row]), FIBRE_SLOTS - counts[m])
            slots = slice(counts[m], counts[m] + take)
            samples[m, slots] = done.theta[row, :take]
            residual[m, slots] = done.residual[row, :take]
            folded[m, slots] = done.theta3_free[row, :take]
            counts[m] += take
    return dataclasses.replace(
        solutions,
        fibre_rows=rows,
        fibre_samples=samples,
        fibre_residual=residual,
        fibre_count=counts,
        fibre_theta3_free=folded,
    )


def _pack(setup, theta1, cand: _Candidates, valid, free, phi, count: int, out=None):
    """The configurations of each input angle as rows of `Solutions`, shape (n, 4, 4).

    Of the C candidates per input angle the first `MAX_SOLUTIONS` valid ones, in
    candidate order, are kept (an RRRRS has at most four isolated configurations at one
    theta_1); rows are padded with NaN. With ``out`` (a `Solutions` of preallocated
    arrays) the results are written there.

    Parameters
    ----------
    setup : SolverSetup
    theta1 : numpy.ndarray, shape (n,)
    cand : _Candidates
        With m candidates.
    valid : numpy.ndarray of bool, shape (m,)
        Verified and not a duplicate.
    free : numpy.ndarray of bool, shape (n,)
        theta_2 is free.
    phi : sequence of 5 arrays, shape (n,)
    count : int
        Candidates per input angle, C.
    out : Solutions, optional
    """
    n = len(theta1)
    if out is None:
        out = _allocate(theta1, setup)
    kept = np.flatnonzero(valid)
    row = cand.row[kept]
    # slot of each kept candidate: the number of kept ones of lower k at its input angle
    # (the candidates are listed by k, each input angle at most once per k)
    bounds = np.searchsorted(cand.kind[kept], np.arange(count + 1))
    below = np.zeros(n, dtype=np.int64)
    slot = np.empty(len(kept), dtype=np.int64)
    for lo, hi in itertools.pairwise(bounds):
        part = row[lo:hi]
        slot[lo:hi] = below[part]
        below[part] += 1
    np.minimum(below, MAX_SOLUTIONS, out=out.count)
    if count > MAX_SOLUTIONS:
        fits = np.flatnonzero(slot < MAX_SOLUTIONS)
        kept, row, slot = kept[fits], row[fits], slot[fits]
    at = row * MAX_SOLUTIONS + slot  # row-major index into the (n, 4) table of slots
    # The output arrays are C-contiguous (`_allocate`, `_slice`): reshape gives views.
    theta = out.theta.reshape(-1, 4)
    theta.fill(np.nan)
    theta[:, 0][at] = _in_range(theta1)[row]
    for k, (c, s) in enumerate(((cand.c2, cand.s2), (cand.c3, cand.s3), (cand.c4, cand.s4))):
        theta[:, k + 1][at] = _angle(c, s)[kept]  # (nearly all candidates are kept)
    residual = out.residual.reshape(-1)
    residual.fill(np.nan)
    residual[at] = cand.residual[kept]
    folded = out.theta3_free.reshape(-1)
    folded.fill(False)
    folded[at] = cand.folded[kept]
    out.theta2_free[:] = free
    np.stack(phi, axis=-1, out=out.coefficients)
    return out


def _angle(c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The angle in (-pi, pi] of a unit vector (c, s): ``arctan2(s, c)`` in less time.

    From the half-angle tangent ``s / (1 + |c|)`` of the vector (c >= 0) or of its
    opposite (c < 0), which is at most 1 in magnitude: one arctan, about 60 % of the time
    of arctan2 (the angles are the most expensive step of `_pack`), to 1 ulp of pi. For a
    vector of length 1 + e the angle is off by about e; every (cos, sin) pair of the
    solver has length 1 up to rounding.

    Parameters
    ----------
    c, s : numpy.ndarray, shape (m,)

    Returns
    -------
    numpy.ndarray, shape (m,)
    """
    half = np.arctan(s / (1 + np.abs(c)))
    back = (c < 0).astype(float)  # 1 where the opposite vector's angle is used
    # +-2 half exactly, then +-pi added in one rounding (blends: np.where is slower)
    angle = (half + half) * (1 - 2 * back)
    angle += np.copysign(np.pi, s) * back
    angle[angle == -np.pi] = np.pi  # (-1, -0.0) gives -pi
    return angle


def _in_range(theta1: np.ndarray) -> np.ndarray:
    """theta1 in (-pi, pi]; unchanged (no copy) when it already is."""
    if np.all((theta1 > -np.pi) & (theta1 <= np.pi)):
        return theta1
    return wrap_angle(theta1)


# ----- does the loop close at all? ----------------------------------------------------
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
