"""A progress bar on stderr: done / total, rate and estimated time left.

On a terminal the bar is redrawn in place; otherwise (a log file, CI) a line is printed
when the work starts, with the first results (the first estimate of the time left), and
then at most every `LOG_INTERVAL` seconds.
"""

from __future__ import annotations

import math
import sys
import time
from typing import TextIO

WIDTH = 28
LOG_INTERVAL = 10.0
WARM_UP = 20.0
"""Seconds of results before the time left comes from the rate at which they arrive;
until then it comes from the measured seconds per member (`Progress.advance`'s
``pace``): the first rate counts the start of the workers and tasks still running."""


class Progress:
    """Counts architectures as they are classified and shows the bar.

    Parameters
    ----------
    total : int
        Members of the family.
    done : int
        Members already done before this run (resumed).
    stream : file, optional
        Default: ``sys.stderr``.
    label : str
    """

    def __init__(self, total: int, done: int = 0, *, stream: TextIO | None = None, label="sweep"):
        self.total = total
        self.skipped = done
        self.done = done
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.start = time.monotonic()
        self._shown = -math.inf
        self._pace: float | None = None
        self._terminal = bool(getattr(self.stream, "isatty", lambda: False)())

    def resume(self, done: int) -> None:
        """Count ``done`` members as already done before this run (resumed)."""
        self.done += done - self.skipped
        self.skipped = done

    @property
    def computed(self) -> int:
        """Members classified in this run."""
        return self.done - self.skipped

    def rate(self) -> float:
        """Architectures per second in this run."""
        elapsed = time.monotonic() - self.start
        return self.computed / elapsed if elapsed > 0 else 0.0

    def line(self) -> str:
        """The bar as text."""
        fraction = self.done / self.total if self.total else 1.0
        filled = round(WIDTH * fraction)
        rate = self.rate()
        left = self.total - self.done
        warm = time.monotonic() - self.start >= WARM_UP
        if self._pace is not None and not warm:
            eta = duration(left * self._pace)
        else:
            eta = duration(left / rate) if rate > 0 else "?"
        return (
            f"{self.label} [{'#' * filled}{'.' * (WIDTH - filled)}] {self.done}/{self.total} "
            f"({100 * fraction:.0f}%)  {rate:.2f}/s  ETA {eta}"
        )

    def show(self) -> None:
        """Draw the bar now (when the work starts)."""
        self.start = time.monotonic()
        self._draw(time.monotonic())

    def advance(self, count: int, pace: float | None = None) -> None:
        """Count finished architectures and redraw.

        Parameters
        ----------
        count : int
        pace : float, optional
            Seconds of wall time per architecture expected from the times measured so
            far (seconds per member / workers): the time left for the first `WARM_UP`
            seconds.
        """
        first = self.computed == 0
        self.done += count
        if pace is not None:
            self._pace = pace
        now = time.monotonic()
        if first or self._terminal or now - self._shown >= LOG_INTERVAL or self.done == self.total:
            self._draw(now)

    def _draw(self, now: float) -> None:
        if self._terminal:
            self.stream.write("\r" + self.line())
            self.stream.flush()
        else:
            self.stream.write(self.line() + "\n")
            self.stream.flush()
            self._shown = now

    def message(self, text: str) -> None:
        """A line of its own (the bar is redrawn after it)."""
        if self._terminal:
            self.stream.write("\r\033[K")
        self.stream.write(f"{text}\n")
        if self._terminal and self.done < self.total:
            self.stream.write(self.line())
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self._terminal:
            self.stream.write("\n")
            self.stream.flush()


def duration(seconds: float) -> str:
    """A duration as ``M:SS``, ``H:MM:SS`` or ``D days H:MM:SS``."""
    seconds = round(seconds)
    days, seconds = divmod(seconds, 86400)
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    clock = f"{hours}:{minutes:02d}:{secs:02d}" if hours or days else f"{minutes}:{secs:02d}"
    return f"{days} day{'s' if days != 1 else ''} {clock}" if days else clock
