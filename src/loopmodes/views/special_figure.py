"""The special values of a one-parameter family drawn along the parameter (PNG or SVG).

Each open interval is a bar coloured by its signature; each special value is a marker
on the axis, coloured by its own signature and labelled with its exact value. One
signature, one colour, wherever it occurs (the legend lists each once).
"""

from __future__ import annotations

from pathlib import Path

from loopmodes.tolerance import REAL_ROOT
from loopmodes.views.palette import distinct_colors


def draw_family_values(result, path: str | Path) -> None:
    """Write the figure of a `loopmodes.special.special_values.FamilyValues`.

    Parameters
    ----------
    result : FamilyValues
    path : str or Path
        ``.png`` (150 dpi) or ``.svg``; the format follows the suffix of ``path`` (or of
        its final name when ``path`` is a temporary name such as ``.map.tmp.png``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    signatures = []
    for item in [*(i.member for i in result.intervals), *(v.member for v in result.special)]:
        if item.signature not in signatures:
            signatures.append(item.signature)
    colour = dict(zip(signatures, distinct_colors(len(signatures)), strict=True))
    fig, ax = plt.subplots(figsize=(10, 3.6), layout="constrained")
    for interval in result.intervals:
        ax.barh(0, interval.high_decimal - interval.low_decimal, left=interval.low_decimal,
                height=0.5, color=colour[interval.member.signature], alpha=0.75,
                edgecolor="white", linewidth=1.5)  # fmt: skip
    top = 0.45
    for k, value in enumerate(result.special):
        m = value.member
        ax.plot([m.decimal], [0], marker="o", markersize=11, color=colour[m.signature],
                markeredgecolor="black", zorder=3, clip_on=False)  # fmt: skip
        ax.annotate(f"{result.parameter} = {m.value}\n({m.decimal:.6g})", (m.decimal, 0),
                    xytext=(m.decimal, top + 0.22 * (k % 2)), ha="center", fontsize=8,
                    arrowprops={"arrowstyle": "-", "color": "0.5", "lw": 0.8})  # fmt: skip
    on_intervals = {i.member.signature for i in result.intervals}
    handles = [
        plt.Rectangle((0, 0), 1, 1, color=colour[s], alpha=0.75) if s in on_intervals else
        plt.Line2D([], [], marker="o", linestyle="", markersize=9, color=colour[s],
                   markeredgecolor="black")
        for s in signatures
    ]  # fmt: skip
    ax.legend(handles, signatures, loc="upper center", bbox_to_anchor=(0.5, -0.32),
              ncol=2, fontsize=8, frameon=False)  # fmt: skip
    ax.set_ylim(-0.45, 1.15)
    ax.set_yticks([])
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    low = result.intervals[0].low_decimal if result.intervals else 0.0
    high = result.intervals[-1].high_decimal if result.intervals else 1.0
    margin = 0.02 * (high - low)
    ax.set_xlim(low - margin, high + margin)
    ax.set_xlabel(result.parameter)
    certified = "certified" if result.certified else "NOT certified"
    ax.set_title(f"{result.family}: signature along {result.parameter} "
                 f"({len(result.special)} special values, exact; {certified})",
                 fontsize=10)  # fmt: skip
    name = Path(path).name
    fmt = "svg" if name.lower().endswith(".svg") else "png"
    fig.savefig(path, format=fmt, dpi=150)
    plt.close(fig)


def draw_family_plane(result, path: str | Path, *, resolution: int = 300) -> None:
    """Write the map of a `loopmodes.special.plane.FamilyPlane`: each cell of the
    decomposition filled with its signature's colour, the special curves drawn on it.

    The cells' shapes come from the exact decomposition: at each column of the picture
    (a value of the first parameter, inside one slab) the special curves' roots in the
    second coordinate are computed (numpy) and a pixel takes the colour of the cell whose
    sector holds it. The curves are drawn as the zero contours of their polynomials.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import sympy as sp
    from matplotlib.colors import ListedColormap

    cu, cv = result.curve.coordinates
    (a, b), (c, d) = ((float(sp.N(sp.sympify(lo))), float(sp.N(sp.sympify(hi))))
                      for lo, hi in result.box)  # fmt: skip
    signatures = list(result.regions())
    for curve in result.curves:
        if curve.member.signature not in signatures:
            signatures.append(curve.member.signature)
    colour = dict(zip(signatures, distinct_colors(len(signatures)), strict=True))
    grid = _cell_grid(result, np.linspace(a, b, resolution), np.linspace(c, d, resolution),
                      signatures)  # fmt: skip
    fig, ax = plt.subplots(figsize=(8, 6.4), layout="constrained")
    cmap = ListedColormap([colour[s] for s in signatures])
    masked = np.ma.masked_less(grid, 0)
    top = len(signatures) - 0.5
    ax.imshow(masked, origin="lower", extent=(a, b, c, d), aspect="auto", cmap=cmap,
              vmin=-0.5, vmax=top, alpha=0.7, interpolation="nearest")  # fmt: skip
    _draw_special_curves(ax, result, (a, b, c, d), colour)
    _plane_legend(ax, result, colour)
    ax.set_xlabel(cu.parameter)
    ax.set_ylabel(cv.parameter)
    certified = "certified" if result.certified else "NOT certified"
    ax.set_title(f"{result.family}: special curves of ({cu.parameter}, {cv.parameter}), "
                 f"exact; {len(result.cells)} cells ({certified})", fontsize=10)  # fmt: skip
    name = Path(path).name
    fig.savefig(path, format="svg" if name.lower().endswith(".svg") else "png", dpi=150)
    plt.close(fig)


