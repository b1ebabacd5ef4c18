"""Rich display in Jupyter: the results as HTML, and the viewer in a notebook cell.

`mode_analysis_html` writes a `loopmodes.analysis.result.ModeAnalysis` as HTML (what was
found and how, the modes table, transitions, singular and isolated configurations, the
certificate); `analysis_html` adds, for a whole `loopmodes.analysis.analyze.Analysis`,
its figures as inline PNG images. ``ModeAnalysis._repr_html_`` and
``Analysis._repr_html_`` call them, so that a result shows itself in a notebook.

`viewer` wraps the offline viewer (`loopmodes.views.viewer`) for a notebook cell: an
``<iframe>`` whose ``srcdoc`` holds the whole page, so that it needs no file, no server
and no network (the page loads nothing from outside).

Like every view, these only show what the analysis computed. Importing this module
imports neither matplotlib nor the engines; the figures import `loopmodes.views.plot`
when they are drawn.
"""

from __future__ import annotations

import base64
import html
import io
import math
from dataclasses import dataclass, field

__all__ = ["ViewerCell", "analysis_html", "figure_png", "mode_analysis_html", "viewer"]

STYLE = (
    "<style>"
    ".loopmodes-result{font-family:system-ui,sans-serif;font-size:13px;line-height:1.4}"
    ".loopmodes-result table{border-collapse:collapse;margin:4px 0 10px 0}"
    ".loopmodes-result th,.loopmodes-result td{border:1px solid #d0d7de;padding:2px 6px;"
    "text-align:left;vertical-align:top}"
    ".loopmodes-result th{background:#f6f8fa}"
    ".loopmodes-result .bad{color:#b35900;font-weight:bold}"
    ".loopmodes-result .good{color:#1a7f37;font-weight:bold}"
    ".loopmodes-result code{font-size:12px}"
    "</style>"
)
FIGURE_DPI = 80
"""Resolution of the inline figures (the notebook scales them to the cell's width)."""
MAX_EQUATION = 400
"""Characters of a mode's equations shown in the table (the rest is in ``equations``)."""


def _e(value: object) -> str:
    return html.escape(str(value), quote=True)


def _values(names, theta) -> str:
    """Joint values: revolute ones in degrees, prismatic ones in length units."""
    if not names:
        names = tuple(f"theta{i}" for i in range(1, len(theta) + 1))
    return ", ".join(
        f"{math.degrees(x):.4f}" if name.startswith("theta") else f"{x:.4g}"
        for name, x in zip(names, theta, strict=True)
    )


def _table(header: list[str], rows: list[list[str]]) -> str:
    """An HTML table; the cells are HTML already."""
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _equations(mode) -> str:
    text = "; ".join(mode.equations)
    if len(text) > MAX_EQUATION:
        text = text[:MAX_EQUATION] + f" ... ({len(text)} characters; whole in equations)"
    return f"<code>{_e(text)}</code>"


def _locked(mode) -> str:
    if not mode.locked:
        return "none"
    return ", ".join(
        f"{_e(name)} = {_e(mode.locked_exact.get(name, f'{value:.6g}'))}"
        for name, value in mode.locked.items()
    )


def mode_analysis_html(found) -> str:
    """A mode analysis as an HTML fragment (for Jupyter's ``_repr_html_``).

    Parameters
    ----------
    found : loopmodes.analysis.result.ModeAnalysis

    Returns
    -------
    str
        A ``<div>`` with its own style: a summary line (modes, route, field, certified),
        the table of modes (DOF, kind, circuits, singular, equations, locked and free
        joints), the transitions, the singular configurations inside the modes, the
        isolated configurations, the number of components without real points, the
        tolerance, and what is not proved.
    """
    return f'{STYLE}<div class="loopmodes-result">{_mode_analysis_body(found)}</div>'


def _mode_analysis_body(found) -> str:
    names = found.variables
    parts = []
    if found.engine == "none":
        parts.append('<p><span class="bad">Motion modes NOT KNOWN</span>: no engine answered.</p>')
        parts.append("<ul>" + "".join(f"<li>{_e(n)}</li>" for n in found.outline) + "</ul>")
        return "".join(parts)
    verdict = (
        '<span class="good">certified</span>'
        if found.certified
        else '<span class="bad">NOT CERTIFIED</span>'
    )
    route = "" if found.route == "exact" else f", {_e(found.route)}"
    parts.append(
        f"<p><b>{_e(found.mechanism)}</b>: {len(found.modes)} motion mode(s), "
        f"{len(found.transitions)} transition(s); {_e(found.engine)} route over "
        f"{_e(found.field)}{route}; {verdict}. Every configuration closes the loop to "
        f"{found.tolerance:g} &times; {found.length_scale:g} (length scale).</p>"
    )
    rows = []
    for m in found.modes:
        rows.append(
            [
                str(m.id),
                str(m.dof),
                _e(m.kind),
                "-" if m.circuits is None else str(m.circuits),
                '<span class="bad">yes</span>' if m.singular else "no",
                _equations(m),
                _locked(m),
                _e(", ".join(m.free) or "none"),
                "yes" if m.certified else '<span class="bad">no</span>',
            ]
        )
    header = ["mode", "DOF", "kind", "circuits", "singular", "equations", "locked", "free"]
    parts.append(_table([*header, "certified"], rows))
    if found.transitions:
        rows = [
            [str(t.id), _e(", ".join(map(str, t.modes))), _e(_values(names, t.theta)),
             f"{t.residual:.1e}", "yes" if t.certified else '<span class="bad">no</span>']
            for t in found.transitions
        ]  # fmt: skip
        unit = "joint values (deg; lengths for d)"
        parts.append(_table(["transition", "modes", unit, "residual", "certified"], rows))
    else:
        parts.append("<p>No transitions: no two modes meet.</p>")
    if found.singular:
        rows = [
            [str(c.id), str(c.mode), _e(c.kind), "-" if c.branches is None else str(c.branches),
             _e(_values(names, c.theta)), f"{c.residual:.1e}"]
            for c in found.singular
        ]  # fmt: skip
        header = ["singular configuration", "mode", "kind", "branches", "joint values (deg)"]
        parts.append(_table([*header, "residual"], rows))
    elif found.singular_known:
        parts.append("<p>No singular configurations inside the modes.</p>")
    if found.isolated:
        rows = [
            [str(c.id), _e(_values(names, c.theta)), str(c.local_dof), f"{c.residual:.1e}"]
            for c in found.isolated
        ]
        header = ["isolated configuration", "joint values (deg)", "local DOF", "residual"]
        parts.append(_table(header, rows))
    if found.complex_components:
        parts.append(f"<p>{len(found.complex_components)} component(s) without real points.</p>")
    notes = [*found.outline, *(f"unproved: {u}" for u in found.unproved)]
    if notes:
        parts.append("<ul>" + "".join(f"<li>{_e(n)}</li>" for n in notes) + "</ul>")
    return "".join(parts)


