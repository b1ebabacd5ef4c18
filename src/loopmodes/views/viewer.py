"""An interactive viewer in one self-contained HTML file (works offline).

The file holds everything it needs: the page, its style and its script are inlined
(`loopmodes/viewer_assets`), and the data is embedded as JSON: the D-H table (revolute
and prismatic joints) and the closure, the solid model's triangle meshes in their body
frames (`loopmodes.geometry.solid`, base64 float32/uint32), and the configurations of the
analysis's paths (`loopmodes.analysis.paths`), each closing the loop. The script draws
the solid model with a small software z-buffer renderer on a 2D canvas (no WebGL, no
library, no network request), computes the body poses by forward kinematics, and
offers a selector of every mode, every transition and (for an RRRRS) every QME branch:

- a path (a 1-DOF mode, a transition, a branch) gets one slider, the position along
  it, labelled with the joint that drives it;
- a 2-DOF mode gets one slider per driving joint, over the mode's grid of
  configurations (`loopmodes.analysis.paths.ModeGrid`).

The 3D view shows the joint numbers, an axes triad of the base frame and a legend of
the link colours; beside it, a plot of the second joint against the first with every
mode in its colour, the transitions numbered and the current configuration marked.

The page exposes ``window.loopmodesViewer`` (current entry and position, loop residual
of the configuration shown, ``setFrame``, ``setSliders``, ``selectPath``) for tests and
scripting.
"""

from __future__ import annotations

import base64
import html
import json
from importlib import resources
from pathlib import Path
from string import Template

import numpy as np

from loopmodes.analysis.joint_text import degrees_wrapped, joint_symbol, seam_copies
from loopmodes.analysis.paths import ConfigurationPath
from loopmodes.destination import write_text_atomically
from loopmodes.geometry.solid import SolidExtent, SolidStyle, joint_anchor, solid_parts
from loopmodes.tolerance import AXIS_SPAN_FLOOR, CLOSURE_TOLERANCE
from loopmodes.views.palette import mode_hex
from loopmodes.views.raster import OrthoCamera, RasterScene
from loopmodes.views.still import link_colors, view_elevation

CANVAS = (640, 560)
"""Size of the 3D view, CSS pixels."""


def viewer_entries(analysis) -> list[dict]:
    """What the viewer's selector offers, in order: the modes (a 2-DOF mode as its grid
    with two sliders and as its tour path), the transitions, the QME branches.

    Returns
    -------
    list of dict
        Each with ``group``, ``kind`` (``"path"`` or ``"grid"``) and ``path``
        (ConfigurationPath) or ``grid`` (ModeGrid, with ``circuit``: (k, count), one grid
        per counted circuit of a 2-DOF mode).
    """
    paths = analysis.paths
    out = []
    for path in paths.modes:
        mode_id = path.modes[0]
        grids = [g for g in paths.grids if g.mode == mode_id] if (
            path.name == f"mode-{mode_id}") else []  # fmt: skip
        for k, grid in enumerate(grids):  # one per circuit the first grid does not reach
            out.append({"group": "Modes", "kind": "grid", "grid": grid, "path": path,
                        "circuit": (k + 1, len(grids))})  # fmt: skip
        out.append({"group": "Modes", "kind": "path", "path": path})
    out += [{"group": "Transitions", "kind": "path", "path": p} for p in paths.transitions]
    out += [{"group": "Crossings inside modes", "kind": "path", "path": p} for p in paths.singular]
    out += [{"group": "QME branches", "kind": "path", "path": p} for p in paths.branches]
    return out


