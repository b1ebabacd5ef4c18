"""The offline viewer: its embedded data, no external URL, and end to end in Chromium."""

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest
from browser import ARGS, CHROMIUM
from linkages import parallelogram, slider_loop

from loopmodes.analysis.analyze import analyze, from_modes
from loopmodes.kinematics.forward import loop_residual
from loopmodes.model.mechfile import load
from loopmodes.views.viewer import write_viewer


@pytest.fixture(scope="module")
def viewer(tmp_path_factory):
    analysis = analyze(load("rrrrs-perpendicular"))
    path = write_viewer(analysis, tmp_path_factory.mktemp("viewer") / "viewer.html")
    return analysis, path


@pytest.fixture(scope="module")
def general_viewers(tmp_path_factory):
    """Viewers of a rigid closure (the parallelogram) and of a prismatic joint."""
    folder = tmp_path_factory.mktemp("general-viewers")
    out = []
    for build in (parallelogram, slider_loop):
        mech, modes = build()
        analysis = from_modes(mech, modes)
        out.append((analysis, write_viewer(analysis, folder / f"{mech.name}.html")))
    return out


def embedded(path: Path) -> dict:
    text = path.read_text(encoding="utf-8")
    match = re.search(
        r'<script type="application/json" id="loopmodes-data">(.*?)</script>', text, re.S
    )
    return json.loads(match.group(1))


def test_html_has_no_external_url(viewer):
    _, path = viewer
    text = path.read_text(encoding="utf-8")
    assert "http://" not in text and "https://" not in text
    for attr in re.findall(r'\b(?:src|href)\s*=\s*"([^"]*)"', text):
        assert attr.startswith("data:"), attr
    assert not re.search(r"<script[^>]*\bsrc=", text)
    assert not re.search(r"url\(", text)
    assert "import(" not in text and "fetch(" not in text and "XMLHttpRequest" not in text


def test_every_mode_and_transition_has_an_entry(viewer):
    analysis, path = viewer
    mech = analysis.mechanism
    data = embedded(path)
    names = [p["name"] for p in data["paths"]]
    for m in analysis.modes.modes:
        assert f"mode-{m.id}" in names
    for t in analysis.modes.transitions:
        assert f"transition-{t.id}" in names
    assert len([n for n in names if n.startswith("branch-")]) == len(
        analysis.method.branches.branches
    )
    for p in data["paths"]:
        if p["kind"] == "path":
            theta = np.array(p["theta"])
            assert theta.shape[1] == 4 and len(theta) >= 30
            assert loop_residual(mech, theta).max() < 1e-9
            assert p["segments"][0]["start"] == 0 and p["segments"][-1]["stop"] == len(theta)
    (grid,) = [p for p in data["paths"] if p["kind"] == "grid"]  # the 2-DOF mode
    assert len(grid["drive"]) == 2 and [len(v) for v in grid["values"]] == [49, 49]
    nodes = np.array([c for row in grid["theta"] for c in row])
    assert loop_residual(mech, nodes).max() < 1e-9
    parts = data["mesh"]["parts"]
    assert [p["name"] for p in parts][:2] == ["ground", "joint1"]
    for p in parts:
        verts = np.frombuffer(base64.b64decode(p["vertices"]), dtype="<f4").reshape(-1, 3)
        faces = np.frombuffer(base64.b64decode(p["faces"]), dtype="<u4").reshape(-1, 3)
        assert len(faces) and faces.max() < len(verts)
    np.testing.assert_allclose(data["mechanism"]["dh"]["a"], mech.dh.a)
    assert data["plot"]["vanishing"] == pytest.approx([-45.0, 45.0])
    assert {m["id"] for m in data["plot"]["modes"]} == {m.id for m in analysis.modes.modes}
    assert [e["label"] for e in data["legend"]] == [
        "link 1",
        "link 2",
        "link 3",
        "link 4",
        "ground",
    ]


