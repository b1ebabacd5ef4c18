"""Command-line interface: a thin shell over the Python API.

Exit codes: 0 success, 1 the analysis failed (or did not finish within ``--timeout``),
2 bad input (file, field, value). Every command runs under one time budget
(``--timeout``, `loopmodes.limits`), the loader included.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from loopmodes import __version__
from loopmodes.analysis.engine_names import engine_choices
from loopmodes.destination import check_file, check_folder, write_atomically, write_text_atomically
from loopmodes.errors import AnalysisError, InputError
from loopmodes.limits import (
    DEFAULT_TIMEOUT,
    STOP_GRACE,
    Deadline,
    TimeLimitExceeded,
    Watchdog,
    kill_descendants,
)
from loopmodes.tolerance import PROJECTION_LIMIT

if TYPE_CHECKING:
    import numpy as np

    from loopmodes.model.mechanism import Mechanism

PAPER_PRESETS = ("rrrrs-perpendicular", "rrrrs-parallel")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``loopmodes`` console script."""
    parser = _parser()
    args = parser.parse_args(argv)
    whole = getattr(args, "whole_command_timeout", True)  # a sweep limits each member instead
    args.deadline = Deadline.after(getattr(args, "timeout", DEFAULT_TIMEOUT) if whole else None)
    try:
        with Watchdog(args.deadline, f"loopmodes {args.command}"):
            return args.run(args)
    except InputError as exc:
        print(f"loopmodes: error: {exc}", file=sys.stderr)
        return 2
    except TimeLimitExceeded as exc:
        kill_descendants()  # a Singular run in a background thread ends with the command
        print(
            f"loopmodes: {args.command}: {exc} (the time limit of the command; raise it with "
            "--timeout S)",
            file=sys.stderr,
        )
        return 1
    except AnalysisError as exc:
        print(f"loopmodes: analysis failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        kill_descendants()  # external programs run in their own sessions: Ctrl-C misses them
        print("loopmodes: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        sys.stdout = open(os.devnull, "w")
        return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="loopmodes",
        description=(
            "Reconfiguration analysis of single-loop mechanisms. MECH is a preset name "
            "(see 'loopmodes presets') or the path of a TOML mechanism file."
        ),
        epilog="Angles on the command line are in degrees; JSON output is in radians.",
    )
    parser.add_argument("--version", action="version", version=f"loopmodes {__version__}")
    sub = parser.add_subparsers(title="commands", required=True, metavar="COMMAND", dest="command")

    p = sub.add_parser("presets", help="list the mechanisms shipped with loopmodes")
    p.add_argument("--show", metavar="NAME", help="print the TOML file of one preset")
    _timeout_argument(p)
    p.set_defaults(run=_presets)

    p = sub.add_parser(
        "solve",
        help="every real configuration at given input joint values, verified",
        description=(
            "Every real configuration with the given joints held at the given values, each "
            "verified by forward kinematics. For an RRRRS with --theta1: the paper's method "
            "(the quartic motion equation at each theta1, every real theta2 completed in "
            "closed form; where all coefficients vanish, samples of the free theta2 fibre). "
            "For any loop with --input: the loop equations with those joints fixed, solved "
            "exactly (msolve) and polished; if the inputs leave the mechanism free to move, "
            "it says so and gives sample configurations, and every configuration that is rigid "
            "at those values (isolated in the fibre, e.g. on another motion mode)."
        ),
    )
    _mechanism_arguments(p)
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument(
        "--theta1",
        nargs="+",
        metavar="DEG",
        type=_finite_float,
        help="input angle(s) theta1 in degrees",
    )
    group.add_argument(
        "--input",
        action="append",
        metavar="NAME=VALUE",
        help=(
            "hold a joint at a value (degrees for theta<i>, length units for d<i> of a "
            "prismatic joint), e.g. --input theta1=30 --input theta3=-45; repeatable"
        ),
    )
    p.add_argument("--json", action="store_true", help="print JSON (radians) to stdout")
    p.set_defaults(run=_solve)

    p = sub.add_parser(
        "analyze",
        help="every motion mode, transition and isolated configuration of a loop; report",
        description=(
            "Analyse a loop of 3 to 7 joints: every motion mode (an irreducible component of "
            "the configuration set with real points) with its DOF, equations, locked and "
            "free joints, joint ranges and sample configurations checked by forward "
            "kinematics and by local mobility; every transition where modes meet; isolated "
            "real configurations; components without real points; which route answered "
            "and whether it is certified. For an RRRRS first the paper's method: QME "
            "coefficients over theta1, the theta1 where all coefficients vanish (exactly), "
            "theta2(theta1) as continuous branches, and for the paper's two architectures "
            "its claims beside the findings. With --out: the report (HTML, Markdown), the "
            "viewer, figures, pictures and animations of every mode and transition."
        ),
    )
    _mechanism_arguments(p)
    p.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="write the report (HTML, Markdown), viewer, figures, animations, JSON and CSV here",
    )
    p.add_argument("--json", action="store_true", help="print JSON (radians) to stdout")
    p.add_argument(
        "--grid",
        type=_grid,
        default=1440,
        metavar="N",
        help="grid nodes on the theta1 circle (default 1440)",
    )
    p.add_argument(
        "--engine",
        choices=engine_choices(),
        default="auto",
        help=(
            "route to the components. 'auto': for an RRRRS the structured route (factor "
            "the QME exactly, milliseconds); for any other loop (coaxial neighbouring "
            "joints merged first) the elimination route where it proves the answer "
            "(planar and spherical loops of any length, four-joint loops), msolve's "
            "rigidity check, then Singular's minimal primes, then a witness slice or the "
            "modular outline (labelled not certified) if Singular does not finish, and the "
            "numerical route last. 'structured': the RRRRS route only. 'singular': minimal "
            "primes of the loop ideal (for an RRRRS checked against the structured route, "
            "which answers if Singular is missing or slow). 'elimination', 'msolve', "
            "'witness', 'modular': that engine alone"
        ),
    )
    _output_arguments(p)
    p.set_defaults(run=_analyze)

    p = sub.add_parser(
        "local",
        help="local mobility at one configuration (first order and higher order)",
        description=(
            "Local mobility at a configuration: the first-order result (rank of the loop "
            "Jacobian, 3 x n for a spherical closure, 6 x n for a rigid one: the "
            "instantaneous DOF) and a higher-order test (points of the "
            "configuration set on a small sphere about the configuration, grouped into "
            "branches) giving the local DOF and a classification: regular, singular (one "
            "branch, first-order DOF above the local DOF), transition (two or more branches "
            "meet) or isolated."
        ),
    )
    _mechanism_arguments(p)
    p.add_argument(
        "--theta",
        nargs="+",
        required=True,
        metavar="Q",
        type=_finite_float,
        help=(
            "the configuration: one value per joint, degrees for revolute joints (length "
            "units for prismatic ones); projected onto the loop if it is slightly off"
        ),
    )
    p.add_argument("--json", action="store_true", help="print JSON (radians) to stdout")
    p.set_defaults(run=_local)

    p = sub.add_parser(
        "export",
        help="write the mechanism for other tools: MuJoCo MJCF (.xml) or glTF (.glb/.gltf)",
        description=(
            "MJCF: the chain's hinge (revolute) and slide (prismatic) joints, the loop closed "
            "by an equality: a connect at the centre of S (spherical closure) or a weld "
            "(rigid closure); one keyframe per configuration found at each --theta1 "
            "(default 0; any loop), or the --theta given. glTF: the solid model at one "
            "configuration (--theta, or the first configuration found at the first "
            "--theta1)."
        ),
    )
    _mechanism_arguments(p)
    p.add_argument("output", type=Path, metavar="FILE", help="output .xml, .glb or .gltf")
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--theta",
        nargs="+",
        metavar="Q",
        type=_finite_float,
        help=(
            "a closing configuration: one value per joint, degrees (length units for "
            "prismatic joints); projected onto the loop if it is slightly off"
        ),
    )
    group.add_argument(
        "--theta1",
        nargs="+",
        metavar="DEG",
        type=_finite_float,
        help="input angle(s) in degrees; every configuration there is exported",
    )
    group.add_argument(
        "--mode",
        type=int,
        metavar="K",
        help="glTF only: the solid model moving along mode K, as a glTF animation "
        "(runs the analysis first)",
    )
    group.add_argument(
        "--transition",
        type=int,
        metavar="K",
        help="glTF only: the solid model moving through transition K, as a glTF animation",
    )
    p.set_defaults(run=_export)

    p = sub.add_parser(
        "paper",
        help="analyze the paper's two architectures (what 'make demo' runs)",
        description="Run 'analyze' on rrrrs-perpendicular and rrrrs-parallel into DIR/<preset>/.",
    )
    p.add_argument(
        "--out", type=Path, default=Path("out"), metavar="DIR", help="output folder (default: out)"
    )
    _timeout_argument(p)
    _output_arguments(p)
    p.set_defaults(run=_paper)
    _add_sweep_command(sub)
    _add_family_command(sub)
    return parser


