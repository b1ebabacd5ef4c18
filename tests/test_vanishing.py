"""Exact vanishing configurations against the paper and hand constructions.

The perpendicular preset's QME coefficients are written out by hand here
(`hand_coefficients`, from the paper's Equations (6)-(10) with Table 1) and checked
against the independent derivation `test_qme.hand_qme`; the vanishing points and their
multiplicities are read off those closed forms.
"""

import numpy as np
import pytest
from test_qme import hand_qme

from loopmodes import find_vanishing, load

R2 = np.sqrt(2.0)
TABLE_1 = [(-np.pi / 2, 1 / R2, 0.0), (np.pi / 2, 0.0, -1 / R2), (np.pi / 2, 1 / R2, 1 / R2),
           (np.pi / 2, -1.0, 0.0)]  # fmt: skip


def hand_coefficients(theta1) -> np.ndarray:
    """phi_0 ... phi_4 of Table 1 (r = 1), shape (..., 5), derived by hand.

    In Equations (6)-(10) put a2 = 0, p2 = p3 = 0, q2 = q3 = 1, d2 = -1/sqrt2,
    a3 = d3 = 1/sqrt2, a4 = -1, d4 = 0, and (Section 4.1) x~ = cos t1 - 1/sqrt2, y~ = 0,
    z~ = -sin t1: E0 = -L0 = x~/sqrt2, E1 = L1 = 0, A~ = -1/2, alpha^2 = 1/2 and
    B~ = B = (x~^2 + z~^2 - 1/2)/2 + z~/sqrt2 = 1/2 - sin(t1 + pi/4). So zeta = B^2 - 1/4,
    beta0 = x~^2, beta1 = beta2 = beta4 = 0, beta3 = -sqrt2 x~ (B + 1/2), and
    phi0 = phi4 = B^2 - 1/4, phi1 = phi3 = -2 sqrt2 x~ (B + 1/2),
    phi2 = 2 (B^2 - 1/4) + 4 x~^2.
    """
    t = np.asarray(theta1, dtype=float)[..., None]
    x, b = np.cos(t) - 1 / R2, 0.5 - np.sin(t + np.pi / 4)
    outer, odd = b * b - 0.25, -2 * R2 * x * (b + 0.5)
    return np.concatenate([outer, odd, 2 * outer + 4 * x * x, odd, outer], axis=-1)


def test_hand_coefficients_are_the_qme(rng):
    """The closed forms give the QME of the independent derivation (test_qme.hand_qme)."""
    for theta1, theta2 in rng.uniform(-np.pi, np.pi, size=(20, 2)):
        t = np.tan(theta2 / 2)
        quartic = np.polyval(hand_coefficients(theta1)[::-1], t) / (1 + t * t) ** 2
        assert quartic == pytest.approx(hand_qme(TABLE_1, [1, 0, 0], theta1, theta2), abs=1e-13)


@pytest.mark.parametrize("name", ["rrrrs-perpendicular", "rrrrs-parallel"])
def test_vanishing_at_plus_minus_pi_over_4(name):
    # Paper, Sections 4.1 and 4.2: all coefficients vanish at theta1 = +-pi/4.
    result = find_vanishing(load(name))
    assert result.method == "exact"
    assert not result.everywhere
    assert [p.exact for p in result.points] == ["-pi/4", "pi/4"]
    np.testing.assert_allclose(result.theta1, [-np.pi / 4, np.pi / 4], atol=1e-15)


def test_vanishing_is_scale_invariant():
    result = find_vanishing(load("rrrrs-perpendicular", r="7/3"))
    assert [p.exact for p in result.points] == ["-pi/4", "pi/4"]


def test_vanishing_points_really_vanish_and_others_do_not():
    """All hand coefficients vanish iff x~ = 0 (theta1 = +-pi/4) and B = +-1/2, which holds
    at both (B = -1/2 at pi/4, 1/2 at -pi/4): the points found are those, and the hand
    coefficients are away from zero elsewhere on a grid."""
    mech = load("rrrrs-perpendicular")
    result = find_vanishing(mech)
    assert np.abs(hand_coefficients(result.theta1)).max() < 1e-15
    grid = np.linspace(-np.pi, np.pi, 3601)
    away = np.min(np.abs(grid[:, None] - result.theta1), axis=1) > 1e-2
    assert np.abs(hand_coefficients(grid[away])).max(axis=1).min() > 1e-6


def test_multiplicity_matches_the_hand_order():
    """Near pi/4, B + 1/2 = 1 - cos(theta1 - pi/4) vanishes to second order and x~ to
    first: phi0 = (B - 1/2)(B + 1/2) and phi2 to order 2, phi1 to order 3, so the
    coefficients vanish quadratically. Near -pi/4, B - 1/2 = -sin(theta1 + pi/4) vanishes
    to first order: phi0 linearly. Checked on the closed forms numerically as well."""
    mech = load("rrrrs-perpendicular")
    points = {p.exact: p.multiplicity for p in find_vanishing(mech).points}
    assert points == {"-pi/4": 1, "pi/4": 2}
    for exact, centre in (("-pi/4", -np.pi / 4), ("pi/4", np.pi / 4)):
        small = np.abs(hand_coefficients(centre + 1e-3)).max()
        smaller = np.abs(hand_coefficients(centre + 1e-4)).max()
        assert round(np.log10(small / smaller)) == points[exact]


def test_numeric_route_agrees_with_exact_route():
    # The numeric route on the exact preset finds the exact route's points.
    from loopmodes.families.rrrrs.vanishing import _numeric

    mech = load("rrrrs-perpendicular")
    numeric = _numeric(mech)
    assert numeric.method == "numeric"
    np.testing.assert_allclose(numeric.theta1, [-np.pi / 4, np.pi / 4], atol=1e-7)


def test_transcendental_values_use_numeric_route(tmp_path):
    # alpha_1 given as a decimal: an exact rational, so cos(alpha_1) is transcendental.
    path = tmp_path / "m.toml"
    path.write_text(preset_with_alpha1("-1.5707963267948966"))
    result = find_vanishing(load(path))
    assert result.method == "numeric"
    np.testing.assert_allclose(result.theta1, [-np.pi / 4, np.pi / 4], atol=1e-6)


def preset_with_alpha1(alpha: str) -> str:
    from loopmodes.model.mechfile import preset_text

    return preset_text("rrrrs-perpendicular").replace('alpha = "-pi/2"', f"alpha = {alpha}", 1)
