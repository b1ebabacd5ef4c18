"""Figures of an analysis: the modes in joint space (any loop) and, for an RRRRS, the
paper's coefficient curves and theta_2(theta_1) branches.

- ``modes``: every joint against the first one along every mode, in the mode's colour
  (`loopmodes.views.palette`), the transitions marked and numbered (any loop);
- ``coefficients``: R_i = phi_i / max |phi_i| against theta_1 (the paper's Figures 3, 8);
- ``theta2``: theta_2 against theta_1 as continuous branches, each labelled with the
  mode it lies on, the modes that are no branch (theta_1 locked) drawn too, and every
  transition marked and numbered (the paper's Figures 4, 9).

Matplotlib `Figure` objects are built directly (no pyplot state, no global style);
legends sit outside the axes, so that they cover no curve. Each figure is written as
PNG and SVG. Angles are shown in degrees in (-180, 180], as in the paper.
"""

from __future__ import annotations

import textwrap
from collections import Counter
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure
from matplotlib.legend_handler import HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from loopmodes.analysis.joint_text import SEAM, degrees_wrapped, joint_symbol, seam_copies
from loopmodes.destination import write_atomically
from loopmodes.views.palette import branch_style, mode_hex

COEFFICIENT_COLORS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e")
END_MARKERS = {
    "fold": ("o", "fold"),
    "junction": ("D", "junction"),
    "vanishing": ("s", r"limit at all $\varphi_i = 0$"),
    "end": ("x", "end"),
}
FORMATS = ("png", "svg")
TITLE_WIDTH = 72
"""Characters in a line of a figure's title."""
LINE_WIDTH = 2.4
"""Width (points) of a mode's or branch's line that no other coincides with."""
LAYER_STEP = 4.5
"""Points a line is wider than the widest line that coincides with it on top."""
CASING = 1.0
"""Width (points, both sides) of the white rim around a line."""
DISC_SIZE = 14.0
"""Marker size (points) of a mode that is one point in a panel: wider than a ring."""
DISC_STEP = 5.0
"""Points a disc is wider than the widest disc on top of it."""
REGION_ALPHA = 0.3
"""Opacity of the area a mode of 2 DOF covers (its legend swatch the same)."""
COINCIDE_CELL = 2.5
"""Screen cell (points) in which two curves count as drawn on one another."""
COINCIDE_RUN = 16
"""Cells in a row (40 points, more than two lines crossing at 11 deg or more share)
along which two curves coincide, whatever their lengths."""

_SAME_CURVE = 1e-9
"""Largest difference of two normalized coefficient curves drawn as one."""
_MODE_LINE_EXTENT = 1e-6
"""Smallest extent (joint units) of a mode's piece drawn as a line (shorter: a point)."""
_PATH_LINE_EXTENT = 1e-9
"""Smallest extent (joint units) of a path's piece kept as a line (shorter: dropped)."""


def figure_names(analysis) -> tuple[str, ...]:
    """The figures `write_figures` writes for this analysis."""
    names = ("coefficients", "theta2") if analysis.method is not None else ()
    return (*names, "modes") if analysis.paths.modes else names


def coefficient_figure(analysis) -> Figure:
    """R_i = phi_i / max|phi_i| against theta_1 (the paper's Figures 3 and 8)."""
    curves = analysis.method.coefficients
    fig, ax = _figure()
    x = np.degrees(curves.theta1)
    normalized = curves.normalized
    zero = [rf"$\varphi_{i}$" for i in range(5) if curves.identically_zero[i]]
    drawn: list[int] = []
    for i in range(5):
        if curves.identically_zero[i]:
            continue
        same = [
            j for j in drawn if np.allclose(normalized[:, i], normalized[:, j], atol=_SAME_CURVE)
        ]
        if same:  # coinciding curves (e.g. phi_0 = phi_4): dashed on top, one label
            ax.plot(
                x,
                normalized[:, i],
                color=COEFFICIENT_COLORS[i],
                lw=1.6,
                ls=(0, (4, 4)),
                label=f"$R_{i} = R_{same[0]}$",
            )
        else:
            ax.plot(x, normalized[:, i], color=COEFFICIENT_COLORS[i], lw=1.6, label=f"$R_{i}$")
        drawn.append(i)
    if zero:
        ax.plot([], [], " ", label=", ".join(zero) + r" $\equiv 0$")
    _mark_vanishing(ax, analysis)
    ax.axhline(0, color="0.3", lw=0.7)
    ax.set_ylim(-1.08, 1.08)
    ax.set_ylabel(r"$R_i = \varphi_i\,/\,\max|\varphi_i|$")
    ax.set_title(_title(analysis, "QME coefficients"), fontsize=10)
    _legend(fig, ax)
    return fig


