"""Nothing outlives its command: children of a SIGKILLed loopmodes die with it.

Each test starts a real loopmodes process, waits until the child in question (Singular,
msolve, a forked worker) runs, kills the loopmodes process with SIGKILL (no clean-up code
runs) and checks that the child is gone a few seconds later.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from loopmodes.algebra.msolve import find_msolve
from loopmodes.algebra.singular import find_singular
from loopmodes.errors import AnalysisError
from loopmodes.limits import descendants

ROOT = Path(__file__).resolve().parents[1]
GONE_WITHIN = 5.0  # s after the parent's death


def _name(pid: int) -> str | None:
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return None


def _alive(pid: int) -> bool:
    """Running (a zombie waiting for a reaper counts as dead)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _wait_for_child(parent: subprocess.Popen, name: str, seconds: float) -> int:
    """Process id of the first descendant of ``parent`` called ``name``."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if parent.poll() is not None:
            _, err = parent.communicate()
            pytest.fail(f"loopmodes ended before {name} ran: {err[-800:]}")
        for pid in descendants(parent.pid):
            if _name(pid) == name:
                return pid
        time.sleep(0.05)
    pytest.fail(f"no {name} started within {seconds} s")


def _kill_and_check(parent: subprocess.Popen, child: int, name: str) -> None:
    family = descendants(parent.pid)  # for the clean-up should the test fail
    try:
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=10)
        end = time.monotonic() + GONE_WITHIN
        while _alive(child) and time.monotonic() < end:
            time.sleep(0.05)
        assert not _alive(child), f"{name} (pid {child}) outlived the killed loopmodes"
    finally:
        for pid in [child, *family]:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def _start(arguments: list[str]) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, *arguments],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def _have(finder) -> bool:
    try:
        finder(None)
    except AnalysisError:
        return False
    return True


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs Linux /proc")
@pytest.mark.skipif(not _have(find_singular), reason="Singular not installed")
def test_singular_dies_with_a_killed_analyze():
    # Singular's decomposition of a generic 7R runs for minutes (far beyond 60 s)
    loop = "benchmarks/loops/generic-7r.toml"
    command = ["-m", "loopmodes", "analyze", loop, "--engine", "singular", "--timeout", "200"]
    parent = _start(command)
    child = _wait_for_child(parent, "Singular", 60)
    time.sleep(0.5)  # well inside the computation
    assert _alive(child)
    _kill_and_check(parent, child, "Singular")


HARD_MSOLVE = textwrap.dedent(
    """
    import itertools, random
    from fractions import Fraction
    from loopmodes.algebra.msolve import MsolveSystem, run_msolve
    n = 9  # 2^9 solutions of dense quadrics: msolve takes well over 20 s
    rng = random.Random(1)
    monomials = [e for e in itertools.product(range(3), repeat=n) if sum(e) <= 2]
    system = MsolveSystem(
        tuple(f"x{i}" for i in range(n)),
        tuple({e: Fraction(rng.randint(1, 9)) for e in monomials} for _ in range(n)),
    )
    run_msolve(system, timeout=200.0)
    """
)


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs Linux /proc")
@pytest.mark.skipif(not _have(find_msolve), reason="msolve not installed")
def test_msolve_dies_with_its_killed_parent():
    parent = _start(["-c", HARD_MSOLVE])
    child = _wait_for_child(parent, "msolve", 60)
    time.sleep(0.5)
    assert _alive(child)
    _kill_and_check(parent, child, "msolve")


FORKED_WORKER = textwrap.dedent(
    """
    import time
    from loopmodes.limits import Deadline, run_limited
    run_limited(time.sleep, 200, deadline=Deadline.after(300), stage="sleep")
    """
)


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs Linux /proc")
def test_forked_worker_dies_with_its_killed_parent():
    parent = _start(["-c", FORKED_WORKER])
    end = time.monotonic() + 30
    while not descendants(parent.pid) and time.monotonic() < end:
        time.sleep(0.05)
    (child,) = descendants(parent.pid)
    time.sleep(0.3)
    _kill_and_check(parent, child, "the forked worker")


def test_a_child_whose_parent_is_gone_ends_at_once():
    # the race the check after prctl closes: the parent ended before the child set it up
    code = "from loopmodes.lifetime import die_with_parent; die_with_parent(1); print('alive')"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 1
    assert "alive" not in done.stdout


PYTHON_LAUNCHER = textwrap.dedent(
    """
    import os, subprocess, sys, time
    from loopmodes import lifetime
    command = [sys.executable, "-S", "-c", lifetime._LAUNCHER, str(os.getpid())]
    subprocess.Popen([*command, "/bin/sleep", "200"])
    time.sleep(200)
    """
)


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs Linux /proc")
def test_the_python_launcher_also_ties_the_program_to_its_parent():
    """Where setpriv is missing, programs start through a small Python launcher."""
    parent = _start(["-c", PYTHON_LAUNCHER])
    child = _wait_for_child(parent, "sleep", 30)
    _kill_and_check(parent, child, "sleep started by the Python launcher")