def viewer_data(
    analysis,
    *,
    segments: int = 20,
    elev: float | None = None,
    azim: float = -58.0,
) -> dict:
    """The JSON document embedded in the viewer.

    Parameters
    ----------
    analysis : loopmodes.analysis.analyze.Analysis
    segments : int
        Facets around cylinders and spheres of the solid model.
    elev, azim : float
        Initial camera angles, degrees (``elev`` None: chosen for the mechanism,
        `loopmodes.views.still.view_elevation`).

    Returns
    -------
    dict
        ``mechanism``, ``mesh``, ``legend``, ``view``, ``plot`` and ``paths`` (the
        selector's entries, see the module).

    Raises
    ------
    ValueError
        If the analysis has no path to show.
    """
    mech = analysis.mechanism
    entries = viewer_entries(analysis)
    if not entries:
        raise ValueError("the viewer needs at least one path (the analysis has none)")
    elev = view_elevation(mech, entries[0]["path"].theta[0]) if elev is None else elev
    dh = mech.dh
    every = np.vstack([p.theta for p in analysis.paths.all()])
    extent = SolidExtent.of(mech, every)
    style = SolidStyle(segments=segments)
    parts = []
    for part in solid_parts(mech, style, extent=extent):
        verts, faces = part.mesh(style.segments)
        parts.append(
            {
                "name": part.name,
                "kind": part.kind,
                "body": part.body,
                "color": [round(float(c), 4) for c in part.color[:3]],
                "vertices": _b64(verts, "<f4"),
                "faces": _b64(faces, "<u4"),
            }
        )
    scene = RasterScene.build(mech, style, segments=10, max_edge=np.inf, extent=extent)
    legend = [
        {"label": label, "color": "#{:02x}{:02x}{:02x}".format(*rgb)}
        for label, rgb in link_colors(scene)
    ]
    closure = {"type": dh.closure.type}
    if dh.closure.type == "spherical":
        closure["center"] = dh.center.tolist()
    return {
        "format": "loopmodes-viewer/2",
        "mechanism": {
            "name": mech.name,
            "title": mech.title,
            "reference": mech.reference,
            "reconstruction": bool(mech.reconstruction),
            "notes": mech.notes,
            "joints": {
                "names": list(mech.variable_names),
                "symbols": [joint_symbol(n) for n in mech.variable_names],
                "revolute": [bool(r) for r in dh.revolute],
            },
            "dh": {
                "a": dh.a.tolist(),
                "d": dh.d.tolist(),
                "cos_alpha": dh.cos_alpha.tolist(),
                "sin_alpha": dh.sin_alpha.tolist(),
                "cos_theta": dh.cos_theta.tolist(),
                "sin_theta": dh.sin_theta.tolist(),
            },
            "closure": closure,
            "length_scale": mech.length_scale,
            "joint_anchor": joint_anchor(mech),
            "tolerance": CLOSURE_TOLERANCE,
        },
        "mesh": {"parts": parts},
        "legend": legend,
        "view": {"elev": elev, "azim": azim},
        "plot": _plot(analysis),
        "paths": [_entry(mech, scene, e, elev, azim) for e in entries],
    }


def viewer_html(analysis, **kwargs) -> str:
    """The viewer page as one string (see `viewer_data` for the arguments)."""
    data = viewer_data(analysis, **kwargs)
    mech = analysis.mechanism
    assets = resources.files("loopmodes.views") / "viewer_assets"
    template = Template((assets / "viewer.html").read_text(encoding="utf-8"))
    notice = ""
    if mech.reconstruction:
        notice = (
            '<p class="notice"><strong>RECONSTRUCTION:</strong> this D-H table is not the '
            "source's own; it is reconstructed from the source's statements.</p>"
        )
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False)
    # Inside <script>, "</" could close the element: escape it (JSON allows "\/").
    payload = payload.replace("</", "<\\/")
    names = data["mechanism"]["joints"]["symbols"]
    return template.substitute(
        title=html.escape(f"{mech.title or mech.name}: loopmodes viewer"),
        heading=html.escape(mech.title or mech.name),
        subtitle=html.escape(mech.reference or mech.name),
        notice=notice,
        width=CANVAS[0],
        height=CANVAS[1],
        plot_caption=html.escape(
            f"{names[1]} against {names[0]}: every mode in its colour, transitions numbered, "
            "the selected path in black, the configuration shown as a circle"
        ),
        css=(assets / "viewer.css").read_text(encoding="utf-8"),
        data=payload,
        script=(assets / "viewer.js").read_text(encoding="utf-8"),
    )


