"""Colours that tell modes and branches apart, the same in every view.

Mode k has the k-th colour of `DISTINCT` in every figure, animation and the viewer.
Beyond the fixed list, colours are spread around the hue circle by the golden angle
(`distinct_colors`). QME branches in the theta_2 figure are told apart by neutral
tones and dash patterns (`branch_style`), so that no branch looks like a mode.
"""

from __future__ import annotations

import colorsys

DISTINCT = (
    "#1f77b4",
    "#d62728",
    "#2ca02c",
    "#9467bd",
    "#ff7f0e",
    "#8c564b",
    "#17becf",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#393b79",
    "#637939",
    "#ad494a",
    "#3182bd",
)
"""Well separated colours (matplotlib's tab10 and a few darker ones), as hex."""


def distinct_colors(count: int) -> list[str]:
    """``count`` different colours, hex ``"#rrggbb"``."""
    out = list(DISTINCT[:count])
    k = 0
    while len(out) < count:
        hue = (0.11 + 0.618033988749895 * k) % 1.0
        lightness = 0.38 + 0.14 * (k % 3)
        r, g, b = colorsys.hls_to_rgb(hue, lightness, 0.75)
        out.append(f"#{round(255 * r):02x}{round(255 * g):02x}{round(255 * b):02x}")
        k += 1
    return out


def mode_hex(mode_id: int) -> str:
    """Colour of mode ``mode_id`` (1-based), hex."""
    return distinct_colors(mode_id)[mode_id - 1]


def mode_color(mode_id: int) -> tuple[int, int, int]:
    """Colour of mode ``mode_id`` (1-based), RGB 0-255."""
    text = mode_hex(mode_id)
    return tuple(int(text[i : i + 2], 16) for i in (1, 3, 5))


BRANCH_TONES = ("#000000", "#666666")
"""Neutral tones of QME branches: black and dark grey, unlike every mode colour."""

BRANCH_DASHES = ((), (7.0, 3.5), (8.0, 2.5, 2.0, 2.5), (1.5, 2.5))
"""Dash patterns of QME branches (on, off, ... in points; empty: solid): each shows within
a legend swatch (a long dash of 14 did not, and read as solid)."""


def branch_style(index: int) -> tuple[str, tuple[float, ...]]:
    """Tone and dash pattern of QME branch ``index`` (0-based).

    Parameters
    ----------
    index : int
        Branch index, 0-based.

    Returns
    -------
    tuple
        ``(colour, dashes)``: a hex colour of `BRANCH_TONES` and a pattern of
        `BRANCH_DASHES`. Solid black, solid grey, dashed black, dashed grey, ...; the
        combinations repeat after ``len(BRANCH_TONES) * len(BRANCH_DASHES)``.
    """
    tone = BRANCH_TONES[index % len(BRANCH_TONES)]
    dash = BRANCH_DASHES[(index // len(BRANCH_TONES)) % len(BRANCH_DASHES)]
    return tone, dash
