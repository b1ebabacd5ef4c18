"""Run a sweep: every member of a family not yet in the results folder, in tasks.

Tasks are chunks of members (`tasks.Chunk`), sized by measured time (`sizing`), run by
an engine (`engines`); the rows of each task are written to the folder as soon as it
finishes (`store`), so an interruption loses only work in progress, and running the same
sweep again computes only what is missing, and what a larger time limit (or
``retry_failed``) asks to be computed again. The members are taken one task at a time
from the family (never the whole list).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from loopmodes.sweep.classify import TIMEOUT
from loopmodes.sweep.engines import DaskEngine, ProcessEngine
from loopmodes.sweep.family import Family
from loopmodes.sweep.progress import Progress, duration
from loopmodes.sweep.sizing import TaskSizer, chunks
from loopmodes.sweep.store import ResultStore

BLOCK = 65536
"""Members looked at together when listing the pending ones."""

Engine = ProcessEngine | DaskEngine


@dataclass(frozen=True)
class SweepOutcome:
    """What one run of a sweep did.

    Attributes
    ----------
    table : pyarrow.Table or None
        Every member's result, sorted (None if the run ended before all were done).
    computed : int
        Members classified in this run (``recomputed`` included).
    skipped : int
        Members already in the folder (and not computed again).
    seconds : float
        Wall time from the first task sent to the last result received (0 if none).
    engine : str
        Where the tasks ran ("" if nothing was computed).
    recomputed : int
        Members in the folder computed again: timed out under a smaller limit, or failed
        (``retry_failed``).
    """

    table: object
    computed: int
    skipped: int
    seconds: float
    engine: str
    recomputed: int = 0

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
    retry_failed: bool = False,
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
        Members per task (default: sized by the measured time, `sizing.TaskSizer`).
    timeout : float
        Time limit of each member, seconds. Members stored as timed out under a smaller
        limit are computed again.
    retry_failed : bool
        Also compute again the members stored as failed (status ``error``) or timed out.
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
        return _run(store, family, out, engine, bar, chunk, timeout, retry_failed)


def _run(store, family, out, engine, bar, chunk, timeout, retry_failed) -> SweepOutcome:
    stored = store.table()
    done = stored["member"].to_numpy()
    redo = store.redo(timeout, failed=retry_failed, table=stored)
    again = np.union1d(redo["timeout"], redo["error"])
    pending = family.size - len(done) + len(again)
    bar.resume(len(done) - len(again))
    if not pending:
        bar.close()
        return SweepOutcome(store.finish(), 0, len(done), 0.0, "")
    owned = not isinstance(engine, ProcessEngine | DaskEngine)
    runner = engine if not owned else (engine or ProcessEngine)()
    try:
        sizer = TaskSizer(runner.workers, pending, fixed=chunk)
        bar.message(
            f"loopmodes: sweep: {family.size:,} architectures, {pending:,} to classify on "
            f"{runner.description}; {sizer.describe()}"
            + (f" ({len(done) - len(again)} already in {out})" if len(done) > len(again) else "")
        )
        if len(again):
            bar.message(_recompute_message(redo, timeout, retry_failed))
        bar.message(_first_estimate(stored, again, pending, runner.workers))
        start = time.monotonic()
        bar.show()

        def write(rows: list[dict]) -> None:
            store.write(rows)
            sizer.record(rows)
            mean = sizer.member_seconds
            bar.advance(len(rows), pace=mean / sizer.workers if mean else None)

        members = pending_members(family.size, done, again)
        runner.run(chunks(family, members, sizer, timeout), write)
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
    return SweepOutcome(
        store.finish(), bar.computed, len(done) - len(again), seconds, runner.description,
        recomputed=len(again),
    )  # fmt: skip


def pending_members(size: int, done: np.ndarray, again: np.ndarray) -> Iterator[int]:
    """Member indices without a result (not in ``done``) or to compute again (in
    ``again``), in order, listed `BLOCK` at a time.

    Parameters
    ----------
    size : int
        Members of the family.
    done, again : numpy.ndarray
        Sorted member indices.
    """
    for start in range(0, size, BLOCK):
        stop = min(size, start + BLOCK)
        todo = np.ones(stop - start, dtype=bool)
        todo[_between(done, start, stop) - start] = False
        todo[_between(again, start, stop) - start] = True
        yield from (start + np.flatnonzero(todo)).tolist()


def _between(indices: np.ndarray, start: int, stop: int) -> np.ndarray:
    return indices[np.searchsorted(indices, start) : np.searchsorted(indices, stop)]


def _recompute_message(redo: dict, timeout: float, retry_failed: bool) -> str:
    parts = []
    if len(redo["timeout"]):
        why = "timed out" if retry_failed else f"timed out under a limit below {timeout:g} s"
        parts.append(f"{len(redo['timeout'])} that {why}")
    if len(redo["error"]):
        parts.append(f"{len(redo['error'])} that failed")
    return "loopmodes: sweep: computing again " + " and ".join(parts)


def _first_estimate(stored, again: np.ndarray, pending: int, workers: int) -> str:
    """The first estimate of the time the sweep takes: from the members already stored,
    if any, else a word on when it comes."""
    keep = ~np.isin(stored["member"].to_numpy(), again)
    seconds = stored["seconds"].to_numpy(zero_copy_only=False)[keep].astype(float)
    seconds = seconds[np.isfinite(seconds)]
    if not len(seconds):
        return (
            "loopmodes: sweep: first estimate of the time left with the first results "
            "(in seconds: the first tasks hold one member each)"
        )
    left = float(seconds.mean()) * pending / workers
    return (
        f"loopmodes: sweep: first estimate {duration(left)} (at {seconds.mean():.3g} s per "
        f"architecture, the mean of the {len(seconds):,} already done, on {workers} workers)"
    )
