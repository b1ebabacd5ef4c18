"""Paths along every mode and through every transition, the fast renderer and the
GIF/MP4 animations: content checks against hand-written kinematics and known modes."""

import itertools
import shutil
import subprocess

import numpy as np
import pytest
from linkages import (
    anti_parallelogram_theta,
    parallelogram,
    parallelogram_theta,
    slider_end,
    slider_loop,
)
from PIL import Image

from loopmodes.analysis.analyze import analyze, from_modes
from loopmodes.kinematics.forward import loop_residual
from loopmodes.model.mechfile import load
from loopmodes.views.animation import (
    AnimationJob,
    AnimationStyle,
    find_ffmpeg,
    play_order,
    write_animation,
    write_animations,
)
from loopmodes.views.raster import OrthoCamera, RasterScene, render

from independent import chain_frames, random_rrrrs

DEG = np.pi / 180
SMALL = AnimationStyle(width=400, height=220, fps=12.5)


def wrap(a):
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)


@pytest.fixture(scope="module")
def perpendicular():
    return analyze(load("rrrrs-perpendicular"))


@pytest.fixture(scope="module")
def parallel():
    return analyze(load("rrrrs-parallel"))


@pytest.fixture(scope="module")
def four_bar():
    mech, modes = parallelogram()
    return from_modes(mech, modes)


def independent_residual(mech, theta):
    dh = mech.dh
    rows = list(zip(dh.alpha, dh.a, dh.d, strict=True))
    return np.array([np.linalg.norm(chain_frames(rows, t)[-1][:3, 3] - dh.center) for t in theta])


# ----- paths along the modes -------------------------------------------------------------
def test_every_mode_of_the_presets_has_a_closing_path(perpendicular, parallel):
    for analysis in (perpendicular, parallel):
        mech = analysis.mechanism
        ids = {p.modes[0] for p in analysis.paths.modes}
        assert ids == {m.id for m in analysis.modes.modes}
        for path in analysis.paths.modes:
            assert independent_residual(mech, path.theta).max() < 1e-9 * mech.length_scale
            assert np.abs(np.diff(path.theta, axis=0)).max() < 0.12  # no jump


def test_theta1_locked_modes_turn_their_free_joint(perpendicular):
    """Paper, Table 1 architecture: theta1 = -pi/4 with theta2 turning (theta3 = pi/2,
    theta4 = 3pi/4), and theta1 = 3pi/4, theta2 = -pi/2 with theta3 turning."""
    locked_values = {
        (1,): {0: -np.pi / 4, 2: np.pi / 2, 3: 3 * np.pi / 4},
        (2,): {0: 3 * np.pi / 4, 1: -np.pi / 2, 3: -np.pi / 4},
    }
    for free, locked in locked_values.items():
        (mode,) = [
            m
            for m in perpendicular.modes.modes
            if all(
                abs(wrap(m.locked.get(f"theta{k + 1}", 9) - v)) < 1e-9 for k, v in locked.items()
            )
        ]
        path = perpendicular.paths.mode(mode.id)
        assert path.drive == free and path.closed
        for k, v in locked.items():
            np.testing.assert_allclose(wrap(path.theta[:, k] - v), 0.0, atol=1e-12)
        assert np.ptp(path.theta[:, free[0]]) == pytest.approx(2 * np.pi, abs=1e-9)


