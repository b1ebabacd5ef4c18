"""The command line's arguments: one parser, its subcommands and the argument types."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from loopmodes import __version__
from loopmodes.analysis.engine_names import engine_choices
from loopmodes.cli.commands import (
    run_analyze,
    run_export,
    run_family,
    run_local,
    run_paper,
    run_presets,
    run_solve,
    run_sweep,
)
from loopmodes.limits import (
    DEFAULT_TIMEOUT,
    STOP_GRACE,
)


def build_parser() -> argparse.ArgumentParser:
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
    timeout_argument(p)
    p.set_defaults(run=run_presets)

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
    p.set_defaults(run=run_solve)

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
            "(planar and spherical loops of any length, four-joint loops, chains closed "
            "by a spherical joint), msolve's "
            "rigidity check, then Singular's minimal primes, then a witness slice or the "
            "modular outline (labelled not certified) if Singular does not finish, and the "
            "numerical route last. 'structured': the RRRRS route only. 'singular': minimal "
            "primes of the loop ideal (for an RRRRS checked against the structured route, "
            "which answers if Singular is missing or slow). 'elimination', 'msolve', "
            "'witness', 'modular': that engine alone"
        ),
    )
    _output_arguments(p)
    p.set_defaults(run=run_analyze)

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
    p.set_defaults(run=run_local)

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
    p.set_defaults(run=run_export)

    p = sub.add_parser(
        "paper",
        help="analyze the paper's two architectures (what 'make demo' runs)",
        description="Run 'analyze' on rrrrs-perpendicular and rrrrs-parallel into DIR/<preset>/.",
    )
    p.add_argument(
        "--out", type=Path, default=Path("out"), metavar="DIR", help="output folder (default: out)"
    )
    timeout_argument(p)
    _output_arguments(p)
    p.set_defaults(run=run_paper)
    _add_sweep_command(sub)
    _add_family_command(sub)
    return parser


def timeout_argument(p: argparse.ArgumentParser) -> None:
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
    timeout_argument(p)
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
    p.set_defaults(run=run_sweep, whole_command_timeout=False)


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 1 <= value <= 100_000:
        raise argparse.ArgumentTypeError(f"expected 1 <= N <= 100000, got {value}")
    return value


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
            "joints with a rigid or spherical closure: where a member has a configuration "
            "that is not regular (between those values the members' real configuration "
            "sets are diffeomorphic; which circuits share a mode is checked at one member "
            "per interval), or, where every member has such configurations, where they "
            "gain mobility."
        ),
    )
    timeout_argument(p)
    p.add_argument("family", metavar="FAMILY", help="family file (TOML)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument(
        "--plot",
        type=Path,
        metavar="FILE",
        help="draw the signatures along the parameter into FILE (.png or .svg)",
    )
    p.set_defaults(run=run_family)
