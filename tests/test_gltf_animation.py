"""Animated glTF: the solid model moving along a mode, checked against independent
forward kinematics and by the Khronos glTF validator.

- Each part's node carries its body's pose frame by frame: the keyframe translations and
  rotations must be the D-H frames computed here by explicit 4x4 products
  (`independent.chain_frames`), at every frame of a Grashof four-bar's traced mode.
- The Khronos glTF validator (npm package gltf-validator, installed by .ci/run) must find
  no error and no warning in the .glb that `loopmodes export --mode` writes.
"""

from __future__ import annotations

import json
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from browser import ARGS, CHROMIUM
from scipy.spatial.transform import Rotation

from loopmodes.export import gltf_animation_document
from loopmodes.kinematics.forward import loop_residual
from loopmodes.model.mechfile import load

from independent import chain_frames

VALIDATOR = (
    Path(__file__).resolve().parent.parent / ".ci" / "npm" / "node_modules" / "gltf-validator"
)


def rows_of(mech):
    dh = mech.dh
    return list(zip(dh.alpha, dh.a, dh.d, strict=True))


def read_accessor(document, buffer, index):
    accessor = document["accessors"][index]
    view = document["bufferViews"][accessor["bufferView"]]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[accessor["type"]]
    data = buffer[view["byteOffset"] : view["byteOffset"] + view["byteLength"]]
    return np.frombuffer(data, dtype="<f4").reshape(accessor["count"], width)


def test_keyframes_are_the_bodies_poses():
    mech = load("planar-4r-generic")
    from loopmodes.analysis.general import find_modes_general

    (mode,) = find_modes_general(mech).modes
    points = mode.branches[0].points
    thetas = points[:: max(1, len(points) // 30)]
    assert len(thetas) >= 10
    assert loop_residual(mech, thetas).max() < 1e-9 * mech.length_scale
    document, buffer = gltf_animation_document(mech, thetas, seconds=2.0, name="mode-1")
    (animation,) = document["animations"]
    nodes = document["nodes"]
    for channel in animation["channels"]:
        node = nodes[channel["target"]["node"]]
        body = int(node["name"][4:]) if node["name"].startswith("link") else None
        if body is None:
            continue
        sampler = animation["samplers"][channel["sampler"]]
        times = read_accessor(document, buffer, sampler["input"])[:, 0]
        values = read_accessor(document, buffer, sampler["output"])
        assert times[0] == 0 and times[-1] == pytest.approx(2.0)
        for f, theta in enumerate(thetas):
            frame = chain_frames(rows_of(mech), theta)[body]
            if channel["target"]["path"] == "translation":
                assert values[f] == pytest.approx(frame[:3, 3], abs=1e-5)
            else:
                rotation = Rotation.from_quat(values[f]).as_matrix()
                assert rotation == pytest.approx(frame[:3, :3], abs=1e-5)


MISSING = "node or the gltf-validator npm package missing (.ci/run installs them)"


@pytest.mark.skipif(shutil.which("node") is None or not VALIDATOR.exists(), reason=MISSING)
def test_exported_animation_passes_the_khronos_validator(tmp_path):
    out = tmp_path / "mode.glb"
    run = subprocess.run(
        [sys.executable, "-m", "loopmodes", "export", "planar-4r-generic", str(out), "--mode", "1"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "animated" in run.stdout
    magic, version, total = struct.unpack("<III", out.read_bytes()[:12])
    assert (magic, version, total) == (0x46546C67, 2, out.stat().st_size)
    script = (
        "const v = require(process.argv[1]); const fs = require('fs');"
        "v.validateBytes(new Uint8Array(fs.readFileSync(process.argv[2])))"
        ".then(r => console.log(JSON.stringify(r)));"
    )
    checked = subprocess.run(["node", "-e", script, str(VALIDATOR), str(out)],
                             capture_output=True, text=True, timeout=120)  # fmt: skip
    report = json.loads(checked.stdout)
    assert report["issues"]["numErrors"] == 0, report["issues"]["messages"]
    assert report["issues"]["numWarnings"] == 0, report["issues"]["messages"]
    assert report["info"]["animationCount"] == 1


THREE = VALIDATOR.parent / "three"
PAGE = """<!doctype html><html><head><script type="importmap">
{"imports": {"three": "/three/build/three.module.js"}}</script></head><body>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from '/three/examples/jsm/loaders/GLTFLoader.js';
new GLTFLoader().load('/model.glb', (gltf) => {
  const clip = gltf.animations[0];
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce);  // at the end, the last keyframe (not the first again)
  action.clampWhenFinished = true;
  action.play();
  const positions = [];
  for (const t of TIMES) {
    mixer.setTime(t);
    gltf.scene.updateMatrixWorld(true);
    const p = new THREE.Vector3();
    gltf.scene.getObjectByName('link2').getWorldPosition(p);
    positions.push([p.x, p.y, p.z]);
  }
  window.RESULT = {tracks: clip.tracks.length, duration: clip.duration, positions};
}, undefined, (e) => { window.RESULT = {error: String(e)}; });
</script></body></html>"""


NO_BROWSER = "Chromium or the three npm package missing (.ci/run installs them)"


@pytest.mark.skipif(not CHROMIUM.exists() or not THREE.exists(), reason=NO_BROWSER)
def test_animation_plays_in_three_js(tmp_path):
    """three.js (GLTFLoader, AnimationMixer) in Chromium, served on loopback: link 2's
    world position at keyframe times is the keyframe's translation turned Z up -> Y up."""
    import functools
    import http.server
    import threading

    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    mech = load("planar-4r-generic")
    from loopmodes.analysis.general import find_modes_general
    from loopmodes.export import glb_bytes

    (mode,) = find_modes_general(mech).modes
    thetas = mode.branches[0].points[::10]
    document, buffer = gltf_animation_document(mech, thetas, seconds=3.0)
    (tmp_path / "model.glb").write_bytes(glb_bytes(document, buffer))
    (tmp_path / "three").symlink_to(THREE)
    link2 = next(k for k, n in enumerate(document["nodes"]) if n["name"] == "link2")
    animation = document["animations"][0]
    channel = next(c for c in animation["channels"]
                   if c["target"] == {"node": link2, "path": "translation"})  # fmt: skip
    sampler = animation["samplers"][channel["sampler"]]
    times = read_accessor(document, buffer, sampler["input"])[:, 0]
    keys = read_accessor(document, buffer, sampler["output"])
    picked = [0, len(times) // 3, len(times) - 1]
    page_text = PAGE.replace("TIMES", json.dumps([float(times[k]) for k in picked]))
    (tmp_path / "index.html").write_text(page_text, encoding="utf-8")
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(tmp_path))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        with sync_api.sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
            page = browser.new_page()
            page.goto(f"http://127.0.0.1:{server.server_address[1]}/index.html")
            page.wait_for_function("window.RESULT !== undefined", timeout=60000)
            result = page.evaluate("window.RESULT")
            browser.close()
    finally:
        server.shutdown()
    assert "error" not in result, result
    assert result["tracks"] == len(animation["channels"])
    assert result["duration"] == pytest.approx(3.0, abs=1e-5)
    for k, seen in zip(picked, result["positions"], strict=True):
        x, y, z = keys[k]
        assert seen == pytest.approx([x, z, -y], abs=1e-5)  # the root turns Z up to Y up
