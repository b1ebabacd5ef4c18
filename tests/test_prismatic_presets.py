"""The presets with prismatic joints, against the textbook answers (hand formulas).

- Slider-crank, crank r, coupler l, offset e (r + e < l): one 1-DOF mode, two assembly
  circuits; the slide stops where crank and coupler are collinear, at
  |d| = sqrt((l -+ r)^2 - e^2).
- Elliptic trammel, rod L: one 1-DOF mode, one circuit, d1^2 + d4^2 = L^2 and the rod
  angles theta3 = 90 deg - theta2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import loopmodes
from loopmodes.analysis.general import find_modes_general
from loopmodes.kinematics.forward import loop_residual


@pytest.mark.parametrize(
    ("name", "r", "coupler", "e"),
    [("slider-crank-centred", 1, 3, 0), ("slider-crank-offset", 1, 3, 0.5)],
)
def test_slider_crank_stroke_and_circuits(name, r, coupler, e):
    mechanism = loopmodes.load(name)
    assert mechanism.kinds == ("revolute", "revolute", "revolute", "prismatic")
    found = find_modes_general(mechanism)
    (mode,) = found.modes
    assert mode.dof == 1 and mode.circuits == 2 and found.certified
    assert mode.ranges["theta1"] == ((-math.pi, math.pi),)  # the crank turns fully
    ends = sorted(abs(x) for arc in mode.ranges["d4"] for x in arc)
    inner = math.sqrt((coupler - r) ** 2 - e**2)
    outer = math.sqrt((coupler + r) ** 2 - e**2)
    assert np.allclose(ends, [inner, inner, outer, outer], atol=1e-3)
    for s in mode.samples:
        assert loop_residual(mechanism, np.asarray(s.theta)) < 1e-9
    # the exact dead-centre positions of the slide, and the crank and coupler turn fully
    limits = {j.joint: j for j in found.joint_limits}
    assert limits["theta1"].crank and limits["theta2"].crank
    slide = limits["d4"]
    assert not slide.crank and slide.certified
    assert np.allclose(sorted(abs(v) for v in slide.values), [inner, inner, outer, outer])
    for theta in slide.positions:  # crank and coupler collinear there
        assert abs(math.sin(theta[1])) < 1e-9


def test_elliptic_trammel():
    mechanism = loopmodes.load("elliptic-trammel")
    found = find_modes_general(mechanism)
    (mode,) = found.modes
    assert mode.dof == 1 and mode.circuits == 1 and found.certified
    assert mode.ranges["theta2"] == ((-math.pi, math.pi),)  # the rod turns fully
    # the shown equations cut the curve out: three of them, every variable in one
    shown = " ".join(mode.equations)
    assert len(mode.equations) == 3
    assert all(
        any(v in shown for v in (f"d{k}", f"theta{k}", f"c{k}", f"s{k}")) for k in range(1, 5)
    )
    for s in mode.samples:
        d1, theta2, theta3, d4 = s.theta
        assert d1**2 + d4**2 == pytest.approx(4.0, abs=1e-9)
        assert math.cos(theta2 + theta3) == pytest.approx(0.0, abs=1e-9)
        assert math.sin(theta2 + theta3) == pytest.approx(1.0, abs=1e-9)


def test_slider_crank_paths_run_along_both_circuits():
    # two assembly circuits (r + e < l): one path each, the slider on either side of the
    # crank pivot (d4 > 0 on one, d4 < 0 on the other)
    from loopmodes.analysis.analyze import analyze

    analysis = analyze(loopmodes.load("slider-crank-offset"), timeout=120)
    paths = [p for p in analysis.paths.modes if p.modes == (1,)]
    assert len(paths) == 2
    signs = sorted({int(np.sign(np.median(p.theta[:, 3]))) for p in paths})
    assert signs == [-1, 1]