def theta2_figure(analysis) -> Figure:
    """theta_2 against theta_1: the QME branches, labelled with their modes, the modes
    that are no branch, and every transition (the paper's Figures 4 and 9).

    Branches are drawn in neutral tones and dash patterns (`branch_style`), so that no
    branch takes a mode's colour; branches that coincide are stacked, the earlier one
    wider and beneath (`_widths`).
    """
    qme = analysis.method
    fig, ax = _figure(width=8.2)
    ax.set_ylim(-215, 195)  # below -190: room for the theta_1 values of the vanishing bands
    ax.set_yticks(np.arange(-180, 181, 45))
    _mark_vanishing(ax, analysis, label_free=True)
    branches = qme.branches.branches
    on = analysis.paths.branch_modes or ((),) * len(branches)
    curves = [
        list(_seam_copies(_segments(b.theta[:, 0], b.theta[:, 1]), True, True)) for b in branches
    ]
    widths = _widths(ax, curves)
    for k, (pieces, modes, width) in enumerate(zip(curves, on, widths, strict=False)):
        label = f"branch {k + 1}" + (f" · mode {', '.join(map(str, modes))}" if modes else "")
        color, dashes = branch_style(k)
        _draw_lines(ax, pieces, color, width, 2 + 0.01 * k, label=label, dashes=dashes)
    extra = [_stacked_key("branches")] if len(set(widths)) > 1 else []
    shown = set()
    for end in qme.ends():
        marker, name = END_MARKERS[end.kind]
        ax.plot(
            np.degrees(end.theta[0]),
            np.degrees(end.theta[1]),
            marker=marker,
            ms=6,
            mfc="white" if end.kind in ("fold", "vanishing") else "black",
            mec="black",
            ls="none",
            label=None if name in shown else name,
            zorder=5,
            clip_on=False,  # a marker on the edge shows whole
        )
        shown.add(name)
    modes = analysis.modes
    if modes is not None:
        covered = {m for ids in on for m in ids}
        upright: dict[float, list] = {}  # theta_1 -> the modes locked there, theta_2 free
        for m in modes.modes:
            if m.id in covered or "theta1" not in m.locked:
                continue
            x = degrees_wrapped(m.locked["theta1"])
            if "theta2" not in m.locked:
                upright.setdefault(x, []).append(m)
                continue
            free = ", ".join(joint_symbol(f) for f in m.free) or "nothing"
            for xs in seam_copies(x):
                ax.plot(
                    xs,
                    degrees_wrapped(m.locked["theta2"]),
                    marker="*",
                    ms=13,
                    color=mode_hex(m.id),
                    mec="black",
                    ls="none",
                    zorder=6,
                    clip_on=False,
                    label=f"mode {m.id}: θ1, θ2 locked ({free} turning)",
                )
        for x, group in upright.items():
            _draw_upright(ax, x, group)
        _mark_transitions(ax, modes.transitions, 0, 1)
        _mark_singular(ax, modes, 0, 1)
    ax.set_ylabel(r"$\theta_2$ (deg)")
    ax.set_title(_title(analysis, r"$\theta_2$ as a function of $\theta_1$"), fontsize=10)
    _legend(fig, ax, extra)
    return fig


def _draw_upright(ax, x: float, group) -> None:
    """Modes locked at theta_1 = ``x`` (degrees) with theta_2 free: a vertical line in the
    mode's colour (on both edges at +-180 deg); modes that share the line take turns along
    it in dashes, which the legend says."""
    for rank, m in enumerate(group):
        label = f"mode {m.id} ({m.dof}-DOF): θ1 locked, θ2 free"
        style = "solid"
        if len(group) > 1:
            others = ", ".join(str(o.id) for o in group if o is not m)
            label += f"; dashed in turn with {others}"
            style = (6 * rank, (6, 6 * (len(group) - 1)))
        for xs in seam_copies(x):
            ax.plot([xs, xs], [-180, 180], color=mode_hex(m.id), lw=3.2, zorder=3, ls=style)
        # the legend gets a solid swatch (an offset dash can leave its sample blank)
        ax.plot([], [], color=mode_hex(m.id), lw=3.2, label=label)


