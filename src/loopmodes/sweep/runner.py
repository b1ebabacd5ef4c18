"""Run a sweep: every member of a family not yet in the results folder, in chunks.

Tasks are chunks of members (`tasks.Chunk`) run by an engine (`engines`); the rows of
each task are written to the folder as soon as it finishes (`store`), so an
interruption loses only work in progress, and running the same sweep again computes only
what is missing.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from loopmodes.sweep.classify import TIMEOUT
from loopmodes.sweep.engines import DaskEngine, ProcessEngine
from loopmodes.sweep.family import Family
from loopmodes.sweep.progress import Progress
from loopmodes.sweep.store import ResultStore
from loopmodes.sweep.tasks import Chunk

MAX_CHUNK = 32
"""Largest number of members in one task."""
TASKS_PER_WORKER = 4
"""Tasks per worker at least (while chunks stay <= MAX_CHUNK): the last tasks to finish
leave workers idle, so small tasks lose less time at the end; but every task costs a
forked child (about 0.1 s of copy-on-write under load, as much as 4 generic members)."""

Engine = ProcessEngine | DaskEngine


@dataclass(frozen=True)
class SweepOutcome:
    """What one run of a sweep did.

    Attributes
    ----------
    table : pyarrow.Table or None
        Every member's result, sorted (None if the run ended before all were done).
    computed : int
        Members classified in this run.
    skipped : int
        Members already in the folder.
    seconds : float
        Wall time from the first task sent to the last result received (0 if none).
    engine : str
        Where the tasks ran ("" if nothing was computed).
    """

    table: object
    computed: int
    skipped: int
    seconds: float
    engine: str

    @property
    def complete(self) -> bool:
        """True if every member has a result."""
        return self.table is not None


def run_sweep(
    family: Family,
    out: str | Path,
    *,
    engine: Engine | Callable[[], Engine] | None = None,
    chunk: int | None = None,
    timeout: float = TIMEOUT,
    progress: Progress | None = None,
) -> SweepOutcome:
    """Classify every member of a family into a results folder, resuming what is there.

    Parameters
    ----------
    family : Family
    out : path
        The results folder (`store.ResultStore`).
    engine : ProcessEngine, DaskEngine or a callable returning one, optional
        Where tasks run (default: worker processes on all cores); a callable is called
        only if something is left to do, and its engine closed at the end. An engine
        passed in is not closed here.
    chunk : int, optional
        Members per task (default: enough tasks to keep every worker busy, at most
        `MAX_CHUNK`).
    timeout : float
        Time limit of each member, seconds.
    progress : Progress, optional
        Progress bar (default: one on stderr).

    Returns
    -------
    SweepOutcome

    Raises
    ------
    InputError
        If the folder holds another family's results (nothing is written), another
        sweep is writing into it, or the engine cannot be started (unreachable scheduler).
    KeyboardInterrupt
        After writing every finished result and stopping the engine.
    """
    store = ResultStore.open(out, family)
    with store.writing() as lock:
        bar = progress or Progress(family.size)
        if lock.taken_over is not None:
            dead = lock.taken_over
            bar.message(
                f"loopmodes: sweep: the sweep that was writing into {out} (process "
                f"{dead.pid} on {dead.host}) is gone; its lock is taken over"
            )
        return _run(store, family, out, engine, bar, chunk, timeout)


def _run(store, family, out, engine, bar, chunk, timeout) -> SweepOutcome:
    done = store.done()
    todo = np.ones(family.size, dtype=bool)
    todo[done] = False
    pending = np.flatnonzero(todo)
    bar.resume(len(done))
    if not len(pending):
        bar.close()
        return SweepOutcome(store.finish(), 0, len(done), 0.0, "")
    owned = not isinstance(engine, ProcessEngine | DaskEngine)
    runner = engine if not owned else (engine or ProcessEngine)()
    try:
        size = chunk or _chunk_size(len(pending), runner.workers)
        start = time.monotonic()
        bar.message(
            f"loopmodes: sweep: {len(pending)} of {family.size} architectures to classify on "
            f"{runner.description}, {size} per task"
            + (f" ({len(done)} already in {out})" if len(done) else "")
        )

        def write(rows: list[dict]) -> None:
            store.write(rows)
            bar.advance(len(rows))

        runner.run(_chunks(family, pending, size, timeout), write)
        seconds = time.monotonic() - start
    except KeyboardInterrupt:
        bar.message(
            f"loopmodes: sweep interrupted: {bar.done} of {family.size} architectures are in "
            f"{out}; run the same command again to finish"
        )
        raise
    finally:
        bar.close()
        if owned:
            runner.close()
    return SweepOutcome(store.finish(), bar.computed, len(done), seconds, runner.description)


def _chunk_size(pending: int, workers: int) -> int:
    return max(1, min(MAX_CHUNK, math.ceil(pending / (TASKS_PER_WORKER * workers))))


def _chunks(family: Family, indices: np.ndarray, size: int, timeout: float) -> Iterator[Chunk]:
    text = family.mechanism_text
    for start in range(0, len(indices), size):
        members = tuple((m.index, m.values) for m in family.members(indices[start : start + size]))
        yield Chunk(text, family.source, members, timeout)
