"""Pictures of the solid model: written files, what is on them, and where the joints are."""

import xml.etree.ElementTree as ET

import matplotlib
import numpy as np
import pytest
from matplotlib.colors import rgb_to_hsv
from matplotlib.image import imread

from loopmodes.geometry.solid import solid_model
from loopmodes.model.mechfile import load
from loopmodes.views.picture import make_figure, save_picture

from independent import chain_frames

GENERAL = np.radians([60.0, 50.11445777, -129.88554223, 60.0])


@pytest.fixture(scope="module")
def general(tmp_path_factory):
    mech = load("rrrrs-perpendicular")
    before = dict(matplotlib.rcParams)
    backend = matplotlib.get_backend()
    path = tmp_path_factory.mktemp("pictures") / "general.png"
    picture = save_picture(mech, GENERAL, path, formats=("png", "svg"))
    assert dict(matplotlib.rcParams) == before  # global style untouched
    assert matplotlib.get_backend() == backend
    return mech, picture


def test_files_written(general):
    _, picture = general
    png, svg = picture.paths["png"], picture.paths["svg"]
    assert png.suffix == ".png" and svg.suffix == ".svg"
    pixels = imread(png)
    assert pixels.shape == picture.image.shape
    assert picture.size == (900, 900)  # 6 in x 150 dpi
    np.testing.assert_allclose(pixels, picture.image / 255.0, atol=1 / 255)
    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg")
    assert sum(1 for e in root.iter() if e.tag.endswith("path")) > 1000


def test_image_has_content_and_link_colours(general):
    _, picture = general
    rgb = picture.image[..., :3] / 255.0
    assert rgb.std() > 0.1
    background = np.all(picture.image[..., :3] == 255, axis=-1)
    assert 0.08 < 1 - background.mean() < 0.8
    hsv = rgb_to_hsv(rgb)
    links = {name: c for name, c in picture.colors.items() if name.startswith("link")}
    assert len(links) == 4
    for name, color in links.items():
        # Shading scales the colour: hue and saturation stay those of the link.
        h, s, _ = rgb_to_hsv(np.array(color[:3]))
        dh = np.abs((hsv[..., 0] - h + 0.5) % 1.0 - 0.5)
        match = (dh < 0.02) & (np.abs(hsv[..., 1] - s) < 0.08) & (hsv[..., 2] > 0.15)
        assert match.sum() > 300, f"{name} is hardly visible ({match.sum()} pixels)"


def test_joint_pixels_match_forward_kinematics(general):
    mech, picture = general
    dh = mech.dh
    frames = chain_frames(list(zip(dh.alpha, dh.a, dh.d, strict=True)), GENERAL)
    origins = np.array([f[:3, 3] for f in frames])
    expected = picture.camera.project(origins)
    np.testing.assert_allclose(picture.joint_pixels, expected, atol=1e-9)
    np.testing.assert_allclose(picture.center_pixel, expected[-1], atol=1e-6)  # O_4 = S
    width, height = picture.size
    drawn = ~np.all(picture.image[..., :3] >= 250, axis=-1)
    for col, row in expected:
        assert 0 <= col < width and 0 <= row < height
        i, j = int(row), int(col)
        assert drawn[i - 2 : i + 3, j - 2 : j + 3].any()  # a joint or the ball is drawn there


@pytest.mark.parametrize("projection", ["ortho", "persp"])
def test_camera_matches_the_drawn_pixels(tmp_path, projection):
    # Without title, legend and labels, the drawn pixels span the projected solid model.
    mech = load("rrrrs-perpendicular")
    picture = save_picture(
        mech,
        GENERAL,
        tmp_path / "bare.png",
        title=False,
        legend=False,
        labels=False,
        projection=projection,
        elev=35.0,
        azim=-120.0,
    )
    drawn = np.argwhere(np.any(picture.image[..., :3] < 245, axis=-1))  # (row, col)
    vertices = np.vstack([m.vertices for m in solid_model(mech, GENERAL)])
    projected = picture.camera.project(vertices)  # (col, row)
    np.testing.assert_allclose(drawn.min(axis=0), projected.min(axis=0)[::-1], atol=2.0)
    np.testing.assert_allclose(drawn.max(axis=0) + 1, projected.max(axis=0)[::-1], atol=2.0)


def test_orthographic_camera_has_equal_aspect():
    mech = load("rrrrs-perpendicular")
    for elev, azim in [(22.0, -58.0), (90.0, -90.0), (-10.0, 140.0)]:
        _, camera, _ = make_figure(mech, GENERAL, elev=elev, azim=azim, labels=False)
        p0 = camera.project(np.zeros(3))
        # Projection of the base axes: rows of a scaled orthonormal 2x3 matrix.
        basis = (camera.project(np.eye(3)) - p0).T
        gram = basis @ basis.T
        np.testing.assert_allclose(gram, gram[0, 0] * np.eye(2), atol=1e-9 * gram[0, 0])
        if elev == 90.0:  # top view: x to the right, y up the image, z straight at us
            np.testing.assert_allclose(basis[:, 2], 0.0, atol=1e-9)
            assert basis[0, 0] > 0 and basis[1, 1] < 0


def test_title_frames_and_views(tmp_path):
    mech = load("rrrrs-perpendicular")
    fig, _, parts = make_figure(mech, GENERAL, frames=True)
    text = " ".join(t.get_text() for t in fig.texts)
    assert "θ1 = 60.0°" in text and "θ3 = -129.9°" in text
    assert "perpendicular" in text
    assert sum(p.kind == "frame" for p in parts) == 15
    picture = save_picture(
        mech, GENERAL, tmp_path / "side", elev=0.0, azim=-90.0, title=False, legend=False
    )
    assert picture.paths == {"png": tmp_path / "side.png"}
    assert picture.image[..., :3].std() > 0.05


def test_rejects_unknown_format(tmp_path):
    with pytest.raises(ValueError, match="unknown picture format 'pdfx'"):
        save_picture(load("rrrrs-perpendicular"), GENERAL, tmp_path / "x.pdfx")
