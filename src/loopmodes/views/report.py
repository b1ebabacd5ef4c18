"""One report of an analysis: ``report.html`` (self-contained, offline) and ``report.md``.

`write_report` writes into a folder:

- ``report.html``: every image inlined (base64 data URIs), no script, no external URL;
  it links the viewer, a sibling file;
- ``report.md``: the same content, images as relative links;
- ``viewer.html`` (`loopmodes.views.viewer`), ``figures/`` (`loopmodes.views.plot`),
  ``pictures/`` (the solid model at every mode, `loopmodes.views.still`),
  ``animations/`` (GIF, and MP4 where ffmpeg exists, along every mode and through every
  transition; `loopmodes.views.animation`).

Contents: the mechanism and its D-H table (with the RECONSTRUCTION notice where the
table is not the source's own), the motion modes and transitions, the modes figure,
for an RRRRS the QME summary, the angles where every coefficient vanishes, its figures,
the branches (each with its mode) and the paper's claims beside the findings, then
every mode with its picture and animation, every isolated configuration (a real
configuration that cannot move) with its picture, every transition with its animation,
and the certificate: how each answer was proved, or what is not proved.
Nothing here computes a configuration: every one shown comes from the analysis's paths
(`loopmodes.analysis.paths`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from loopmodes.analysis.joint_text import degrees_wrapped, joint_symbol, joint_value_text
from loopmodes.destination import write_text_atomically
from loopmodes.geometry.solid import SolidExtent
from loopmodes.views.animation import (
    AnimationJob,
    AnimationStyle,
    ModePlot,
    write_animations,
)
from loopmodes.views.certificate import certificate_entries, certificate_verdict
from loopmodes.views.document import Document
from loopmodes.views.plot import write_figures
from loopmodes.views.raster import RasterScene
from loopmodes.views.still import StillStyle, save_still, still
from loopmodes.views.text_output import isolated_kind
from loopmodes.views.viewer import write_viewer

ANIMATION_FRAMES = 36
"""Frames of each animation in the report (``--frames``)."""

ANIMATION_STYLE = AnimationStyle(width=640, height=350, fps=12.5, supersample=2)
"""Size and timing of the report's animations."""

PICTURE_STYLE = StillStyle(width=560, height=500, supersample=3)
"""Size of the report's pictures."""

_STILL_FRAMES = 110  # figures, pictures and viewer take about as long as this many frames

CASES = {
    "quartic": "quartic in T = tan(θ2/2)",
    "parallel34": "square of a quadratic (sin α3 = 0: joints 3 and 4 parallel; two elbows)",
    "a3zero": "square of a quadratic (a3 = 0; two elbows)",
}

_LOCKED_COSINE = 1e-9
"""1 - cos of the difference of a mode's locked value and a given angle below which they are one."""


def _locked(mode, name: str, value: float) -> bool:
    return name in mode.locked and abs(np.cos(mode.locked[name] - value) - 1) < _LOCKED_COSINE


PAPER_FIGURES = {
    "rrrrs-perpendicular": (
        ("Figure 6", lambda m: m.dof == 2),
        (
            "Figure 5",
            lambda m: m.dof == 1 and _locked(m, "theta2", -np.pi / 2) and "theta1" not in m.locked,
        ),
        ("Figure 2", lambda m: m.dof == 1 and not m.locked),
    ),
    "rrrrs-parallel": (
        ("Figure 7", lambda m: m.dof == 2),
        (
            "Figure 10",
            lambda m: m.dof == 1 and _locked(m, "theta2", 0.0) and "theta1" not in m.locked,
        ),
        (
            "Figure 11",
            lambda m: m.dof == 1 and _locked(m, "theta2", np.pi) and "theta1" not in m.locked,
        ),
    ),
}
"""Which of the paper's figures shows the same kind of motion as a mode (its presets)."""

