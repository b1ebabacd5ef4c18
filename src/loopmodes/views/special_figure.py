"""The special values of a one-parameter family drawn along the parameter (PNG or SVG).

Each open interval is a bar coloured by its signature; each special value is a marker
on the axis, coloured by its own signature and labelled with its exact value. One
signature, one colour, wherever it occurs (the legend lists each once).
"""

from __future__ import annotations

from pathlib import Path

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