def modes_figure(analysis) -> Figure:
    """Every joint against the first one along every mode, transitions numbered.

    A 1-DOF mode is a line in its colour (all its circuits alike), a mode of 2 DOF the
    area its grid covers (a line where that area is seen edge-on), a mode that is one
    point in a panel a disc larger than a transition ring. Lines (and discs) that
    coincide in a panel are stacked, the earlier mode wider and beneath (`_widths`); the
    legend explains every kind of mark drawn.
    """
    mech = analysis.mechanism
    names = mech.variable_names
    rows = max(1, len(names) - 1)
    fig = Figure(figsize=(8.2, 1.0 + 2.1 * rows), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    axes = np.atleast_1d(fig.subplots(rows, 1, sharex=True))
    revolute = mech.dh.revolute
    grids: dict[int, list] = {}
    for grid in analysis.paths.grids:  # one or more per 2-DOF mode (one per circuit)
        grids.setdefault(grid.mode, []).append(grid)
    order = sorted({p.modes[0] for p in analysis.paths.modes} | set(grids))
    seen: dict[int, set[str]] = {m: set() for m in order}  # "area", "line", "disc"
    stacked: set[str] = set()
    for row, ax in enumerate(axes, start=1):
        _modes_panel_axes(ax, names, revolute, row)
        lines, points = _modes_panel_shapes(ax, analysis, order, grids, row, seen)
        stacked |= _draw_modes_panel(ax, order, lines, points, seen)
        if analysis.modes is not None:
            _mark_transitions(ax, analysis.modes.transitions, 0, row, revolute)
            _mark_singular(ax, analysis.modes, 0, row, revolute)
            _mark_isolated(ax, analysis.modes, 0, row, revolute)
    unit = " (deg)" if revolute[0] else ""
    axes[-1].set_xlabel(f"{joint_symbol(names[0])}{unit}")
    axes[0].set_title(_title(analysis, "joint values along every mode"), fontsize=10)
    handles, labels = _modes_legend(analysis, axes, order, seen, stacked)
    if handles:
        fig.legend(handles, labels, loc="outside right upper", fontsize=7.5, frameon=False,
                   handler_map={tuple: HandlerTuple(ndivide=1)})  # fmt: skip
    return fig


def _modes_panel_axes(ax, names, revolute, row: int) -> None:
    """Grid, limits, ticks and label of the panel of joint ``row`` against joint 0 (angles
    over a full turn with a margin, lengths scaled to what is drawn)."""
    ax.grid(True, color="0.88", lw=0.6)
    if revolute[0]:
        ax.set_xlim(-190, 190)  # a margin: lines and marks at +-180 lie inside
        ax.set_xticks(np.arange(-180, 181, 45))
    if revolute[row]:
        ax.set_ylim(-200, 200)  # room for the widest line at +-180
        ax.set_yticks(np.arange(-180, 181, 90))
    unit = " (deg)" if revolute[row] else ""
    ax.set_ylabel(f"{joint_symbol(names[row])}{unit}")


def _modes_panel_shapes(ax, analysis, order, grids, row: int, seen) -> tuple[dict, dict]:
    """What each mode is in the panel of joint ``row`` against joint 0: the areas of the
    modes of 2 DOF (drawn here, and noted in ``seen``), then each mode's lines and, for
    a mode that is one point there, its points.

    Returns
    -------
    lines : dict of int to list of (x, y)
        Pieces of positive length of each mode.
    points : dict of int to list of (float, float)
        The points of a mode that has no line in the panel (empty otherwise).
    """
    revolute = analysis.mechanism.dh.revolute
    lines, points = {}, {}
    for m in order:
        if m in grids:
            parts = [_region_parts(g, 0, row, revolute) for g in grids[m]]
            areas = [a for part, _ in parts for a in part]
            pieces = [p for _, part in parts for p in part]
            if len(areas):
                ax.add_collection(PolyCollection(areas, facecolors=mode_hex(m),
                                                 edgecolors="none", alpha=REGION_ALPHA,
                                                 zorder=1.5))  # fmt: skip
                seen[m].add("area")
        else:
            pieces = _mode_pieces(analysis.paths.modes, m, row, revolute)
        lines[m] = [p for p in pieces if _extent(p) > _MODE_LINE_EXTENT]
        points[m] = [] if lines[m] else sorted({(x[0], y[0]) for x, y in pieces})
    return lines, points


def _draw_modes_panel(ax, order, lines, points, seen) -> set[str]:
    """Draw each mode's lines and discs in a panel, the axes first fitted to them, the
    ones that coincide stacked (`_widths`); the kinds drawn are noted in ``seen``.

    Returns
    -------
    set of str
        ``"line"`` and ``"disc"`` where lines or discs of different widths were stacked.
    """
    _fit(ax, [p for m in order for p in lines[m]] + [([x], [y]) for m in order
                                                       for x, y in points[m]])  # fmt: skip
    drawn = [m for m in order if lines[m]]
    widths = dict(zip(drawn, _widths(ax, [lines[m] for m in drawn]), strict=True))
    dotted = [m for m in order if points[m]]
    sizes = _widths(ax, [[([x], [y]) for x, y in points[m]] for m in dotted],
                    base=DISC_SIZE, step=DISC_STEP)  # fmt: skip
    sizes = dict(zip(dotted, sizes, strict=True))
    stacked = {"line"} if len(set(widths.values())) > 1 else set()
    stacked |= {"disc"} if len(set(sizes.values())) > 1 else set()
    for layer, m in enumerate(order):
        if lines[m]:
            _draw_lines(ax, lines[m], mode_hex(m), widths[m], 2 + 0.01 * layer)
            seen[m].add("line")
        if points[m]:
            x, y = np.array(points[m]).T
            ax.plot(x, y, marker="o", ms=sizes[m], ls="none", color=mode_hex(m), mec="white",
                    mew=1.0, zorder=4 + 0.01 * layer, clip_on=False)  # fmt: skip
            seen[m].add("disc")
    return stacked


def _modes_legend(analysis, axes, order, seen, stacked) -> tuple[list, list[str]]:
    """The modes figure's legend entries: the modes as drawn (`_mode_keys`), what a disc
    and stacked lines mean where there are any, then the transitions, singular and
    isolated configurations marked in the panels, once each."""
    handles, labels = _mode_keys(analysis, order, seen)
    if any("disc" in kinds for kinds in seen.values()):
        handles.append(Line2D([], [], ls="none", marker="o", ms=9, color="0.55", mec="white"))
        labels.append("disc: the mode is a point there")
    if stacked:
        handle, label = _stacked_key("modes")
        handles.append(handle)
        labels.append(label)
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    return handles, labels


def _mode_pieces(paths, mode_id: int, row: int, revolute) -> list:
    """The pieces (`_segments`, `_seam_copies`) of every path along a mode (every circuit)
    in the plane of joint 0 and joint ``row``."""
    return [
        piece
        for path in paths
        if path.modes[0] == mode_id
        for piece in _seam_copies(
            _segments(path.theta[:, 0], path.theta[:, row], revolute[0], revolute[row]),
            revolute[0],
            revolute[row],
        )
    ]


def _mode_keys(analysis, order, seen) -> tuple[list, list[str]]:
    """Legend entries of the modes of the modes figure: a line, an area swatch (the
    colour the area is drawn in), or both, as drawn; a disc only for a mode that is a
    point in every panel."""
    circuits = Counter(p.modes[0] for p in analysis.paths.modes)
    handles, labels = [], []
    for m in order:
        kinds, color = seen[m], mode_hex(m)
        parts = []
        if "area" in kinds:
            parts.append(Patch(facecolor=color, edgecolor="none", alpha=REGION_ALPHA))
        if "line" in kinds:
            parts.append(Line2D([], [], color=color, lw=LINE_WIDTH + 1.0))
        if not parts:
            parts.append(Line2D([], [], ls="none", marker="o", ms=9, color=color, mec="white"))
        label = _mode_label(analysis, m)
        if circuits[m] > 1:
            label += f", {circuits[m]} circuits"
        if "area" in kinds:
            label += ": area" + (" or line (edge-on)" if "line" in kinds else "")
        handles.append(parts[0] if len(parts) == 1 else tuple(parts))
        labels.append(label)
    return handles, labels


def _stacked_key(what: str) -> tuple[tuple, str]:
    """Legend entry saying how coinciding lines are drawn: a narrow line with a white
    rim on a wide one."""
    wide = LINE_WIDTH + LAYER_STEP
    handle = (
        Line2D([], [], color="0.6", lw=wide, solid_capstyle="butt"),
        Line2D([], [], color="white", lw=LINE_WIDTH + CASING, solid_capstyle="butt"),
        Line2D([], [], color="0.25", lw=LINE_WIDTH, solid_capstyle="butt"),
    )
    return handle, f"{what} on one another: earlier wider"


def _region_parts(grid, i: int, j: int, revolute) -> tuple[np.ndarray, list]:
    """The set a mode of 2 DOF covers in the plane of joints i and j, from the image of
    its grid's cells (a cell across a +-180 deg seam drawn at both edges).

    Returns
    -------
    areas : numpy.ndarray, shape (K, 4, 2)
        Cells of positive area (degrees or length units).
    bands : list of (x, y)
        The diagonals of the cells of no area, where a joint is locked or tied to joint
        i: the region seen edge-on, drawn as a line (or a point).
    """
    x = _shown(grid.theta[..., i].ravel(), revolute[i]).reshape(grid.theta.shape[:2])
    y = _shown(grid.theta[..., j].ravel(), revolute[j]).reshape(grid.theta.shape[:2])
    corners = [(slice(None, -1), slice(None, -1)), (slice(1, None), slice(None, -1)),
               (slice(1, None), slice(1, None)), (slice(None, -1), slice(1, None))]  # fmt: skip
    xs = np.stack([x[c] for c in corners], axis=-1)
    ys = np.stack([y[c] for c in corners], axis=-1)
    keep = np.isfinite(xs).all(axis=-1) & np.isfinite(ys).all(axis=-1)
    xs, x_crossed = _across_seam(np.nan_to_num(xs), revolute[i])
    ys, y_crossed = _across_seam(np.nan_to_num(ys), revolute[j])
    keep &= (np.ptp(xs, axis=-1) < 90) & (np.ptp(ys, axis=-1) < 90)
    crossed = x_crossed | y_crossed
    # a cell across a seam is drawn at both edges (the axes clip each copy), a cell
    # across both seams at all four corners; bands (below) only from cells inside
    cells = [np.stack([xs[keep & ~crossed], ys[keep & ~crossed]], axis=-1)]
    for dx in (-360.0, 0.0, 360.0):
        for dy in (-360.0, 0.0, 360.0):
            pick = keep & crossed & (x_crossed | (dx == 0)) & (y_crossed | (dy == 0))
            cells.append(np.stack([xs[pick] + dx, ys[pick] + dy], axis=-1))
    quads = np.concatenate(cells)
    if not len(quads):
        return quads, []
    x, y = quads[..., 0], quads[..., 1]
    area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))
    flat = area < 1.0  # deg^2: the joint is locked or tied to joint i there: a band
    inside = np.arange(len(quads)) < len(cells[0])  # not a copy across a seam
    # each flat cell as its longer diagonal, ends in order; cells that fall on one another
    # (the joints depend on one driving joint only) drawn once
    lines = quads[flat & inside]
    pairs = np.round(np.stack([lines[:, [0, 2]], lines[:, [1, 3]]], axis=1), 6)
    longer = np.argmax(np.ptp(pairs, axis=2).sum(axis=-1), axis=1)
    diagonals = pairs[np.arange(len(pairs)), longer]
    start, stop = diagonals[:, 0], diagonals[:, 1]
    swap = (start[:, 0] > stop[:, 0]) | ((start[:, 0] == stop[:, 0]) & (start[:, 1] > stop[:, 1]))
    diagonals[swap] = diagonals[swap, ::-1]
    diagonals = np.unique(diagonals.reshape(-1, 4), axis=0).reshape(-1, 2, 2)
    bands = list(_seam_copies([(d[:, 0], d[:, 1]) for d in diagonals], revolute[i], revolute[j]))
    return quads[~flat], bands