def _timeout_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--timeout",
        type=_seconds,
        default=DEFAULT_TIMEOUT,
        metavar="S",
        help=(
            f"time limit of the whole command in seconds (default {DEFAULT_TIMEOUT:g}); "
            "every stage, external programs included, ends within it (a stage stuck "
            f"inside one call is stopped at most {STOP_GRACE:g} s later)"
        ),
    )


def _mechanism_arguments(p: argparse.ArgumentParser) -> None:
    _timeout_argument(p)
    p.add_argument("mechanism", metavar="MECH", help="preset name or TOML file")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a parameter (number or expression), e.g. --set r=2.5; repeatable",
    )


def _output_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the files written with --out."""
    p.add_argument(
        "--no-animations",
        dest="animations",
        action="store_false",
        help="write no animations (the report is much faster; the viewer still has every path)",
    )
    p.add_argument(
        "--frames",
        type=_frames,
        default=None,
        metavar="N",
        help="frames of each animation (default 36, from 8 to 2000)",
    )
    p.add_argument(
        "--mp4",
        action="store_true",
        help="also write every animation as MP4 (needs ffmpeg; the report shows the GIFs)",
    )


def _frames(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 8 <= value <= 2000:
        raise argparse.ArgumentTypeError(f"expected 8 <= N <= 2000 frames, got {value}")
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of degrees, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number of degrees, got {text!r}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and 0 < value <= 86400):
        raise argparse.ArgumentTypeError(f"expected 0 < S <= 86400 seconds, got {text!r}")
    return value


def _grid(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 64 <= value <= 100_000:
        raise argparse.ArgumentTypeError(f"expected 64 <= N <= 100000, got {value}")
    return value


def _load(args) -> Mechanism:
    from loopmodes.model.sources import read_source

    overrides = {}
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise InputError(f"expected NAME=VALUE, got {item!r}", source="--set")
        overrides[name.strip()] = value.strip()
    text, source = read_source(args.mechanism)  # a missing file is said before SymPy loads
    from loopmodes.model.file_format import read_toml

    read_toml(text, source=source)  # and so is a typo'd key or a wrong shape
    from loopmodes.kinematics.collapse import collapsed_closure
    from loopmodes.model.mechfile import parse_mechanism

    mechanism = parse_mechanism(text, source=source)
    if overrides:
        mechanism = mechanism.with_parameters(**overrides)
    collapse = collapsed_closure(mechanism)
    if collapse is not None:
        print(f"loopmodes: warning: {mechanism.source}: {collapse}", file=sys.stderr)
    return mechanism


def _progress(name: str):
    def say(message: str) -> None:
        print(f"loopmodes: {name}: {message} ...", file=sys.stderr, flush=True)

    return say


# ----- commands -----------------------------------------------------------------------
def _presets(args) -> int:
    from loopmodes.model.sources import preset_header, preset_names, preset_text, read_source

    if args.show:
        if args.show not in preset_names():
            read_source(args.show)  # raises the helpful "no such preset" error
        print(preset_text(args.show), end="")
        return 0
    for name in preset_names():
        header = preset_header(name)
        flag = "  [reconstructed table]" if header["reconstruction"] else ""
        print(f"{name:<22} {header['title']}{flag}")
        if header["reference"]:
            print(f"{'':<22} {header['reference']}")
    return 0


def _solve(args) -> int:
    mech = _load(args)  # input errors first, before the heavy imports
    import numpy as np

    from loopmodes.analysis.solve import solve_inputs
    from loopmodes.families.rrrrs.solver import Solutions
    from loopmodes.solving import solve
    from loopmodes.views.json_output import solutions_json
    from loopmodes.views.text_output import general_solutions_text, solutions_text

    if args.input:  # the general solver, certified, for any loop and any inputs
        found = solve_inputs(mech, _inputs(mech, args.input), deadline=args.deadline)
    else:
        theta1 = np.radians(np.asarray(args.theta1, dtype=float))
        with _flag("--theta1"):
            found = solve(mech, {"theta1": theta1}, deadline=args.deadline)
    if isinstance(found, Solutions):  # an RRRRS: the QME solver
        _require_assembly(mech, found, args.deadline)
        if args.json:
            print(json.dumps(solutions_json(mech, found), indent=1))
        else:
            print(solutions_text(mech, found))
    elif args.json:
        print(json.dumps(found.to_json(), indent=1))
    else:
        print("\n\n".join(general_solutions_text(mech, r) for r in found.results))
    return 0


@contextlib.contextmanager
def _flag(flag: str):
    """Name the command-line flag in input errors the library attributes to its inputs."""
    try:
        yield
    except InputError as exc:
        if exc.source not in (None, "inputs"):
            raise
        raise InputError(exc.message, source=flag) from None


def _inputs(mech: Mechanism, items: list[str]) -> dict[str, float]:
    """--input NAME=VALUE items as joint values in the API's units (radians, lengths)."""
    names = mech.variable_names
    out: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or name not in names:
            raise InputError(
                f"expected NAME=VALUE with NAME one of {', '.join(names)}, got {item!r}",
                source="--input",
            )
        try:
            value = float(text)
        except ValueError:
            raise InputError(
                f"expected a number after '=', got {item!r}", source="--input"
            ) from None
        if not math.isfinite(value):
            raise InputError(f"expected a finite number, got {item!r}", source="--input")
        if name in out:
            raise InputError(
                f"{name} is given more than once ({item!r} after an earlier value): "
                "expected each joint at most once",
                source="--input",
            )
        out[name] = math.radians(value) if name.startswith("theta") else value
    return out


