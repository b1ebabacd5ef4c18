"""The report and the text output say the same as the analysis, and not more: every
isolated configuration listed (joint values that close the loop) and pictured, no empty
modes table, no "exact" beside an answer that is not certified, one consistent account of
what is certified, and preset notes that agree with the analysis."""

import re

import numpy as np
import pytest

from loopmodes.analysis.analyze import analyze
from loopmodes.kinematics.forward import frames, loop_residual
from loopmodes.model.mechfile import load
from loopmodes.model.sources import preset_names
from loopmodes.views.json_output import analysis_json
from loopmodes.views.report import write_report
from loopmodes.views.text_output import analysis_text

ROW = re.compile(r"^\| (\d+) \| ((?:θ\d+|d\d+) = [^|]*) \|", re.MULTILINE)
"""A row of the isolated configurations table: its id and its joint values."""


def _report(name, folder, engine="auto"):
    analysis = analyze(load(name), engine=engine)
    return analysis, write_report(analysis, folder, animations=False)


@pytest.fixture(scope="module")
def flat(tmp_path_factory):
    return _report("planar-4r-flat", tmp_path_factory.mktemp("report-flat"))


@pytest.fixture(scope="module")
def general_6r(tmp_path_factory):
    return _report("general-6r", tmp_path_factory.mktemp("report-6r"))


