"""Linkages whose configurations are known by hand, as mechanisms and mode analyses.

- `parallelogram`: the planar four-bar with a = (2, 1, 2, 1), alpha = d = 0, closed
  rigidly. Its configurations (derived below) form two modes: the parallelogram
  theta = (phi, pi - phi, phi, pi - phi), and the anti-parallelogram, where O_2 is the
  mirror image of the parallelogram's O_2 in the line O_1 O_3; they meet where the
  linkage lies flat, at theta = (0, pi, 0, pi) and (pi, 0, pi, 0).
- `SPHERICAL_4R_DEG`: a spherical 4R (all axes through the origin) with twists 30, 70, 50,
  80 deg, closed rigidly.
- `slider_loop`: a loop with a prismatic joint, closed by a spherical joint put at the
  end point O_4 of a chosen configuration, which therefore closes the loop.

The mode analyses are written out by hand (the general engines are not needed to test
the views); every configuration in them is computed here from the geometry.
"""

from __future__ import annotations

import numpy as np

from loopmodes.analysis.result import Mode, ModeAnalysis, Sample, Transition
from loopmodes.model.mechfile import parse_mechanism

from independent import chain_frames

PARALLELOGRAM_TOML = """
name = "planar-parallelogram"
title = "Planar parallelogram (2, 1, 2, 1)"
reference = "a planar four-bar with equal opposite links; two modes meeting twice"
angle_unit = "rad"
[[joints]]
alpha = 0
a = 2
d = 0
[[joints]]
alpha = 0
a = 1
d = 0
[[joints]]
alpha = 0
a = 2
d = 0
[[joints]]
alpha = 0
a = 1
d = 0
[closure]
type = "rigid"
"""

SPHERICAL_4R_DEG = (
    'name = "spherical-4r"\nangle_unit = "deg"\n'
    + "".join(f"[[joints]]\nalpha = {alpha}\na = 0\nd = 0\n" for alpha in (30, 70, 50, 80))
    + '[closure]\ntype = "rigid"\n'
)

FULL = ((-np.pi, np.pi),)


def parallelogram_theta(phi: float) -> np.ndarray:
    """The parallelogram mode at crank angle phi."""
    return np.array([phi, np.pi - phi, phi, np.pi - phi])


def anti_parallelogram_theta(phi: float) -> np.ndarray:
    """The anti-parallelogram at crank angle phi (by the mirror construction)."""
    o1 = 2 * np.exp(1j * phi)
    o3 = -1.0 + 0j
    o2p = o1 - 1.0  # the parallelogram's O_2
    u = (o3 - o1) / abs(o3 - o1)  # mirror O_2 in the line O_1 O_3
    o2 = o1 + u * np.conj((o2p - o1) / u)
    t1 = phi
    t12 = np.angle(o2 - o1)
    t123 = np.angle(o3 - o2)
    return np.array([t1, t12 - t1, t123 - t12, -t123])


def parallelogram():
    """The mechanism and its mode analysis (2 modes, 2 transitions)."""
    mech = parse_mechanism(PARALLELOGRAM_TOML, source="parallelogram.toml")
    rows = [(0.0, a, 0.0) for a in (2.0, 1.0, 2.0, 1.0)]

    def sample(theta):
        pose = chain_frames(rows, theta)[-1]
        residual = float(
            np.linalg.norm(pose[:3, 3]) + 2.0 * np.linalg.norm(pose[:3, :3] - np.eye(3))
        )
        return Sample(tuple(float(x) for x in theta), residual, 1, 1, "regular")

    names = ("theta1", "theta2", "theta3", "theta4")
    modes = (
        Mode(
            1,
            1,
            "curve",
            ("theta2 = pi - theta1", "theta3 = theta1", "theta4 = pi - theta1"),
            {},
            {},
            names,
            dict.fromkeys(names, FULL),
            tuple(sample(parallelogram_theta(p)) for p in (0.7, 1.9, -2.2)),
            False,
            1,
            1,
        ),
        Mode(
            2,
            1,
            "curve",
            ("anti-parallelogram: O_2 mirrored in the line O_1 O_3",),
            {},
            {},
            names,
            dict.fromkeys(names, FULL),
            tuple(sample(anti_parallelogram_theta(p)) for p in (0.7, 1.9, -2.2)),
            False,
            1,
            2,
        ),
    )
    transitions = (
        Transition(1, (1, 2), (0.0, np.pi, 0.0, np.pi), 0.0),
        Transition(2, (1, 2), (np.pi, 0.0, np.pi, 0.0), 0.0),
    )
    analysis = ModeAnalysis(
        mechanism=mech.name,
        engine="hand",
        engine_notes=("derived by hand",),
        field="QQ",
        modes=modes,
        transitions=transitions,
        complex_components=(),
        tolerance=1e-9,
        length_scale=mech.length_scale,
    )
    return mech, analysis


SLIDER_ROWS = (  # (alpha, a, d or None for the prismatic joint, theta of the prismatic joint)
    (np.pi / 2, 1.0, 0.2, None),
    (-np.pi / 3, 0.7, 0.1, None),
    (np.pi / 2, 0.5, None, 0.3),
    (0.0, 0.8, 0.0, None),
)
SLIDER_CONFIGURATION = np.array([0.4, -0.7, 0.9, 1.1])  # theta1, theta2, d3, theta4


def slider_end(q: np.ndarray) -> np.ndarray:
    """O_4 of the slider loop at joint values q, by explicit 4 x 4 products."""
    rows, theta = [], []
    for (alpha, a, d, fixed), value in zip(SLIDER_ROWS, q, strict=True):
        if d is None:  # prismatic: d is the variable, theta fixed
            rows.append((alpha, a, value))
            theta.append(fixed)
        else:
            rows.append((alpha, a, d))
            theta.append(value)
    return chain_frames(rows, theta)[-1][:3, 3]


def slider_loop():
    """A 4-joint loop (R, R, P, R) closed by a spherical joint at O_4 of
    `SLIDER_CONFIGURATION`, and its mode analysis (one 1-DOF mode, that sample)."""
    center = slider_end(SLIDER_CONFIGURATION)
    lines = ['name = "slider-loop"', 'title = "RRPR-S loop"', 'angle_unit = "rad"', ""]
    for alpha, a, d, fixed in SLIDER_ROWS:
        lines += ["[[joints]]", f"alpha = {alpha!r}", f"a = {a!r}"]
        lines += [f"d = {d!r}"] if d is not None else ['type = "prismatic"', f"theta = {fixed!r}"]
        lines.append("")
    lines += [
        "[closure]",
        'type = "spherical"',
        f"center = [{', '.join(repr(float(c)) for c in center)}]",
    ]
    mech = parse_mechanism("\n".join(lines), source="slider.toml")
    names = mech.variable_names
    sample = Sample(tuple(float(x) for x in SLIDER_CONFIGURATION), 0.0, 1, 1, "regular")
    mode = Mode(
        1,
        1,
        "curve",
        ("(found by continuation)",),
        {},
        {},
        names,
        {n: FULL for n in names},
        (sample,),
        False,
        1,
        1,
    )
    analysis = ModeAnalysis(
        mechanism=mech.name,
        engine="hand",
        engine_notes=(),
        field="QQ",
        modes=(mode,),
        transitions=(),
        complex_components=(),
        tolerance=1e-9,
        length_scale=mech.length_scale,
    )
    return mech, analysis