def _across_seam(corners: np.ndarray, revolute: bool) -> tuple[np.ndarray, np.ndarray]:
    """Cell corners (degrees, shape (..., 4)) moved by whole turns to within 180 degrees of
    the first corner, and which cells crossed the +-180 deg seam to get there."""
    if not revolute:
        return corners, np.zeros(corners.shape[:-1], dtype=bool)
    moved = corners - 360.0 * np.round((corners - corners[..., :1]) / 360.0)
    return moved, np.ptp(corners, axis=-1) >= 180


def write_figures(analysis, folder: Path) -> dict[str, list[Path]]:
    """Write the figures of `figure_names` as PNG and SVG into ``folder``.

    Returns
    -------
    dict
        Figure name to ``[png, svg]``.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    builders = {"coefficients": coefficient_figure, "theta2": theta2_figure, "modes": modes_figure}
    out = {}
    for name in figure_names(analysis):
        fig = builders[name](analysis)
        paths = [_save(fig, folder / f"{name}.{FORMATS[0]}")]
        fig.set_layout_engine("none")  # laid out once: the other formats reuse it
        out[name] = paths + [_save(fig, folder / f"{name}.{fmt}") for fmt in FORMATS[1:]]
    return out


def _mode_label(analysis, mode_id: int) -> str:
    modes = analysis.modes
    if modes is None:
        return f"mode {mode_id}"
    m = modes.mode(mode_id)
    return f"mode {m.id} ({m.dof}-DOF{', singular' if m.singular else ''})"


def _mark_transitions(ax, transitions, i: int, j: int, revolute=None) -> None:
    """A numbered ring at every transition, in the projection on joints i and j."""
    _mark_points(ax, transitions, i, j, revolute, "o", "transition (number)")


def _mark_singular(ax, modes, i: int, j: int, revolute=None) -> None:
    """A numbered diamond at every singular configuration inside a mode (a crossing of
    two of its branches, a cusp, an acnode), in the projection on joints i and j."""
    _mark_points(ax, modes.singular, i, j, revolute, "D", "singular inside a mode (number)",
                 prefix="s")  # fmt: skip


def _mark_isolated(ax, modes, i: int, j: int, revolute=None) -> None:
    """A numbered square at every isolated configuration (a rigid real assembly, or a real
    point of a moving component with no real motion through it), in the projection on
    joints i and j."""
    _mark_points(ax, modes.isolated, i, j, revolute, "s", "isolated configuration (number)",
                 prefix="i")  # fmt: skip


def _mark_points(ax, points, i: int, j: int, revolute, marker: str, label: str,
                 prefix: str = "") -> None:  # fmt: skip
    """A numbered marker at every point (objects with ``id`` and ``theta``); points that
    project to one place share a marker ("3,4")."""
    revolute = (True,) * (max(i, j) + 1) if revolute is None else revolute
    groups: dict[tuple[float, float], list[int]] = {}
    for t in points:
        x = float(_shown(np.array([t.theta[i]]), revolute[i])[0])
        y = float(_shown(np.array([t.theta[j]]), revolute[j])[0])
        for xs in seam_copies(x) if revolute[i] else [x]:
            for ys in seam_copies(y) if revolute[j] else [y]:
                groups.setdefault((round(xs, 6), round(ys, 6)), []).append(t.id)
    for k, ((x, y), ids) in enumerate(groups.items()):
        ax.plot(
            x,
            y,
            marker=marker,
            ms=11 if marker == "o" else 8,
            mfc="none",
            mec="black",
            mew=1.4,
            ls="none",
            zorder=7,
            clip_on=False,  # a marker on the edge shows whole
            label=label if k == 0 else None,
        )
        # inside the axes: below a point near the top edge, above one near the bottom,
        # left of one near the right; a singular configuration's number above it and an
        # isolated one's below (at the top or bottom edge: left and right of it), so that an
        # acnode (both) shows both
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        top = y > y1 - 0.08 * (y1 - y0)
        bottom = y < y0 + 0.08 * (y1 - y0)
        right = x > x1 - 0.06 * (x1 - x0)
        dy = -13 if top else (5 if marker in ("o", "D") or bottom else -11)
        right = right or (marker == "D" and (top or bottom))  # at an edge: left of it
        ax.annotate(
            ",".join(f"{prefix}{n}" for n in ids),
            (x, y),
            xytext=(-6 if right else 6, dy),
            textcoords="offset points",
            ha="right" if right else "left",
            fontsize=8,
            fontweight="bold",
            color="black",
            zorder=8,
        )


def _figure(width: float = 7.6):
    fig = Figure(figsize=(width, 4.2), dpi=150, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_xlim(-190, 190)  # a margin: lines and marks at +-180 lie inside
    ax.set_xticks(np.arange(-180, 181, 45))
    ax.set_xlabel(r"$\theta_1$ (deg)")
    ax.grid(True, color="0.88", lw=0.6)
    return fig, ax


def _legend(fig: Figure, ax, extra=()) -> None:
    """The axes' labelled artists and the ``(handle, label)`` pairs of ``extra``, in a
    legend outside the axes."""
    handles, labels = ax.get_legend_handles_labels()
    for handle, label in extra:
        handles.append(handle)
        labels.append(label)
    if handles:
        fig.legend(handles, labels, loc="outside right upper", fontsize=7, frameon=False,
                   handler_map={tuple: HandlerTuple(ndivide=1)})  # fmt: skip


def _title(analysis, what: str) -> str:
    """The mechanism's title (in lines of at most `TITLE_WIDTH` characters, so that it
    stays over the axes, clear of the legend) and ``what`` the figure shows."""
    mech = analysis.mechanism
    flag = ""
    if mech.reconstruction and "reconstruct" not in mech.title.lower():
        flag = " [reconstructed D-H table]"
    return f"{textwrap.fill(f'{mech.title or mech.name}{flag}', TITLE_WIDTH)}\n{what}"


def _mark_vanishing(ax, analysis, label_free: bool = False, annotate=True) -> None:
    """Vertical bands at the theta_1 where every coefficient vanishes."""
    for k, point in enumerate(analysis.method.vanishing.points):
        x = np.degrees(point.theta1)
        label = None
        if k == 0:
            label = r"all $\varphi_i = 0$ ($\theta_2$ free)" if label_free else r"all $\varphi_i=0$"
        ax.axvline(x, color="#f0b400", lw=3.0, alpha=0.55, label=label, zorder=1)
        if annotate:  # at the foot of the axes (the caller keeps it clear of markers)
            ax.annotate(
                _degrees_text(point),
                (x, 0.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, 2),
                textcoords="offset points",
                fontsize=7,
                color="0.25",
                va="bottom",
            )


def _degrees_text(point) -> str:
    """``-π/4 (-45°)``, with minus signs (not hyphens) throughout."""
    text = f"{np.degrees(point.theta1):.6g}°"
    if point.exact:
        text = f"{point.exact.replace('pi', 'π')} ({np.degrees(point.theta1):.4g}°)"
    return text.replace("-", "−")


def _shown(values: np.ndarray, revolute: bool) -> np.ndarray:
    """Degrees in (-180, 180] for angles, the value itself for lengths."""
    values = np.asarray(values, dtype=float)
    return np.atleast_1d(degrees_wrapped(values)) if revolute else values


def _segments(q1, q2, revolute1: bool = True, revolute2: bool = True) -> list:
    """The curve (q1, q2) as drawn, in pieces of degrees in (-180, 180] for angles (the
    value itself for lengths).

    Where the curve crosses the +-180 deg seam of an angle, a piece ends on the seam and
    the next one begins on its other side (the crossing interpolated), so that a curve,
    closed or not, runs up to the edges. Non-finite values break the curve. Pieces of
    no length are left out, unless the whole curve is one point.
    """
    q1, q2 = np.asarray(q1, dtype=float), np.asarray(q2, dtype=float)
    finite = np.isfinite(q1) & np.isfinite(q2)
    runs = np.split(np.arange(len(q1)), np.flatnonzero(np.diff(finite)) + 1)
    pieces = [
        piece
        for run in runs
        if len(run) and finite[run[0]]
        for piece in _cut(
            _unwrapped(q1[run], revolute1), _unwrapped(q2[run], revolute2), revolute1, revolute2
        )
    ]
    long = [p for p in pieces if _extent(p) > _PATH_LINE_EXTENT]
    return long if long else pieces[:1]


def _unwrapped(q: np.ndarray, revolute: bool) -> np.ndarray:
    """Angles as continuous degrees, values within `SEAM` of an odd multiple of 180
    snapped onto it (so that a joint locked at pi does not cross the seam back and forth
    by rounding); lengths as they are."""
    if not revolute:
        return q
    deg = np.degrees(np.unwrap(q))
    seam = 180.0 + 360.0 * np.round((deg - 180.0) / 360.0)
    return np.where(np.abs(deg - seam) < SEAM, seam, deg)


def _turns(values: np.ndarray, revolute: bool) -> np.ndarray:
    """Which turn each continuous angle (degrees) lies in: 0 for (-180, 180]."""
    return np.ceil((values - 180.0) / 360.0) if revolute else np.zeros(len(values))


def _cut(x: np.ndarray, y: np.ndarray, revolute1: bool, revolute2: bool) -> list:
    """Continuous coordinates cut into pieces at every +-180 deg seam, each shifted into
    (-180, 180] (`_segments`)."""
    tx, ty = _turns(x, revolute1), _turns(y, revolute2)
    turn = [tx[0], ty[0]]
    pieces, xs, ys, start = [], [x[:1]], [y[:1]], 1
    for k in np.flatnonzero((np.diff(tx) != 0) | (np.diff(ty) != 0)):
        xs.append(x[start : k + 1])
        ys.append(y[start : k + 1])
        start = k + 1
        dx, dy = x[k + 1] - x[k], y[k + 1] - y[k]
        crossings = []
        for axis, (values, turns) in enumerate(((x, tx), (y, ty))):
            step = 1 if turns[k + 1] > turns[k] else -1
            for m in range(int(min(turns[k], turns[k + 1])), int(max(turns[k], turns[k + 1]))):
                t = (180.0 + 360.0 * m - values[k]) / (values[k + 1] - values[k])
                crossings.append((t, axis, step))
        for t, axis, step in sorted(crossings):
            at_x, at_y = np.array([x[k] + t * dx]), np.array([y[k] + t * dy])
            xs.append(at_x)
            ys.append(at_y)
            pieces.append(
                (np.concatenate(xs) - 360.0 * turn[0], np.concatenate(ys) - 360.0 * turn[1])
            )
            turn[axis] += step
            xs, ys = [at_x], [at_y]
    xs.append(x[start:])
    ys.append(y[start:])
    pieces.append((np.concatenate(xs) - 360.0 * turn[0], np.concatenate(ys) - 360.0 * turn[1]))
    return pieces


def _extent(piece) -> float:
    """How far a piece ``(x, y)`` reaches along either axis (0 for a point)."""
    x, y = piece
    return float(np.ptp(x) + np.ptp(y)) if len(x) else 0.0


def _fit(ax, pieces) -> None:
    """Take the pieces into the axes' data limits and rescale the axes that are not
    fixed, so that the figure's scale is known before widths are chosen."""
    points = [np.column_stack([x, y]) for x, y in pieces if len(x)]
    if points:
        ax.update_datalim(np.vstack(points))
        ax.autoscale_view()


