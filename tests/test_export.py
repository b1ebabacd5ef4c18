"""MJCF (loaded and simulated in MuJoCo) and glTF (parsed by hand) exports."""

import base64
import json
import struct

import numpy as np
import pytest

from loopmodes import solve
from loopmodes.export import gltf_document, mjcf_string, write_gltf, write_mjcf
from loopmodes.geometry.solid import solid_model
from loopmodes.kinematics.forward import loop_residual
from loopmodes.model.mechfile import load

from independent import chain_frames, random_rrrrs

mujoco = pytest.importorskip("mujoco")

FOLDED = np.array([0.0, -np.pi / 2, np.pi / 2, np.pi / 2])


def rows_of(mech):
    dh = mech.dh
    return list(zip(dh.alpha, dh.a, dh.d, strict=True))


def perpendicular_keys():
    mech = load("rrrrs-perpendicular")
    sol = solve(mech, np.radians([60.0, -100.0]))
    general = next(c for c in sol.configurations(0) if abs(c[1] - np.radians(50.11)) < 1e-3)
    return mech, {
        "general": general,
        "folded": FOLDED,
        "two_dof": np.array([np.pi / 4, 0.7, -2.0, np.pi / 4]),  # O_2 at S: theta_2, theta_3 free
        "other": sol.configurations(1)[0],
    }


def anchors(model, data):
    """World positions of the connect's anchor on body1 and on body2."""
    out = []
    for body, local in (
        (model.eq_obj1id[0], model.eq_data[0, :3]),
        (model.eq_obj2id[0], model.eq_data[0, 3:6]),
    ):
        out.append(data.xpos[body] + data.xmat[body].reshape(3, 3) @ local)
    return out


def test_mjcf_keyframes_close_the_loop():
    mech, keys = perpendicular_keys()
    model = mujoco.MjModel.from_xml_string(mjcf_string(mech, keys))
    assert (model.nq, model.nv, model.neq, model.nkey) == (4, 4, 1, 4)
    assert model.eq_type[0] == mujoco.mjtEq.mjEQ_CONNECT
    assert model.body(model.eq_obj1id[0]).name == "link4"
    assert model.eq_obj2id[0] == 0  # the world
    np.testing.assert_allclose(model.eq_data[0, :3], 0.0)  # O_4 in frame 4
    np.testing.assert_allclose(model.eq_data[0, 3:6], mech.dh.center, atol=1e-12)  # S
    data = mujoco.MjData(model)
    rows = rows_of(mech)
    for k, (name, theta) in enumerate(keys.items()):
        assert model.key(k).name == name
        np.testing.assert_allclose(model.key_qpos[k], theta, atol=1e-6)
        mujoco.mj_resetDataKeyframe(model, data, k)
        mujoco.mj_forward(model, data)
        on_link, on_world = anchors(model, data)
        assert np.linalg.norm(on_link - on_world) < 1e-9
        assert np.abs(data.efc_pos[: data.nefc]).max() < 1e-9
        # Every body sits at its D-H frame, computed here with explicit 4x4 products.
        frames = chain_frames(rows, data.qpos)
        for i in range(1, 5):
            body = model.body(f"link{i}").id
            np.testing.assert_allclose(data.xpos[body], frames[i][:3, 3], atol=1e-12)
            np.testing.assert_allclose(data.xmat[body].reshape(3, 3), frames[i][:3, :3], atol=1e-12)
            # Hinge i turns about Z_{i-1} through O_{i-1}.
            jnt = model.joint(f"joint{i}").id
            np.testing.assert_allclose(data.xaxis[jnt], frames[i - 1][:3, 2], atol=1e-12)
            np.testing.assert_allclose(data.xanchor[jnt], frames[i - 1][:3, 3], atol=1e-12)


def simulate(mech, xml, key, steps=200):
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(key).id)
    start = data.qpos.copy()
    worst = 0.0
    for _ in range(steps):
        mujoco.mj_step(model, data)
        worst = max(worst, float(loop_residual(mech, data.qpos)))
    return worst, np.abs(data.qpos - start).max()


def test_mjcf_simulation_stays_on_the_loop():
    mech, keys = perpendicular_keys()
    xml = mjcf_string(mech, keys)
    for key in ("general", "folded"):
        worst, moved = simulate(mech, xml, key)
        assert worst < 1e-3 * mech.length_scale
        assert moved > 1e-3  # gravity does move the mechanism


def test_mjcf_random_architectures(rng):
    for _ in range(2):
        mech, rows, pose = random_rrrrs(rng)
        xml = mjcf_string(mech, {"pose": pose})
        model = mujoco.MjModel.from_xml_string(xml)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        mujoco.mj_forward(model, data)
        on_link, on_world = anchors(model, data)
        assert np.linalg.norm(on_link - on_world) < 1e-9
        np.testing.assert_allclose(on_world, chain_frames(rows, pose)[-1][:3, 3], atol=1e-12)
        worst, _ = simulate(mech, xml, "pose")
        assert worst < 1e-3 * mech.length_scale


