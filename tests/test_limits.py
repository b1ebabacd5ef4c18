"""The time budget: deadlines, and stages run in a child that dies at the deadline."""

import math
import os
import signal
import time

import pytest

from loopmodes.errors import AnalysisError
from loopmodes.limits import Deadline, ProcessClock, TimeLimitExceeded, Watchdog, run_limited


def _spin_forever():
    while True:
        pass


def _square(x):
    return x * x


def _fail():
    raise ValueError("bad value inside the child")


def test_deadline_share_and_check():
    deadline = Deadline.after(100.0)
    assert 99.0 < deadline.remaining() <= 100.0
    part = deadline.share(0.5, at_most=10.0)
    assert part.seconds == pytest.approx(10.0, abs=0.1)
    assert part.at <= deadline.at
    assert Deadline.none().remaining() == math.inf
    passed = Deadline(time.monotonic() - 1.0, 1.0)
    assert passed.expired()
    with pytest.raises(TimeLimitExceeded, match="factoring did not finish within 1 s"):
        passed.check("factoring")


def test_run_limited_returns_the_value_and_reraises():
    assert run_limited(_square, 7, deadline=Deadline.after(30), stage="square") == 49
    with pytest.raises(ValueError, match="bad value inside the child"):
        run_limited(_fail, deadline=Deadline.after(30), stage="fail")


def test_run_limited_kills_a_stage_that_does_not_end():
    children_before = _children()
    with pytest.raises(TimeLimitExceeded) as caught:
        run_limited(_spin_forever, deadline=Deadline.after(0.5), stage="spin")
    assert isinstance(caught.value, AnalysisError)
    assert caught.value.stage == "spin"
    assert _children() == children_before  # the child was killed and reaped


def _children() -> set[int]:
    me = os.getpid()
    found = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as handle:
                    fields = handle.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == me:
                found.add(int(entry))
    return found


def test_watchdog_interrupts_python_code():
    with pytest.raises(TimeLimitExceeded, match="spinning did not finish"):
        with Watchdog(Deadline.after(0.3), "spinning"):
            _spin_forever()


def test_watchdog_ends_a_process_stuck_in_one_call():
    """Code stuck where the signal cannot reach it (here: SIGALRM blocked, as inside a
    long C call) is ended by the watchdog's thread, with a message and exit code 1."""
    import subprocess
    import sys

    code = (
        "import signal, time\n"
        "from loopmodes.limits import Deadline, Watchdog\n"
        "with Watchdog(Deadline.after(0.5), 'power', grace=4.0):\n"
        "    signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGALRM])\n"
        "    time.sleep(30)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert "power did not finish within the time limit of 0.5 s" in done.stderr


def test_watchdog_ends_a_process_that_holds_the_interpreter_lock():
    """A long C routine that never releases Python's lock (here summing a huge range, a
    minute of work) stops the SIGALRM handler and the watchdog's thread alike; the
    watcher process ends the command by SIGKILL, with the message."""
    import subprocess
    import sys

    code = (
        "from loopmodes.limits import Deadline, Watchdog\n"
        "with Watchdog(Deadline.after(0.5), 'summing', grace=1.0):\n"
        "    sum(range(10**10))\n"
        "print('finished')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == -signal.SIGKILL
    assert "summing did not finish within the time limit of 0.5 s" in done.stderr
    assert "finished" not in done.stdout


def test_watchdog_leaves_no_watcher_behind():
    import subprocess
    import sys

    code = (
        "import os\n"
        "from loopmodes.limits import Deadline, Watchdog, descendants\n"
        "with Watchdog(Deadline.after(60), 'quick'):\n"
        "    inside = len(descendants(os.getpid()))\n"
        "print(inside, len(descendants(os.getpid())))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.stdout.split() == ["1", "0"]  # the watcher while it runs, nothing after


def _start_a_program_in_its_own_session_and_wait():
    import subprocess

    subprocess.run(["sleep", "300"], start_new_session=True, check=False)


def test_a_killed_stage_takes_the_programs_it_started_with_it():
    """External programs run in their own sessions (as Singular and msolve do): killing
    the stage's child at the deadline must end them too, not leave them to init."""
    before = _sleepers()
    with pytest.raises(TimeLimitExceeded):
        run_limited(_start_a_program_in_its_own_session_and_wait, deadline=Deadline.after(1.0),
                    stage="program")  # fmt: skip
    time.sleep(0.2)
    assert _sleepers() == before


def _sleepers() -> set[int]:
    found = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as handle:
                    if handle.read().split(b"\0")[:2] == [b"sleep", b"300"]:
                        found.add(int(entry))
            except OSError:
                continue
    return found


def _child(code: str):
    import subprocess
    import sys

    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)


def test_process_clock_counts_processor_time_not_waiting():
    """A child that works until its own processor clock shows 0.4 s has used at least
    that much (whatever the machine's load, however long that took on the wall clock);
    one that sleeps for 0.6 s has used almost none."""
    busy = _child(
        "import time\nwhile time.process_time() < 0.4: pass\nprint('done', flush=True)\n"
        "time.sleep(30)"
    )
    clock = ProcessClock()
    assert clock.seconds() == 0.0  # not started yet
    clock.start(busy.pid)
    try:
        assert busy.stdout.readline().strip() == "done"
        assert clock.seconds() >= 0.35
    finally:
        busy.kill()
        busy.wait()
    idle = _child(
        "import time\ntime.sleep(0.6)\nprint(time.process_time(), flush=True)\ntime.sleep(30)"
    )
    clock = ProcessClock()
    clock.start(idle.pid)
    own = float(idle.stdout.readline())  # the child's own processor clock after its sleep
    reading = clock.seconds()
    idle.kill()
    _, _, usage = os.wait4(idle.pid, 0)  # the kernel's own account, once it is reaped
    idle.returncode = -9
    assert reading == pytest.approx(usage.ru_utime + usage.ru_stime, abs=0.05)
    # the 0.6 s asleep are not counted: the reading is the child's own processor time
    # (the comparison with the wall clock is in benchmarks/bench_process_clock.py)
    assert reading == pytest.approx(own, abs=0.05)
