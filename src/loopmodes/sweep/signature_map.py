"""A map of mode signatures over two parameters of a sweep, kinematotropic regions marked.

Each member is drawn at its values of the two chosen parameters (twists in degrees): a
family whose members fill a grid of them as cells, any other (a sampled one) as points.
Kinematotropic signatures get strong warm colours and a black outline, the others muted
cool ones, failures light grey with a cross. Where other parameters vary too, several
members share a cell; the cell shows a kinematotropic member if it has one, else its
most frequent signature. Matplotlib `Figure` objects are built directly (no pyplot
state, no global style).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pyarrow as pa
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PatchCollection
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from loopmodes.errors import InputError

KINEMATOTROPIC_COLORS = ("#d62728", "#ff7f0e", "#8c2d04", "#e7298a", "#fdae6b", "#bd0026")
PLAIN_COLORS = ("#9ecae1", "#c7c7c7", "#a1d99b", "#bcbddc", "#6baed6", "#d9d9d9", "#c6dbef")
FAILED_COLOR = "#f4f4f4"
FORMATS = ("png", "svg")
_GRID_LIMIT = 400  # distinct values per axis up to which a family is drawn as cells


def map_axes(parameters: tuple[str, ...], choice: str | None) -> tuple[str, str | None]:
    """The parameters to map: ``"X,Y"``, ``"X"``, or (default) the first two varied ones.

    Raises
    ------
    InputError
        (source ``--map-axes``) If a name is not a varied parameter.
    """
    if choice is None:
        return parameters[0], (parameters[1] if len(parameters) > 1 else None)
    names = [n.strip() for n in choice.split(",")]
    if not 1 <= len(names) <= 2 or not all(names):
        raise InputError(
            f"expected one or two parameter names X,Y, got {choice!r}", source="--map-axes"
        )
    for name in names:
        if name not in parameters:
            raise InputError(
                f"{name!r} is not a varied parameter of the family (varied: "
                f"{', '.join(parameters)})",
                source="--map-axes",
            )
    if len(names) == 2 and names[0] == names[1]:
        raise InputError("the two map axes must differ", source="--map-axes")
    return names[0], (names[1] if len(names) == 2 else None)


def signature_map(
    table: pa.Table,
    x: str,
    y: str | None = None,
    *,
    degrees: dict[str, float] | None = None,
    title: str = "",
    curves=(),
) -> Figure:
    """The map of signatures over parameters ``x`` (and ``y``) of a results table.

    Parameters
    ----------
    table : pyarrow.Table
        A sweep's results (`loopmodes.sweep.store`).
    x, y : str
        Parameter columns; without ``y`` the map is a strip over ``x``.
    degrees : dict of str to float, optional
        Factor from a parameter's value to degrees, for twists.
    title : str
    curves : sequence of callable, optional
        Exact special curves to draw: each ``f(X, Y) -> array`` of the plotted values
        (degrees for twists) whose zero set is the curve (for a strip, ``Y`` is ignored
        and the zeros are vertical lines); drawn as black dashed lines.
    """
    degrees = degrees or {}
    xs = np.asarray(table[x].to_numpy(zero_copy_only=False), dtype=float) * degrees.get(x, 1.0)
    ys = (
        np.asarray(table[y].to_numpy(zero_copy_only=False), dtype=float) * degrees.get(y, 1.0)
        if y
        else np.zeros(len(xs))
    )
    labels, kinematotropic = _labels(table)
    cells = _cells(xs, ys, labels, kinematotropic)
    order = _category_order(labels, kinematotropic)
    colors = _colors(order, kinematotropic)
    fig = Figure(figsize=(9.0, 5.2 if y else 3.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ux, uy = np.unique(cells[:, 0]), np.unique(cells[:, 1])
    on_grid = len(cells) == len(ux) * len(uy) and max(len(ux), len(uy)) <= _GRID_LIMIT
    codes = {label: k for k, label in enumerate(order)}
    if on_grid:
        _draw_cells(ax, cells, ux, uy, codes, colors, order, kinematotropic)
    else:
        _draw_points(ax, cells, codes, colors, order, kinematotropic)
    if curves:
        _draw_curves(ax, curves)
    counts = Counter(labels)
    handles = [
        Patch(
            facecolor=colors[label],
            edgecolor="black" if kinematotropic.get(label) else "0.6",
            linewidth=1.6 if kinematotropic.get(label) else 0.6,
            hatch="xx" if label.startswith("(") else None,
            label=f"{label}{'  [kinematotropic]' if kinematotropic.get(label) else ''}"
            f" ({counts[label]})",
        )
        for label in order
    ]
    if curves:
        handles.append(Line2D([], [], color="black", linestyle="--", linewidth=1.2,
                              label="exact special values (loopmodes family)"))  # fmt: skip
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=8,
        title="mode signature (members)",
        title_fontsize=8,
        frameon=False,
    )
    ax.set_xlabel(_axis_label(x, degrees))
    if y:
        ax.set_ylabel(_axis_label(y, degrees))
    else:
        ax.set_yticks([])
    shared = len(xs) / max(1, len(cells))
    note = (
        f"; {shared:.3g} members per cell, a kinematotropic one shown if any" if shared > 1 else ""
    )
    ax.set_title(
        f"{title}{': ' if title else ''}mode signatures of {len(xs)} architectures{note}",
        fontsize=10,
    )
    return fig


def write_map(fig: Figure, folder: str | Path, stem: str = "map") -> list[Path]:
    """Write the figure as PNG and SVG; returns the paths."""
    folder = Path(folder)
    paths = []
    for fmt in FORMATS:
        path = folder / f"{stem}.{fmt}"
        fig.savefig(path, dpi=150)
        paths.append(path)
    return paths


def _labels(table: pa.Table) -> tuple[list[str], dict[str, bool]]:
    signatures = table["signature"].to_pylist()
    flags = table["kinematotropic"].to_pylist()
    statuses = table["status"].to_pylist()
    labels, kinematotropic = [], {}
    for signature, flag, status in zip(signatures, flags, statuses, strict=True):
        label = signature if status == "ok" else f"({status})"
        labels.append(label)
        kinematotropic[label] = bool(flag) and status == "ok"
    return labels, kinematotropic


def _cells(xs, ys, labels, kinematotropic) -> np.ndarray:
    """One representative per (x, y): rows (x, y, label index into labels)."""
    groups: dict[tuple[float, float], list[int]] = {}
    for k, key in enumerate(zip(np.round(xs, 12), np.round(ys, 12), strict=True)):
        groups.setdefault(key, []).append(k)
    out = []
    for (gx, gy), members in groups.items():
        kin = [k for k in members if kinematotropic[labels[k]]]
        if kin:
            chosen = Counter(labels[k] for k in kin).most_common(1)[0][0]
        else:
            chosen = Counter(labels[k] for k in members).most_common(1)[0][0]
        index = next(k for k in members if labels[k] == chosen)
        out.append((gx, gy, index))
    cells = np.array(out, dtype=object)
    cells[:, 2] = [labels[int(k)] for k in cells[:, 2]]
    return cells


def _category_order(labels, kinematotropic) -> list[str]:
    counts = Counter(labels)
    return sorted(
        counts,
        key=lambda label: (
            label.startswith("("),
            not kinematotropic[label],
            -counts[label],
            label,
        ),
    )


def _colors(order, kinematotropic) -> dict[str, str]:
    colors, warm, cool = {}, 0, 0
    for label in order:
        if label.startswith("("):
            colors[label] = FAILED_COLOR
        elif kinematotropic[label]:
            colors[label] = KINEMATOTROPIC_COLORS[warm % len(KINEMATOTROPIC_COLORS)]
            warm += 1
        else:
            colors[label] = PLAIN_COLORS[cool % len(PLAIN_COLORS)]
            cool += 1
    return colors


def _edges(values: np.ndarray) -> np.ndarray:
    if len(values) == 1:
        return np.array([values[0] - 0.5, values[0] + 0.5])
    middle = (values[1:] + values[:-1]) / 2
    return np.concatenate([[2 * values[0] - middle[0]], middle, [2 * values[-1] - middle[-1]]])


def _draw_cells(ax, cells, ux, uy, codes, colors, order, kinematotropic) -> None:
    ex, ey = _edges(ux.astype(float)), _edges(uy.astype(float))
    grid = np.full((len(uy), len(ux)), -1)
    ix = {v: k for k, v in enumerate(ux)}
    iy = {v: k for k, v in enumerate(uy)}
    for cx, cy, label in cells:
        grid[iy[cy], ix[cx]] = codes[label]
    cmap = ListedColormap([colors[label] for label in order]).with_extremes(bad="white")
    masked = np.ma.masked_less(grid, 0)
    ax.pcolormesh(
        ex,
        ey,
        masked,
        cmap=cmap,
        vmin=-0.5,
        vmax=len(order) - 0.5,
        edgecolors="white",
        linewidth=0.3,
    )
    outlines, crosses = [], []
    for cx, cy, label in cells:
        i, j = ix[cx], iy[cy]
        if kinematotropic[label]:
            outlines.append(Rectangle((ex[i], ey[j]), ex[i + 1] - ex[i], ey[j + 1] - ey[j]))
        elif label.startswith("("):
            crosses.append((cx, cy))
    if outlines:
        ax.add_collection(
            PatchCollection(outlines, facecolor="none", edgecolor="black", linewidth=1.6, zorder=3)
        )
    if crosses:
        px, py = np.array(crosses, dtype=float).T
        ax.plot(px, py, "x", color="0.4", ms=5, zorder=3)
    ax.set_xlim(ex[0], ex[-1])
    ax.set_ylim(ey[0], ey[-1])


def _draw_points(ax, cells, codes, colors, order, kinematotropic) -> None:
    for label in reversed(order):  # kinematotropic last: on top
        chosen = cells[cells[:, 2] == label]
        if not len(chosen):
            continue
        px, py = chosen[:, 0].astype(float), chosen[:, 1].astype(float)
        if kinematotropic[label]:
            ax.scatter(
                px, py, s=42, color=colors[label], edgecolors="black", linewidths=1.0, zorder=3
            )
        elif label.startswith("("):
            ax.scatter(px, py, s=18, marker="x", color="0.4", zorder=2)
        else:
            ax.scatter(px, py, s=14, color=colors[label], edgecolors="none", zorder=1)


def _draw_curves(ax, curves) -> None:
    """The zero sets of ``curves`` inside the axes' limits, as black dashed lines."""
    (left, right), (bottom, top) = ax.get_xlim(), ax.get_ylim()
    grid_x, grid_y = np.meshgrid(np.linspace(left, right, 800), np.linspace(bottom, top, 400))
    for f in curves:
        values = np.broadcast_to(np.asarray(f(grid_x, grid_y), dtype=float), grid_x.shape)
        if np.nanmin(values) < 0 < np.nanmax(values):
            ax.contour(grid_x, grid_y, values, levels=[0], colors="black",
                       linestyles="--", linewidths=1.2)  # fmt: skip
    ax.set_xlim(left, right)
    ax.set_ylim(bottom, top)


def _axis_label(name: str, degrees: dict[str, float]) -> str:
    return f"{name} (deg)" if name in degrees else name