def _cell_grid(result, xs, ys, signatures: list[str]):
    """Which signature each pixel of the map shows: its index in ``signatures``, -1
    outside every slab.

    Parameters
    ----------
    result : FamilyPlane
    xs, ys : numpy.ndarray, shape (W,) and (H,)
        The pixels' parameter values, increasing; ``ys[0]`` is the bottom of the box.
    signatures : list of str

    Returns
    -------
    numpy.ndarray of int, shape (H, W)
    """
    import numpy as np
    import sympy as sp

    cu, cv = result.curve.coordinates
    to_u, to_v = cu.numeric, cv.numeric
    bottom = to_v(ys[0])
    grid = np.full((len(ys), len(xs)), -1, dtype=int)
    polys = [sp.Poly(f.as_expr(), sp.Symbol("v")) for f in result.factors]
    sectors = [{cell.index: cell for cell in result.cells if cell.slab == slab}
               for slab in result.slabs]  # fmt: skip
    for col, x in enumerate(xs):
        slab = next((k for k, (lo, hi) in enumerate(result.slabs) if lo <= x <= hi), None)
        if slab is None:
            continue
        roots = _real_roots_at(polys, to_u(x))
        for row, y in enumerate(ys):
            v = to_v(y)
            index = sum(1 for r in roots if bottom < r < v)  # the sector above the bottom
            cell = sectors[slab].get(index)
            if cell is not None:
                grid[row, col] = signatures.index(cell.member.signature)
    return grid


def _real_roots_at(polys, u: float) -> list[float]:
    """The real roots in v of the special curves' polynomials (in u and v) at one value
    of u, numerically (numpy)."""
    import numpy as np
    import sympy as sp

    u_symbol = sp.Symbol("u")
    roots = []
    for poly in polys:
        if poly.degree() <= 0:
            continue
        coefficients = [float(sp.N(cf.subs(u_symbol, u))) for cf in poly.all_coeffs()]
        for r in np.roots(coefficients):
            if abs(r.imag) < REAL_ROOT:
                roots.append(r.real)
    return roots


def _draw_special_curves(ax, result, box, colour) -> None:
    """Each special curve as the zero contour of its polynomial over ``box`` (x from,
    x to, y from, y to), in its signature's colour."""
    import numpy as np
    import sympy as sp

    a, b, c, d = box
    cu, cv = result.curve.coordinates
    gx, gy = np.meshgrid(np.linspace(a, b, 600), np.linspace(c, d, 600))
    gu, gv = cu.numeric(gx), cv.numeric(gy)
    for f, curve in zip(result.factors, result.curves, strict=True):
        function = sp.lambdify((sp.Symbol("u"), sp.Symbol("v")), f.as_expr(), "numpy")
        values = np.broadcast_to(function(gu, gv), gu.shape)
        ax.contour(gx, gy, values, levels=[0], colors=[colour[curve.member.signature]],
                   linewidths=2.2)  # fmt: skip


def _plane_legend(ax, result, colour) -> None:
    """The legend below the map: each region's signature, then each special curve with
    its polynomial and signature; titled with the twists' coordinates, if any."""
    import matplotlib.pyplot as plt

    handles = [plt.Rectangle((0, 0), 1, 1, color=colour[s], alpha=0.7) for s in result.regions()]
    labels = list(result.regions())
    for curve in result.curves:
        handles.append(plt.Line2D([], [], color=colour[curve.member.signature], lw=2.2))
        labels.append(f"{curve.polynomial}: {curve.member.signature}")
    twists = [c.text() for c in result.curve.coordinates if c.kind == "twist"]
    ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=1,
              fontsize=8, frameon=False, title=", ".join(twists) or None,
              title_fontsize=8)  # fmt: skip
