"""One time budget for a whole command, and stages that cannot outlive it.

A `Deadline` is a point on the monotonic clock. Every command creates one from its
``--timeout`` and hands it down; each stage either checks it between steps
(`Deadline.check`) or, when the stage is a single call that cannot be interrupted (a
SymPy factorisation, a Gröbner basis), runs in a forked child process that is killed
when the budget is spent (`run_limited`). Both raise `TimeLimitExceeded`, so the caller
can fall back to a route that does finish and say which route answered.

A command also runs under a `Watchdog`: at the deadline it interrupts the main thread
(`TimeLimitExceeded` raised from a SIGALRM handler, between two Python bytecodes), and if
the command is still running a grace period later (stuck inside one C call) it prints a
message and ends the process. So no input can make a command run without limit.

Typical use::

    deadline = Deadline.after(60.0)
    try:
        exact = run_limited(factor_exactly, mech, deadline=deadline.share(0.5), stage="factor")
    except TimeLimitExceeded:
        exact = None  # fall back, and say so in the output
"""

from __future__ import annotations

import math
import os
import pickle
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from loopmodes.errors import AnalysisError
from loopmodes.lifetime import die_with_parent

DEFAULT_TIMEOUT = 300.0
"""Default budget of one command, seconds (``--timeout``)."""
RUN_TIMEOUT = 60.0
"""Default time limit of one run of an external program (a Singular job) and of a
family's background check, seconds, when no command budget is given."""
STOP_GRACE = 5.0
"""Seconds after its deadline by which a command stuck inside one call is ended."""

_T = TypeVar("_T")

SHORTEST_WAIT = 1e-3
"""Seconds: the shortest time limit handed to a timer, solver or subprocess (a spent
deadline still gets this much, so that the call ends by timing out, not on a zero limit)."""


class TimeLimitExceeded(AnalysisError):
    """A stage did not finish within its share of the time budget.

    Attributes
    ----------
    stage : str
        What was running (e.g. ``"structured route"``).
    seconds : float
        The budget the stage had, seconds.
    """

    def __init__(self, stage: str, seconds: float):
        self.stage = stage
        self.seconds = seconds
        super().__init__(f"{stage} did not finish within {seconds:.3g} s")


@dataclass(frozen=True)
class Deadline:
    """A point in time by which work must be done.

    Attributes
    ----------
    at : float
        ``time.monotonic()`` value of the deadline (``inf``: no limit).
    seconds : float
        The budget it was created with, seconds (for messages).
    """

    at: float
    seconds: float

    @classmethod
    def after(cls, seconds: float | None) -> Deadline:
        """A deadline ``seconds`` from now; None or ``inf`` means no limit."""
        if seconds is None or math.isinf(seconds):
            return cls(math.inf, math.inf)
        if not seconds > 0:
            raise ValueError(f"expected a positive number of seconds, got {seconds!r}")
        return cls(time.monotonic() + float(seconds), float(seconds))

    @classmethod
    def none(cls) -> Deadline:
        """No limit."""
        return cls(math.inf, math.inf)

    def remaining(self) -> float:
        """Seconds left (``inf`` without a limit, 0.0 once passed)."""
        return max(0.0, self.at - time.monotonic())

    def expired(self) -> bool:
        """True once the deadline has passed."""
        return time.monotonic() >= self.at

    def check(self, stage: str) -> None:
        """Raise `TimeLimitExceeded` for ``stage`` if the deadline has passed."""
        if self.expired():
            raise TimeLimitExceeded(stage, self.seconds)

    def share(self, fraction: float, *, at_most: float | None = None) -> Deadline:
        """A deadline for a sub-stage: ``fraction`` of the time left, optionally capped.

        Parameters
        ----------
        fraction : float
            In (0, 1].
        at_most : float, optional
            Upper bound of the sub-stage's budget, seconds.
        """
        left = self.remaining()
        budget = left * fraction
        if at_most is not None:
            budget = min(budget, at_most)
        if math.isinf(budget):
            return Deadline.none()
        return Deadline(time.monotonic() + budget, budget)

    def earliest(self, other: Deadline) -> Deadline:
        """The earlier of two deadlines."""
        return self if self.at <= other.at else other


class ProcessClock:
    """The processor time a child process has used, for budgets that must not depend on
    how busy the machine is (``time.monotonic`` runs on while the child waits for a core).

    The process that runs the child sets `pid` once it has started it; `seconds` reads
    user plus system time of the child and of its reaped children from ``/proc`` (Linux),
    and falls back to the wall time since the start where ``/proc`` is not readable.
    """

    def __init__(self) -> None:
        self.pid: int | None = None
        self._started: float | None = None
        self._last = 0.0

    def start(self, pid: int) -> None:
        """Record the child's process id (called by the runner right after the start)."""
        self.pid = pid
        self._started = time.monotonic()

    def seconds(self) -> float:
        """Processor seconds used so far (0.0 before the start; the last value read once
        the child has ended)."""
        if self.pid is None:
            return 0.0
        try:
            with open(f"/proc/{self.pid}/stat", encoding="ascii") as handle:
                fields = handle.read().rsplit(")", 1)[1].split()
            ticks = sum(int(fields[k]) for k in (11, 12, 13, 14))
            self._last = ticks / os.sysconf("SC_CLK_TCK")
        except (OSError, ValueError, IndexError):
            if self._last == 0.0 and self._started is not None and not os.path.isdir("/proc"):
                return time.monotonic() - self._started
        return self._last


