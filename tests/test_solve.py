"""solve() against an independent numerical solution, the paper and hand constructions."""

from pathlib import Path

import numpy as np
import pytest

import loopmodes
from loopmodes import load, solve
from loopmodes.model.mechfile import parse_mechanism

from independent import end_points, newton_multistart, random_rrrrs, rrrrs_toml


def circular_distance(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))).max(axis=-1)


def assert_same_sets(found, reference, tol=1e-6):
    for q in reference:
        assert len(found) and circular_distance(found, q).min() < tol, f"missed {q}"
    for q in found:
        assert len(reference) and circular_distance(reference, q).min() < tol, f"extra {q}"


@pytest.mark.parametrize("seed", range(6))
def test_random_architectures_agree_with_multistart_newton(seed):
    rng = np.random.default_rng(seed)
    mech, rows, pose = random_rrrrs(rng)
    center = mech.dh.center
    theta1 = np.concatenate([[pose[0]], rng.uniform(-np.pi, np.pi, size=3)])
    result = solve(mech, theta1)
    for n, t1 in enumerate(theta1):
        found = result.configurations(n)
        reference = newton_multistart(rows, center, t1, 200, rng)
        assert_same_sets(found, reference)
        if len(found):
            closure = np.linalg.norm(end_points(rows, found) - center, axis=1)
            assert closure.max() < 1e-9 * mech.length_scale
    # The pose the centre was built from is among the solutions at its theta1.
    assert circular_distance(result.configurations(0), pose).min() < 1e-8


def test_residuals_reported_are_forward_kinematics():
    mech, rows, _ = random_rrrrs(np.random.default_rng(7))
    result = solve(mech, np.linspace(-np.pi, np.pi, 50))
    configs = result.all_configurations()
    valid = ~np.isnan(result.residual)
    np.testing.assert_allclose(
        result.residual[valid],
        np.linalg.norm(end_points(rows, configs) - mech.dh.center, axis=1),
        atol=1e-14,
    )


def test_output_shapes_and_angle_range():
    mech = load("rrrrs-perpendicular")
    result = solve(mech, np.linspace(-4, 4, 101))
    assert result.theta.shape == (101, 4, 4)
    assert result.residual.shape == (101, 4)
    assert result.coefficients.shape == (101, 5)
    angles = result.all_configurations()
    assert np.all(angles > -np.pi) and np.all(angles <= np.pi)
    assert np.all(np.isnan(result.theta[np.arange(4)[None, :] >= result.count[:, None]]))


def test_perpendicular_folded_branch_everywhere():
    # Paper, Section 4.1: folded configuration theta2 = -pi/2 (Figure 5). It is a
    # double root of the QME and is listed once at every theta1 (not only on
    # [-3pi/4, pi/4) where the paper's plot shows it).
    mech = load("rrrrs-perpendicular")
    theta1 = np.radians(np.arange(-179, 180, 2.0))
    result = solve(mech, theta1)
    assert list(theta1[result.theta2_free]) == list(np.radians([-45.0, 45.0]))
    for n in np.flatnonzero(~result.theta2_free):
        theta2 = result.configurations(n)[:, 1]
        assert np.sum(np.abs(theta2 + np.pi / 2) < 1e-7) == 1


def test_perpendicular_second_branch_on_pi4_to_5pi4():
    # Paper: on theta1 in (pi/4, 5pi/4) the other QME roots are real; outside, only the
    # folded branch. Two more configurations inside, none outside.
    mech = load("rrrrs-perpendicular")
    inside = np.radians([50, 90, 150, 200, 220])
    outside = np.radians([-120, -90, -30, 0, 40])
    assert list(solve(mech, inside).count) == [3] * 5
    assert list(solve(mech, outside).count) == [1] * 5


def test_theta2_free_at_vanishing_points():
    mech = load("rrrrs-perpendicular")
    result = solve(mech, [np.pi / 4, -np.pi / 4, 0.3])
    assert list(result.theta2_free) == [True, True, False]
    assert list(result.count[:2]) == [0, 0]


