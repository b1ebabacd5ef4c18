"""The chunks of a large batch spread over threads, or over forked processes writing into
shared memory (near a degenerate case, where Newton polishing holds the GIL)."""

from __future__ import annotations

import ctypes
import itertools
import multiprocessing
import os
import queue

import numpy as np

from loopmodes.errors import AnalysisError
from loopmodes.families.rrrrs.chunk_solve import solve_chunk
from loopmodes.families.rrrrs.solutions import ROW_FIELDS, Solutions, SolverSetup, row_slice
from loopmodes.lifetime import die_with_parent
from loopmodes.limits import Deadline

CHUNK = 32768
"""Input angles per chunk: large enough that the per-chunk Python steps (which hold the
GIL) are a small part of the work, small enough for bounded memory (about 20 MB)."""


def fill_forked(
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
    """`fill_range` in a forked worker that dies with its parent (process id ``parent``)."""
    die_with_parent(parent)
    _keep_heap()
    fill_range(*args)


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


def fill_range(
    setup: SolverSetup, theta1: np.ndarray, out: Solutions, lo: int, hi: int, deadline: Deadline
) -> None:
    """Solve ``theta1[lo:hi]`` into ``out``, chunk by chunk (`fill_chunks`)."""
    chunks: queue.SimpleQueue[tuple[int, int]] = queue.SimpleQueue()
    for start in range(lo, hi, CHUNK):
        chunks.put((start, min(start + CHUNK, hi)))
    fill_chunks(setup, theta1, out, chunks, deadline)


def fill_chunks(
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
        solve_chunk(setup, theta1[start:stop], out=row_slice(out, start, stop), defer=deferred)
        later += [start + rows for rows in deferred]
    rows = np.concatenate(later) if later else np.zeros(0, dtype=np.int64)
    for start in range(0, len(rows), CHUNK):
        deadline.check("solve")
        part = rows[start : start + CHUNK]
        again = solve_chunk(setup, theta1[part])
        for name in ROW_FIELDS:
            getattr(out, name)[part] = getattr(again, name)
