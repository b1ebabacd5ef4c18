"""An isolated real point on the curve mode of an RRRRS (an acnode), found by the
structured route.

The perpendicular architecture (Table 1, docs/sources.md) with alpha_3 = 2 atan(2/3)
instead of pi/2 closes at theta = (-90, -90, 90, 180) deg: checked here with the test's
own D-H product. No configuration within 0.02 rad of it closes the loop (the test's own
minimisation of the residual over that small sphere), so it is an isolated real
assembly, although its complex component is a curve (the one mode of this member).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize

import loopmodes
from loopmodes.analysis.modes import find_modes

H = 1 / math.sqrt(2)
TWIST = 2 * math.atan(2 / 3)
ROWS = [(-math.pi / 2, H, 0.0), (math.pi / 2, 0.0, -H), (TWIST, H, H), (math.pi / 2, -1.0, 0.0)]
ACNODE = np.radians([-90.0, -90.0, 90.0, 180.0])
TEXT = """name = "perpendicular-twisted"
angle_unit = "rad"
[[joints]]
alpha = "-pi/2"
a = "1/sqrt(2)"
d = 0
[[joints]]
alpha = "pi/2"
a = 0
d = "-1/sqrt(2)"
[[joints]]
alpha = "2*atan(2/3)"
a = "1/sqrt(2)"
d = "1/sqrt(2)"
[[joints]]
alpha = "pi/2"
a = -1
d = 0
[closure]
type = "spherical"
center = [1, 0, 0]
"""


def _gap(theta) -> float:
    """|O_4 - S| by the test's own D-H product, S = (1, 0, 0)."""
    pose = np.eye(4)
    for t, (alpha, a, d) in zip(theta, ROWS, strict=True):
        c, s, ca, sa = math.cos(t), math.sin(t), math.cos(alpha), math.sin(alpha)
        pose = pose @ np.array([[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s],
                                [0, sa, ca, d], [0, 0, 0, 1]])  # fmt: skip
    return float(np.linalg.norm(pose[:3, 3] - (1.0, 0.0, 0.0)))


def _closest_on_sphere(radius: float, rng) -> float:
    """The smallest residual on the sphere of ``radius`` (rad) around the point (the
    test's own minimisation from 40 random starts)."""
    best = math.inf
    for _ in range(40):

        def squared(x):
            return _gap(ACNODE + radius * x / np.linalg.norm(x)) ** 2

        found = minimize(squared, rng.normal(size=4), method="Nelder-Mead",
                         options={"xatol": 1e-10, "fatol": 1e-18, "maxiter": 4000})  # fmt: skip
        best = min(best, found.fun)
    return math.sqrt(best)


def test_the_acnode_closes_and_nothing_near_it_does(rng):
    assert _gap(ACNODE) < 1e-14
    # on a real curve through the point the residual would reach 0 on every small sphere;
    # here it stays away from 0 and grows like the radius squared: an isolated real point
    near, far = _closest_on_sphere(0.01, rng), _closest_on_sphere(0.04, rng)
    assert near > 1e-7 and 10 < far / near < 22


def test_the_structured_route_lists_it_as_an_isolated_configuration(tmp_path):
    path = tmp_path / "twisted.toml"
    path.write_text(TEXT)
    found = find_modes(loopmodes.load(path))
    assert found.engine == "structured" and [m.dof for m in found.modes] == [1]
    [point] = found.isolated
    assert np.max(np.abs(np.array(point.theta) - ACNODE)) < 1e-7
    assert point.local_dof == 0 and point.dimension == 1 and not point.certified
    assert any("acnodes" in text for text in found.unproved)


def test_flint_discriminant_roots_are_sympys():
    """Over Q the discriminant and its real roots come from python-flint: the same roots
    as SymPy's discriminant and real roots (an independent implementation)."""
    import mpmath
    import sympy as sp

    from loopmodes.families.rrrrs.acnodes import _discriminant_roots

    u, t = sp.symbols("u T")
    expr = (u**2 - 3) * t**2 + sp.Rational(5, 2) * u * t + 2 * u**3 - u - 1
    ring = sp.ring("u,T", sp.QQ)[0]
    f = ring.from_dict(sp.Poly(expr, u, t).as_dict())
    with mpmath.workdps(50):
        roots = _discriminant_roots(f, expr, t, sp.QQ)
    expected = sorted(float(r) for r in sp.real_roots(sp.discriminant(expr, t), u))
    assert [float(r) for r in sorted(roots)] == pytest.approx(expected, abs=1e-12)
    assert len(expected) >= 2


@pytest.mark.parametrize("source", ["twisted", "rrrrs-generic-rational"])
def test_structured_circuits_agree_with_the_cores_tracing(source):
    """The RRRRS route counts a curve mode's real circuits from its branches of
    theta2(theta1); the general core's elimination route traces the same mode by
    continuation in all joints (another tracer): the counts agree (2 for both loops)."""
    from loopmodes.analysis.general import find_modes_general
    from loopmodes.model.mechfile import parse_mechanism

    mechanism = parse_mechanism(TEXT) if source == "twisted" else loopmodes.load(source)
    structured = find_modes(mechanism)
    core = find_modes_general(mechanism, engine="elimination")
    assert structured.engine == "structured" and core.engine == "elimination"
    assert [m.circuits for m in structured.modes] == [m.circuits for m in core.modes] == [2]