def test_two_dof_mode_has_a_grid_over_two_joints(perpendicular):
    """theta1 = theta4 = pi/4 puts O_2 at S: every (theta2, theta3) closes the loop."""
    (mode,) = [m for m in perpendicular.modes.modes if m.dof == 2]
    grid = perpendicular.paths.grid(mode.id)
    assert grid.drive == (1, 2)
    assert grid.closes.all()
    for values in grid.values:
        assert np.ptp(values) == pytest.approx(2 * np.pi)
    theta = grid.theta.reshape(-1, 4)
    np.testing.assert_allclose(theta[:, [0, 3]], np.pi / 4, atol=1e-12)
    u, v = np.meshgrid(*grid.values, indexing="ij")
    np.testing.assert_allclose(theta[:, 1], u.ravel(), atol=1e-12)
    np.testing.assert_allclose(theta[:, 2], v.ravel(), atol=1e-12)
    mech = perpendicular.mechanism
    assert independent_residual(mech, theta).max() < 1e-9
    path = perpendicular.paths.mode(mode.id)  # the tour: each driving joint in turn
    assert [s.label.split(": ")[1] for s in path.segments] == [
        "θ2 turning, θ3 fixed",
        "θ3 turning, θ2 fixed",
    ]
    assert path.closed


def test_every_transition_is_passed_from_one_mode_into_another(perpendicular, parallel):
    for analysis in (perpendicular, parallel):
        mech = analysis.mechanism
        names = mech.variable_names
        assert {p.transitions[0] for p in analysis.paths.transitions} == {
            t.id for t in analysis.modes.transitions
        }
        for t in analysis.modes.transitions:
            path = analysis.paths.transition(t.id)
            assert independent_residual(mech, path.theta).max() < 1e-9 * mech.length_scale
            gap = np.abs(wrap(path.theta - np.array(t.theta))).max(axis=1)
            assert gap.min() < 1e-9  # it passes through the transition configuration
            a, b = (analysis.modes.mode(i) for i in path.modes)
            assert set(path.modes) <= set(t.modes) and a.id != b.id
            for mode, row in ((a, path.theta[0]), (b, path.theta[-1])):
                for name, value in mode.locked.items():
                    assert abs(wrap(row[names.index(name)] - value)) < 1e-9
            assert gap[0] > 0.3 and gap[-1] > 0.3  # it starts and ends away from it
            assert np.abs(np.diff(path.theta, axis=0)).max() < 0.15


def test_transition_5_passes_from_the_theta3_mode_into_the_folded_mode(perpendicular):
    """(135, -90, 90, -45) deg: theta3 turning at theta1 = 3pi/4 meets theta2 = -pi/2."""
    path = perpendicular.paths.transition(5)
    start, end = path.theta[0], path.theta[-1]
    np.testing.assert_allclose(wrap(start[[0, 1, 3]]), np.radians([135, -90, -45]), atol=1e-9)
    assert abs(wrap(start[2] - np.pi / 2)) > 0.3
    np.testing.assert_allclose(wrap(end[[1, 2]]), [-np.pi / 2, np.pi / 2], atol=1e-9)
    assert abs(wrap(end[0] - 3 * np.pi / 4)) > 0.3


def test_branches_are_labelled_with_their_modes(perpendicular):
    """A branch with theta2 = -90 deg throughout is the folded mode (theta2 = -pi/2
    locked); a branch with theta4 = theta1, theta3 = theta2 + pi is the smooth mode."""
    modes = perpendicular.modes
    branches = perpendicular.method.branches.branches
    for branch, on in zip(branches, perpendicular.paths.branch_modes, strict=True):
        theta = branch.theta[1:-1]  # the ends: limits where theta3 may be free
        if np.abs(wrap(theta[:, 1] + np.pi / 2)).max() < 1e-6:
            expected = [m.id for m in modes.modes if m.kind == "curve" and "theta2" in m.locked]
        else:
            assert np.abs(wrap(theta[:, 3] - theta[:, 0])).max() < 1e-5
            assert np.abs(wrap(theta[:, 2] - theta[:, 1] - np.pi)).max() < 1e-5
            expected = [m.id for m in modes.modes if m.kind == "curve" and not m.locked]
        assert list(on) == expected