def test_mjcf_default_reference_and_file(tmp_path):
    mech = load("rrrrs-parallel")
    path = write_mjcf(mech, tmp_path / "out" / "parallel.xml")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nkey == 0
    assert loop_residual(mech, model.qpos0) < 1e-12  # bodies placed at a closing pose
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    on_link, on_world = anchors(model, data)
    assert np.linalg.norm(on_link - on_world) < 1e-9


def test_mjcf_rejects_bad_keyframes():
    mech = load("rrrrs-perpendicular")
    with pytest.raises(ValueError, match="keyframe 'open' does not close the loop"):
        mjcf_string(mech, {"open": np.zeros(4)})
    with pytest.raises(ValueError, match=r"expected joint values of shape \(4,\)"):
        mjcf_string(mech, {"short": np.zeros(3)})
    with pytest.raises(ValueError, match="unique"):
        mjcf_string(mech, [("a", FOLDED), ("a", FOLDED)])


def parse_glb(blob):
    magic, version, length = struct.unpack_from("<III", blob, 0)
    assert magic == 0x46546C67 and version == 2 and length == len(blob)
    json_len, json_type = struct.unpack_from("<II", blob, 12)
    assert json_type == 0x4E4F534A and json_len % 4 == 0
    document = json.loads(blob[20 : 20 + json_len])
    bin_len, bin_type = struct.unpack_from("<II", blob, 20 + json_len)
    assert bin_type == 0x004E4942 and bin_len % 4 == 0
    binary = blob[28 + json_len : 28 + json_len + bin_len]
    assert 28 + json_len + bin_len == len(blob)
    return document, binary


def check_gltf(document, binary, meshes):
    assert document["asset"]["version"] == "2.0"
    assert len(binary) >= document["buffers"][0]["byteLength"]
    root = document["nodes"][document["scenes"][document["scene"]]["nodes"][0]]
    assert len(root["children"]) == len(meshes) == len(document["meshes"])
    sizes = {5126: 4, 5125: 4}
    ncomp = {"VEC3": 3, "SCALAR": 1}
    for view in document["bufferViews"]:
        assert view["byteOffset"] % 4 == 0
        assert view["byteOffset"] + view["byteLength"] <= document["buffers"][0]["byteLength"]

    def read(index, dtype, width):
        acc = document["accessors"][index]
        view = document["bufferViews"][acc["bufferView"]]
        assert acc["count"] * sizes[acc["componentType"]] * ncomp[acc["type"]] == view["byteLength"]
        raw = binary[view["byteOffset"] : view["byteOffset"] + view["byteLength"]]
        return acc, np.frombuffer(raw, dtype=dtype).reshape(-1, width)

    for child, mesh in zip(root["children"], meshes, strict=True):
        node = document["nodes"][child]
        assert node["name"] == mesh.name
        (prim,) = document["meshes"][node["mesh"]]["primitives"]
        assert prim["mode"] == 4
        acc, positions = read(prim["attributes"]["POSITION"], "<f4", 3)
        assert acc["count"] == len(mesh.vertices)
        np.testing.assert_array_equal(positions, mesh.vertices.astype(np.float32))
        np.testing.assert_array_equal(acc["min"], positions.min(axis=0))
        np.testing.assert_array_equal(acc["max"], positions.max(axis=0))
        acc, indices = read(prim["indices"], "<u4", 3)
        assert acc["count"] == 3 * len(mesh.faces)
        assert indices.max() < len(mesh.vertices)
        np.testing.assert_array_equal(indices, mesh.faces)
        material = document["materials"][prim["material"]]
        np.testing.assert_allclose(material["pbrMetallicRoughness"]["baseColorFactor"], mesh.color)


def test_glb_structure(tmp_path):
    mech = load("rrrrs-perpendicular")
    path = write_gltf(mech, FOLDED, tmp_path / "folded.glb")
    document, binary = parse_glb(path.read_bytes())
    meshes = solid_model(mech, FOLDED)
    check_gltf(document, binary, meshes)
    names = [document["nodes"][c]["name"] for c in document["nodes"][0]["children"]]
    assert {"ground", "link1", "link4", "joint1", "spherical"} <= set(names)
    # Ball centred at S: the accessor bounds are symmetric about it.
    ball = next(m for m in meshes if m.name == "spherical")
    np.testing.assert_allclose(ball.vertices.mean(axis=0), mech.dh.center, atol=1e-12)