def test_reconstruction_notice(tmp_path):
    analysis = analyze(load("rrrrs-parallel"))
    text = write_viewer(analysis, tmp_path / "v.html").read_text(encoding="utf-8")
    assert "RECONSTRUCTION" in text


def test_rigid_and_prismatic_data(general_viewers):
    (_, four_bar_path), (_, slider_path) = general_viewers
    data = embedded(four_bar_path)
    assert data["mechanism"]["closure"] == {"type": "rigid"}
    assert "spherical" not in [p["name"] for p in data["mesh"]["parts"]]
    data = embedded(slider_path)
    assert data["mechanism"]["joints"]["revolute"] == [True, True, False, True]
    assert data["mechanism"]["joints"]["symbols"][2] == "d3"


@pytest.fixture(scope="module")
def browser_page(viewer, tmp_path_factory):
    if not CHROMIUM.exists():
        pytest.skip("no /usr/bin/chromium (Debian package 'chromium'): browser test skipped")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    _, path = viewer
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_api.sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(profile),
            executable_path=str(CHROMIUM),
            args=ARGS,
            headless=True,
            viewport={"width": 1280, "height": 800},
        )
        page = context.new_page()
        events = {"console": [], "errors": [], "requests": [], "blocked": []}
        page.on("console", lambda m: events["console"].append((m.type, m.text)))
        page.on("pageerror", lambda e: events["errors"].append(str(e)))
        page.on("request", lambda r: events["requests"].append(r.url))

        def guard(route):
            if route.request.url.startswith(("file://", "data:")):
                route.continue_()
            else:
                events["blocked"].append(route.request.url)
                route.abort()

        context.route("**/*", guard)
        page.goto(path.resolve().as_uri())
        page.wait_for_function("window.loopmodesViewer && window.loopmodesViewer.ready")
        yield page, events, path
        context.close()