def test_parallelogram_modes_follow_the_hand_derivation(four_bar):
    mech = four_bar.mechanism
    one, two = four_bar.paths.mode(1), four_bar.paths.mode(2)
    assert one.closed and two.closed
    for path, formula in ((one, parallelogram_theta), (two, anti_parallelogram_theta)):
        assert np.ptp(path.theta[:, 0]) == pytest.approx(2 * np.pi, abs=1e-6)
        expected = np.array([formula(t) for t in path.theta[:, 0]])
        near_flat = np.abs(np.sin(path.theta[:, 0])) < 1e-3  # the two modes meet there
        np.testing.assert_allclose(wrap(path.theta - expected)[~near_flat], 0.0, atol=1e-7)
        assert loop_residual(mech, path.theta).max() < 1e-9 * mech.length_scale
    for t in four_bar.modes.transitions:
        path = four_bar.paths.transition(t.id)
        first, last = path.theta[0], path.theta[-1]
        np.testing.assert_allclose(wrap(first - parallelogram_theta(first[0])), 0.0, atol=1e-7)
        np.testing.assert_allclose(wrap(last - anti_parallelogram_theta(last[0])), 0.0, atol=1e-7)
        assert np.abs(wrap(last - parallelogram_theta(last[0]))).max() > 0.2


def test_prismatic_loop_is_traced_by_its_joints():
    mech, modes = slider_loop()
    analysis = from_modes(mech, modes)
    (path,) = analysis.paths.modes
    center = mech.dh.center
    gaps = [np.linalg.norm(slider_end(q) - center) for q in path.theta]
    assert max(gaps) < 1e-9 * mech.length_scale
    assert np.ptp(path.theta[:, 2]) > 0.3  # d3 slides
    frames = path.resampled(30, mechanism=mech)
    assert max(np.linalg.norm(slider_end(q) - center) for q in frames.theta) < 1e-9 * 4


def test_resampled_paths_close_and_keep_their_segments(perpendicular):
    mech = perpendicular.mechanism
    for path in perpendicular.paths.transitions:
        out = path.resampled(48, mechanism=mech)
        assert len(out) == 48
        assert [s.kind for s in out.segments] == [s.kind for s in path.segments]
        assert out.segments[0].start == 0 and out.segments[-1].stop == 48
        assert independent_residual(mech, out.theta).max() < 1e-9


def test_paths_of_a_random_architecture_close_the_loop(rng):
    mech, _, _ = random_rrrrs(rng)
    analysis = analyze(mech, grid=360)
    paths = analysis.paths.all()
    assert paths
    for path in paths:
        assert independent_residual(mech, path.theta).max() < 1e-9 * mech.length_scale


# ----- renderer ----------------------------------------------------------------------------
def test_renderer_draws_the_joints_where_forward_kinematics_puts_them(perpendicular):
    mech = perpendicular.mechanism
    theta = np.radians([60.0, 50.11445777, -129.88554223, 60.0])
    scene = RasterScene.build(mech)
    camera = OrthoCamera.fit(scene.vertices(theta), 300, 300)
    image = render(scene, theta, camera)
    assert image.shape == (300, 300, 3)
    drawn = ~np.all(image >= 250, axis=-1)
    assert 0.05 < drawn.mean() < 0.7
    dh = mech.dh
    origins = np.array(
        [f[:3, 3] for f in chain_frames(list(zip(dh.alpha, dh.a, dh.d, strict=True)), theta)]
    )
    pixels, _ = camera.project(origins)
    for col, row in pixels:
        i, j = int(row), int(col)
        assert drawn[i - 1 : i + 2, j - 1 : j + 2].any()
    # the ball at S is grey: neither the white background nor a link colour
    col, row = camera.project(dh.center)[0].astype(int)
    r, g, b = image[row, col].astype(int)
    assert max(r, g, b) - min(r, g, b) < 30 and max(r, g, b) < 230


# ----- animations ---------------------------------------------------------------------------
def test_play_order_loops_closed_paths_and_ping_pongs_open_ones():
    sequence, durations = play_order(5, True, 80)
    assert sequence.tolist() == [0, 1, 2, 3, 4] and durations == [80] * 5
    sequence, durations = play_order(5, False, 80)
    assert sequence.tolist() == [0, 1, 2, 3, 4, 3, 2, 1]
    assert durations[0] > 80 and durations[4] > 80 and set(durations[1:4] + durations[5:]) == {80}


