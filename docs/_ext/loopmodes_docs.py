"""Sphinx extension of the loopmodes documentation: commands run during the build, and the
pictures the build produces.

Directives (MyST: ```` ```{loopmodes-run} analyze bennett ```` ````):

``loopmodes-run ARGS``
    Runs ``loopmodes ARGS`` from the repository's root while the site is built and shows
    the command and what it printed (stdout; ``:stderr:`` adds stderr). A command that
    exits with another code than ``:returncode:`` (default 0) is a build error, so every
    command the site shows is one that ran, with the output it gave. ``:lines: A-B``
    shows only those lines of the output (1-based, inclusive), ``:from: TEXT`` from the
    first line that contains TEXT, ``:until: TEXT`` up to the next line that contains
    TEXT (not included); a part of the output says which lines it is. ``:timing:``
    adds how long the command took in this build.
``loopmodes-script``
    Runs its body with bash in a fresh folder that holds a copy of ``docs/examples``,
    with the virtual environment's ``bin`` first on ``PATH``; shows the script and its
    stdout (``:returncode:``, ``:timing:`` as above).
``loopmodes-gallery NAME``
    The gallery entry of a preset: its figures and a picture of the solid model, made
    by ``gallery_job.py`` during the build, and a line of facts from the analysis.
``loopmodes-figure NAME``
    A figure drawn by ``figures.py`` during the build (``dh``: the D-H convention).

Every command, script and gallery job of the site starts when the builder starts (the
sources are scanned for the directives), two at a time, so that the build takes the time
of the longest chain rather than the sum; a directive waits for its own result.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import ClassVar

from docutils import nodes
from docutils.parsers.rst import directives
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

HERE = Path(__file__).resolve().parent
DOCS = HERE.parent
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
WORKERS = 2
COMMAND_TIMEOUT = 600.0
_DIRECTIVE = re.compile(r"^```\{(loopmodes-[a-z]+)\}[ \t]*(.*?)\n(.*?)^```[ \t]*$", re.M | re.S)

logger = logging.getLogger(__name__)


class _Jobs:
    """The build's commands, started at once and awaited by their directives."""

    def __init__(self) -> None:
        self.pool: ThreadPoolExecutor | None = None
        self.futures: dict[tuple, Future] = {}

    def start(self, key: tuple, function, *args) -> Future:
        if key not in self.futures:
            if self.pool is None:
                self.pool = ThreadPoolExecutor(max_workers=WORKERS)
            self.futures[key] = self.pool.submit(function, *args)
        return self.futures[key]

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True)
            self.pool = None
        self.futures.clear()


JOBS = _Jobs()


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("MPLBACKEND", "Agg")
    env["COLUMNS"] = "100"
    return env


def _run(argv: list[str], cwd: Path) -> dict:
    start = time.perf_counter()
    proc = subprocess.run(
        argv,
        cwd=cwd,
        env=_environment(),
        capture_output=True,
        text=True,
        timeout=COMMAND_TIMEOUT,
        stdin=subprocess.DEVNULL,
    )
    return {
        "stdout": proc.stdout,
        "stderr": proc.stderr,
        "returncode": proc.returncode,
        "seconds": time.perf_counter() - start,
    }


def run_command(arguments: str) -> dict:
    """``loopmodes ARGUMENTS`` from the repository's root."""
    return _run([sys.executable, "-m", "loopmodes", *shlex.split(arguments)], ROOT)


def run_script(script: str) -> dict:
    """A bash script in a fresh folder holding a copy of ``docs/examples``."""
    with tempfile.TemporaryDirectory(prefix="loopmodes-docs-") as folder:
        work = Path(folder)
        for item in (DOCS / "examples").iterdir():
            if item.is_file():
                shutil.copy(item, work / item.name)
        return _run(["bash", "-euo", "pipefail", "-c", script], work)


def run_gallery(name: str) -> dict:
    """The gallery pictures of one preset (``gallery_job.py``, its own process)."""
    out = GENERATED / "gallery"
    out.mkdir(parents=True, exist_ok=True)
    result = _run([sys.executable, str(HERE / "gallery_job.py"), name, str(out)], ROOT)
    summary = out / f"{name}.json"
    result["summary"] = json.loads(summary.read_text()) if summary.is_file() else None
    return result


def run_figure(name: str) -> dict:
    """A figure of ``figures.py`` (its own process)."""
    out = GENERATED / "figures"
    out.mkdir(parents=True, exist_ok=True)
    return _run([sys.executable, str(HERE / "figures.py"), name, str(out)], ROOT)


RUNNERS = {
    "loopmodes-run": lambda argument, body: ("run", argument, run_command, argument),
    "loopmodes-script": lambda argument, body: ("script", body, run_script, body),
    "loopmodes-gallery": lambda argument, body: ("gallery", argument, run_gallery, argument),
    "loopmodes-figure": lambda argument, body: ("figure", argument, run_figure, argument),
}