PAPER_CLAIMS = {
    "rrrrs-perpendicular": [
        "All QME coefficients vanish at θ1 = ±π/4 (Section 4.1, Figure 3).",
        "θ1 ∈ [−3π/4, π/4): θ2 = −π/2, the folded configuration (Figure 5).",
        "θ1 ∈ [π/4, 5π/4): a smooth 1-DOF motion with real QME roots (Figure 2); at "
        "θ1 = π/4, θ2 → π/2 and O2 coincides with S, the 2-DOF configuration (Figure 6).",
        "One 2-DOF motion mode and two 1-DOF motion modes (Section 4.1, Conclusions).",
    ],
    "rrrrs-parallel": [
        "The QME is φ2 T² = 0 for every θ1: θ2 = 0 or π (Section 4.2).",
        "φ2 vanishes at θ1 = ±π/4, where the mechanism has 2 DOF (Figure 8).",
        "The motion is symmetric about θ1 = π (Figures 8 and 9).",
        "Table 2 is lost; this preset's table is a reconstruction (see the notice).",
    ],
}
"""What the paper says about each preset (shown when the modes could not be compared)."""


@dataclass(frozen=True)
class Report:
    """What `write_report` wrote.

    Attributes
    ----------
    html, markdown, viewer : pathlib.Path
        ``viewer`` is None when the analysis has no path to show.
    figures, pictures, animations : list of pathlib.Path
    timings : dict of str to float
        Wall time of each stage, seconds.
    """

    html: Path
    markdown: Path
    viewer: Path | None
    figures: list[Path] = field(default_factory=list)
    pictures: list[Path] = field(default_factory=list)
    animations: list[Path] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)

    def paths(self) -> list[Path]:
        """Every file written."""
        viewer = [self.viewer] if self.viewer is not None else []
        return [self.html, self.markdown, *viewer, *self.figures, *self.pictures, *self.animations]


def paper_figure(mechanism_name: str, mode) -> str | None:
    """The paper's figure that shows the same kind of motion as a mode (presets only)."""
    for figure, matches in PAPER_FIGURES.get(mechanism_name, ()):
        if matches(mode):
            return figure
    return None


def write_report(
    analysis,
    folder: str | Path,
    *,
    animations: bool = True,
    animation_frames: int = ANIMATION_FRAMES,
    mp4: bool = False,
    svg: bool = False,
    workers: int = 2,
    progress: Callable[[str], None] | None = None,
) -> Report:
    """Write ``report.html``, ``report.md`` and their files into ``folder``.

    Parameters
    ----------
    analysis : loopmodes.analysis.analyze.Analysis
    folder : str or pathlib.Path
        Created if needed.
    animations : bool
        Write and show the animations (the slowest part).
    animation_frames : int
        Frames of each animation.
    mp4 : bool
        Also write each animation as MP4 (where ffmpeg exists; the report shows GIFs).
    svg : bool
        Also write SVG pictures of the solid model (`loopmodes.views.picture`; slow).
    workers : int
        Processes sharing the animations.
    progress : callable, optional
        Called with a short message before each stage.

    Returns
    -------
    Report
    """
    say = progress or (lambda message: None)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[name] = now - clock
        clock = now

    mech = analysis.mechanism
    isolated = analysis.modes.isolated if analysis.modes is not None else ()
    shown = [p.theta for p in analysis.paths.all()] + list(analysis.paths.pictures.values())
    shown += [np.asarray(c.theta, dtype=float)[None, :] for c in isolated]
    extent = SolidExtent.of(mech, np.vstack(shown)) if shown else None
    scene = RasterScene.build(mech, segments=16, max_edge=np.inf, extent=extent)
    done: dict[str, object] = {}

    def still_parts() -> None:  # figures, pictures, viewer: beside the animations
        say("figures")
        done["figures"] = write_figures(analysis, folder / "figures")
        lap("figures")
        say("solid-model pictures")
        done["pictures"] = _pictures(analysis, scene, folder / "pictures", svg, extent)
        done["isolated"] = _isolated_pictures(analysis, scene, folder / "pictures", svg)
        lap("pictures")
        done["viewer"] = None
        if analysis.paths.all():
            say("viewer")
            done["viewer"] = write_viewer(analysis, folder / "viewer.html")
        lap("viewer")

    movies = {}
    jobs = []
    if animations:
        jobs = [
            AnimationJob(p, folder / "animations" / f"{p.name}.gif", animation_frames)
            for p in _animated(analysis)
        ]
    if jobs:
        say(f"animations ({len(jobs)} of {animation_frames} frames, {workers} processes)")
        style = ANIMATION_STYLE
        plot = ModePlot(analysis, style.width - style.height - 10, round(0.46 * style.height))
        formats = ("gif", "mp4") if mp4 else ("gif",)
        results = write_animations(
            analysis,
            jobs,
            formats=formats,
            style=style,
            scene=scene,
            plot=plot,
            workers=workers,
            meanwhile=still_parts,
            meanwhile_frames=_STILL_FRAMES,
        )
        movies = {job.path.name: (job.path, r) for job, r in zip(jobs, results, strict=True)}
        lap("animations")
    else:
        still_parts()
    figures, pictures, viewer = done["figures"], done["pictures"], done["viewer"]
    isolated_pictures = done["isolated"]
    say("report")
    doc = Document(folder)
    _contents(doc, analysis, figures, pictures, movies, viewer, animation_frames)
    _isolated_gallery(doc, analysis, isolated_pictures)
    md_path = write_text_atomically(folder / "report.md", doc.markdown())
    html_path = write_text_atomically(
        folder / "report.html", doc.html(f"{mech.title or mech.name}: loopmodes report")
    )
    lap("report")
    return Report(
        html=html_path,
        markdown=md_path,
        viewer=viewer,
        figures=[p for paths in figures.values() for p in paths],
        pictures=[p for paths in [*pictures.values(), *isolated_pictures.values()] for p in paths],
        animations=[p for _, r in movies.values() for p in r.paths.values()],
        timings=timings,
    )