def _require_assembly(mech: Mechanism, result, deadline: Deadline) -> None:
    """Nothing closes at the given theta1: refuse the file only if the loop provably closes
    nowhere (`loopmodes.families.rrrrs.reach`)."""
    from loopmodes.families.rrrrs.solver import reach

    if result.count.sum() or result.theta2_free.any():
        return
    found = reach(mech, deadline=deadline.share(0.5))
    if found.closes is False:
        raise InputError(
            "the loop closes for no theta_1: the spherical joint centre is out of reach of "
            f"the chain ({found.route}; expected a centre the chain can reach)",
            source=mech.source,
            field="closure.center",
        )


def _analyze(args) -> int:
    if args.out:
        check_folder(args.out)  # before the analysis: a bad destination fails at once
    mech = _load(args)  # input errors first, before the heavy imports
    from loopmodes.analysis.analyze import analyze
    from loopmodes.views.json_output import analysis_json
    from loopmodes.views.text_output import analysis_text

    say = _progress(mech.name)
    analysis = analyze(
        mech,
        grid=args.grid,
        progress=say,
        engine=args.engine,
        timeout=args.deadline.remaining() / 2,
        deadline=args.deadline.share(0.8),
    )
    if analysis.modes_error:
        print(
            f"loopmodes: {mech.name}: modes not computed: {analysis.modes_error}", file=sys.stderr
        )
    elif analysis.modes is not None:
        for note in analysis.modes.engine_notes:
            print(f"loopmodes: {mech.name}: {note}", file=sys.stderr)
    figures = _write_outputs(analysis, args.out, mech.name, args) if args.out else None
    if args.json:
        print(json.dumps(analysis_json(analysis, figures), indent=1))
    else:
        print(analysis_text(analysis, figures))
    return 0