def _body(text: str) -> str:
    """A directive's body without its ``:option:`` lines."""
    lines = text.splitlines()
    while lines and re.match(r"^:[a-z-]+:", lines[0]):
        lines.pop(0)
    while lines and not lines[0].strip():
        lines.pop(0)
    return "\n".join(lines).strip() + "\n"


def _start_all(app) -> None:
    """Scan the sources and start every command, script, gallery job and figure."""
    GENERATED.mkdir(exist_ok=True)
    found = []
    for path in sorted(Path(app.srcdir).rglob("*.md")):
        if "_build" in path.parts:
            continue
        for match in _DIRECTIVE.finditer(path.read_text(encoding="utf-8")):
            name, argument, body = match.group(1), match.group(2).strip(), _body(match.group(3))
            if name in RUNNERS:
                found.append(RUNNERS[name](argument, body))
    # the longest first (scripts run several commands, a gallery entry a whole analysis),
    # so that the two workers finish together
    order = {"script": 0, "gallery": 1, "figure": 2, "run": 3}
    for kind, key, function, arg in sorted(found, key=lambda job: order[job[0]]):
        JOBS.start((kind, key), function, arg)


def _finish(app, exception) -> None:
    """Say how long each command took (the build's slowest parts), then stop the pool."""
    timed = []
    for (kind, key), future in JOBS.futures.items():
        if future.done() and future.exception() is None:
            label = key.strip().splitlines()[0] if kind == "script" else key
            timed.append((future.result()["seconds"], f"{kind} {label}"[:90]))
    for seconds, label in sorted(timed, reverse=True)[:12]:
        logger.info(f"loopmodes-docs: {seconds:6.1f} s  {label}")
    JOBS.close()


def _find(lines: list[str], text: str, after: int, directive) -> int:
    """1-based number of the first line after line ``after`` that contains ``text``."""
    for k in range(after, len(lines)):
        if text in lines[k]:
            return k + 1
    logger.warning(f"no output line contains {text!r}", location=directive.get_location())
    return len(lines) + 1


def _lines(spec: str):
    first, _, last = spec.partition("-")
    return int(first), int(last) if last else int(first)


class _RunBase(SphinxDirective):
    option_spec: ClassVar[dict] = {
        "returncode": directives.nonnegative_int,
        "stderr": directives.flag,
        "lines": directives.unchanged,
        "from": directives.unchanged,
        "until": directives.unchanged,
        "timing": directives.flag,
    }

    def _result(self, kind: str, key: str, function, arg) -> dict:
        return JOBS.start((kind, key), function, arg).result()

    def _check(self, result: dict, what: str) -> list[nodes.Node]:
        expected = self.options.get("returncode", 0)
        if result["returncode"] != expected:
            tail = (result["stderr"] or result["stdout"])[-1500:]
            logger.warning(
                f"{what} exited with {result['returncode']} (expected {expected}):\n{tail}",
                location=self.get_location(),
            )
        return []

    def _output(self, result: dict) -> list[nodes.Node]:
        text = result["stdout"]
        if "stderr" in self.options:
            text += result["stderr"]
        lines = text.rstrip("\n").splitlines()
        if "lines" in self.options:
            first, last = _lines(self.options["lines"])
        else:
            first, last = 1, len(lines)
        if "from" in self.options:
            first = _find(lines, self.options["from"], 0, self)
        if "until" in self.options:
            last = _find(lines, self.options["until"], first, self) - 1
        partial = (first, last) != (1, len(lines))
        shown = lines[first - 1 : last]
        out: list[nodes.Node] = []
        block = nodes.literal_block("\n".join(shown), "\n".join(shown))
        block["language"] = "text"
        block["classes"].append("loopmodes-output")
        out.append(block)
        notes = []
        if partial:
            notes.append(f"lines {first} to {min(last, len(lines))} of {len(lines)}")
        if "timing" in self.options:
            notes.append(f"took {result['seconds']:.1f} s in this build of the site")
        if notes:
            para = nodes.paragraph(classes=["loopmodes-run-note"])
            note = "Output of this build of the site (" + "; ".join(notes) + ")."
            para += nodes.emphasis(text=note)
            out.append(para)
        return out


class RunDirective(_RunBase):
    """``loopmodes-run ARGS``: the command and its output, run during the build."""

    required_arguments = 1
    final_argument_whitespace = True
    has_content = False

    def run(self) -> list[nodes.Node]:
        arguments = self.arguments[0].strip()
        result = self._result("run", arguments, run_command, arguments)
        command = f"$ loopmodes {arguments}"
        block = nodes.literal_block(command, command)
        block["language"] = "console"
        return [block, *self._check(result, command), *self._output(result)]


