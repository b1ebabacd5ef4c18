"""The report: files, offline HTML, the key numbers, every mode and transition shown,
and a report of a loop that is no RRRRS (no QME parts)."""

import base64
import re

import numpy as np
import pytest
from linkages import parallelogram
from PIL import Image

from loopmodes.analysis.analyze import analyze, from_modes
from loopmodes.model.mechfile import load
from loopmodes.views.report import write_report


@pytest.fixture(scope="module")
def perpendicular(tmp_path_factory):
    analysis = analyze(load("rrrrs-perpendicular"))
    folder = tmp_path_factory.mktemp("report-perpendicular")
    return analysis, write_report(analysis, folder, animation_frames=10)


@pytest.fixture(scope="module")
def parallel(tmp_path_factory):
    analysis = analyze(load("rrrrs-parallel"))
    folder = tmp_path_factory.mktemp("report-parallel")
    return analysis, write_report(analysis, folder, animations=False)


@pytest.fixture(scope="module")
def four_bar(tmp_path_factory):
    mech, modes = parallelogram()
    analysis = from_modes(mech, modes)
    folder = tmp_path_factory.mktemp("report-four-bar")
    return analysis, write_report(analysis, folder, animation_frames=10)


def test_files_are_written(perpendicular):
    analysis, report = perpendicular
    folder = report.html.parent
    assert report.markdown == folder / "report.md" and report.viewer == folder / "viewer.html"
    for path in report.paths():
        assert path.exists() and path.stat().st_size > 0, path
    assert {p.name for p in report.figures} >= {"coefficients.png", "theta2.png", "modes.png"}
    modes = [m.id for m in analysis.modes.modes]
    assert {p.stem for p in report.pictures} == {f"mode-{k}" for k in modes}
    gifs = {p.stem for p in report.animations if p.suffix == ".gif"}
    transitions = [t.id for t in analysis.modes.transitions]
    assert gifs == {f"mode-{k}" for k in modes} | {f"transition-{k}" for k in transitions}
    for png in report.pictures:
        pixels = np.asarray(Image.open(png).convert("RGB"))
        assert 0.05 < (~np.all(pixels >= 250, axis=-1)).mean() < 0.7  # not blank


def test_html_is_offline_with_every_image_inlined(perpendicular):
    analysis, report = perpendicular
    text = report.html.read_text(encoding="utf-8")
    assert "http://" not in text and "https://" not in text
    assert "<script" not in text
    sources = re.findall(r'<img src="([^"]+)"', text)
    count = len(analysis.modes.modes) + len(analysis.modes.transitions)
    assert len(sources) == 3 + len(analysis.modes.modes) + count  # figures, pictures, GIFs
    for src in sources:
        assert src.startswith(("data:image/png;base64,", "data:image/gif;base64,"))
        kind, payload = src.split(",", 1)
        data = base64.b64decode(payload)
        assert data[:4] == (b"\x89PNG" if "png" in kind else b"GIF8")
    hrefs = re.findall(r'href="([^"]+)"', text)
    assert set(hrefs) == {"data:,", "viewer.html"}  # the viewer is a sibling file


def test_report_holds_the_key_numbers(perpendicular):
    analysis, report = perpendicular
    for text in (report.html.read_text(encoding="utf-8"), report.markdown.read_text("utf-8")):
        assert "-pi/4" in text and "pi/4" in text  # exact vanishing angles
        assert "-45°" in text and "45°" in text
        assert f"{len(analysis.method.branches.branches)} branches" in text
        assert "junction" in text and "vanishing" in text
        assert "sqrt(2)*r/2" in text and "r = 1" in text  # the D-H table, exact
        assert "Figure 2" in text and "Figure 5" in text and "Figure 6" in text
        assert "RECONSTRUCTION" not in text
        assert "θ1 = 135.0°, θ2 = -90.0°, θ3 = 90.0°, θ4 = -45.0°" in text  # transition 5
    md = report.markdown.read_text("utf-8")
    for link in re.findall(r"\]\(([^)]+)\)", md):
        assert (report.html.parent / link).exists(), link


