"""The results folder of ``analyze --out`` and ``paper --out``: report, analysis.json,
summary.txt and branches.csv, staged and moved into place at the end (replacing only the
files loopmodes wrote there before), and the paper's index.md."""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

from loopmodes.cli.progress import progress
from loopmodes.destination import write_atomically, write_text_atomically
from loopmodes.errors import InputError

MANIFEST = ".loopmodes-files.json"
"""The list of files loopmodes wrote into an output folder (replaced on the next run)."""


def write_outputs(analysis, folder: Path, name: str, args=None) -> dict:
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
    say = progress(name)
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
            remove_if_empty(folder)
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
            remove_if_empty((folder / old).parent, stop=folder)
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


def remove_if_empty(path: Path, stop: Path | None = None) -> None:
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


def write_index(out: Path, summaries) -> None:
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