@pytest.fixture(scope="module")
def animation(perpendicular, tmp_path_factory):
    path = perpendicular.paths.transition(3)  # from the 2-DOF mode into the folded mode
    out = tmp_path_factory.mktemp("animation") / "transition.gif"
    return write_animation(perpendicular, path, out, frames=60, style=SMALL)


def test_gif_frames_and_durations(animation):
    result = animation
    assert result.frames == 60 and result.frame_ms == 80
    with Image.open(result.paths["gif"]) as gif:
        assert gif.n_frames == len(result.sequence) == 2 * 60 - 2  # ping-pong
        assert gif.info.get("loop") == 0
        durations, frames = [], []
        for k in range(gif.n_frames):
            gif.seek(k)
            durations.append(gif.info["duration"])
            frames.append(np.asarray(gif.convert("RGB"), dtype=np.int16))
    assert durations == result.durations
    side = SMALL.height
    model = [f[:, :side] for f in frames]
    for f in model:  # not blank: the solid model covers part of the square
        covered = ~np.all(f >= 250, axis=-1)
        assert 0.03 < covered.mean() < 0.8
    assert all(np.abs(a - b).max() > 0 for a, b in itertools.pairwise(frames[:60]))
    # no jump at the loop: the last frame played is the neighbour of the first
    assert np.abs(model[-1] - model[0]).mean() < np.abs(model[59] - model[0]).mean()


def test_every_frame_closes_the_loop(animation, perpendicular):
    mech = perpendicular.mechanism
    assert animation.theta.shape == (60, 4)
    assert animation.residual.max() < 1e-9
    assert independent_residual(mech, animation.theta).max() < 1e-9
    np.testing.assert_allclose(loop_residual(mech, animation.theta), animation.residual, atol=1e-15)


def test_mp4_when_ffmpeg_exists(animation):
    if find_ffmpeg() is None:
        assert "mp4" in animation.skipped
        pytest.skip("no ffmpeg: the MP4 was skipped, as it should be")
    data = animation.paths["mp4"].read_bytes()
    assert data[4:8] == b"ftyp" and b"moov" in data
    probe = shutil.which("ffprobe")
    if probe:
        out = subprocess.run(
            [
                probe,
                "-v",
                "error",
                "-count_frames",
                "-select_streams",
                "v:0",
                "-show_entries",
                "stream=nb_read_frames,r_frame_rate",
                "-of",
                "csv=p=0",
                str(animation.paths["mp4"]),
            ],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        rate, count = out.split(",")
        pauses = sum(d // 80 - 1 for d in animation.durations)
        assert (rate, int(count)) == ("25/2", len(animation.sequence) + pauses)


def test_animations_shared_among_processes(four_bar, tmp_path):
    paths = [*four_bar.paths.modes, *four_bar.paths.transitions]
    jobs = [AnimationJob(p, tmp_path / f"{p.name}.gif", 12) for p in paths]
    results = write_animations(four_bar, jobs, formats=("gif",), style=SMALL, workers=2)
    assert [r.title for r in results] == [p.title for p in paths]
    mech = four_bar.mechanism
    for job, result in zip(jobs, results, strict=True):
        assert result.paths["gif"] == job.out and job.out.stat().st_size > 0
        assert loop_residual(mech, result.theta).max() < 1e-9 * mech.length_scale
        with Image.open(job.out) as gif:
            assert gif.n_frames == len(result.sequence)


def test_bad_format_is_refused(perpendicular, tmp_path):
    path = perpendicular.paths.mode(1)
    with pytest.raises(ValueError, match="unknown animation format"):
        write_animation(perpendicular, path, tmp_path / "x.gif", formats=("avi",))