def _animated(analysis) -> list:
    """The paths the report animates: every mode (each real circuit of a 1-DOF mode: a
    four-bar's two assembly circuits are both shown), every transition and every crossing
    inside a mode (switching branch)."""
    paths = analysis.paths
    return [*paths.modes, *paths.transitions, *paths.singular]


def _pictures(analysis, scene, folder: Path, svg: bool, extent) -> dict[int, list[Path]]:
    """One picture of every mode, at the configuration the analysis chose for it."""
    out = {}
    modes = analysis.modes
    for mode_id, theta in analysis.paths.pictures.items():
        mode = modes.mode(mode_id) if modes is not None else None
        title = f"mode {mode_id}" + (f" ({mode.dof}-DOF)" if mode is not None else "")
        out[mode_id] = _picture(analysis, scene, theta, title, folder / f"mode-{mode_id}", svg)
    return out


def _isolated_pictures(analysis, scene, folder: Path, svg: bool) -> dict[int, list[Path]]:
    """One picture of every isolated configuration."""
    isolated = analysis.modes.isolated if analysis.modes is not None else ()
    return {
        c.id: _picture(analysis, scene, np.asarray(c.theta, dtype=float),
                       f"isolated configuration {c.id}", folder / f"isolated-{c.id}", svg)
        for c in isolated
    }  # fmt: skip


def _picture(analysis, scene, theta, title: str, stem: Path, svg: bool) -> list[Path]:
    """The solid model at one configuration: ``stem.png`` (and ``stem.svg``)."""
    image = still(scene, theta, title=title, style=PICTURE_STYLE)
    paths = [save_still(image, stem.with_suffix(".png"))]
    if svg:
        from loopmodes.views.picture import View, save_picture  # matplotlib: slow

        pic = save_picture(
            analysis.mechanism,
            theta,
            stem.with_suffix(".svg"),
            view=View(title=title, size=(5.5, 5.0)),
        )
        paths += list(pic.paths.values())
    return paths