def _widths(ax, curves, base: float | None = None, step: float | None = None) -> list[float]:
    """Line widths (points; or marker sizes) for curves drawn in this order, so that
    curves that coincide all show: a curve that no later one covers is ``base`` wide, one
    under others ``step`` wider than the widest curve on it (`_layers`).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes, its limits set (the scale decides what coincides).
    curves : list of list of (x, y)
        Each curve's pieces, in data units.
    base, step : float, optional
        Width of a curve nothing covers and the width added per layer on top (default
        `LINE_WIDTH`, `LAYER_STEP`).

    Returns
    -------
    list of float
    """
    base = LINE_WIDTH if base is None else base
    step = LAYER_STEP if step is None else step
    return [base + step * n for n in _layers(ax, curves)]


def _layers(ax, curves) -> list[int]:
    """How many layers lie on each curve, drawn in this order: 0 for a curve that no
    later curve coincides with (on the screen: `_coincide`), else one more than the most
    on any later curve that does."""
    cell = COINCIDE_CELL * ax.figure.dpi / 72.0
    cells = [_cells(ax, pieces, cell) for pieces in curves]
    above = [0] * len(cells)
    for k in reversed(range(len(cells))):
        over = [above[j] for j in range(k + 1, len(cells)) if _coincide(cells[j], cells[k])]
        above[k] = 1 + max(over) if over else 0
    return above


