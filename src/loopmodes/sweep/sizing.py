"""How many members go into one sweep task: sized by measured time, not by count.

A task's results are stored when the whole task is done, so a task of many slow members
keeps nothing from a sweep interrupted while it runs (32 members of minutes each: Ctrl-C
after 10 s kept 0 results). Tasks start with one member; as results arrive, the mean
time per member is measured and tasks grow (at most doubling from one task to the next)
toward `TARGET` seconds of work, and never beyond `MAX_CHUNK` members. Near the end tasks
shrink again, so that the last ones do not leave workers idle.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator

from loopmodes.sweep.family import Family
from loopmodes.sweep.tasks import Chunk

TARGET = 3.0
"""Seconds of work aimed at per task: short enough that an interruption loses little,
long enough that the forked child of each task (about 0.1 s under load) is paid rarely."""
MAX_CHUNK = 128
"""Largest number of members in one task."""
TASKS_PER_WORKER = 4
"""Tasks per worker at least, for the members still to send (the last tasks to finish
leave workers idle; small tasks lose less time there)."""

_MEAN_FLOOR = 1e-3
"""Seconds: the smallest mean member time a batch size is computed from."""


class TaskSizer:
    """The size of the next task, from the member times measured so far.

    Parameters
    ----------
    workers : int
        Workers the tasks are shared by.
    pending : int
        Members to classify in this run.
    fixed : int, optional
        Members per task, whatever the times (``--chunk``).
    target : float
        Seconds of work per task.
    """

    def __init__(self, workers: int, pending: int, *, fixed: int | None = None, target=TARGET):
        self.workers = max(1, int(workers))
        self.unsent = pending
        self.fixed = fixed
        self.target = target
        self.measured = 0
        self.seconds = 0.0
        self.last = 0

    @property
    def member_seconds(self) -> float | None:
        """Mean seconds per member so far (None before the first result)."""
        return self.seconds / self.measured if self.measured else None

    def next_size(self) -> int:
        """Members in the next task (at least 1); counted as sent."""
        if self.fixed is not None:
            size = self.fixed
        else:
            mean = self.member_seconds
            ideal = 1 if mean is None else max(1, round(self.target / max(mean, _MEAN_FLOOR)))
            balance = math.ceil(self.unsent / (TASKS_PER_WORKER * self.workers))
            size = max(1, min(ideal, 2 * self.last or 1, MAX_CHUNK, balance))
        size = max(1, min(size, self.unsent)) if self.unsent > 0 else size
        self.last = size
        self.unsent -= size
        return size

    def record(self, rows: list[dict]) -> None:
        """Measure the members of a finished task (their ``seconds``)."""
        for row in rows:
            self.measured += 1
            self.seconds += float(row.get("seconds") or 0.0)

    def describe(self) -> str:
        """How tasks are sized, for the first message of a sweep."""
        if self.fixed is not None:
            return f"{self.fixed} per task"
        return f"tasks grow from 1 member toward about {self.target:g} s of work each"


def chunks(
    family: Family, indices: Iterable[int], sizer: TaskSizer, timeout: float
) -> Iterator[Chunk]:
    """The tasks of a sweep, each as large as ``sizer`` says when it is asked for.

    Parameters
    ----------
    family : Family
    indices : iterable of int
        The members to classify, in order (consumed lazily).
    sizer : TaskSizer
    timeout : float
        Time limit of each member, seconds.
    """
    text = family.mechanism_text
    members = iter(indices)
    while True:
        batch = list(itertools.islice(members, sizer.next_size()))
        if not batch:
            return
        values = tuple((m.index, m.values) for m in family.members(batch))
        yield Chunk(text, family.source, values, timeout)