def _isolated_rows(markdown: str, mechanism) -> dict[int, np.ndarray]:
    """The joint values of each row of the isolated configurations table (radians,
    lengths for prismatic joints), read from the text alone."""
    section = markdown.split("### Isolated configurations", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for number, cell in ROW.findall(section):
        values = {}
        for item in cell.split(", "):
            name, value = item.split(" = ")
            values[name.replace("θ", "theta")] = value
        assert list(values) == list(mechanism.variable_names), cell
        rows[int(number)] = np.array(
            [
                np.radians(float(v.rstrip("°"))) if v.endswith("°") else float(v)
                for v in values.values()
            ]
        )
    return rows


def test_flat_four_bar_lists_and_pictures_its_stretched_configuration(flat):
    """Links 1, 1, 1 reach the ground link 3 only stretched along it: theta = (180, 0, 0,
    180) deg by construction, the one real configuration, which cannot move."""
    analysis, report = flat
    md = report.markdown.read_text("utf-8")
    rows = _isolated_rows(md, analysis.mechanism)
    assert list(rows) == [1]
    assert np.allclose(np.degrees(rows[1]), [180, 0, 0, 180], atol=1e-4)
    assert "θ1 = 180.0000°, θ2 = 0.0000°, θ3 = 0.0000°, θ4 = 180.0000°" in md
    assert "isolated real point of a 1-dimensional complex component" in md
    assert "that there are no others is not proved" in md  # how it is (not) certified
    picture = report.html.parent / "pictures" / "isolated-1.png"
    assert picture in report.pictures and picture.stat().st_size > 0
    assert "](pictures/isolated-1.png)" in md
    html = report.html.read_text("utf-8")
    assert html.count('<img src="data:image/png;base64,') == len(report.pictures)


def test_a_loop_without_motion_says_so_without_an_empty_table(flat, general_6r):
    for analysis, report in (flat, general_6r):
        md = report.markdown.read_text("utf-8")
        assert "0 motion modes" not in md and "(DOF )" not in md
        assert "No motion mode: no component with real points moves" in md
        assert "| mode | DOF |" not in md  # no modes table without a mode
        assert "No transitions" not in md
        text = analysis_text(analysis)
        assert "Motion modes: none (" in text and "Motion modes: 0" not in text


def test_general_6r_report_lists_every_real_assembly_and_each_closes_the_loop(general_6r):
    analysis, report = general_6r
    mech = analysis.mechanism
    listed = analysis_json(analysis)["isolated_configurations"]
    assert len(listed) == 8  # 16 complex assemblies, 8 real (msolve, certified)
    md = report.markdown.read_text("utf-8")
    rows = _isolated_rows(md, mech)
    assert sorted(rows) == [c["id"] for c in listed]
    for c in listed:
        theta = rows[c["id"]]
        # four decimals of a degree: the loop closes to what that rounding allows
        assert float(loop_residual(mech, theta)) < 1e-4 * mech.length_scale
        gap = np.angle(np.exp(1j * (theta - np.asarray(c["theta"]))))
        assert np.abs(np.degrees(gap)).max() < 1e-4
    assert "Isolated configurations (8 of 16 complex)" in md
    assert md.count("a rigid assembly (a point of a zero-dimensional component)") >= 8
    assert "isolated configurations 1-8: each a real point of a certified" in md
    assert {p.name for p in report.pictures} == {f"isolated-{k}.png" for k in range(1, 9)}


def test_flat_four_bar_verdict_does_not_hide_what_is_not_proved(flat):
    """The answer is certified (every component and rigid assembly), but its one isolated
    configuration was found by a numerical search: the verdict says it does not cover
    that, in the text and in the report."""
    analysis, report = flat
    text = " ".join(analysis_text(analysis).split())
    assert "this verdict does not cover the 1 entry above that is not certified " in text
    assert "(isolated configuration 1)" in text
    assert "not proved: isolated configurations [1]" in text
    md = report.markdown.read_text("utf-8")
    assert "## Certificate" in md and "(isolated configuration 1)" in md


def test_an_answer_that_is_not_certified_is_never_called_exact(tmp_path):
    # the witness route on purpose: the automatic one now proves this Bricard
    analysis, report = _report("bricard-line-symmetric", tmp_path, engine="witness")
    assert not analysis.modes.certified and analysis.modes.engine == "witness"
    md = report.markdown.read_text("utf-8")
    modes = md.split("## Motion modes", 1)[1].split("\n## ", 1)[0]
    assert "exact over" not in modes
    assert "**NOT CERTIFIED**" in modes
    assert "**NOT CERTIFIED**: see the lines above" in md
    assert len(_isolated_rows(md, analysis.mechanism)) == len(analysis.modes.isolated) == 4
    assert "<strong>NOT CERTIFIED</strong>" in report.html.read_text("utf-8")


def test_kite_text_keeps_transitions_apart_from_singular_configurations():
    """The kite's two modes meet at two transitions; neither mode is singular anywhere.
    The text says both, and its verdict names what it does not cover."""
    analysis = analyze(load("planar-kite"))
    assert analysis.modes.singular == () and analysis.modes.singular_known
    assert len(analysis.modes.transitions) == 2
    text = " ".join(analysis_text(analysis).split())
    assert "Singular configurations inside the modes: none (every mode is smooth" in text
    assert "at the transitions above two modes meet, each of them smooth there" in text
    uncertified = sum(not j.certified for j in analysis.modes.joint_limits)
    assert uncertified and f"does not cover the {uncertified} entries above" in text


def test_preset_notes_hold_no_placeholder():
    for name in preset_names():
        mech = load(name)
        assert "..." not in mech.notes and "..." not in mech.title, name


def test_centred_slider_crank_circuits_are_mirror_images_in_the_normal_line():
    """What the preset's notes say of its two circuits, checked on the traced points:
    the slider (at O2, on the slider line through the crank pivot) stays on one side of
    the pivot on each circuit, d4 in [2, 4] or [-4, -2]; mirroring a circuit in the line
    through the pivot normal to the slider line gives the other circuit, mirroring it in
    the slider line gives itself."""
    mech = load("slider-crank-centred")
    assert "d4 in [2, 4] and [-4, -2]" in mech.notes
    assert "mirror images of each other in the line through the crank pivot normal" in mech.notes
    mode = analyze(mech).modes.modes[0]
    assert mode.circuits == 2 and len(mode.branches) == 2
    clouds = []
    for branch in mode.branches:
        poses = np.array([frames(mech.dh, q) for q in branch.points])
        pins = poses[:, 1:3, :2, 3].reshape(len(poses), 4)  # crank pin O1, slider O2 (x, y)
        assert np.allclose(poses[:, 2, 0, 3], 0, atol=1e-9)  # the slider line: x = 0
        assert np.allclose(np.abs(poses[:, 2, 1, 3]), np.abs(branch.points[:, 3]), atol=1e-9)
        clouds.append(pins)
    sides = sorted((b.points[:, 3].min(), b.points[:, 3].max()) for b in mode.branches)
    assert np.allclose(sides, [(-4, -2), (2, 4)], atol=1e-3)

    def gap(points, cloud):  # farthest point of one set from the other
        return np.linalg.norm(points[:, None] - cloud[None], axis=2).min(axis=1).max()

    normal = np.array([1, -1, 1, -1])  # (x, y) -> (x, -y) for both points
    slider_line = np.array([-1, 1, -1, 1])  # (x, y) -> (-x, y)
    step = max(np.linalg.norm(np.diff(c, axis=0), axis=1).max() for c in clouds)
    assert gap(clouds[0] * normal, clouds[1]) < step
    assert gap(clouds[0] * slider_line, clouds[0]) < step
    assert gap(clouds[0] * slider_line, clouds[1]) > 3