def _cells(ax, pieces, cell: float) -> list[list[tuple[int, int]]]:
    """The screen cells (``cell`` pixels wide) each piece of a curve passes through, in
    order."""
    out = []
    for x, y in pieces:
        if not len(x):
            continue
        pts = ax.transData.transform(np.column_stack([x, y]))
        if len(pts) > 1:  # points at most half a cell apart
            step = np.diff(pts, axis=0)
            n = np.ceil(np.hypot(step[:, 0], step[:, 1]) / (0.5 * cell)).astype(int)
            n = np.maximum(n, 1)
            k = np.repeat(np.arange(len(step)), n)
            frac = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
            pts = np.vstack([pts[k] + step[k] * frac[:, None], pts[-1:]])
        index = np.floor(pts / cell).astype(int)
        keep = np.r_[True, (np.diff(index, axis=0) != 0).any(axis=1)]
        out.append(list(map(tuple, index[keep].tolist())))
    return out


def _coincide(mine, theirs) -> bool:
    """True if a curve (the cells of its pieces, `_cells`) runs along another: for
    `COINCIDE_RUN` cells in a row (longer than where two curves cross), or for a good
    part of the shorter of the two."""
    near = {(i + di, j + dj) for piece in theirs for i, j in piece
            for di in (-1, 0, 1) for dj in (-1, 0, 1)}  # fmt: skip
    shared, longest = 0, 0
    for piece in mine:
        inside = np.array([c in near for c in piece])
        shared += int(inside.sum())
        edges = np.flatnonzero(np.diff(np.r_[0, inside.astype(int), 0]))
        longest = max(longest, int(np.max(edges[1::2] - edges[::2], initial=0)))
    shorter = min(sum(map(len, mine)), sum(map(len, theirs)))
    return longest >= COINCIDE_RUN or shared >= max(1.0, 0.3 * shorter)