def test_gltf_embedded_buffer(tmp_path):
    mech = load("rrrrs-parallel")
    theta = solve(mech, np.array([1.0])).configurations(0)[0]
    path = write_gltf(mech, theta, tmp_path / "parallel.gltf", frames=True)
    document = json.loads(path.read_text())
    prefix = "data:application/octet-stream;base64,"
    uri = document["buffers"][0]["uri"]
    assert uri.startswith(prefix)
    binary = base64.b64decode(uri[len(prefix) :])
    assert len(binary) == document["buffers"][0]["byteLength"]
    check_gltf(document, binary, solid_model(mech, theta, frames=True))
    again, buffer = gltf_document(mech, theta, frames=True)
    assert buffer == binary and len(again["meshes"]) == len(document["meshes"])
    with pytest.raises(ValueError, match=r"\.glb or \.gltf"):
        write_gltf(mech, theta, tmp_path / "x.obj")


# ----- other loops: a rigid closure (weld) and a prismatic joint (slide) ---------------------
def test_mjcf_parallelogram_is_welded_and_moves_on_its_loop():
    """Planar parallelogram a = (2, 1, 2, 1): theta = (phi, pi - phi, phi, pi - phi) closes
    (by hand); a rigid closure needs a weld (a connect leaves the last link free to turn)."""
    from linkages import parallelogram, parallelogram_theta

    mech, _ = parallelogram()
    keys = {f"phi{k}": parallelogram_theta(p) for k, p in enumerate((0.4, 1.0, 2.0))}
    model = mujoco.MjModel.from_xml_string(mjcf_string(mech, keys))
    assert (model.nq, model.neq, model.nkey) == (4, 1, 3)
    assert model.eq_type[0] == mujoco.mjtEq.mjEQ_WELD
    assert model.body(model.eq_obj1id[0]).name == "link4" and model.eq_obj2id[0] == 0
    assert all(model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
    data = mujoco.MjData(model)
    rows = [(0.0, a, 0.0) for a in (2.0, 1.0, 2.0, 1.0)]
    for k in range(model.nkey):
        mujoco.mj_resetDataKeyframe(model, data, k)
        mujoco.mj_forward(model, data)
        assert np.abs(data.efc_pos[: data.nefc]).max() < 1e-9  # the weld holds
        frames = chain_frames(rows, data.qpos)
        for i in range(1, 5):
            body = model.body(f"link{i}").id
            np.testing.assert_allclose(data.xpos[body], frames[i][:3, 3], atol=1e-12)
            np.testing.assert_allclose(data.xmat[body].reshape(3, 3), frames[i][:3, :3], atol=1e-12)
    model.opt.gravity[:] = (0.0, -9.81, 0.0)  # in the plane of the linkage
    worst, moved = simulate_model(mech, model, "phi0")
    assert worst < 1e-3 * mech.length_scale and moved > 1e-2


def test_mjcf_prismatic_joint_is_a_slide():
    from linkages import SLIDER_CONFIGURATION, slider_end, slider_loop

    mech, _ = slider_loop()
    model = mujoco.MjModel.from_xml_string(mjcf_string(mech, {"given": SLIDER_CONFIGURATION}))
    assert model.jnt_type.tolist() == [
        mujoco.mjtJoint.mjJNT_HINGE,
        mujoco.mjtJoint.mjJNT_HINGE,
        mujoco.mjtJoint.mjJNT_SLIDE,
        mujoco.mjtJoint.mjJNT_HINGE,
    ]
    assert model.eq_type[0] == mujoco.mjtEq.mjEQ_CONNECT
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    on_link, on_world = anchors(model, data)
    assert np.linalg.norm(on_link - on_world) < 1e-9
    np.testing.assert_allclose(on_link, slider_end(data.qpos), atol=1e-12)
    # sliding joint 3 by 0.1 moves link 3's frame by 0.1 along the slide's axis
    body = model.body("link3").id
    before = data.xpos[body].copy()
    data.qpos[2] += 0.1
    mujoco.mj_forward(model, data)
    axis = data.xaxis[model.joint("joint3").id]
    np.testing.assert_allclose(data.xpos[body] - before, 0.1 * axis, atol=1e-12)
    worst, moved = simulate_model(mech, model, "given")
    assert worst < 1e-3 * mech.length_scale and moved > 1e-3


def test_gltf_of_a_rigid_closure(tmp_path):
    from linkages import parallelogram, parallelogram_theta

    mech, _ = parallelogram()
    theta = parallelogram_theta(0.6)
    path = write_gltf(mech, theta, tmp_path / "four-bar.glb")
    document, binary = parse_glb(path.read_bytes())
    check_gltf(document, binary, solid_model(mech, theta))


def simulate_model(mech, model, key, steps=300):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(key).id)
    start = data.qpos.copy()
    worst = 0.0
    for _ in range(steps):
        mujoco.mj_step(model, data)
        worst = max(worst, float(loop_residual(mech, data.qpos)))
    return worst, np.abs(data.qpos - start).max()