def _local(args) -> int:
    mech = _load(args)  # input errors first, before the heavy imports
    from loopmodes.analysis.local import local_mobility
    from loopmodes.kinematics.projection import onto_loop
    from loopmodes.views.json_output import local_json
    from loopmodes.views.text_output import local_text

    given = onto_loop(mech, _joint_values(mech, args.theta, "--theta"), source="--theta")
    result = local_mobility(mech, given.theta[0])
    moved = float(given.moved[0])
    if args.json:
        data = local_json(mech, result)
        data["projection"] = {"moved": moved, "limit": PROJECTION_LIMIT}
        print(json.dumps(data, indent=1))
    else:
        if moved > 0:
            print(f"(the given configuration was moved onto the loop by {moved:.3g})")
        print(local_text(mech, result))
    return 0


def _joint_values(mech: Mechanism, values, source: str) -> np.ndarray:
    """Command-line joint values (degrees; length units at prismatic joints) in the API's
    units (radians)."""
    import numpy as np

    values = np.asarray(values, dtype=float)
    if values.shape != (mech.n_joints,):
        raise InputError(
            f"expected {mech.n_joints} values ({', '.join(mech.variable_names)}), "
            f"got {values.size}",
            source=source,
        )
    return np.where(mech.dh.revolute, np.radians(values), values)