# ----- contents ---------------------------------------------------------------------------
def _contents(doc, analysis, figures, pictures, movies, viewer, frames) -> None:
    mech = analysis.mechanism
    names = mech.variable_names
    doc.heading(1, mech.title or mech.name)
    doc.paragraph(f"Mechanism `{mech.name}` ({mech.source}). Reference: {mech.reference or '-'}")
    if mech.reconstruction:
        doc.notice(
            "RECONSTRUCTION: this D-H table is not the source's own table; it is "
            "reconstructed from the source's statements. " + mech.notes
        )
    elif mech.notes:
        doc.paragraph(mech.notes)
    if viewer is not None:
        doc.link(
            "Interactive 3D viewer (offline, one file): every mode with a slider per "
            "driving joint, every transition",
            viewer.name,
        )
    doc.paragraph(
        f"Every configuration shown closes the loop: its loop residual is at most "
        f"{analysis.tolerance:g} × {analysis.length_scale:g} (tolerance × length scale, the "
        "mechanism's largest length), checked by forward kinematics."
    )

    doc.heading(2, "D-H table")
    doc.paragraph("Standard Denavit-Hartenberg convention: T_i = Rz(θi) Tz(di) Tx(ai) Rx(αi).")
    rows = [["i", "joint", "variable", "αi", "ai", "di", "θi"]]
    for i, row in enumerate(mech.joints, start=1):  # as written, over the parameters
        d = str(row.d) if row.revolute else "variable"
        theta = "variable" if row.revolute else str(row.theta)
        rows.append(
            [str(i), row.kind, joint_symbol(names[i - 1]), str(row.alpha), str(row.a), d, theta]
        )
    doc.table(rows)
    if mech.closure.type == "spherical":
        center = ", ".join(str(c) for c in mech.exact_center())
        doc.paragraph(f"Spherical joint centre S = ({center}) in the base frame.")
    else:
        doc.paragraph("Rigid closure: T_1 ⋯ T_n = I, the last link is fixed to the base.")
    if mech.parameters:
        values = ", ".join(f"{k} = {v}" for k, v in mech.parameters.items())
        doc.paragraph(f"Parameters: {values}.")

    _modes_section(doc, analysis)
    if "modes" in figures:
        doc.image(
            _png(figures["modes"]),
            "Every joint along every mode (mode colours); transitions marked and numbered",
        )
    _certificate_section(doc, analysis)
    if analysis.method is not None:
        _qme_section(doc, analysis, figures)
    _paper_section(doc, analysis)
    _mode_gallery(doc, analysis, pictures, movies, frames)


def _modes_section(doc, analysis) -> None:
    """The motion modes: what was found and how, the modes table, the transitions, the
    components without real points and the isolated configurations."""
    doc.heading(2, "Motion modes")
    modes = analysis.modes
    if modes is None:
        doc.paragraph(f"Motion modes not computed: {analysis.modes_error or 'not asked for'}.")
        return
    doc.paragraph(_modes_summary(modes))
    for note in modes.engine_notes:
        doc.paragraph(note)
    if modes.outline:
        doc.paragraph("What is known and what is not:")
        doc.bullets(list(modes.outline))
    if modes.modes:
        _modes_table(doc, analysis)
        _transitions_table(doc, analysis)
        _singular_section(doc, analysis)
    if modes.complex_components:
        doc.paragraph(f"{len(modes.complex_components)} component(s) without real points.")
    _isolated_section(doc, analysis)
    for note in analysis.paths.notes:
        doc.paragraph(f"Not animated: {note}.")


def _modes_summary(modes) -> str:
    """The paragraph opening the modes section: how many modes (or why none is known)
    and which route found them."""
    if modes.engine == "none":
        return (
            "Motion modes **NOT KNOWN**: no engine answered within the time limit (each "
            "declined, ran out of time or failed numerically, as the notes say); what is "
            "known is listed below."
        )
    if modes.modes:
        count = len(modes.modes)
        dofs = ", ".join(str(m.dof) for m in modes.modes)
        return (
            f"{count} motion mode{'s' if count > 1 else ''} (DOF {dofs}): the irreducible "
            f"components of the configuration set that have real points ({_route(modes)}). "
            "Singular: the first-order DOF exceeds the DOF all along the mode. Driven by: the "
            "joints stepped in the animation and the viewer (the others follow by projection "
            "onto the loop, locked joints held)."
        )
    if modes.certified:
        return f"No motion mode: no component with real points moves ({_route(modes)})."
    return (
        f"No motion mode found ({_route(modes)}: components known only modulo a prime "
        "were not searched for real points)."
    )


def _transitions_table(doc, analysis) -> None:
    """The transitions (configurations where modes meet), or that there is none."""
    modes = analysis.modes
    if not modes.transitions:
        doc.paragraph("No transitions: no two modes meet.")
        return
    names = analysis.mechanism.variable_names
    rows = [["transition", "modes", "configuration", "residual"]]
    for t in modes.transitions:
        where = ", ".join(joint_value_text(n, v) for n, v in zip(names, t.theta, strict=True))
        rows.append([str(t.id), ", ".join(map(str, t.modes)), where, f"{t.residual:.1e}"])
    doc.table(rows)


