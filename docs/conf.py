"""Sphinx configuration of the loopmodes documentation (``make docs``).

Everything is built offline: no intersphinx, no web fonts, no scripts from the web. The
commands the pages show run while the site is built, and the pictures of the gallery and
of the D-H convention are drawn then (``_ext/loopmodes_docs.py``).
"""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import loopmodes  # noqa: E402

project = "loopmodes"
author = "the loopmodes developers"
copyright = "2026, the loopmodes developers"
version = release = loopmodes.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "loopmodes_docs",
]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "_generated/**/*.json", "examples", "**.ipynb_checkpoints"]
templates_path = ["_templates"]
html_static_path = ["_static"]
html_theme = "furo"
html_title = f"loopmodes {release}"
default_role = "py:obj"
# Docstrings name objects in single backticks; a short name such as `name` can match
# several attributes: keep the link to the first rather than fail the build.
suppress_warnings = ["ref.python"]

myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# Notebooks run with a real kernel in every build; an error in a cell fails the build.
nb_execution_mode = "force"
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_ipywidgets_js = {}  # no widget scripts from the web

autodoc_default_options = {"members": True}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
napoleon_use_ivar = True