def _export(args) -> int:
    from loopmodes.export import mjcf_string, write_gltf

    out = args.output
    suffix = out.suffix.lower()
    if suffix not in (".xml", ".mjcf", ".glb", ".gltf"):
        raise InputError(
            f"unknown output format {suffix or '(none)'!r}: expected .xml (MJCF), .glb or .gltf",
            source=str(out),
        )
    animated = args.mode is not None or args.transition is not None
    if animated and suffix not in (".glb", ".gltf"):
        raise InputError("--mode and --transition write a glTF animation: expected a .glb or "
                         f".gltf file, got {suffix!r}", source=str(out))  # fmt: skip
    check_file(out)  # before any work: a bad destination fails at once
    mech = _load(args)
    if animated:
        return _export_animation(mech, args, out)
    configs = _export_configurations(mech, args)
    if suffix in (".xml", ".mjcf"):
        names = [f"config{k + 1}" for k in range(len(configs))]
        text = mjcf_string(mech, dict(zip(names, configs, strict=True)))
    if suffix in (".xml", ".mjcf"):
        _write_atomically(out, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    else:
        _write_atomically(out, lambda tmp: write_gltf(mech, configs[0], tmp))
    what = f"{len(configs)} keyframe(s)" if suffix in (".xml", ".mjcf") else "1 configuration"
    print(f"{out}: {what}, {out.stat().st_size:,} bytes")
    return 0


def _write_atomically(out: Path, write) -> None:
    """``write(tmp)`` then rename onto ``out``: no half-written file, whatever fails
    (an OSError becomes an InputError naming the file)."""
    created = not out.parent.exists()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(out, write)
    except OSError as exc:
        if created:
            _remove_if_empty(out.parent)
        raise InputError(
            f"cannot write the file ({exc.strerror or exc}); nothing was written", source=str(out)
        ) from None


def _export_animation(mech: Mechanism, args, out: Path) -> int:
    """glTF of the solid model moving along a mode or through a transition."""
    from loopmodes.analysis.analyze import analyze
    from loopmodes.export.gltf import gltf_animation_document, write_gltf_document

    analysis = analyze(mech, progress=_progress(mech.name),
                       timeout=args.deadline.remaining() / 2,
                       deadline=args.deadline.share(0.9))  # fmt: skip
    if args.mode is not None:
        what, number, path = "mode", args.mode, analysis.paths.mode(args.mode)
        known = sorted({p.modes[0] for p in analysis.paths.modes})
    else:
        what, number = "transition", args.transition
        path = analysis.paths.transition(args.transition)
        known = sorted({p.transitions[0] for p in analysis.paths.transitions})
    if path is None:
        listed = ", ".join(map(str, known)) or "none"
        raise InputError(f"no path along {what} {number} (the analysis has {what}s: {listed})",
                         source=f"--{what}")  # fmt: skip
    frames = path.resampled(EXPORT_FRAMES, mechanism=mech)
    document, buffer = gltf_animation_document(mech, frames.theta, name=path.name)
    _write_atomically(out, lambda tmp: write_gltf_document(document, buffer, tmp))
    print(f"{out}: {what} {number} animated ({len(frames.theta)} frames), "
          f"{out.stat().st_size:,} bytes")  # fmt: skip
    return 0


EXPORT_FRAMES = 120
"""Keyframes of an exported glTF animation."""


def _export_configurations(mech: Mechanism, args) -> list[np.ndarray]:
    """Closing configurations to export, radians; InputError if none closes the loop."""
    import numpy as np

    from loopmodes.kinematics.projection import onto_loop
    from loopmodes.solving import solve

    if args.theta is not None:
        given = onto_loop(mech, _joint_values(mech, args.theta, "--theta"), source="--theta")
        return [np.array(given.theta[0])]
    theta1 = np.radians(np.asarray(args.theta1 if args.theta1 else [0.0], dtype=float))
    with _flag("--theta1"):
        configs = list(solve(mech, {"theta1": theta1}, deadline=args.deadline).all_configurations())
    if not configs:
        raise InputError(
            "no configuration closes the loop at these theta1 (try 'loopmodes analyze' to "
            "see where it closes)",
            source="--theta1",
        )
    return configs


def _paper(args) -> int:
    check_folder(args.out)  # before the analyses: a bad destination fails at once
    from loopmodes.analysis.analyze import analyze
    from loopmodes.model.mechfile import load
    from loopmodes.views.text_output import analysis_text

    summaries = []
    for name in PAPER_PRESETS:
        mech = load(name)
        analysis = analyze(mech, progress=_progress(name))
        folder = args.out / name
        figures = _write_outputs(analysis, folder, name, args)
        text = analysis_text(analysis, figures)
        print(text)
        print()
        summaries.append((name, mech, analysis))
    try:
        _write_index(args.out, summaries)
    except OSError as exc:
        raise InputError(
            f"cannot write the index ({exc.strerror or exc})", source=str(args.out / "index.md")
        ) from None
    print(f"Index of results: {args.out / 'index.md'}")
    return 0


# ----- files --------------------------------------------------------------------------
MANIFEST = ".loopmodes-files.json"
"""The list of files loopmodes wrote into an output folder (replaced on the next run)."""


def _write_outputs(analysis, folder: Path, name: str, args=None) -> dict:
    """The report (HTML, Markdown, figures, pictures, animations, viewer), analysis.json,
    branches.csv (RRRRS) and summary.txt.

    Everything is written into a staging folder inside ``folder`` first and moved into
    place at the end, replacing the files loopmodes wrote there before (listed in
    `MANIFEST`) and no other file. If anything cannot be written (a full disk, a file
    size limit), nothing is left behind: InputError naming the folder.

    Returns
    -------
    dict
        File group to paths, relative to ``folder``.
    """
    from loopmodes.views.animation import EncoderError
    from loopmodes.views.json_output import analysis_json
    from loopmodes.views.report import ANIMATION_FRAMES, write_report  # matplotlib: only here
    from loopmodes.views.text_output import analysis_text

    created = not folder.exists()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=".loopmodes-staging-", dir=folder))
    except OSError as exc:
        raise InputError(f"cannot create the output folder: {exc}", source=str(folder)) from None
    say = _progress(name)
    try:
        report = write_report(
            analysis,
            staging,
            animations=getattr(args, "animations", True),
            animation_frames=getattr(args, "frames", None) or ANIMATION_FRAMES,
            mp4=getattr(args, "mp4", False),
            progress=say,
        )
        figures = {"report": [report.html, report.markdown]}
        if report.viewer is not None:
            figures["viewer"] = [report.viewer]
        for path in report.figures:
            figures.setdefault(path.stem, []).append(path)
        figures["pictures"] = list(report.pictures)
        figures["animations"] = list(report.animations)
        figures = {k: [p.relative_to(staging) for p in v] for k, v in figures.items() if v}
        write_text_atomically(
            staging / "analysis.json", json.dumps(analysis_json(analysis, figures), indent=1)
        )
        write_text_atomically(staging / "summary.txt", analysis_text(analysis, figures) + "\n")
        if analysis.method is not None:
            _write_branches_csv(analysis, staging / "branches.csv")
        _install(staging, folder)
    except (OSError, EncoderError) as exc:
        shutil.rmtree(staging, ignore_errors=True)
        if created:
            _remove_if_empty(folder)
        reason = getattr(exc, "strerror", None) or str(exc)
        raise InputError(
            f"cannot write the results ({reason}); nothing was written", source=str(folder)
        ) from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return figures