def write_viewer(analysis, out: str | Path, **kwargs) -> Path:
    """Write the viewer page to ``out`` (an ``.html`` file); returns the path."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    return write_text_atomically(out, viewer_html(analysis, **kwargs))


def _entry(mech, scene, entry: dict, elev: float, azim: float) -> dict:
    path: ConfigurationPath = entry["path"]
    names = [joint_symbol(n) for n in mech.variable_names]
    if entry["kind"] == "grid":
        grid = entry["grid"]
        theta = grid.theta
        shown = theta[grid.closes]
        fit = _fit(scene, shown[:: max(1, len(shown) // 40)], elev, azim)
        cells = np.round(theta, 10)
        nested = [[None if not np.isfinite(c).all() else c.tolist() for c in row] for row in cells]
        i, j = grid.drive
        k, count = entry.get("circuit", (1, 1))
        return {
            "name": f"{path.name}-grid" + (f"-{k}" if k > 1 else ""),
            "group": entry["group"],
            "kind": "grid",
            "title": f"mode {grid.mode} (2-DOF): set {names[i]} and {names[j]}"
            + (f" (circuit {k} of {count})" if count > 1 else ""),
            "drive": [int(i), int(j)],
            "values": [np.round(v, 10).tolist() for v in grid.values],
            "theta": nested,
            "view": fit,
            "color": mode_hex(grid.mode),
        }
    fit = _fit(scene, [*path.theta[:: max(1, len(path) // 24)], path.theta[-1]], elev, azim)
    return {
        "name": path.name,
        "group": entry["group"],
        "kind": "path",
        "title": path.title,
        "closed": bool(path.closed),
        "drive": [int(k) for k in path.drive],
        "theta": np.round(np.asarray(path.theta), 12).tolist(),
        "view": fit,
        "segments": [
            {"start": s.start, "stop": s.stop, "kind": s.kind, "label": s.label}
            for s in path.segments
        ],
    }


def _fit(scene, configurations, elev, azim) -> dict:
    points = np.vstack([scene.vertices(t) for t in configurations])
    fit = OrthoCamera.fit(points, *CANVAS, elev=elev, azim=azim, margin=0.08)
    return {"target": fit.target.tolist(), "pixels_per_unit": fit.pixels_per_unit}


def _plot(analysis) -> dict:
    """The plot's data: every mode's path projected on the first two joints."""
    mech = analysis.mechanism
    revolute = [bool(mech.dh.revolute[k]) for k in range(2)]

    def shown(values, k):
        return np.round(degrees_wrapped(values) if revolute[k] else np.asarray(values), 3)

    modes = []
    for path in analysis.paths.modes:
        x, y = shown(path.theta[:, 0], 0), shown(path.theta[:, 1], 1)
        modes.append(
            {
                "id": path.modes[0],
                "color": mode_hex(path.modes[0]),
                "points": np.column_stack([np.atleast_1d(x), np.atleast_1d(y)]).tolist(),
            }
        )

    def marks(points) -> list[dict]:  # on the +-180 seam at both ends (`seam_copies`)
        out = []
        for t in points:
            x, y = float(shown(t.theta[0], 0)), float(shown(t.theta[1], 1))
            for xs in seam_copies(x) if revolute[0] else [x]:
                out += [{"id": t.id, "x": xs, "y": ys}
                        for ys in (seam_copies(y) if revolute[1] else [y])]  # fmt: skip
        return out

    found = analysis.modes
    transitions = marks(found.transitions) if found is not None else []
    singular = marks(found.singular) if found is not None else []
    limits = []
    for k in range(2):
        if revolute[k]:
            limits.append([-180.0, 180.0])
        else:
            values = np.concatenate([p.theta[:, k] for p in analysis.paths.all()])
            pad = 0.05 * max(float(np.ptp(values)), AXIS_SPAN_FLOOR)
            limits.append([float(values.min() - pad), float(values.max() + pad)])
    vanishing = []
    if analysis.method is not None:
        vanishing = [float(np.degrees(p.theta1)) for p in analysis.method.vanishing.points]
    return {
        "axes": [joint_symbol(n) for n in mech.variable_names[:2]],
        "revolute": revolute,
        "limits": limits,
        "modes": modes,
        "transitions": transitions,
        "singular": singular,
        "vanishing": vanishing,
    }


def _b64(array: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")
