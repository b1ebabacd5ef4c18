"""A small seeded run of the command-line fuzzing (benchmarks/fuzz_cli.py).

30 generated invocations of analyze, solve, local and export (mutated presets, random
loops, bad values and output paths), each through ``loopmodes.cli.main`` in a forked
child under ``--timeout 5``: no traceback, exit code 0 or 2 (or 1 with a message), within
the time limit plus the watchdog's grace, and every configuration of a JSON output
closes the loop by forward kinematics written out in the script.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from loopmodes.limits import STOP_GRACE

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "fuzz_cli.py"
SEED = 13
COUNT = 30
TIMEOUT = 5.0


def _fuzz():
    spec = importlib.util.spec_from_file_location("fuzz_cli", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("fuzz_cli", module)  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def fuzz():
    return _fuzz()


def test_generated_runs_follow_the_exit_code_rules(fuzz, tmp_path):
    cases = fuzz.generate(COUNT, SEED, TIMEOUT, ("analyze", "solve", "local", "export"))
    assert len(cases) == COUNT and {c.command for c in cases} >= {"analyze", "solve"}
    results, failures = fuzz.campaign(cases, tmp_path, TIMEOUT, STOP_GRACE, say=print)
    assert not failures, fuzz.report(results, failures)
    verdicts = {outcome.verdict for _, outcome in results}
    assert "ok" in verdicts and "ok-exit2" in verdicts  # both good and bad input were made


def test_the_checks_catch_what_they_look_for(fuzz, tmp_path):
    """The closure check refuses a configuration that does not close, and a traceback or
    a silent exit code 1 is a failure."""
    case = fuzz.Case("solve", ["solve", "mech.toml", "--json"], {}, "test", "mech.toml")
    (tmp_path / "mech.toml").write_text(fuzz.preset_texts()["planar-parallelogram"])
    # solve planar-parallelogram --input theta1=30 (residual 2e-17)
    closing = ('[{"configurations": [[0.5235987755982988, 2.6179938779914944, '
               '0.5235987755982988, 2.6179938779914944]]}]')  # fmt: skip
    assert fuzz.check_json(case, closing, tmp_path) == ""
    assert "does not close" in fuzz.check_json(case, '[{"theta": [0, 1, 0, 1]}]', tmp_path)
    for stderr, code, verdict in (
        ("Traceback (most recent call last):\n  ...\nValueError: x\n", 1, "traceback"),
        ("", 1, "bad-exit1"),
        ("loopmodes: error: bad\n", 2, "ok-exit2"),
        ("loopmodes: analyze: x did not finish within 5 s\n", 1, "ok-timelimit"),
    ):
        outcome = fuzz.Outcome(code, 0.1, "", stderr, "ok")
        fuzz.judge(case, outcome, 10.0, tmp_path)
        assert outcome.verdict == verdict