def _install(staging: Path, folder: Path) -> None:
    """Move the staged files into ``folder``: first remove what loopmodes wrote there
    before (its manifest; else the figure list of its analysis.json), then move every
    staged file in and write the new manifest."""
    new = sorted(p.relative_to(staging) for p in staging.rglob("*") if p.is_file())
    for old in _previous_files(folder):
        if old not in new:
            (folder / old).unlink(missing_ok=True)
            _remove_if_empty((folder / old).parent, stop=folder)
    for rel in new:
        target = folder / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging / rel, target)
    write_text_atomically(folder / MANIFEST, json.dumps([p.as_posix() for p in new], indent=1))


def _previous_files(folder: Path) -> list[Path]:
    """Files (relative to ``folder``) that loopmodes wrote there before; only files
    inside ``folder``."""
    names: list[str] = []
    manifest = folder / MANIFEST
    try:
        if manifest.exists():
            names = [str(n) for n in json.loads(manifest.read_text(encoding="utf-8"))]
        elif (folder / "analysis.json").exists():  # written before manifests existed
            doc = json.loads((folder / "analysis.json").read_text(encoding="utf-8"))
            names = [str(p) for paths in doc.get("figures", {}).values() for p in paths]
            names += ["analysis.json", "summary.txt", "branches.csv"]
    except (OSError, ValueError, AttributeError, TypeError):
        return []
    root = folder.resolve()
    out = []
    for name in names:
        given = Path(name)
        # relative to the folder; an old analysis.json's paths: to the working directory
        candidates = [given] if given.is_absolute() else [folder / given, given]
        path = next((c for c in candidates if c.is_file()), None)
        if path is None:
            continue
        try:
            rel = path.resolve().relative_to(root)
        except ValueError:
            continue
        if rel.parts and rel.name != MANIFEST and rel not in out:
            out.append(rel)
    return out