def processor_seconds() -> float:
    """Processor time of this process (all threads) and of its ended children, seconds:
    what a computation has cost, whatever else the machine is doing."""
    children = os.times()
    return time.process_time() + children.children_user + children.children_system


class ProcessorAllowance:
    """Processor seconds for one stage, within a wall-clock deadline.

    The stage's own processor time (this process, all threads) and that of the programs
    it runs, each reported as it ends (`add_child`; a program is also stopped once it
    alone has used what was left when it started). A busy machine makes the stage take
    longer, not stop elsewhere. Where a `Deadline` is expected, it stands for one:
    `expired` and `remaining` (the wall clock's).

    Parameters
    ----------
    seconds : float
        The allowance, processor seconds.
    deadline : Deadline
        The wall-clock bound (the command's budget).
    """

    def __init__(self, seconds: float, deadline: Deadline) -> None:
        self.seconds = float(seconds)
        self.deadline = deadline
        self._start = time.process_time()
        self._children = 0.0
        self._lock = threading.Lock()

    def add_child(self, seconds: float) -> None:
        """Count the processor time of a program this stage ran."""
        with self._lock:
            self._children += float(seconds)

    def spent(self) -> float:
        """Processor seconds used so far."""
        with self._lock:
            return time.process_time() - self._start + self._children

    def left(self) -> float:
        """Processor seconds left (0 when used up)."""
        return max(self.seconds - self.spent(), 0.0)

    def expired(self) -> bool:
        """True when the allowance is used up or the wall-clock deadline has passed."""
        return self.deadline.expired() or self.left() <= 0.0

    def remaining(self) -> float:
        """Wall-clock seconds left (of the deadline)."""
        return self.deadline.remaining()


def run_limited(
    function: Callable[..., _T],
    *args: Any,
    deadline: Deadline,
    stage: str,
    **kwargs: Any,
) -> _T:
    """Call ``function(*args, **kwargs)`` in a forked child that dies at the deadline.

    For work that cannot check a deadline itself (one long SymPy call). The child's
    return value comes back pickled; an exception raised in the child is raised here.
    Without a limit (``deadline.at`` infinite) or where ``fork`` is unavailable, the
    function runs in this process.

    Parameters
    ----------
    function : callable
        Must return a picklable value.
    deadline : Deadline
    stage : str
        Name of the stage, for the error.

    Raises
    ------
    TimeLimitExceeded
        If the deadline passes first (the child is killed and reaped).
    """
    if math.isinf(deadline.at) or not hasattr(os, "fork"):
        return function(*args, **kwargs)
    deadline.check(stage)
    pid, read_fd = fork_call(function, *args, **kwargs)
    try:
        data = _read_until(read_fd, deadline)
    finally:
        os.close(read_fd)
        if data is None:
            _kill(pid)
    if data is None:
        raise TimeLimitExceeded(stage, deadline.seconds)
    os.waitpid(pid, 0)
    if not data:
        raise AnalysisError(f"{stage}: the worker process died without a result")
    ok, value = pickle.loads(data)
    if ok:
        return value
    raise value


