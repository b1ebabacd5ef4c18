"""The layout is a map of the architecture: a lower layer never imports a higher one, the
core finds families only through the entry-point registry, and the RRRRS family is
registered there.

The order of the layers is written here, independently of the code: the README's map
("How it works, and where") in the same order.
"""

from __future__ import annotations

import ast
from pathlib import Path

import loopmodes
from loopmodes.analysis.engine_names import engine_choices, family_engine_names
from loopmodes.analysis.family import families, family_of

SRC = Path(loopmodes.__file__).resolve().parent
LAYERS = (
    "errors", "tolerance", "lifetime", "limits", "lazy", "destination",
    "model", "kinematics", "algebra", "analysis",
    "families", "geometry", "views", "export", "solving", "sweep", "special",
    "cli", "__init__", "__main__",
)  # fmt: skip
# the results' `_repr_html_` (Jupyter asks for it) draws with the notebook view
ALLOWED = {("loopmodes.analysis.analyze", "loopmodes.views.notebook"),
           ("loopmodes.analysis.result", "loopmodes.views.notebook")}  # fmt: skip


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_no_layer_imports_a_higher_one():
    upward = []
    for path in SRC.rglob("*.py"):
        parts = path.relative_to(SRC.parent).with_suffix("").parts
        module = ".".join(p for p in parts if p != "__init__")
        mine = _layer(module) if path.name != "__init__.py" or len(parts) > 2 else "__init__"
        assert mine in LAYERS, f"{module}: layer {mine!r} is not on the map"
        for other in _imports(path):
            if not other.startswith("loopmodes.") or _layer(other) == mine:
                continue
            assert _layer(other) in LAYERS, f"{module} imports {other}: not on the map"
            if LAYERS.index(_layer(other)) > LAYERS.index(mine):
                if (module, other) not in ALLOWED:
                    upward.append(f"{module} imports {other}")
    assert upward == []


def test_the_core_names_no_family():
    core = ("model", "kinematics", "algebra", "analysis")
    named = [
        f"{path.relative_to(SRC)} imports {other}"
        for layer in core
        for path in (SRC / layer).rglob("*.py")
        for other in _imports(path)
        if other.startswith("loopmodes.families")
    ]
    assert named == []


def _string_constants(path: Path):
    """The string literals of a module's code (not its docstrings, which may name a family
    as an example)."""
    tree = ast.parse(path.read_text())
    prose = {id(node.value) for node in ast.walk(tree) if isinstance(node, ast.Expr)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            if id(node) not in prose:
                yield node.value


def test_the_core_code_names_no_family_engine():
    # the RRRRS's engine is named in pyproject.toml (entry point), not in the core's code
    assert family_engine_names() == ("structured",)
    assert "structured" in engine_choices()
    core = ("model", "kinematics", "algebra", "analysis")
    named = [
        f"{path.relative_to(SRC)}: {text!r}"
        for layer in core
        for path in (SRC / layer).rglob("*.py")
        for text in _string_constants(path)
        for word in ("structured", "rrrrs", "RRRRS")
        if word in text.split() or text == word
    ]
    assert named == []


def test_the_rrrrs_family_is_found_through_its_entry_point():
    assert [f.name for f in families()] == ["rrrrs"]
    assert family_of(loopmodes.load("rrrrs-perpendicular")).name == "rrrrs"
    # a Bennett linkage (rigid closure) and a four-bar belong to no family
    assert family_of(loopmodes.load("bennett")) is None
    assert family_of(loopmodes.load("planar-4r-generic")) is None