def _remove_if_empty(path: Path, stop: Path | None = None) -> None:
    """Remove empty folders from ``path`` up to (not including) ``stop``."""
    path = Path(path)
    while path != stop and path.is_dir() and not any(path.iterdir()):
        path.rmdir()
        if stop is None:
            return
        path = path.parent


def _write_branches_csv(analysis, path: Path) -> None:
    from loopmodes.kinematics.joint_space import wrap_angle

    on = analysis.paths.branch_modes or ((),) * len(analysis.method.branches.branches)

    def write(tmp: Path) -> None:
        with tmp.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(
                ["branch", "theta1_rad", "theta2_rad", "theta3_rad", "theta4_rad", "modes"]
            )
            for k, (branch, modes) in enumerate(
                zip(analysis.method.branches.branches, on, strict=False), start=1
            ):
                wrapped = wrap_angle(branch.theta)
                label = " ".join(map(str, modes))
                for row in wrapped:
                    writer.writerow([k, *(f"{v:.15g}" for v in row), label])

    write_atomically(path, write)


def _write_index(out: Path, summaries) -> None:
    lines = ["# loopmodes: the paper's two architectures", ""]
    lines.append(
        "Ruggiu & Kong (2018), Reconfiguration Analysis of an RRRRS Single-Loop Mechanism. "
        "Each folder holds `report.html` (open it in a browser; it works offline), "
        "`report.md`, `viewer.html` (interactive 3D), `summary.txt`, `analysis.json`, "
        "`branches.csv`, and the figures, pictures and animations."
    )
    for name, mech, analysis in summaries:
        lines += ["", f"## {mech.title}", ""]
        if mech.reconstruction:
            lines.append("**The D-H table is a reconstruction** (the paper's Table 2 is lost).")
            lines.append("")
        qme = analysis.method
        if qme is not None:
            points = ", ".join(
                p.exact or f"{math.degrees(p.theta1):.6g} deg" for p in qme.vanishing.points
            )
            lines.append(f"- all QME coefficients vanish at theta1 = {points}")
            lines.append(f"- {len(qme.branches.branches)} branches of theta2(theta1)")
        if analysis.modes is not None:
            m = analysis.modes
            dofs = ", ".join(str(x.dof) for x in m.modes)
            paper = qme.paper if qme is not None else ()
            differ = sum(not c.agrees for c in paper)
            lines.append(
                f"- {len(m.modes)} motion modes (DOF {dofs}), {len(m.transitions)} transitions; "
                f"{differ} of the paper's {len(paper)} claims checked "
                f"{'differs' if differ == 1 else 'differ'} "
                "(see summary.txt)"
            )
        lines.append(
            f"- report: [{name}/report.html]({name}/report.html), "
            f"viewer: [{name}/viewer.html]({name}/viewer.html)"
        )
        lines.append("")
        for figure in ("coefficients", "theta2", "modes"):
            if (out / name / "figures" / f"{figure}.png").exists():
                lines.append(f"![{figure}]({name}/figures/{figure}.png)")
    write_text_atomically(out / "index.md", "\n".join(lines) + "\n")


