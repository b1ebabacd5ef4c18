"""Child processes that cannot outlive the process that started them.

A command may end in any way: a clean exit, an exception, Ctrl-C, or a SIGKILL from a job
scheduler, ``timeout -s KILL`` or the out-of-memory killer. Only the first ones run any
clean-up code. So every child asks the kernel, as it starts, to be killed when its
parent ends (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``; the setting survives ``exec``).
A chain of children (loopmodes, a forked worker, Singular) then dies link by link.

- `die_with_parent` is called first thing in a forked child (workers, pools).
- `start_program` starts an external program (Singular, msolve) in its own session, so
  that its process group can be killed as a whole, through a launcher that sets the
  parent-death signal before it executes the program.
- `stop_program` kills such a program's process group and reaps it.

Elsewhere than on Linux the parent-death signal is not available; there the time limits
of `loopmodes.limits` and the clean-up on a normal exit remain.
"""

from __future__ import annotations

import ctypes
import functools
import os
import shutil
import signal
import subprocess
import sys
from collections.abc import Callable, Sequence

_PR_SET_PDEATHSIG = 1
"""``prctl`` option: the signal sent to this process when its parent thread ends."""

_REAP = 5.0
"""Seconds to wait for a killed program to be reaped."""


def _prctl() -> Callable[..., int] | None:
    """libc's ``prctl`` (None where there is none: not Linux)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


def _death_signal_setter(parent: int) -> Callable[[], None]:
    """A function to run in a new child: set the parent-death signal, then make sure the
    parent (process id ``parent``) had not already ended before it was set."""
    prctl = _prctl()  # looked up here, in the parent: nothing to load after the fork

    def set_death_signal() -> None:
        if prctl is not None:
            prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        if os.getppid() != parent:  # the parent ended between the fork and the prctl
            os._exit(1)

    return set_death_signal


def die_with_parent(parent: int) -> None:
    """Have this (forked) process killed as soon as its parent ends.

    Call it first thing in a child made with ``os.fork`` or a ``fork`` multiprocessing
    context. If the parent has already ended, this process ends at once.

    Parameters
    ----------
    parent : int
        Process id of the parent, read *before* the fork (``os.getpid()`` there).
    """
    _death_signal_setter(parent)()


def start_program(
    command: Sequence[str],
    *,
    stdin: bool = False,
    env: dict[str, str] | None = None,
) -> subprocess.Popen:
    """Start an external program that dies with this process.

    The program runs in its own session (its process group can be killed as a whole,
    and Ctrl-C at the terminal reaches only loopmodes, which then stops it), with pipes
    for standard output and error (text), and standard input when ``stdin``. It is
    started through a launcher that sets the parent-death signal and then executes it
    (``setpriv --pdeathsig KILL``, else a small Python launcher): code run between fork
    and exec in this process (``preexec_fn``) can deadlock when other threads run, as
    they do while engines race.

    Parameters
    ----------
    command : sequence of str
        Program and arguments.
    stdin : bool
        Open a pipe to the program's standard input.
    env : dict, optional
        Environment of the program (default: this process's).

    Returns
    -------
    subprocess.Popen

    Raises
    ------
    OSError
        If the program cannot be started.
    """
    return subprocess.Popen(
        [*_launcher(os.getpid()), *command],
        stdin=subprocess.PIPE if stdin else subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env=env,
    )


_LAUNCHER = (
    "import ctypes, os, sys\n"
    "ctypes.CDLL(None).prctl(1, 9, 0, 0, 0)\n"  # PR_SET_PDEATHSIG, SIGKILL
    "if os.getppid() != int(sys.argv[1]):\n"
    "    os._exit(1)\n"
    "os.execv(sys.argv[2], sys.argv[2:])\n"
)


def _launcher(parent: int) -> list[str]:
    """The command prefix that starts a program with the parent-death signal set (empty
    where there is none: not Linux)."""
    if not sys.platform.startswith("linux"):
        return []
    setpriv = _setpriv()
    if setpriv is not None:
        return [setpriv, "--pdeathsig", "KILL", "--"]
    return [sys.executable, "-S", "-c", _LAUNCHER, str(parent)]


@functools.cache
def _setpriv() -> str | None:
    """util-linux's ``setpriv`` if it knows ``--pdeathsig`` (a constant of the machine)."""
    path = shutil.which("setpriv")
    if path is None:
        return None
    try:
        done = subprocess.run([path, "--help"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return path if "--pdeathsig" in done.stdout else None


def stop_program(process: subprocess.Popen) -> None:
    """SIGKILL a program started by `start_program` (its whole process group) and reap it."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        process.communicate(timeout=_REAP)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait(timeout=_REAP)
