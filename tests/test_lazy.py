"""Public names imported on first use (loopmodes.lazy), in a fresh interpreter each."""

from __future__ import annotations

import subprocess
import sys


def run(code: str) -> str:
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    return done.stdout.strip()


def test_a_lazy_name_that_is_also_a_submodule_gives_the_function():
    # loopmodes.analysis.analyze is both a module and the function the package exports
    code = "from loopmodes.analysis import analyze; print(type(analyze).__name__)"
    assert run(code) == "function"


def test_package_names_resolve_to_what_they_name():
    code = (
        "import loopmodes; "
        "print(loopmodes.solve.__module__, loopmodes.Solutions.__name__, "
        "loopmodes.GeneralBatch.__name__)"
    )
    assert run(code) == "loopmodes.solving Solutions GeneralBatch"