def figure_png(fig, dpi: int = FIGURE_DPI) -> bytes:
    """A matplotlib figure as PNG bytes."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def _img(png: bytes, alt: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<img alt="{_e(alt)}" style="max-width:100%" src="data:image/png;base64,{data}"/>'


def analysis_html(analysis, figures: bool = True) -> str:
    """A whole analysis as an HTML fragment (for Jupyter's ``_repr_html_``).

    Parameters
    ----------
    analysis : loopmodes.analysis.analyze.Analysis
    figures : bool, optional
        Add the figures (`loopmodes.views.plot`: every joint against the first along
        every mode; for an RRRRS also theta2 against theta1) as inline PNG images.

    Returns
    -------
    str
        The mechanism's title and source, `mode_analysis_html` of its modes (or why
        they were not computed), the QME's vanishing inputs for an RRRRS, and the
        figures.
    """
    mech = analysis.mechanism
    parts = [f"<h4>{_e(mech.title or mech.name)}</h4>"]
    if mech.reference:
        parts.append(f"<p>{_e(mech.reference)}</p>")
    if mech.reconstruction:
        parts.append('<p class="bad">RECONSTRUCTION: this D-H table is not the source\'s own.</p>')
    if analysis.modes is not None:
        parts.append(_mode_analysis_body(analysis.modes))
    else:
        parts.append(f'<p class="bad">Modes not computed: {_e(analysis.modes_error)}</p>')
    if analysis.method is not None:
        points = analysis.method.vanishing.points
        where = ", ".join(_e(p.exact or f"{p.theta1:.6f}") for p in points) or "nowhere"
        parts.append(f"<p>QME: every coefficient vanishes (theta2 free) at theta1 = {where}.</p>")
    if figures:
        parts.append(_figures(analysis))
    return f'{STYLE}<div class="loopmodes-result">{"".join(parts)}</div>'


def _figures(analysis) -> str:
    from loopmodes.views.plot import figure_names, modes_figure, theta2_figure

    builders = {"modes": modes_figure, "theta2": theta2_figure}
    out = []
    for name in figure_names(analysis):
        if name in builders and (name != "modes" or analysis.paths.modes):
            png = figure_png(builders[name](analysis))
            out.append(_img(png, f"{name} figure of {analysis.mechanism.name}"))
    return "".join(out)


@dataclass(frozen=True)
class ViewerCell:
    """The offline viewer of an analysis, for a notebook cell.

    Attributes
    ----------
    page : str
        The viewer's whole HTML page (`loopmodes.views.viewer.viewer_html`).
    height : int
        Height of the cell's frame, pixels, until the page has loaded; then the frame
        grows to the page's height where the notebook runs the frame's ``onload``
        handler (a trusted output), and scrolls otherwise.
    """

    page: str = field(repr=False)
    height: int = 720

    def __repr__(self) -> str:
        return f"ViewerCell(page of {len(self.page)} characters, height={self.height})"

    def _repr_html_(self) -> str:
        source = html.escape(self.page, quote=True)
        # Grows to the page's height once loaded where the notebook runs the handler
        # (a trusted output); ``height`` otherwise, and the frame scrolls.
        grow = (
            "try{var h=this.contentWindow.document.documentElement.scrollHeight;"
            "if(h>this.clientHeight){this.style.height=(h+4)+'px';}}catch(e){}"
        )
        return (
            f'<iframe srcdoc="{source}" style="width:100%;height:{self.height}px;'
            f'border:1px solid #d0d7de" onload="{grow}" title="loopmodes viewer"></iframe>'
        )


def viewer(analysis, height: int = 720, **kwargs) -> ViewerCell:
    """The interactive viewer of an analysis, to show in a notebook cell (offline).

    Parameters
    ----------
    analysis : loopmodes.analysis.analyze.Analysis
    height : int, optional
        Height of the frame, pixels.
    **kwargs
        Passed to `loopmodes.views.viewer.viewer_html`.

    Returns
    -------
    ViewerCell
        Displays itself (``_repr_html_``) as an ``<iframe>`` holding the page in its
        ``srcdoc``: no file, no server, nothing loaded from the network.
    """
    from loopmodes.views.viewer import viewer_html

    return ViewerCell(viewer_html(analysis, **kwargs), height=height)