def test_html_shows_emphasis_not_markdown(perpendicular):
    _, report = perpendicular
    text = report.html.read_text(encoding="utf-8")
    assert "**" not in text
    assert "<strong>no</strong>" in text  # a claim of the paper that loopmodes finds false
    assert "**no**" in report.markdown.read_text("utf-8")


def test_branches_table_names_the_modes(perpendicular):
    analysis, report = perpendicular
    md = report.markdown.read_text("utf-8")
    rows = [line for line in md.splitlines() if re.match(r"\| \d+ \| \d", line)]
    branch_rows = [r for r in rows if "[" in r]  # the branch table has theta ranges
    assert len(branch_rows) == len(analysis.method.branches.branches)
    for row, on in zip(branch_rows, analysis.paths.branch_modes, strict=True):
        assert row.split(" | ")[1] == ", ".join(map(str, on))


def test_parallel_report_says_reconstruction_and_shows_figures_7_10_11(parallel):
    analysis, report = parallel
    text = report.html.read_text(encoding="utf-8")
    assert "RECONSTRUCTION" in text
    assert "Figure 7" in text and "Figure 10" in text and "Figure 11" in text
    assert len(report.pictures) == len(analysis.modes.modes)
    assert not report.animations


def test_report_of_a_loop_without_qme(four_bar):
    _, report = four_bar
    text = report.markdown.read_text("utf-8")
    assert "Quartic motion equation" not in text and "Compared with the paper" not in text
    assert "Rigid closure" in text and "| 4 | revolute | θ4 |" in text
    assert {p.name for p in report.figures} == {"modes.png", "modes.svg"}
    assert {p.stem for p in report.animations} == {
        "mode-1",
        "mode-2",
        "transition-1",
        "transition-2",
    }
    assert "2 motion modes (DOF 1, 1)" in text


def test_report_of_a_loop_whose_modes_are_unknown(tmp_path):
    mech, _ = parallelogram()
    analysis = analyze(mech)  # no engine for this loop in this version: modes_error
    report = write_report(analysis, tmp_path)
    text = report.markdown.read_text("utf-8")
    if analysis.modes is None:
        assert "Motion modes not computed" in text
        assert report.viewer is None and not report.animations
    assert "D-H table" in text


def test_both_assembly_circuits_of_a_grashof_four_bar_are_animated(tmp_path):
    """Lengths 2, 3, 4, 7/2: s + l = 6 < p + q = 13/2, a Grashof four-bar, whose one mode
    has two real circuits (the two assemblies) that never meet: each gets its animation,
    and the configurations of the two animated circuits stay apart."""
    analysis = analyze(load("planar-4r-generic"))
    report = write_report(analysis, tmp_path, animation_frames=6)
    names = {p.name for p in report.animations if p.suffix == ".gif"}
    assert {"mode-1.gif", "mode-1-circuit-2.gif"} <= names
    one, two = (np.asarray(p.theta) for p in analysis.paths.modes[:2])
    gap = np.abs(np.angle(np.exp(1j * (one[:, None, :] - two[None, :, :])))).max(axis=2)
    assert gap.min() > 0.1


def test_every_structured_mode_says_what_proves_it(perpendicular):
    """The RRRRS structured route leaves its modes' own certificate empty: the text and
    the report say what the route proves for each kind of mode, never an empty line."""
    from loopmodes.views.text_output import analysis_text

    analysis, report = perpendicular
    text = analysis_text(analysis)
    assert not re.search(r"^\s+mode \d+:\s*$", text, re.MULTILINE)
    md = report.markdown.read_text("utf-8")
    assert "## Certificate" in md
    kinds = {m.id: m.kind for m in analysis.modes.modes}
    assert set(kinds.values()) == {"surface", "fibre", "point", "curve"}
    for mode_id in kinds:
        line = next(x for x in md.splitlines() if x.startswith(f"- mode {mode_id}: "))
        assert line.startswith(f"- mode {mode_id}: structured route: ")
        assert f"exact factorisation over {analysis.modes.field}" in line or "exactly" in line
        assert f"mode {mode_id}: structured route: " in " ".join(text.split())
    fibre = next(m for m in analysis.modes.modes if m.kind == "fibre")
    assert "every QME coefficient vanishes" in md.split(f"- mode {fibre.id}: ")[1].split("\n")[0]
