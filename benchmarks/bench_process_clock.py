"""What `loopmodes.limits.ProcessClock` reads for a child that sleeps, beside the wall clock.

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_process_clock.py``

A child sleeps 0.6 s; the clock (the child's processor time, from /proc) should read far
less than the wall time that passed, whatever the machine's load: the Singular race and
the absPrimdecGTZ seeds rely on it so that a busy machine does not change the answer.
"""

from __future__ import annotations

import subprocess
import sys
import time

from loopmodes.limits import ProcessClock


def main() -> None:
    start = time.monotonic()
    child = subprocess.Popen(
        [sys.executable, "-c", "import time\ntime.sleep(0.6)\nprint('done', flush=True)\n"
         "time.sleep(30)"],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    clock = ProcessClock()
    clock.start(child.pid)
    child.stdout.readline()
    elapsed = time.monotonic() - start
    reading = clock.seconds()
    child.kill()
    child.wait()
    print(f"wall {elapsed:.3f} s, processor clock {reading:.3f} s, "
          f"ratio {reading / elapsed:.3f} (a sleeping child: far below 1)")  # fmt: skip


if __name__ == "__main__":
    main()