def _route(modes) -> str:
    """Which route answered and whether the answer is certified, e.g. ``"elimination
    route, exact over Q"``."""
    if modes.certified:
        text = f"{modes.engine} route, exact over {modes.field}"
    else:
        text = (
            f"{modes.engine} route over {modes.field}, **NOT CERTIFIED**: a modular, witness "
            "or numerical outline; the certificate below says what is not proved"
        )
    if modes.route != "exact":
        text = (
            f"{modes.engine} route over {modes.field}, **NOT CERTIFIED for the values given**: "
            "the exact work used nearby exact values of some of them (the notes say which)"
        )
    return text


def _modes_table(doc, analysis) -> None:
    names = analysis.mechanism.variable_names
    rows = [["mode", "DOF", "singular", "real circuits", "equations", "locked", "free joints",
             "driven by"]]  # fmt: skip
    for m in analysis.modes.modes:
        path = analysis.paths.mode(m.id)
        drive = ", ".join(joint_symbol(names[k]) for k in path.drive) if path else "-"
        locked = ", ".join(f"{joint_symbol(k)} = {v}" for k, v in m.locked_exact.items()) or "-"
        rows.append(
            [
                str(m.id),
                str(m.dof),
                "**yes**" if m.singular else "no",
                _circuits_cell(m),
                "; ".join(m.equations),
                locked,
                ", ".join(map(joint_symbol, m.free)) or "-",
                drive,
            ]
        )
    doc.table(rows)


def _singular_section(doc, analysis) -> None:
    """The singular configurations inside the modes (crossings, cusps, acnodes), or that
    there are none, or that they were not computed for every mode."""
    modes = analysis.modes
    if not modes.singular:
        doc.paragraph(
            "No singular configuration inside the modes: every mode is smooth at every real point."
            if modes.singular_known
            else "Singular configurations inside the modes: not computed for every mode (the "
            "notes above say which and why)."
        )
        return
    doc.heading(3, f"Singular configurations inside the modes ({len(modes.singular)})")
    doc.paragraph(
        "Where a mode is itself singular (a transition joins two modes, these lie inside "
        "one): a crossing, where the linkage can switch branch; a cusp; an acnode, an "
        "isolated real point of the mode's complex curve that the real motion never reaches. "
        "Branches: the real branches of the mode through the point. Certified: a point of "
        "the mode's singular locus computed exactly and listed completely (the branch count "
        "is numerical; the certificate below says how each was found)."
        + ("" if modes.singular_known else " Not computed for every mode: the notes say which.")
    )
    rows = [["#", "mode", "kind", "branches", "configuration", "residual", "certified"]]
    for c in modes.singular:
        also = f" (also transition {', '.join(map(str, c.transitions))})" if c.transitions else ""
        rows.append(
            [
                str(c.id),
                str(c.mode),
                c.kind + also,
                "-" if c.branches is None else str(c.branches),
                _configuration_cell(analysis.mechanism, c.theta),
                f"{c.residual:.1e}",
                "yes" if c.certified else "**no**",
            ]
        )
    doc.table(rows)


def _isolated_section(doc, analysis) -> None:
    """Every isolated configuration: its joint values, residual, local test, what it is
    and whether it is certified (how: the certificate section)."""
    modes = analysis.modes
    if not modes.isolated:
        return
    mech = analysis.mechanism
    of = f" of {modes.complex_count} complex" if modes.complex_count is not None else ""
    doc.heading(3, f"Isolated configurations ({len(modes.isolated)}{of})")
    doc.paragraph(
        "Real configurations that cannot move. Revolute joints in degrees, prismatic joints "
        "in length units; each closes the loop (residual by forward kinematics); local DOF "
        "by the higher-order test, first-order DOF from the loop Jacobian. How each is "
        "proved: the certificate below; pictures at the end."
    )
    rows = [["#", "configuration", "residual", "local DOF", "first-order DOF", "what it is",
             "certified"]]  # fmt: skip
    for c in modes.isolated:
        rows.append(
            [
                str(c.id),
                _configuration_cell(mech, c.theta),
                f"{c.residual:.1e}",
                str(c.local_dof),
                str(c.first_order_dof),
                isolated_kind(c),
                "yes" if c.certified else "**no**",
            ]
        )
    doc.table(rows)


