"""The commands: each reads its input, calls the API and prints or writes the answer."""

from __future__ import annotations

import contextlib
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from loopmodes.cli.progress import progress
from loopmodes.cli.results import remove_if_empty, write_index, write_outputs
from loopmodes.destination import check_file, check_folder, write_atomically
from loopmodes.errors import InputError
from loopmodes.limits import (
    Deadline,
)
from loopmodes.tolerance import PROJECTION_LIMIT

if TYPE_CHECKING:
    import numpy as np

    from loopmodes.model.mechanism import Mechanism


PAPER_PRESETS = ("rrrrs-perpendicular", "rrrrs-parallel")


def load_mechanism(args) -> Mechanism:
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


def run_presets(args) -> int:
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


def run_solve(args) -> int:
    mech = load_mechanism(args)  # input errors first, before the heavy imports
    import numpy as np

    from loopmodes.analysis.solve import solve_inputs
    from loopmodes.families.rrrrs.solutions import Solutions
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


def run_analyze(args) -> int:
    if args.out:
        check_folder(args.out)  # before the analysis: a bad destination fails at once
    mech = load_mechanism(args)  # input errors first, before the heavy imports
    from loopmodes.analysis.analyze import analyze
    from loopmodes.views.json_output import analysis_json
    from loopmodes.views.text_output import analysis_text

    say = progress(mech.name)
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
    figures = write_outputs(analysis, args.out, mech.name, args) if args.out else None
    if args.json:
        print(json.dumps(analysis_json(analysis, figures), indent=1))
    else:
        print(analysis_text(analysis, figures))
    return 0


def run_local(args) -> int:
    mech = load_mechanism(args)  # input errors first, before the heavy imports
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


def run_export(args) -> int:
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
    mech = load_mechanism(args)
    if animated:
        return _export_animation(mech, args, out)
    configs = _export_configurations(mech, args)
    if suffix in (".xml", ".mjcf"):
        names = [f"config{k + 1}" for k in range(len(configs))]
        text = mjcf_string(mech, dict(zip(names, configs, strict=True)))
    if suffix in (".xml", ".mjcf"):
        write_file(out, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    else:
        write_file(out, lambda tmp: write_gltf(mech, configs[0], tmp))
    what = f"{len(configs)} keyframe(s)" if suffix in (".xml", ".mjcf") else "1 configuration"
    print(f"{out}: {what}, {out.stat().st_size:,} bytes")
    return 0


def write_file(out: Path, write) -> None:
    """``write(tmp)`` then rename onto ``out``: no half-written file, whatever fails
    (an OSError becomes an InputError naming the file)."""
    created = not out.parent.exists()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(out, write)
    except OSError as exc:
        if created:
            remove_if_empty(out.parent)
        raise InputError(
            f"cannot write the file ({exc.strerror or exc}); nothing was written", source=str(out)
        ) from None


def _export_animation(mech: Mechanism, args, out: Path) -> int:
    """glTF of the solid model moving along a mode or through a transition."""
    from loopmodes.analysis.analyze import analyze
    from loopmodes.export.gltf import gltf_animation_document, write_gltf_document

    analysis = analyze(mech, progress=progress(mech.name),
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
    write_file(out, lambda tmp: write_gltf_document(document, buffer, tmp))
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


def run_paper(args) -> int:
    check_folder(args.out)  # before the analyses: a bad destination fails at once
    from loopmodes.analysis.analyze import analyze
    from loopmodes.model.mechfile import load
    from loopmodes.views.text_output import analysis_text

    summaries = []
    for name in PAPER_PRESETS:
        mech = load(name)
        analysis = analyze(mech, progress=progress(name))
        folder = args.out / name
        figures = write_outputs(analysis, folder, name, args)
        text = analysis_text(analysis, figures)
        print(text)
        print()
        summaries.append((name, mech, analysis))
    try:
        write_index(args.out, summaries)
    except OSError as exc:
        raise InputError(
            f"cannot write the index ({exc.strerror or exc})", source=str(args.out / "index.md")
        ) from None
    print(f"Index of results: {args.out / 'index.md'}")
    return 0


def run_sweep(args) -> int:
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


def run_family(args) -> int:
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
        write_file(args.plot, lambda path: draw(result, path))
    if args.json:
        print(json.dumps(result.to_json(), indent=1))
    else:
        from loopmodes.special.text import family_plane_text

        print(family_plane_text(result) if plane else family_values_text(result))
        if args.plot:
            print(f"\nwritten: {args.plot}")
    return 0
