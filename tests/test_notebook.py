"""Rich display in Jupyter (`loopmodes.views.notebook`) and the example notebook.

The expected values come from outside the code: a planar parallelogram has 2 motion
modes that meet at its two flat configurations and a rhombus 3 modes (Husty and
Schadlbauer 2013, the presets' sources); a Grashof four-bar whose shortest link is next
to the base is a crank-rocker with two assembly circuits (Grashof's criterion, computed
in the notebook from the link lengths). The notebook runs in a real Jupyter kernel.
"""

from __future__ import annotations

import base64
import html
import io
import re
import subprocess
import sys
from pathlib import Path

import pytest
from browser import ARGS, CHROMIUM
from PIL import Image

import loopmodes
from loopmodes.analysis.analyze import analyze

NOTEBOOK = Path(__file__).resolve().parent.parent / "docs" / "notebooks" / "four_bar.ipynb"


def _rows(table_html: str) -> list[list[str]]:
    """The body rows of an HTML table, each a list of cell texts (tags removed)."""
    body = table_html.split("<tbody>", 1)[1].split("</tbody>", 1)[0]
    rows = re.findall(r"<tr>(.*?)</tr>", body)
    return [
        [html.unescape(re.sub(r"<[^>]+>", "", c)) for c in re.findall(r"<td>(.*?)</td>", r)]
        for r in rows
    ]


def _table(page: str, first_header: str) -> list[list[str]]:
    for table in re.findall(r"<table>.*?</table>", page):
        if f"<th>{first_header}</th>" in table.split("</th>", 1)[0] + "</th>":
            return _rows(table)
    raise AssertionError(f"no table starting with {first_header!r}")


def test_parallelogram_table_has_its_two_modes_and_flat_transitions():
    page = loopmodes.find_modes(loopmodes.load("planar-parallelogram"))._repr_html_()
    modes = _table(page, "mode")
    assert len(modes) == 2  # parallelogram and anti-parallelogram motion
    assert [row[1] for row in modes] == ["1", "1"]  # both 1-DOF
    transitions = _table(page, "transition")
    # the two modes meet where all four joints are aligned (the flat configurations)
    flat = {tuple(round(float(x)) % 360 for x in row[2].split(", ")) for row in transitions}
    assert flat == {(0, 180, 0, 180), (180, 0, 180, 0)}
    assert "certified" in page


def test_rhombus_table_has_three_modes():
    page = loopmodes.find_modes(loopmodes.load("planar-rhombus"))._repr_html_()
    assert len(_table(page, "mode")) == 3


def test_analysis_html_has_the_table_and_a_figure():
    result = analyze(loopmodes.load("planar-parallelogram"))
    page = result._repr_html_()
    assert len(_table(page, "mode")) == 2
    images = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert len(images) == 1  # the modes figure (no QME figure for a four-bar)
    picture = Image.open(io.BytesIO(base64.b64decode(images[0])))
    assert picture.format == "PNG" and picture.width > 300 and picture.height > 300
    assert "Planar parallelogram" in page  # the preset's title


def test_viewer_cell_holds_the_whole_offline_page():
    from loopmodes.views.notebook import viewer
    from loopmodes.views.viewer import viewer_html

    result = analyze(loopmodes.load("planar-parallelogram"))
    cell = viewer(result, height=500)._repr_html_()
    assert cell.startswith("<iframe ") and "height:500px" in cell
    srcdoc = html.unescape(re.search(r'srcdoc="([^"]*)"', cell).group(1))
    assert srcdoc == viewer_html(result)
    # nothing is loaded from the network: no external script, style, image or frame
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", srcdoc)


def test_notebook_module_imports_no_matplotlib():
    code = (
        "import sys, loopmodes.views.notebook; "
        "print(sorted(m for m in ('matplotlib', 'sympy', 'scipy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_example_notebook_runs_in_a_kernel():
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        notebook, timeout=300, kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOK.parent)}},
    )  # fmt: skip
    client.execute()
    texts, pages = [], []
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            if "text" in output:
                texts.append(output["text"])
            if "text/html" in output.get("data", {}):
                pages.append(output["data"]["text/html"])
    text = "\n".join(texts)
    # Grashof's criterion on the link lengths 2, 3, 4, 7/2: 2 + 4 < 3 + 7/2
    assert "s + l = 6.0, p + q = 6.5: Grashof True" in text
    # a Grashof crank-rocker: one 1-DOF mode, two circuits, the shortest link's joints cranks
    assert "modes: 1 DOF: 1 circuits: 2" in text
    assert "turn fully: ['theta1', 'theta2']" in text
    analysis_page, viewer_page = pages
    assert len(_table(analysis_page, "mode")) == 1
    assert "data:image/png;base64," in analysis_page
    assert viewer_page.startswith("<iframe ")


def test_viewer_cell_runs_offline_in_a_browser(tmp_path):
    """The cell's HTML in a page as a notebook shows it: the viewer runs inside the frame,
    requests nothing outside the page, grows to its content and moves with its slider."""
    if not CHROMIUM.exists():
        pytest.skip("no /usr/bin/chromium (Debian package 'chromium'): browser test skipped")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    from loopmodes.views.notebook import viewer

    result = analyze(loopmodes.load("planar-parallelogram"))
    page_path = tmp_path / "cell.html"
    cell = viewer(result, height=300)._repr_html_()
    page_path.write_text(f"<!DOCTYPE html><html><body><div>{cell}</div></body></html>")
    outside = []
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        context = browser.new_context(viewport={"width": 1280, "height": 800})

        def guard(route):
            if route.request.url.startswith(("file://", "data:", "about:")):
                route.continue_()
            else:
                outside.append(route.request.url)
                route.abort()

        context.route("**/*", guard)
        page = context.new_page()
        page.goto(page_path.as_uri())
        frame = page.frames[1]
        frame.wait_for_function("window.loopmodesViewer && window.loopmodesViewer.ready")
        page.wait_for_function("document.querySelector('iframe').clientHeight > 300")
        inner = frame.evaluate("document.documentElement.scrollHeight")
        assert page.evaluate("document.querySelector('iframe').clientHeight") >= inner
        last = int(frame.locator("#slider").get_attribute("max"))
        frame.locator("#slider").fill(str(last // 2))
        state = frame.evaluate("({...window.loopmodesViewer})")
        assert state["frame"] == last // 2
        assert state["residual"] < 1e-9  # the configuration shown closes the loop
        browser.close()
    assert outside == []