def canvas_pixels(page, selector: str) -> np.ndarray:
    import io

    from PIL import Image

    png = page.locator(selector).screenshot()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def test_slider_changes_the_picture(browser_page):
    page, _, _ = browser_page
    names = page.evaluate("window.loopmodesViewer.paths")
    page.select_option("#path", str(names.index("mode-4")))
    before, plot_before = canvas_pixels(page, "#model"), canvas_pixels(page, "#plot")
    drawn = ~np.all(before >= 245, axis=-1)
    assert 0.03 < drawn.mean() < 0.8  # the solid model is on the canvas
    last = int(page.locator("#slider").get_attribute("max"))
    page.locator("#slider").fill(str(last // 2))
    state = page.evaluate("({...window.loopmodesViewer})")
    assert state["frame"] == last // 2 and state["sliders"] == 1
    assert state["residual"] < 1e-9  # the configuration shown closes the loop (in JS)
    after, plot_after = canvas_pixels(page, "#model"), canvas_pixels(page, "#plot")
    assert np.abs(after - before).max(axis=-1).astype(bool).mean() > 0.01
    assert np.abs(plot_after - plot_before).max() > 0  # the marker moved
    assert "θ1 =" in page.locator("#angles").inner_text()


def test_two_dof_mode_has_two_sliders(browser_page):
    page, _, _ = browser_page
    kinds = page.evaluate("window.loopmodesViewer.kinds")
    page.select_option("#path", str(kinds.index("grid")))
    assert page.locator("#sliders input[type=range]").count() == 2
    first = page.evaluate("({...window.loopmodesViewer})")
    page.locator("#slider2").fill("5")  # the second slider: theta3
    second = page.evaluate("({...window.loopmodesViewer})")
    assert second["cell"] == [first["cell"][0], 5]
    np.testing.assert_allclose(
        np.array(second["theta"])[[0, 1, 3]], np.array(first["theta"])[[0, 1, 3]]
    )
    assert second["theta"][2] != pytest.approx(first["theta"][2])
    page.locator("#slider").fill("3")  # the first slider: theta2
    third = page.evaluate("({...window.loopmodesViewer})")
    assert third["cell"] == [3, 5] and third["theta"][2] == pytest.approx(second["theta"][2])
    assert third["residual"] < 1e-9
    assert (
        "θ2" in page.locator("#sliders").inner_text()
        and "θ3" in page.locator("#sliders").inner_text()
    )


def test_joint_labels_triad_and_legend(browser_page):
    page, _, _ = browser_page
    state = page.evaluate("({...window.loopmodesViewer})")
    labels = state["overlay"]["labels"]
    shown = sorted(",".join(sorted(x["text"].split(","))) for x in labels)
    assert "".join(shown).replace(",", "").count("S") == 1
    assert sorted("".join(shown).replace(",", "")) == sorted("1234S")
    pixels = canvas_pixels(page, "#model")
    scale = pixels.shape[1] / 640
    for label in labels:  # a white box with dark text at each label
        x, y = int(label["x"] * scale), int(label["y"] * scale)
        box = pixels[y - 6 : y + 7, x - 4 : x + 5]
        assert (box.min(axis=-1) < 100).any() and (box.min(axis=-1) > 240).any()
    axes = {t["axis"]: t for t in state["overlay"]["triad"]}
    assert set(axes) == {"X", "Y", "Z"}
    assert axes["Z"]["to"][1] < axes["Z"]["from"][1]  # Z_0 points up on the screen
    legend = page.locator("#legend").inner_text()
    assert "link 1" in legend and "ground" in legend


def test_path_selector_and_play(browser_page):
    page, _, _ = browser_page
    names = page.evaluate("window.loopmodesViewer.paths")
    index = names.index("transition-5")
    page.select_option("#path", str(index))
    assert page.evaluate("window.loopmodesViewer.path") == names[index]
    page.locator("#play").click()
    page.wait_for_function("window.loopmodesViewer.frame > 5", timeout=10_000)
    page.locator("#play").click()
    assert page.evaluate("window.loopmodesViewer.playing") is False
    assert "θ1 =" in page.locator("#angles").inner_text()
    page.evaluate("window.loopmodesViewer.setFrame(0)")
    assert "mode 3" in page.locator("#label").inner_text()
    page.evaluate("window.loopmodesViewer.setFrame(1000)")
    assert "mode 5" in page.locator("#label").inner_text()


def test_no_console_error_and_no_network_request(browser_page):
    page, events, path = browser_page
    page.evaluate("window.loopmodesViewer.setFrame(3)")
    assert not events["errors"], events["errors"]
    assert not [m for m in events["console"] if m[0] in ("error", "warning")], events["console"]
    assert not events["blocked"], events["blocked"]
    assert events["requests"] == [path.resolve().as_uri()]


def test_rigid_and_prismatic_kinematics_in_the_browser(browser_page, general_viewers):
    """The page's own forward kinematics closes the loop on every configuration it shows:
    the rigid closure's pose error and the prismatic joint's slide (checked in JS)."""
    page, _, _ = browser_page
    for analysis, path in general_viewers:
        page.goto(path.resolve().as_uri())
        page.wait_for_function("window.loopmodesViewer && window.loopmodesViewer.ready")
        for name in page.evaluate("window.loopmodesViewer.paths"):
            page.select_option(
                "#path", str(page.evaluate("window.loopmodesViewer.paths").index(name))
            )
            worst = page.evaluate(
                """() => { const v = window.loopmodesViewer; let worst = 0;
                  for (let k = 0; k < 400; k += 7) {
                    v.setFrame(k); worst = Math.max(worst, v.residual);
                  }
                  return worst; }"""
            )
            assert worst < 1e-9 * analysis.mechanism.length_scale, name
        # an open configuration is seen as open: the residual check is not vacuous
        bad = page.evaluate("window.loopmodesViewer.loopResidual([0.3, 0.2, 0.1, 0.4])")
        assert bad > 1e-3
