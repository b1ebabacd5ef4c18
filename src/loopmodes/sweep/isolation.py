"""Run a function over many items in one forked child, each item under its own time limit.

`loopmodes.limits.run_limited` forks one child per call; over thousands of cheap
architectures the fork and the copy-on-write of the parent's memory cost as much as the
work (about 30-80 ms against 30-50 ms). Here one child works through the items in order
and sends each result back as soon as it has it; the parent gives every item its own
deadline, and when one passes it kills the child, reports the item as timed out and
forks a fresh child for the items after it. A child that dies reports its item as
failed and is replaced the same way.

The child pauses the cyclic garbage collector (a collection would walk, and so copy,
every page of the parent's objects), ends itself a second after an item's deadline, and
stops when its parent is gone, so it cannot outlive a killed worker.
"""

from __future__ import annotations

import math
import os
import pickle
import selectors
import signal
import struct
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from loopmodes.errors import AnalysisError
from loopmodes.lifetime import die_with_parent
from loopmodes.limits import TimeLimitExceeded, kill_descendants, kill_tree

_HEADER = struct.Struct("<Q")


def map_limited(
    function: Callable[[Any], Any], items: Sequence[Any], *, seconds: float, stage: str
) -> Iterator[tuple[bool, Any, float]]:
    """``function(item)`` for each item, in order, each within ``seconds``.

    Parameters
    ----------
    function : callable
        Takes one item; returns a picklable value.
    items : sequence
    seconds : float
        Time limit of each item (``inf``: no limit, and no child: run here).
    stage : str
        Name of the work, for `TimeLimitExceeded`.

    Yields
    ------
    ok : bool
        False if the item raised, ran out of time or killed its child.
    value : object
        The result, or the exception (`TimeLimitExceeded` for a time-out).
    elapsed : float
        Seconds the item took (its limit for a time-out).
    """
    if math.isinf(seconds) or not hasattr(os, "fork"):
        for item in items:
            yield _call(function, item)
        return
    start = 0
    while start < len(items):
        child = _Child(function, items, start, seconds)
        try:
            for ok, value, elapsed in child.results(seconds, stage):
                start += 1
                yield ok, value, elapsed
        finally:
            child.stop()


def _call(function, item) -> tuple[bool, Any, float]:
    begin = time.perf_counter()
    try:
        value = function(item)
    except Exception as exc:
        return False, exc, time.perf_counter() - begin
    return True, value, time.perf_counter() - begin


class _Child:
    """One forked child working through ``items[start:]`` (not exported)."""

    def __init__(self, function, items, start: int, seconds: float):
        self.count = len(items) - start
        read, write = os.pipe()
        parent = os.getpid()
        pid = os.fork()
        if pid == 0:  # child: never returns
            os.close(read)
            _serve(function, items[start:], write, parent, seconds)
        os.close(write)
        self.pid, self.fd, self.buffer = pid, read, b""

    def results(self, seconds: float, stage: str) -> Iterator[tuple[bool, Any, float]]:
        with selectors.DefaultSelector() as selector:
            selector.register(self.fd, selectors.EVENT_READ)
            for _ in range(self.count):
                deadline = time.monotonic() + seconds
                message = self._next(selector, deadline)
                if message is None:  # out of time: the caller forks a new child
                    self.stop()
                    yield False, TimeLimitExceeded(stage, seconds), seconds
                    return
                if message is EOFError:
                    self.stop()
                    yield False, AnalysisError(f"{stage}: the child died without a result"), 0.0
                    return
                try:
                    yield pickle.loads(message)
                except Exception as exc:  # e.g. an exception type that cannot be rebuilt
                    yield False, AnalysisError(f"{stage}: unreadable result ({exc})"), 0.0

    def _next(self, selector, deadline: float):
        """The next message; None at the deadline; EOFError if the child ended."""
        while True:
            if len(self.buffer) >= _HEADER.size:
                (size,) = _HEADER.unpack_from(self.buffer)
                if len(self.buffer) >= _HEADER.size + size:
                    message = self.buffer[_HEADER.size : _HEADER.size + size]
                    self.buffer = self.buffer[_HEADER.size + size :]
                    return message
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            if not selector.select(timeout=min(left, 1.0)):
                continue
            chunk = os.read(self.fd, 1 << 20)
            if not chunk:
                return EOFError
            self.buffer += chunk

    def stop(self) -> None:
        if self.fd is None:
            return
        os.close(self.fd)
        self.fd = None
        kill_tree(self.pid)  # Singular and msolve it started too (own sessions)
        try:
            os.waitpid(self.pid, 0)
        except ChildProcessError:
            pass


def _end_itself(signum, frame) -> None:
    """A child past its own limit: end the programs it started, then itself."""
    kill_descendants()
    os._exit(1)


def _serve(function, items, fd: int, parent: int, seconds: float) -> None:
    """The child's life: every item's result down the pipe, then exit."""
    status = 0
    try:
        die_with_parent(parent)
        import gc

        gc.disable()
        signal.signal(signal.SIGALRM, _end_itself)
        with os.fdopen(fd, "wb") as pipe:
            for item in items:
                if os.getppid() != parent:
                    break
                signal.setitimer(signal.ITIMER_REAL, seconds + 1.0)
                ok, value, elapsed = _call(function, item)
                signal.setitimer(signal.ITIMER_REAL, 0)
                try:
                    payload = pickle.dumps((ok, value, elapsed))
                    pickle.loads(payload)
                except Exception as exc:
                    failure = AnalysisError(f"{type(value).__name__}: {value} ({exc})")
                    payload = pickle.dumps((False, failure, elapsed))
                pipe.write(_HEADER.pack(len(payload)) + payload)
                pipe.flush()
    except BaseException:
        status = 1
    finally:
        os._exit(status)
