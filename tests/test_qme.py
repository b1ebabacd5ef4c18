"""The paper's QME against a hand derivation and against the paper's statements."""

import numpy as np
import pytest

from loopmodes import load, qme_coefficients
from loopmodes.errors import InputError
from loopmodes.model.mechfile import parse_mechanism

from independent import chain_frames, random_rrrrs


def hand_qme(rows, center, theta1, theta2):
    """(a3 K1)^2 + (q3 K2)^2 - (a3 a4 q3)^2, derived by hand from l = S - O_2 in frame 2.

    The sub-chain beyond joint 2 reaches l when l = (0, 0, d3) + Rz(theta3) w with
    w = (a3 + a4 c4, p3 a4 s4 - q3 d4, q3 a4 s4 + p3 d4); eliminating theta3 leaves
    l3 = d3 + q3 a4 s4 + p3 d4 and |l|^2 = a3^2 + a4^2 + d4^2 + d3^2 + 2 a3 a4 c4
    + 2 d3 (q3 a4 s4 + p3 d4).
    """
    frame2 = chain_frames(rows, [theta1, theta2, 0.0, 0.0])[2]
    l_vec = frame2[:3, :3].T @ (np.asarray(center) - frame2[:3, 3])
    (_, _, _), (_, _, _d2), (alpha3, a3, d3), (_, a4, d4) = rows
    p3, q3 = np.cos(alpha3), np.sin(alpha3)
    k1 = l_vec[2] - d3 - p3 * d4  # = a4 q3 s4
    k2 = (l_vec @ l_vec - 2 * d3 * l_vec[2] + d3**2 - a3**2 - a4**2 - d4**2) / 2  # = a3 a4 c4
    return (a3 * k1) ** 2 + (q3 * k2) ** 2 - (a3 * a4 * q3) ** 2


def test_qme_equals_hand_derivation(rng):
    for _ in range(10):
        mech, rows, _ = random_rrrrs(rng)
        center = mech.dh.center
        for theta1 in rng.uniform(-np.pi, np.pi, size=4):
            phi = qme_coefficients(mech, theta1)
            for theta2 in rng.uniform(-3, 3, size=4):
                t = np.tan(theta2 / 2)
                quartic = np.polyval(phi[::-1], t) / (1 + t * t) ** 2
                expected = hand_qme(rows, center, theta1, theta2)
                assert quartic == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_batched_shape():
    mech = load("rrrrs-perpendicular")
    assert qme_coefficients(mech, np.zeros((3, 2))).shape == (3, 2, 5)
    assert qme_coefficients(mech, 0.3).shape == (5,)


def test_perpendicular_coefficients_by_hand():
    # Paper, Section 4.1: x~ = r (cos t1 - 1/sqrt 2), y~ = 0, z~ = -r sin t1. At theta1 = 0,
    # by Equations (6)-(10) with Table 1 (r = 1): A = -1/sqrt2, B = (x~^2 + 1/2 ... ) etc.
    # Evaluated independently here from the hand derivation above at four theta2 values.
    mech = load("rrrrs-perpendicular")
    rows = list(zip(mech.dh.alpha, mech.dh.a, mech.dh.d, strict=True))
    phi = qme_coefficients(mech, 0.0)
    t = np.array([-2.0, -0.5, 0.5, 3.0])
    values = [hand_qme(rows, mech.dh.center, 0.0, 2 * np.arctan(x)) for x in t]
    np.testing.assert_allclose(np.polyval(phi[::-1], t) / (1 + t * t) ** 2, values, atol=1e-14)


def test_perpendicular_folded_branch_is_a_double_root():
    # Paper: theta2 = -pi/2 (T = -1) on the folded branch. It is a root of the QME for
    # every theta1, and a double one (the QME touches zero there).
    mech = load("rrrrs-perpendicular")
    theta1 = np.linspace(-np.pi, np.pi, 37)
    phi = qme_coefficients(mech, theta1)
    value = phi @ np.array([1, -1, 1, -1, 1.0])
    slope = phi @ np.array([0, 1, -2, 3, -4.0])
    np.testing.assert_allclose(value, 0, atol=1e-13)
    np.testing.assert_allclose(slope, 0, atol=1e-13)


def test_parallel_properties_i_ii_iv():
    # docs/sources.md, reconstructed Table 2: (i) the QME is phi_2 T^2 = 0 for every theta1;
    # (ii) phi_2 vanishes only at theta1 = +-pi/4; (iv) phi_2 is symmetric about pi.
    mech = load("rrrrs-parallel")
    theta1 = np.linspace(-np.pi, np.pi, 721)
    phi = qme_coefficients(mech, theta1)
    np.testing.assert_allclose(phi[:, [0, 1, 3, 4]], 0, atol=1e-13)
    zero = np.abs(phi[:, 2]) < 1e-12 * np.abs(phi[:, 2]).max()  # grid step 0.5 deg
    np.testing.assert_allclose(theta1[zero], [-np.pi / 4, np.pi / 4], atol=1e-12)
    assert np.all(phi[~zero, 2] > 1e-6)
    mirrored = qme_coefficients(mech, 2 * np.pi - theta1)
    np.testing.assert_allclose(mirrored[:, 2], phi[:, 2], atol=1e-13)


def test_not_an_rrrrs():
    text = """
name = "three"
[[joints]]
alpha = 1
a = 1
d = 0
[[joints]]
alpha = 1
a = 1
d = 0
[[joints]]
alpha = 1
a = 1
d = 0
[closure]
type = "spherical"
center = [1, 0, 0]
"""
    mech = parse_mechanism(text, source="three.toml")
    with pytest.raises(InputError, match="three.toml: joints: .*exactly 4 revolute joints"):
        qme_coefficients(mech, 0.0)
