"""Fuzzing the command line: every run ends in time, with exit 0, 2 or a clear 1.

Run: ``python benchmarks/fuzz_cli.py [--count N] [--seed S] [--timeout T] [--cpu K]``

Generates ``--count`` invocations of ``analyze``, ``solve``, ``local``, ``export`` and
``sweep`` on mechanism files it writes: presets mutated (typos in keys, wrong types,
missing fields, huge, tiny, NaN and infinite values, near-degenerate values such as
lengths of 1e-9 and twists near 0 and pi, joints added or removed, broken text), random
valid loops of 3 to 7 revolute and prismatic joints (spherical closures at a point the
chain reaches, planar rigid loops), bad command-line values and output paths that cannot
be written. Each runs through the real command line: a warm parent process (loopmodes
imported once) forks one child per run, which calls ``loopmodes.cli.main(argv)`` with its
standard output and error in files, under ``--timeout T`` of its own.

Checks per run:

- no traceback on standard error (nor an exception escaping a thread);
- exit code 0 or 2, or 1 with a ``loopmodes:`` message (a time limit, an analysis that
  failed on valid input);
- the run ended within ``T`` plus the grace of the command's watchdog
  (`loopmodes.limits.STOP_GRACE`) plus `STARTUP` seconds for the fork and the exit;
  a sweep (whose time limit is per member) within its members' limits plus that grace
  and 20 s for its worker pool;
- a JSON output parses, and every configuration it reports (``theta``, ``samples``,
  ``points``, ``configurations``, ``isolated_in_fibre``) closes the loop within the
  stated ``tolerance * length_scale``, checked by forward kinematics written out here.

Prints the number of runs per command and per outcome, and each failure with a
reproducer (the kept folder of the run and its command line). Exit code 1 if any run
failed. Use ``--cpu K`` to keep the whole campaign (the analyses' external programs
included) on one core.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import random
import shutil
import signal
import sys
import tempfile
import time
import tomllib
from collections import Counter
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core per run, before numpy loads
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
import tomli_w

COMMANDS = ("analyze", "solve", "local", "export", "sweep")
WEIGHTS = {"analyze": 0.3, "solve": 0.25, "local": 0.2, "export": 0.2, "sweep": 0.05}
STARTUP = 2.0
"""Seconds a run may take beyond its limits for the fork, the argument parsing and the
exit (a warm parent: no imports in the child)."""
SLACK = 1.0 + 1e-6
"""Relative slack of the closure check (rounding of the printed floats)."""
PRESETS_WITH_PARAMETERS = {"rrrrs-perpendicular": ("r",), "rrrrs-parallel": ("r",)}


@dataclasses.dataclass
class Case:
    """One invocation: its arguments, the files it needs, what it exercises."""

    command: str
    argv: list[str]
    files: dict[str, str]
    kind: str
    mechanism: str | None = None  # the mechanism argument, for the closure check
    sets: dict[str, str] = dataclasses.field(default_factory=dict)
    members: int = 1  # sweep members (each under its own limit)
    setup: str = ""  # what to prepare in the run folder: "file-parent"


@dataclasses.dataclass
class Outcome:
    """What one run did."""

    code: int | None
    seconds: float
    stdout: str
    stderr: str
    verdict: str  # "ok", "ok-exit2", "ok-timelimit", "ok-exit1", or a failure
    problem: str = ""


# ----- generation ---------------------------------------------------------------------
def preset_texts() -> dict[str, str]:
    """The TOML text of every preset."""
    from loopmodes.model.mechfile import preset_names, preset_text

    return {name: preset_text(name) for name in preset_names()}


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard D-H transform Rz(theta) Tz(d) Tx(a) Rx(alpha), written out."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _pose(rows: list[dict], q) -> np.ndarray:
    """Pose of the last frame; rows hold float alpha, a and d or theta, q the variables."""
    pose = np.eye(4)
    for row, value in zip(rows, q, strict=True):
        if row.get("type") == "prismatic":
            pose = pose @ _dh(row["theta"], value, row["a"], row["alpha"])
        else:
            pose = pose @ _dh(value, row["d"], row["a"], row["alpha"])
    return pose


def _short(x: float) -> float:
    return float(f"{x:.6g}")


def random_spherical(rng: random.Random) -> tuple[str, list[float]]:
    """A loop of 3 to 7 revolute and prismatic joints closed by a spherical joint at a
    point its chain reaches; returns the text and the configuration used (joint units)."""
    n = rng.randint(3, 7)
    rows, q = [], []
    for _ in range(n):
        row = {"alpha": _short(rng.uniform(-math.pi, math.pi)), "a": _short(rng.uniform(0.2, 2))}
        if rng.random() < 0.25:
            row.update(type="prismatic", theta=_short(rng.uniform(-math.pi, math.pi)))
            q.append(_short(rng.uniform(-1.5, 1.5)))
        else:
            row["d"] = _short(rng.uniform(-1, 1))
            q.append(_short(rng.uniform(-math.pi, math.pi)))
        rows.append(row)
    if rng.random() < 0.3:  # a near-degenerate value somewhere
        k = rng.randrange(n)
        key = rng.choice(["a", "alpha"])
        rows[k][key] = rng.choice([1e-9, -1e-9, 0, math.pi - 1e-9, 1e-6])
    center = _pose(rows, q)[:3, 3]
    data = {
        "name": f"random-spherical-{n}",
        "angle_unit": "rad",
        "joints": rows,
        "closure": {"type": "spherical", "center": [float(c) for c in center]},
    }
    return tomli_w.dumps(data), q


def random_planar(rng: random.Random) -> tuple[str, list[float] | None]:
    """A planar rigid loop of 4 to 7 revolute joints whose longest link is shorter than
    the sum of the others (it closes), sometimes with equal links."""
    n = rng.randint(4, 7)
    lengths = [
        rng.choice([1, 2, 3, 1.5, 0.5, 1e-9]) if rng.random() < 0.3 else _short(rng.uniform(0.3, 3))
        for _ in range(n)
    ]
    longest = max(lengths)
    if longest >= sum(lengths) - longest:
        lengths[lengths.index(longest)] = _short(0.9 * (sum(lengths) - longest))
    twists = [rng.choice([0, 0, 0, "pi"]) for _ in lengths]
    if twists.count("pi") % 2:  # an odd number of flips leaves the last frame upside down
        twists[twists.index("pi")] = 0
    rows = [{"alpha": t, "a": a, "d": 0} for t, a in zip(twists, lengths, strict=True)]
    data = {"name": f"random-planar-{n}", "joints": rows, "closure": {"type": "rigid"}}
    return tomli_w.dumps(data), None


def random_spatial_rigid(rng: random.Random) -> tuple[str, list[float] | None]:
    """A random rigid loop (generically it closes nowhere, or is rigid)."""
    n = rng.randint(3, 7)
    rows = []
    for _ in range(n):
        row = {
            "alpha": rng.choice([0, "pi/2", "-pi/2", _short(rng.uniform(-3, 3))]),
            "a": rng.choice([0, 1, _short(rng.uniform(0.1, 2))]),
        }
        if rng.random() < 0.3:
            row.update(type="prismatic", theta=rng.choice([0, "pi/2"]))
        else:
            row["d"] = rng.choice([0, _short(rng.uniform(-1, 1))])
        rows.append(row)
    data = {"name": f"random-rigid-{n}", "joints": rows, "closure": {"type": "rigid"}}
    return tomli_w.dumps(data), None


STRANGE = [
    1e-9,
    -1e-9,
    1e-100,
    1e-101,
    1e-300,
    1e12,
    1e13,
    1e300,
    0,
    -0.0,
    math.nan,
    math.inf,
    -math.inf,
    "nan",
    "inf",
    "1e-9",
    "pi - 1e-9",
    "pi/2 + 1e-9",
    "1e-120",
    "1e121",
    "sqrt(-1)",
    "1/0",
    "acos(2)",
    "r*1e11",
    "",
    "x",
    True,
    [1, 2],
    {"a": 1},
    "pi",
    "2*pi",
    "3.14159265358979",
    1e-12,
    7,
]


def _typo(key: str, rng: random.Random) -> str:
    if len(key) > 1 and rng.random() < 0.5:
        k = rng.randrange(len(key))
        return key[:k] + key[k + 1 :]
    return key + rng.choice("sx_") if rng.random() < 0.5 else key.upper()


def mutate(text: str, rng: random.Random) -> tuple[str, str]:
    """A mutated mechanism text and the name of the mutation."""
    data = tomllib.loads(text)
    how = rng.choice(
        [
            "value",
            "value",
            "value",
            "typo",
            "type",
            "missing",
            "joints",
            "closure",
            "text",
            "degenerate",
            "degenerate",
        ]
    )
    joints = data.get("joints", [])
    if how in ("value", "degenerate", "type") and joints:
        row = rng.choice(joints)
        keys = [k for k in row if k != "type"] or ["a"]
        key = rng.choice(keys)
        if how == "degenerate":
            row[key] = rng.choice([1e-9, -1e-9, 1e-100, 0, "pi - 1e-9", "1e-9", "pi/2"])
        elif how == "type":
            row[key] = rng.choice([True, [1, 2, 3], {"x": 1}, "1 +", "theta1"])
        else:
            row[key] = rng.choice(STRANGE)
    elif how == "typo":
        table = rng.choice([data, *(joints or [data]), data.get("closure", data)])
        if table:
            key = rng.choice(list(table))
            table[_typo(key, rng)] = table.pop(key)
    elif how == "missing":
        table = rng.choice([data, *(joints or [data])])
        if table:
            table.pop(rng.choice(list(table)))
    elif how == "joints" and joints:
        if rng.random() < 0.5:
            joints.pop(rng.randrange(len(joints)))
        else:
            joints.insert(rng.randrange(len(joints)), dict(rng.choice(joints)))
    elif how == "closure":
        closure = data.setdefault("closure", {})
        closure["type"] = rng.choice(["spherical", "rigid", "sphericl", "planar", 3])
        if rng.random() < 0.5:
            closure["center"] = rng.choice(
                [[1, 0, 0], [0, 0], ["r", 0, 0], [1e12, 0, 0], [math.nan, 0, 0], "origin"]
            )
        elif rng.random() < 0.5:
            closure.pop("center", None)
    if how == "text":
        lines = text.splitlines()
        k = rng.randrange(len(lines))
        choice = rng.random()
        if choice < 0.4:
            del lines[k]
        elif choice < 0.7:
            lines.insert(k, lines[k])
        else:
            lines[k] = lines[k][: rng.randrange(len(lines[k]) + 1)] + rng.choice(["=", "[", '"'])
        return "\n".join(lines) + "\n", how
    try:
        return tomli_w.dumps(data), how
    except (TypeError, ValueError):  # e.g. a value tomli_w cannot write
        return text.replace("alpha", "alpah", 1), "typo"


def _degrees(q: list[float], text: str) -> list[str]:
    """A configuration in command-line units (degrees for revolute joints), 4 decimals."""
    kinds = [row.get("type", "revolute") for row in tomllib.loads(text)["joints"]]
    return [
        f"{math.degrees(v) if k == 'revolute' else v:.4f}" for v, k in zip(q, kinds, strict=True)
    ]


def _mechanism(rng: random.Random, presets: dict[str, str]):
    """A mechanism text for a case: (text, kind, configuration or None, preset name or None)."""
    choice = rng.random()
    if choice < 0.25:
        text, q = random_spherical(rng)
        return text, "valid:random-spherical", q, None
    if choice < 0.35:
        text, q = random_planar(rng)
        return text, "valid:random-planar", q, None
    if choice < 0.42:
        text, q = random_spatial_rigid(rng)
        return text, "valid:random-rigid", q, None
    name = rng.choice(sorted(presets))
    if choice < 0.55:
        return presets[name], f"preset:{name}", None, name
    text, how = mutate(presets[name], rng)
    return text, f"mutated:{how}", None, name


def _sets(rng: random.Random, preset: str | None) -> list[str]:
    if preset not in PRESETS_WITH_PARAMETERS or rng.random() < 0.6:
        return []
    value = rng.choice(
        ["2.5", "0", "1e-9", "-1", "1e12", "nan", "inf", "1e-101", "x", "2", "sqrt(2)", "1e300"]
    )
    name = rng.choice(["r", "r", "R", "q"])
    return [f"{name}={value}"] if rng.random() < 0.95 else ["r"]


def generate(count: int, seed: int, timeout: float, commands=COMMANDS) -> list[Case]:
    """``count`` seeded cases over ``commands``."""
    rng = random.Random(seed)
    presets = preset_texts()
    names = [c for c in commands if c in WEIGHTS]
    weights = [WEIGHTS[c] for c in names]
    return [_case(rng.choices(names, weights)[0], rng, presets, timeout) for _ in range(count)]


def _case(command: str, rng: random.Random, presets, timeout: float) -> Case:
    if command == "sweep":
        return _sweep_case(rng, presets)
    text, kind, q, preset = _mechanism(rng, presets)
    sets = _sets(rng, preset)
    files = {"mech.toml": text}
    argv = [command, "mech.toml", "--timeout", f"{timeout:g}"]
    for item in sets:
        argv += ["--set", item]
    n = len(tomllib.loads(text).get("joints", [])) if _parses(text) else 4
    setup = ""
    if command == "analyze":
        if rng.random() < 0.7:
            argv.append("--json")
        if rng.random() < 0.2:
            argv += [
                "--engine",
                rng.choice(
                    [
                        "auto",
                        "elimination",
                        "msolve",
                        "singular",
                        "witness",
                        "modular",
                        "structured",
                    ]
                ),
            ]
        if rng.random() < 0.04:
            out, setup = rng.choice(
                [
                    ("blocker", "file-parent"),
                    ("blocker/sub", "file-parent"),
                    ("/sys/loopmodes-fuzz", ""),
                    ("/proc/version/x", ""),
                ]
            )
            argv += ["--out", out]
    elif command == "solve":
        if rng.random() < 0.5:
            argv += [
                "--theta1",
                *[
                    rng.choice(["0", "45", "30", "-90", "180", "1e6", "-45", "60", "nan", "12.5"])
                    for _ in range(rng.randint(1, 3))
                ],
            ]
        else:
            for _ in range(rng.choice([1, 1, 2, 3])):
                name = rng.choice(["theta1", "theta2", "theta3", "d2", "theta9", "x"])
                argv += [
                    "--input",
                    f"{name}={rng.choice(['30', '0', '-45', '1e300', 'nan', 'a', '90'])}",
                ]
        if rng.random() < 0.7:
            argv.append("--json")
    elif command == "local":
        if q is not None and rng.random() < 0.8:
            values = _degrees(q, text)
        else:
            values = [
                rng.choice(["0", "90", "-90", "180", "45", "1e9", "nan"])
                for _ in range(n + rng.choice([0, 0, 0, 1, -1]))
            ]
        argv += ["--theta", *values] if values else ["--theta"]
        if rng.random() < 0.7:
            argv.append("--json")
    elif command == "export":
        suffix = rng.choice([".xml", ".glb", ".gltf", ".xml", ".txt", ""])
        target = rng.choice(["out/m", "m", "blocker/m", "/sys/m", "deep/er/m"])
        if target.startswith("blocker"):
            setup = "file-parent"
        argv.insert(2, target + suffix)
        if q is not None and rng.random() < 0.6:
            argv += ["--theta", *_degrees(q, text)]
        elif rng.random() < 0.5:
            argv += ["--theta1", rng.choice(["0", "30", "45", "90"])]
    return Case(
        command,
        argv,
        files,
        kind,
        "mech.toml",
        dict(s.partition("=")[::2] for s in sets if "=" in s),
        setup=setup,
    )


def _parses(text: str) -> bool:
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return False
    return True


def _sweep_case(rng: random.Random, presets) -> Case:
    """A small family (two or three members, each under a short limit)."""
    kind = rng.choice(["base-r", "base-r", "planar", "bad"])
    if kind == "base-r":
        base = rng.choice(["rrrrs-perpendicular", "rrrrs-parallel"])
        values = rng.sample([1, 2, "1/2", 3, 0, "1e-9"], 2)
        text = tomli_w.dumps({"name": "fam", "base": base, "parameters": {"r": {"values": values}}})
        members = 2
    elif kind == "planar":
        text = tomli_w.dumps(
            {
                "name": "planar-fam",
                "parameters": {"b": {"from": 1, "to": 2, "count": 2}},
                "joints": [
                    {"alpha": 0, "a": 1, "d": 0},
                    {"alpha": 0, "a": "b", "d": 0},
                    {"alpha": 0, "a": 1, "d": 0},
                    {"alpha": 0, "a": 2, "d": 0},
                ],
                "closure": {"type": "rigid"},
            }
        )
        members = 2
    else:
        text, _ = mutate(
            tomli_w.dumps(
                {
                    "name": "fam",
                    "base": "rrrrs-perpendicular",
                    "parameters": {"r": {"values": [1, 2]}},
                }
            ),
            rng,
        )
        members = 2
    limit = 3
    argv = ["sweep", "fam.toml", "--out", "res", "--workers", "1", "--timeout", str(limit)]
    if rng.random() < 0.5:
        argv.append("--json")
    return Case("sweep", argv, {"fam.toml": text}, f"sweep:{kind}", members=members)


# ----- running ------------------------------------------------------------------------
def run_case(case: Case, folder: Path, timeout: float, grace: float) -> Outcome:
    """Run one case in a forked child of this (warm) process, in ``folder``."""
    from loopmodes.limits import kill_tree

    folder.mkdir(parents=True, exist_ok=True)
    for name, text in case.files.items():
        (folder / name).write_text(text, encoding="utf-8")
    if case.setup == "file-parent":
        (folder / "blocker").write_text("a file where a folder is expected\n")
    out_path, err_path = folder / "stdout.txt", folder / "stderr.txt"
    sys.stdout.flush()
    sys.stderr.flush()
    start = time.monotonic()
    pid = os.fork()
    if pid == 0:  # the child: one command line, then leave
        code = 1
        try:
            os.setpgid(0, 0)
            os.chdir(folder)
            out = os.open(out_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            err = os.open(err_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(out, 1)
            os.dup2(err, 2)
            # Python's streams too (under pytest they are not the file descriptors)
            sys.stdout = open(1, "w", encoding="utf-8", closefd=False)
            sys.stderr = open(2, "w", encoding="utf-8", closefd=False)
            from loopmodes.cli import main

            try:
                code = main(list(case.argv))
            except SystemExit as exc:  # argparse
                code = exc.code if isinstance(exc.code, int) else 2
            except BaseException:
                import traceback

                traceback.print_exc()
                code = 1
        finally:
            try:
                sys.stdout.flush()
                sys.stderr.flush()
            finally:
                os._exit(code if isinstance(code, int) else 1)
    limit = _limit(case, timeout, grace)
    status = None
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() - start > limit + 10:
            kill_tree(pid)
            os.waitpid(pid, 0)
            status = None
            break
        time.sleep(0.01)
    seconds = time.monotonic() - start
    code = os.waitstatus_to_exitcode(status) if status is not None else None
    stdout = out_path.read_text(errors="replace")
    stderr = err_path.read_text(errors="replace")
    outcome = Outcome(code, seconds, stdout, stderr, "ok")
    judge(case, outcome, limit, folder)
    return outcome


def _limit(case: Case, timeout: float, grace: float) -> float:
    if case.command == "sweep":
        limit = float(case.argv[case.argv.index("--timeout") + 1])
        return case.members * (limit + grace) + 20 + STARTUP  # a worker pool starts too
    return timeout + grace + STARTUP


def judge(case: Case, outcome: Outcome, limit: float, folder: Path) -> None:
    """Fill in the verdict of a run (see the module docstring)."""
    err = outcome.stderr
    if outcome.code is None:
        outcome.verdict, outcome.problem = "hung", f"still running after {limit + 10:.0f} s"
    elif "Traceback (most recent call last)" in err or "Exception in thread" in err:
        outcome.verdict = "traceback"
        outcome.problem = _last_line(err)
    elif outcome.seconds > limit:
        outcome.verdict = "late"
        outcome.problem = f"{outcome.seconds:.1f} s > {limit:.1f} s"
    elif outcome.code == 2:
        outcome.verdict = "ok-exit2"
        if not err.strip():
            outcome.verdict, outcome.problem = "silent-exit2", "exit 2 without a message"
    elif outcome.code == 1:
        if "time limit" in err or "did not finish within" in err:
            outcome.verdict = "ok-timelimit"
        elif "loopmodes:" in err:
            outcome.verdict = "ok-exit1"
        else:
            outcome.verdict, outcome.problem = "bad-exit1", "exit 1 without a message"
    elif outcome.code != 0:
        outcome.verdict, outcome.problem = "bad-exit", f"exit code {outcome.code}"
    elif "--json" in case.argv and case.command != "export":
        problem = check_json(case, outcome.stdout, folder)
        if problem:
            outcome.verdict, outcome.problem = "bad-json", problem


def _last_line(text: str) -> str:
    lines = [line for line in text.splitlines() if line.strip()]
    return lines[-1][:300] if lines else ""


# ----- the closure check --------------------------------------------------------------
CONFIGURATION_KEYS = ("theta", "samples", "points", "configurations", "isolated_in_fibre")


def configurations(doc, n: int) -> list[list[float]]:
    """Every configuration (a list of n numbers) under `CONFIGURATION_KEYS` in a JSON
    document."""
    found: list[list[float]] = []

    def is_point(x) -> bool:
        return isinstance(x, list) and len(x) == n and all(isinstance(v, int | float) for v in x)

    def walk(node) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                if key in CONFIGURATION_KEYS:
                    if is_point(value):
                        found.append(value)
                    elif isinstance(value, list):
                        found.extend(v for v in value if is_point(v))
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(doc)
    return found


def check_json(case: Case, stdout: str, folder: Path) -> str:
    """'' if the JSON parses and every configuration closes the loop, else the problem."""
    try:
        doc = json.loads(stdout)
    except ValueError as exc:
        return f"standard output is not JSON ({exc})"
    if case.mechanism is None:
        return ""
    from loopmodes.model.mechfile import load

    mech = load(folder / case.mechanism, **case.sets)
    dh = mech.dh
    rows = [
        {
            "alpha": float(dh.alpha[k]),
            "a": float(dh.a[k]),
            **(
                {"d": float(dh.d[k])}
                if dh.revolute[k]
                else {"type": "prismatic", "theta": float(dh.theta[k])}
            ),
        }
        for k in range(dh.n)
    ]
    center = np.asarray(dh.closure.center, dtype=float) if dh.closure.type == "spherical" else None
    documents = doc if isinstance(doc, list) else [doc]
    for part in documents:
        tolerance = part.get("tolerance", 1e-9) if isinstance(part, dict) else 1e-9
        scale = part.get("length_scale", mech.length_scale) if isinstance(part, dict) else 1.0
        for q in configurations(part, dh.n):
            pose = _pose(rows, q)
            if center is not None:
                residual = float(np.linalg.norm(pose[:3, 3] - center))
            else:
                rotation = (pose[:3, :3] - np.eye(3)) * scale
                residual = float(np.sqrt(np.sum(pose[:3, 3] ** 2) + np.sum(rotation**2)))
            if not residual <= tolerance * scale * SLACK:
                return (
                    f"configuration {q} does not close the loop: residual {residual:.3g} > "
                    f"{tolerance:g} x {scale:g}"
                )
    return ""


# ----- campaign -----------------------------------------------------------------------
def campaign(cases: list[Case], root: Path, timeout: float, grace: float, *, say=print):
    """Run every case; returns (outcomes, failures as (index, case, outcome, folder))."""
    results, failures = [], []
    started = time.monotonic()
    for index, case in enumerate(cases):
        folder = root / f"case-{index:05d}"
        outcome = run_case(case, folder, timeout, grace)
        results.append((case, outcome))
        if outcome.verdict.startswith("ok"):
            shutil.rmtree(folder, ignore_errors=True)
        else:
            failures.append((index, case, outcome, folder))
            say(f"FAIL {index} {case.command} {case.kind}: {outcome.verdict}: {outcome.problem}")
        if (index + 1) % 250 == 0:
            say(
                f"... {index + 1}/{len(cases)} runs, {len(failures)} failures, "
                f"{time.monotonic() - started:.0f} s"
            )
    return results, failures


def report(results, failures) -> str:
    """Counts per command and outcome, then the failures with reproducers."""
    table = Counter((case.command, outcome.verdict) for case, outcome in results)
    verdicts = sorted({v for _, v in table})
    lines = [
        "runs per command and outcome:",
        "command   " + " ".join(f"{v:>13}" for v in verdicts) + "      total",
    ]
    for command in COMMANDS:
        counts = [table.get((command, v), 0) for v in verdicts]
        if sum(counts):
            lines.append(
                f"{command:<9} " + " ".join(f"{c:>13}" for c in counts) + f" {sum(counts):>10}"
            )
    lines.append(f"total     {len(results)} runs, {len(failures)} failure(s)")
    seconds = Counter()
    for case, outcome in results:
        seconds[case.command] += outcome.seconds
    lines.append(
        "seconds per command: "
        + ", ".join(f"{c} {seconds[c]:.0f}" for c in COMMANDS if c in seconds)
    )
    slowest = max((o.seconds for _, o in results), default=0.0)
    lines.append(f"slowest run: {slowest:.1f} s")
    kinds = Counter(case.kind.split(":")[0] for case, _ in results)
    lines.append("inputs: " + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
    for index, case, outcome, folder in failures:
        lines += [
            "",
            f"failure {index}: {case.command} ({case.kind}): {outcome.verdict}: {outcome.problem}",
            f"  reproduce: cd {folder} && python -m loopmodes {' '.join(map(_quote, case.argv))}",
        ]
    return "\n".join(lines)


def _quote(arg: str) -> str:
    return arg if arg and all(c.isalnum() or c in "-_=./:" for c in arg) else repr(arg)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=5000, help="number of runs (default 5000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the generator")
    parser.add_argument(
        "--timeout", type=float, default=5.0, help="--timeout of each run, seconds (default 5)"
    )
    parser.add_argument(
        "--commands",
        default=",".join(COMMANDS),
        help="comma-separated subset of " + ",".join(COMMANDS),
    )
    parser.add_argument(
        "--keep",
        type=Path,
        default=None,
        help="folder for the runs (failures are kept there; default: a temporary folder)",
    )
    parser.add_argument(
        "--cpu",
        type=int,
        default=None,
        help="run everything on this core only (processor affinity)",
    )
    args = parser.parse_args(argv)
    from loopmodes.limits import STOP_GRACE

    if args.cpu is not None:
        os.sched_setaffinity(0, {args.cpu})
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    root = args.keep or Path(tempfile.mkdtemp(prefix="loopmodes-fuzz-"))
    root.mkdir(parents=True, exist_ok=True)
    cases = generate(args.count, args.seed, args.timeout, tuple(args.commands.split(",")))
    print(
        f"{len(cases)} runs, seed {args.seed}, --timeout {args.timeout:g} s, folder {root}",
        flush=True,
    )
    started = time.monotonic()
    results, failures = campaign(
        cases, root, args.timeout, STOP_GRACE, say=lambda m: print(m, flush=True)
    )
    print(report(results, failures))
    print(f"wall time {time.monotonic() - started:.0f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