# ----- sweep --------------------------------------------------------------------------
def _add_sweep_command(sub) -> None:
    """The ``sweep`` command (logic in `loopmodes.sweep.job`)."""
    p = sub.add_parser(
        "sweep",
        help="classify every architecture of a family (grids, ranges, samples) into a table",
        description=(
            "Classify every member of a family file (a mechanism file whose parameters are "
            "grids, ranges, lists or seeded random distributions): mode signature (modes "
            "with real points and their DOF, isolated assemblies, transitions), whether it "
            "is kinematotropic, the route that answered and the time, each under its own "
            "time limit; failures are recorded, not raised. Results go to DIR/results.parquet "
            "as they arrive; running the same command again resumes. At the end: a summary "
            "per signature and a map of the signatures over two parameters (PNG, SVG)."
        ),
    )
    p.add_argument("family", metavar="FAMILY", help="family file (TOML)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="results folder")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of an existing dask.distributed scheduler (e.g. tcp://host:8786); "
        "default: worker processes on all cores of this machine",
    )
    p.add_argument("--workers", type=_count, metavar="N", help="worker processes on this machine")
    p.add_argument(
        "--chunk",
        type=_count,
        metavar="N",
        help="architectures per task (default: tasks sized to a few seconds of work each)",
    )
    p.add_argument(
        "--timeout",
        type=_seconds,
        default=None,
        metavar="S",
        help="time limit of each architecture in seconds (default 20); architectures that "
        "timed out under a smaller limit are computed again",
    )
    p.add_argument(
        "--retry-failed",
        action="store_true",
        help="compute again the architectures stored as failed or timed out",
    )
    p.add_argument(
        "--map-axes",
        metavar="X,Y",
        help="the two parameters of the map (default: the first two varied ones)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON to stdout")
    p.set_defaults(run=_sweep, whole_command_timeout=False)


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 1 <= value <= 100_000:
        raise argparse.ArgumentTypeError(f"expected 1 <= N <= 100000, got {value}")
    return value


def _sweep(args) -> int:
    try:
        from loopmodes.sweep.classify import TIMEOUT
        from loopmodes.sweep.job import sweep
    except ImportError as exc:
        raise InputError(
            f"sweeps need the optional dependencies: pip install 'loopmodes[sweep]' ({exc})",
            source="sweep",
        ) from None
    from loopmodes.special.sweep_curves import sweep_curves

    report = sweep(
        args.family,
        args.out,
        curves=sweep_curves,
        scheduler=args.scheduler,
        workers=args.workers,
        chunk=args.chunk,
        timeout=args.timeout or TIMEOUT,
        retry_failed=args.retry_failed,
        axes=args.map_axes,
    )
    if args.json:
        print(json.dumps(report.summary.to_json(), indent=2))
    else:
        print(report.summary.text())
        print()
        if report.map_note:
            print(report.map_note)
        print("written: " + ", ".join(str(path) for path in report.files))
    return 0


def _add_family_command(sub) -> None:
    """The ``family`` command (logic in `loopmodes.special`)."""
    p = sub.add_parser(
        "family",
        help="the exact parameter values where a one-parameter family changes",
        description=(
            "For a family file with one free parameter (a range: its from and to give the "
            "interval), find exactly every value where the mode signature (modes, real "
            "circuits, transitions, isolated and singular configurations) changes, the "
            "signature at each and on each interval between them, with a proof. With two "
            "free parameters: the special curves in their plane and the signature of every "
            "region between them. Treated: four-joint families (planar, spherical, "
            "spatial) over lengths or twists, certified; families of 3 to 7 revolute "
            "joints with a rigid or spherical closure, where they gain mobility."
        ),
    )
    _timeout_argument(p)
    p.add_argument("family", metavar="FAMILY", help="family file (TOML)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument(
        "--plot",
        type=Path,
        metavar="FILE",
        help="draw the signatures along the parameter into FILE (.png or .svg)",
    )
    p.set_defaults(run=_family)


def _family(args) -> int:
    if args.plot:
        check_file(args.plot)
        if args.plot.suffix.lower() not in (".png", ".svg"):
            raise InputError(f"expected a .png or .svg file, got {args.plot.suffix or 'no suffix'}",
                             source=str(args.plot), field="--plot")  # fmt: skip
    from loopmodes.special.special_values import family_special_values
    from loopmodes.special.text import family_values_text

    result = family_special_values(args.family, deadline=args.deadline)
    plane = not hasattr(result, "intervals")
    if args.plot:
        from loopmodes.views.special_figure import draw_family_plane, draw_family_values

        draw = draw_family_plane if plane else draw_family_values
        _write_atomically(args.plot, lambda path: draw(result, path))
    if args.json:
        print(json.dumps(result.to_json(), indent=1))
    else:
        from loopmodes.special.text import family_plane_text

        print(family_plane_text(result) if plane else family_values_text(result))
        if args.plot:
            print(f"\nwritten: {args.plot}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
