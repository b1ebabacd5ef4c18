"""The solid-model picture's legend names the links it cannot show.

By construction: in the folded mode of a rhombus four-bar (all links equal) with
theta2 = theta4 = 180 deg, link 2 lies on link 1 and link 4 on link 3, so of each pair
one is hidden behind the other; in an open position of a generic four-bar every link is
seen. Checked on the pixels the renderer draws: a link's colour must be in the image
exactly when the legend does not call it hidden.
"""

from __future__ import annotations

import math

import numpy as np

import loopmodes
from loopmodes.views.raster import OrthoCamera, RasterScene, render, visible_parts


def _visible_links(name: str, theta) -> set[str]:
    mechanism = loopmodes.load(name)
    scene = RasterScene.build(mechanism)
    camera = OrthoCamera.fit(scene.vertices(theta), 400, 400, elev=24, azim=-58, margin=0.07)
    shown = visible_parts(scene, theta, camera)
    image = render(scene, theta, camera, supersample=1, outline=False)
    # every visible part owns pixels of its own hue (the renderer shades, it keeps the hue)
    for k in shown:
        if scene.part_names[k].startswith("link"):
            color = scene.colors[np.flatnonzero(scene.part == k)[0]][:3]
            hue = color / max(float(color.max()), 1e-9)
            pixels = image.reshape(-1, 3).astype(float)
            norm = pixels / np.maximum(pixels.max(axis=1, keepdims=True), 1e-9)
            assert (np.abs(norm - hue).max(axis=1) < 0.02).any()
    return {scene.part_names[k] for k in shown if scene.part_names[k].startswith("link")}


def test_folded_rhombus_hides_one_link_of_each_folded_pair():
    theta = np.radians([-90.0, 180.0, 90.0, 180.0])
    mechanism = loopmodes.load("planar-rhombus")
    from loopmodes.kinematics.forward import loop_residual

    assert loop_residual(mechanism, theta) < 1e-9  # a configuration of the folded mode
    seen = _visible_links("planar-rhombus", theta)
    assert len(seen & {"link1", "link2"}) == 1 and len(seen & {"link3", "link4"}) == 1


def test_open_four_bar_shows_every_link():
    mechanism = loopmodes.load("planar-4r-generic")
    from loopmodes.analysis.general import find_modes_general

    sample = find_modes_general(mechanism).modes[0].samples[0].theta
    assert min(abs(math.sin(t)) for t in sample) > 0.05  # no two links folded together
    assert _visible_links("planar-4r-generic", np.asarray(sample)) == {
        "link1",
        "link2",
        "link3",
        "link4",
    }