def test_parallel_theta2_zero_or_pi_with_two_elbows():
    # docs/sources.md, reconstructed Table 2, property (i): theta2 in {0, pi}; alpha3 = 0
    # makes joints 3, 4 a planar 2R with two elbow solutions for each theta2.
    mech = load("rrrrs-parallel")
    theta1 = np.radians([-170, -100, 0, 100, 170])
    result = solve(mech, theta1)
    assert list(result.count) == [4] * 5
    theta2 = np.abs(result.theta[..., 1])
    assert np.all((theta2 < 1e-9) | (np.abs(theta2 - np.pi) < 1e-9))
    # the two elbows are mirror images: theta4 and -theta4
    t4 = result.theta[:, :2, 3]
    np.testing.assert_allclose(t4[:, 0], -t4[:, 1], atol=1e-9)


def test_theta2_equal_pi_is_found():
    # A mechanism built so that a closing pose has theta2 = pi exactly (T = infinity).
    rng = np.random.default_rng(3)
    mech, rows, pose = random_rrrrs(rng)
    pose = np.array([0.4, np.pi, -0.7, 1.1])
    from independent import chain_frames

    center = chain_frames(rows, pose)[-1][:3, 3]
    mech = parse_mechanism(rrrrs_toml(rows, [float(c) for c in center]))
    result = solve(mech, [0.4])
    assert circular_distance(result.configurations(0), pose).min() < 1e-9


@pytest.mark.parametrize(
    ("rows", "seed"),
    [
        # a3 = 0: the QME is the square of K2 = 0; two elbows of cos(theta4)
        ([(0.7, 0.9, 0.2), (-1.1, 0.6, 0.4), (1.3, 0.0, 0.5), (0.4, 0.8, -0.3)], 11),
        # alpha3 = 0: joints 3, 4 parallel, the QME is the square of K1 = 0
        ([(0.7, 0.9, 0.2), (-1.1, 0.6, 0.4), (0.0, 0.7, 0.5), (0.4, 0.8, -0.3)], 12),
    ],
)
def test_degenerate_cases_agree_with_multistart(rows, seed):
    from independent import chain_frames

    rng = np.random.default_rng(seed)
    pose = np.array([0.3, -1.2, 2.0, 0.9])
    center = chain_frames(rows, pose)[-1][:3, 3]
    mech = parse_mechanism(rrrrs_toml(rows, [float(c) for c in center]))
    for t1 in [0.3, 1.0, -2.0]:
        found = solve(mech, [t1]).configurations(0)
        assert_same_sets(found, newton_multistart(rows, center, t1, 200, rng))


def test_chunked_threads_equal_single():
    mech = load("rrrrs-perpendicular")
    theta1 = np.random.default_rng(0).uniform(-np.pi, np.pi, 40000)
    one = solve(mech, theta1, workers=1)
    two = solve(mech, theta1, workers=2)
    np.testing.assert_array_equal(one.count, two.count)
    np.testing.assert_array_equal(np.isnan(one.theta), np.isnan(two.theta))


def test_solve_chunks_bounded_and_equal():
    from loopmodes.families.rrrrs.solver import solve_chunks

    mech = load("rrrrs-perpendicular")
    theta1 = np.random.default_rng(5).uniform(-np.pi, np.pi, 50000)
    whole = solve(mech, theta1)
    parts = list(solve_chunks(mech, theta1, chunk=8192))
    assert max(len(p) for p in parts) == 8192
    np.testing.assert_array_equal(np.concatenate([p.count for p in parts]), whole.count)


def test_forked_processes_equal_single_thread(tmp_path):
    from loopmodes.families.rrrrs.solver import PROCESS_MIN, prepare

    # a near-degenerate architecture (alpha_3 -> 0: more than one candidate generator),
    # for which large batches take the process path
    text = Path(loopmodes.__file__).parent / "model" / "presets" / "rrrrs-perpendicular.toml"
    third = 'a = "r/sqrt(2)"\nd = "r/sqrt(2)"'
    lines = text.read_text().replace(f'alpha = "pi/2"\n{third}', f'alpha = "1/10000"\n{third}')
    assert '"1/10000"' in lines
    (tmp_path / "near.toml").write_text(lines)
    mech = load(tmp_path / "near.toml")
    assert len(prepare(mech).generators) > 1
    theta1 = np.random.default_rng(9).uniform(-np.pi, np.pi, PROCESS_MIN + 1000)
    one = solve(mech, theta1, workers=1)
    forked = solve(mech, theta1, workers=2)  # large enough for the process path
    np.testing.assert_array_equal(one.count, forked.count)
    np.testing.assert_array_equal(one.theta, forked.theta)
    np.testing.assert_array_equal(one.theta2_free, forked.theta2_free)