def _configuration_cell(mechanism, theta) -> str:
    """Joint values to check by hand: ``"θ1 = 180.0000°, ..., d4 = 1.93649"`` (degrees in
    (-180, 180] to 4 decimals, lengths to 6 significant digits)."""
    parts = []
    for name, value, revolute in zip(
        mechanism.variable_names, theta, mechanism.dh.revolute, strict=True
    ):
        if revolute:
            parts.append(f"{joint_symbol(name)} = {round(degrees_wrapped(value), 4) + 0.0:.4f}°")
        else:
            parts.append(f"{name} = {float(value):.6g}")
    return ", ".join(parts)


def _certificate_section(doc, analysis) -> None:
    """How each answer was proved (the text output's certificate), and the verdict."""
    modes = analysis.modes
    if modes is None or modes.engine == "none":
        return
    doc.heading(2, "Certificate")
    entries = certificate_entries(modes)
    if entries:
        doc.bullets([text for text, _ in entries])
    head, _, rest = certificate_verdict(modes, entries).partition(":")
    doc.paragraph(f"**{head}**:{rest}.")
    if modes.unproved:
        doc.bullets([f"not proved: {claim}" for claim in modes.unproved])


def _circuits_cell(mode) -> str:
    """Real circuits of a mode for the modes table: the count and whether it is exact."""
    if mode.circuits is None:
        return "-"
    isolated = sum(1 for c in mode.circuit_list if c.isolated)
    extra = f" + {isolated} isolated point(s)" if isolated else ""
    return f"{mode.circuits}{extra} ({'exact' if mode.circuits_proof else 'traced'})"


def _qme_section(doc, analysis, figures) -> None:
    qme = analysis.method
    doc.heading(2, "Quartic motion equation (the paper's method)")
    curves = qme.coefficients
    doc.paragraph(f"QME: {CASES.get(qme.case, qme.case)}.")
    zero = [f"φ{i}" for i in range(5) if curves.identically_zero[i]]
    if zero:
        doc.paragraph(f"Identically zero for every θ1: {', '.join(zero)}.")
    doc.paragraph("max |φi| over θ1: " + ", ".join(f"{m:.4g}" for m in curves.max_abs) + ".")
    vanishing = qme.vanishing
    if vanishing.everywhere:
        doc.paragraph("All coefficients vanish for every θ1: θ2 is always free.")
    elif not vanishing.points:
        doc.paragraph(f"All coefficients vanish together nowhere ({vanishing.method}).")
    else:
        doc.paragraph(f"All QME coefficients vanish (θ2 free) at ({vanishing.method}):")
        rows = [["θ1 (exact)", "θ1 (deg)", "u = tan(θ1/2)", "order"]]
        for p in vanishing.points:
            rows.append(
                [
                    p.exact or "",
                    f"{np.degrees(p.theta1):.10g}°",
                    p.u_exact or "",
                    str(p.multiplicity or ""),
                ]
            )
        doc.table(rows)
    captions = {
        "coefficients": "QME coefficients R_i = φi / max|φi| against θ1",
        "theta2": "θ2 as a function of θ1: continuous branches labelled with their modes, "
        "the modes with θ1 locked, every transition numbered",
    }
    for name in ("coefficients", "theta2"):
        if name in figures:
            doc.image(_png(figures[name]), captions[name])
    branches = qme.branches.branches
    doc.heading(3, f"Branches of θ2(θ1): {len(branches)} branches")
    doc.paragraph(
        f"Grid of {qme.branches.grid} nodes on the θ1 circle; ends refined by bisection. "
        "θ1 and θ2 are continuous along a branch (they may pass 180°). Mode: the motion mode the "
        "branch lies on."
    )
    on = analysis.paths.branch_modes or ((),) * len(branches)
    rows = [["#", "mode", "θ1 range (deg)", "θ2 range (deg)", "start", "stop", "samples"]]
    for k, (b, modes) in enumerate(zip(branches, on, strict=False), start=1):
        # both continuous along the branch (a branch passing 180 deg reads [60, 180.2],
        # not [-180, 180])
        t1, t2 = np.degrees(b.theta[:, 0]), np.degrees(np.unwrap(b.theta[:, 1]))
        rows.append(
            [
                str(k),
                ", ".join(map(str, modes)) or "-",
                f"[{t1.min():.3f}, {t1.max():.3f}]",
                f"[{t2.min():.3f}, {t2.max():.3f}]",
                "closed" if b.closed else b.start.kind,
                "closed" if b.closed else b.stop.kind,
                str(len(b.theta)),
            ]
        )
    doc.table(rows)
    ends = qme.ends()
    if ends:
        doc.paragraph(f"Branch ends: {len(ends)}.")
        rows = [["kind", "θ1", "θ2", "θ3", "θ4", "residual", "note"]]
        for e in ends:
            deg = np.atleast_1d(degrees_wrapped(e.theta))
            rows.append(
                [
                    e.kind,
                    *(f"{v:.3f}°" for v in deg),
                    f"{e.residual:.1e}",
                    "θ3 free there" if e.theta3_free else "",
                ]
            )
        doc.table(rows)