def fork_call(function: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[int, int]:
    """Start ``function(*args, **kwargs)`` in a forked child.

    The child dies with this process (`loopmodes.lifetime.die_with_parent`), sends
    ``pickle.dumps((True, value))`` or ``(False, exception)`` through a pipe and leaves
    without running the parent's clean-up.

    Returns
    -------
    pid : int
    read_fd : int
        Read end of the result pipe (the caller closes it and reaps the child).
    """
    read_fd, write_fd = os.pipe()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # child: compute, send, leave
        os.close(read_fd)
        status = 0
        try:
            die_with_parent(parent)
            try:
                payload = pickle.dumps((True, function(*args, **kwargs)))
            except BaseException as exc:
                payload = pickle.dumps((False, _picklable(exc)))
            with os.fdopen(write_fd, "wb") as pipe:
                pipe.write(payload)
        except BaseException:
            status = 1
        finally:
            os._exit(status)
    os.close(write_fd)
    return pid, read_fd


def _read_until(fd: int, deadline: Deadline) -> bytes | None:
    """Everything the child writes until it closes the pipe; None at the deadline."""
    import selectors

    chunks: list[bytes] = []
    with selectors.DefaultSelector() as selector:
        selector.register(fd, selectors.EVENT_READ)
        while True:
            left = deadline.remaining()
            if left <= 0:
                return None
            if not selector.select(timeout=min(left, 1.0)):
                continue
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                return b"".join(chunks)
            chunks.append(chunk)


def _kill(pid: int) -> None:
    kill_tree(pid)
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass


def kill_tree(pid: int) -> None:
    """SIGKILL a process and every process it started (and their process groups).

    External programs run in their own sessions (Singular, msolve), so killing a worker's
    process group does not reach them; their parent links do. The descendants are found
    (Linux ``/proc``) before anything is killed, since a killed parent's children are
    handed to init at once.

    Parameters
    ----------
    pid : int
    """
    _kill_all([*descendants(pid), pid])


def kill_descendants() -> None:
    """SIGKILL every process this process started (for a worker about to end itself)."""
    _kill_all(descendants(os.getpid()))


def _kill_all(pids: list[int]) -> None:
    """SIGKILL each process and its process group (never this process's own group)."""
    own = os.getpgrp()
    for victim in pids:
        for kill, target in ((os.killpg, _pgid(victim)), (os.kill, victim)):
            if target is None or target <= 1 or target == own:
                continue
            try:
                kill(target, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass


def descendants(pid: int) -> list[int]:
    """Process ids of every descendant of ``pid`` (children first; empty without /proc)."""
    children: dict[int, list[int]] = {}
    try:
        entries = os.listdir("/proc")
    except OSError:
        return []
    for entry in entries:
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", "rb") as handle:
                fields = handle.read().rsplit(b")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(entry))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def _pgid(pid: int) -> int | None:
    try:
        return os.getpgid(pid)
    except (ProcessLookupError, PermissionError):
        return None


def _picklable(exc: BaseException) -> BaseException:
    try:
        pickle.dumps(exc)
        return exc
    except Exception:
        return AnalysisError(f"{type(exc).__name__}: {exc}")


class Watchdog:
    """Ends a command that outlives its deadline.

    At the deadline a SIGALRM handler raises `TimeLimitExceeded` in the main thread (only
    where signals are available and this is the main thread). If the command is still
    running shortly after (stuck inside one call), a daemon thread writes a message to
    standard error and ends the process with exit code 1. A call that holds Python's
    global lock (one long C routine) stops that thread too; so a watcher process forked
    at the start ends the command, and everything it started, with SIGKILL at the latest
    ``grace`` seconds after the deadline. Use it as a context manager around the whole
    command.

    Parameters
    ----------
    deadline : Deadline
    stage : str
        What runs (for the error), e.g. ``"loopmodes analyze"``.
    grace : float
        Seconds after the deadline by which the process is ended.
    """

    def __init__(self, deadline: Deadline, stage: str, *, grace: float = STOP_GRACE):
        self.deadline = deadline
        self.stage = stage
        self.grace = grace
        self._done = threading.Event()
        self._previous = None
        self._watcher: int | None = None

    def __enter__(self) -> Watchdog:
        if math.isinf(self.deadline.at):
            return self
        if threading.current_thread() is threading.main_thread() and hasattr(signal, "SIGALRM"):
            self._previous = signal.signal(signal.SIGALRM, self._interrupt)
            signal.setitimer(signal.ITIMER_REAL, max(self.deadline.remaining(), SHORTEST_WAIT))
        threading.Thread(target=self._last_resort, daemon=True).start()
        if hasattr(os, "fork"):
            self._watcher = _start_watcher(self.deadline.at + self.grace, self._message())
        return self

    def __exit__(self, *exc) -> None:
        self._done.set()
        if self._previous is not None:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self._previous)
            self._previous = None
        if self._watcher is not None:
            pid, self._watcher = self._watcher, None
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except (ProcessLookupError, ChildProcessError):
                pass

    def _interrupt(self, signum, frame) -> None:
        raise TimeLimitExceeded(self.stage, self.deadline.seconds)

    def _message(self) -> str:
        return (
            f"loopmodes: {self.stage} did not finish within the time limit of "
            f"{self.deadline.seconds:g} s (--timeout) and was stopped\n"
        )

    def _last_resort(self) -> None:
        early = self.grace - min(2.0, 0.5 * self.grace)  # before the watcher process
        if self._done.wait(self.deadline.remaining() + early):
            return
        sys.stderr.write(self._message())
        sys.stderr.flush()
        kill_descendants()  # Singular, msolve and workers it started
        os._exit(1)


def _start_watcher(at: float, message: str) -> int:
    """Fork a process that SIGKILLs this one and its descendants at ``at`` (monotonic
    clock), unless it is killed first; returns its process id."""
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the watcher: wait, then end the parent if it is still there
        status = 0
        try:
            die_with_parent(parent)
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
            while (left := at - time.monotonic()) > 0:
                time.sleep(min(left, 60.0))
            os.write(2, message.encode())
            _kill_all([parent, *(p for p in descendants(parent) if p != os.getpid())])
        except BaseException:
            status = 1
        finally:
            os._exit(status)
    return pid