def _draw_lines(ax, pieces, color, width: float, zorder: float, label=None, dashes=()) -> None:
    """The pieces as one line of ``width`` points, dashed by ``dashes`` (on, off, ... in
    points) if given, in a white rim drawn beneath the whole line (pieces that meet leave
    no notch; a line over a wider one stands out)."""
    segments = [np.column_stack([x, y]) for x, y in pieces]
    style = (0, tuple(d / width for d in dashes)) if dashes else "solid"  # points, any width
    ax.add_collection(LineCollection(segments, colors="white", linewidths=width + CASING,
                                     capstyle="butt", joinstyle="round", zorder=zorder - 0.005),
                      autolim=False)  # fmt: skip
    ax.add_collection(LineCollection(segments, colors=color, linewidths=width, linestyles=style,
                                     capstyle="butt", joinstyle="round", zorder=zorder,
                                     label=label), autolim=False)  # fmt: skip


def _seam_copies(pieces, revolute1: bool, revolute2: bool):
    """The pieces, plus a copy at -180 deg of a piece held at +180 deg (and the other way
    round) in either coordinate or both: a joint locked at pi is drawn on both edges (a
    point at a corner in all four)."""
    for x, y in pieces:
        for xs in (x, -x) if revolute1 and _on_seam(x) else (x,):
            for ys in (y, -y) if revolute2 and _on_seam(y) else (y,):
                yield xs, ys


def _on_seam(values: np.ndarray) -> bool:
    """True if every value (degrees) lies on the +-180 deg seam (`SEAM`)."""
    return bool(len(values)) and bool(np.all(np.abs(np.abs(values) - 180.0) < SEAM))


def _save(fig: Figure, path: Path) -> Path:
    return write_atomically(path, lambda tmp: fig.savefig(tmp, format=path.suffix[1:]))