class ScriptDirective(_RunBase):
    """``loopmodes-script``: a bash script and its output, run during the build."""

    has_content = True

    def run(self) -> list[nodes.Node]:
        script = "\n".join(self.content).strip() + "\n"
        result = self._result("script", script, run_script, script)
        block = nodes.literal_block(script, script.rstrip("\n"))
        block["language"] = "bash"
        return [block, *self._check(result, "script"), *self._output(result)]


def _image(uri: str, alt: str, width: str | None = None) -> nodes.image:
    image = nodes.image(uri=uri, alt=alt)
    if width:
        image["width"] = width
    return image


class GalleryDirective(SphinxDirective):
    """``loopmodes-gallery NAME``: figures and a still of a preset, made in this build."""

    required_arguments = 1
    has_content = False

    def run(self) -> list[nodes.Node]:
        name = self.arguments[0]
        result = JOBS.start(("gallery", name), run_gallery, name).result()
        summary = result.get("summary")
        if result["returncode"] != 0 or summary is None:
            logger.warning(
                f"gallery job for {name} failed ({result['returncode']}):\n"
                + result["stderr"][-2000:],
                location=self.get_location(),
            )
            return []
        out: list[nodes.Node] = []
        facts = nodes.paragraph()
        facts += nodes.Text(summary["facts"])
        out.append(facts)
        for picture in summary["pictures"]:
            figure = nodes.figure(classes=["loopmodes-gallery"])
            figure += _image(f"/_generated/gallery/{picture['file']}", picture["caption"])
            figure += nodes.caption(text=picture["caption"])
            out.append(figure)
        return out


class FigureDirective(SphinxDirective):
    """``loopmodes-figure NAME``: a figure drawn with matplotlib in this build."""

    required_arguments = 1
    has_content = True

    def run(self) -> list[nodes.Node]:
        name = self.arguments[0]
        result = JOBS.start(("figure", name), run_figure, name).result()
        path = GENERATED / "figures" / f"{name}.png"
        if result["returncode"] != 0 or not path.is_file():
            logger.warning(
                f"figure {name} failed:\n{result['stderr'][-2000:]}", location=self.get_location()
            )
            return []
        caption = " ".join(self.content).strip()
        figure = nodes.figure()
        figure += _image(f"/_generated/figures/{name}.png", caption or name)
        if caption:
            figure += nodes.caption(text=caption)
        return [figure]


_LITERAL = re.compile(r"(``.+?``)")
_BARS = re.compile(r"(?<![\\|])\|([^|`\n]+?)\|(?!\|)")
_SUFFIX = re.compile(r"(`[^`\s][^`]*`)(\w)")


def _plain_text(line: str) -> str:
    """A docstring line as reStructuredText reads it as intended: ``|x|`` (an absolute
    value, not a substitution) and ```name`d`` (a reference with a suffix)."""
    parts = _LITERAL.split(line)
    for k in range(0, len(parts), 2):  # outside ``literals``
        parts[k] = _SUFFIX.sub(r"\1\\ \2", _BARS.sub(r"\\|\1\\|", parts[k]))
    return "".join(parts)


def _docstring(app, what, name, obj, options, lines) -> None:
    """Docstrings are written for readers of the source (numpydoc): escape the two habits
    of plain text that reStructuredText would misread."""
    out, literal_indent = [], None  # inside a literal block (after "::"): as it is
    for line in lines:
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None and line.strip() and indent <= literal_indent:
            literal_indent = None
        out.append(line if literal_indent is not None else _plain_text(line))
        if literal_indent is None and line.rstrip().endswith("::"):
            literal_indent = indent
    lines[:] = out


def generate_api_stubs(app) -> None:
    """One page per module listed in ``api.md`` (``generated/MODULE`` entries): its
    title and ``automodule``. Written here rather than by autosummary, which would take
    ``loopmodes.analysis.analyze`` for the function of that name."""
    out = Path(app.srcdir) / "generated"
    out.mkdir(exist_ok=True)
    text = (Path(app.srcdir) / "api.md").read_text(encoding="utf-8")
    for module in re.findall(r"^generated/(loopmodes[\w.]*)\s*$", text, re.M):
        title = f"``{module}``"
        page = f"{title}\n{'=' * len(title)}\n\n.. automodule:: {module}\n"
        path = out / f"{module}.rst"
        if not path.is_file() or path.read_text(encoding="utf-8") != page:
            path.write_text(page, encoding="utf-8")


def setup(app):
    """Register the directives and start the build's commands when the builder starts."""
    app.add_directive("loopmodes-run", RunDirective)
    app.add_directive("loopmodes-script", ScriptDirective)
    app.add_directive("loopmodes-gallery", GalleryDirective)
    app.add_directive("loopmodes-figure", FigureDirective)
    app.connect("builder-inited", generate_api_stubs)
    app.connect("builder-inited", _start_all)
    app.connect("autodoc-process-docstring", _docstring)
    app.connect("build-finished", _finish)
    app.add_css_file("loopmodes.css")
    return {"version": "1", "parallel_read_safe": False, "parallel_write_safe": True}