def _paper_section(doc, analysis) -> None:
    mech = analysis.mechanism
    comparison = analysis.method.paper if analysis.method is not None else ()
    claims = PAPER_CLAIMS.get(mech.name)
    if comparison:
        doc.heading(2, "Compared with the paper")
        doc.paragraph(
            "Each claim of the paper beside what loopmodes finds, with a configuration "
            "anyone can check where they differ."
        )
        rows = [["paper's claim", "loopmodes finds", "agrees"]]
        for c in comparison:
            finding = c.finding
            if c.evidence and "theta_deg" in c.evidence:
                angles = ", ".join(f"{x:.2f}" for x in c.evidence["theta_deg"])
                finding += f" (check at θ = ({angles})°: {c.evidence.get('check', '')})"
            rows.append([c.claim, finding, "yes" if c.agrees else "**no**"])
        doc.table(rows)
    elif claims:
        doc.heading(2, "What the paper states")
        doc.paragraph("The paper's statements, to compare with the tables above:")
        doc.bullets(claims)


def _mode_gallery(doc, analysis, pictures, movies, frames) -> None:
    mech = analysis.mechanism
    names = mech.variable_names
    modes = analysis.modes
    if pictures or movies:
        doc.heading(2, "Every mode: picture and animation")
        rate = 1000 / ANIMATION_STYLE.frame_ms
        doc.paragraph(
            "Each animation is driven by the mode's free joint(s): the driving joint is "
            "stepped, the locked joints are held and the others are projected onto the loop. "
            f"{frames} frames at {rate:g} frames per second; a path that does not return to "
            "its start plays forward and back. Each frame's configuration closes the loop "
            "(its residual is on the frame)."
        )
    for mode_id, paths in pictures.items():
        mode = modes.mode(mode_id) if modes is not None else None
        doc.heading(3, f"Mode {mode_id}" + (f" ({mode.dof}-DOF)" if mode is not None else ""))
        theta = analysis.paths.pictures[mode_id]
        values = ", ".join(joint_value_text(n, v) for n, v in zip(names, theta, strict=True))
        figure = paper_figure(mech.name, mode) if mode is not None else None
        extra = f" (cf. the paper's {figure})" if figure else ""
        what = "; ".join(mode.equations) if mode is not None else ""
        doc.image(paths[0], f"Mode {mode_id}{extra}: {what}. Configuration: {values}.")
        movie = movies.get(f"mode-{mode_id}")
        if movie is not None:
            _movie(doc, *movie)
    transitions = [m for name, m in movies.items() if name.startswith("transition-")]
    if transitions:
        doc.heading(2, "Every transition: from one mode into another")
        for movie in transitions:
            _movie(doc, *movie)


def _isolated_gallery(doc, analysis, pictures: dict[int, list[Path]]) -> None:
    """A picture of every isolated configuration."""
    if not pictures:
        return
    doc.heading(2, "Every isolated configuration: picture")
    for c in analysis.modes.isolated:
        if c.id in pictures:
            doc.heading(3, f"Isolated configuration {c.id}")
            values = _configuration_cell(analysis.mechanism, c.theta)
            doc.image(
                pictures[c.id][0],
                f"Isolated configuration {c.id}: {isolated_kind(c)}. Configuration: {values} "
                f"(residual {c.residual:.1e}).",
            )


def _movie(doc, path, result) -> None:
    gif = result.paths["gif"]
    extra = ""
    if "mp4" in result.paths:
        extra = f" MP4: {result.paths['mp4'].relative_to(doc.folder).as_posix()}."
    doc.image(gif, f"{path.title}. Largest loop residual {result.residual.max():.0e}.{extra}")


def _png(paths) -> Path:
    return next(p for p in paths if p.suffix == ".png")
