"""glTF 2.0 of the solid model at one configuration, written with json and struct only.

One node and one mesh per part of `loopmodes.geometry.solid` (ground, joints, links, spherical
joint, optional frame arrows), each with its own material (base colour of the part).
Vertex positions are in the mechanism's base frame and length unit; glTF's +Y is up, so
the root node turns the base frame's +Z up (a rotation of -90 degrees about X). Normals
are not stored: the facets are flat, and glTF viewers compute flat normals for
primitives without them.

``.glb`` gives the binary container (JSON chunk and BIN chunk); ``.gltf`` gives a JSON
file whose buffer is embedded as a base64 data URI.
"""

from __future__ import annotations

import base64
import json
import math
import struct
from pathlib import Path

import numpy as np

from loopmodes.geometry.solid import (
    SolidExtent,
    SolidStyle,
    body_poses,
    solid_model,
    solid_parts,
)
from loopmodes.model.mechanism import Mechanism

_FLOAT, _UINT = 5126, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_TRIANGLES = 4
_GLB_MAGIC, _GLB_JSON, _GLB_BIN = 0x46546C67, 0x4E4F534A, 0x004E4942


def gltf_document(
    mechanism: Mechanism,
    theta: np.ndarray,
    *,
    style: SolidStyle | None = None,
    frames: bool = False,
) -> tuple[dict, bytes]:
    """The glTF JSON document and its binary buffer.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint angles, radians.
    style : SolidStyle, optional
        Proportions and colours.
    frames : bool
        Include the D-H frame triads.

    Returns
    -------
    document : dict
        glTF 2.0 JSON; ``buffers[0]`` has ``byteLength`` but no ``uri``.
    buffer : bytes
        Positions (float32, VEC3) and triangle indices (uint32) of every mesh, each view
        4-byte aligned.
    """
    theta = np.asarray(theta, dtype=float)
    meshes = solid_model(mechanism, theta, style, frames=frames)
    buffer = _Buffer()
    gl_meshes, materials, nodes = _mesh_entries(meshes, buffer)

    extras = {"theta_rad": [float(t) for t in theta]}
    document = _document(mechanism, gl_meshes, materials, nodes, buffer, extras)
    return document, buffer.data()


def gltf_animation_document(
    mechanism: Mechanism,
    thetas: np.ndarray,
    *,
    seconds: float = 4.0,
    name: str = "motion",
    style: SolidStyle | None = None,
) -> tuple[dict, bytes]:
    """The glTF JSON document and buffer of the solid model moving along a path.

    Every part is a mesh in the frame of the body that carries it, on a node whose
    translation and rotation follow that body's pose frame by frame (one animation,
    linear interpolation, keyframes evenly spread over ``seconds``).

    Parameters
    ----------
    mechanism : Mechanism
    thetas : array_like, shape (F, n)
        Configurations along the path, radians (lengths for prismatic joints), F >= 2.
    seconds : float
        Duration of the animation.
    name : str
        Name of the animation (e.g. ``"mode-1"``).
    style : SolidStyle, optional

    Returns
    -------
    document : dict
    buffer : bytes
    """
    from scipy.spatial.transform import Rotation

    thetas = np.asarray(thetas, dtype=float)
    if thetas.ndim != 2 or len(thetas) < 2 or thetas.shape[1] != mechanism.n_joints:
        raise ValueError(f"expected frames of shape (F >= 2, {mechanism.n_joints})")
    style = style or SolidStyle()
    parts = solid_parts(mechanism, style, extent=SolidExtent.of(mechanism, thetas))
    # meshes in their body's frame; the nodes carry the poses
    meshes = [part.triangulated(style.segments) for part in parts]
    buffer = _Buffer()
    gl_meshes, materials, nodes = _mesh_entries(meshes, buffer)
    poses = np.array([body_poses(mechanism, t) for t in thetas])  # (F, n + 1, 4, 4)
    times = np.linspace(0.0, seconds, len(thetas)).astype("<f4")
    time_accessor = buffer.accessor(times, "SCALAR", bounds=True)
    samplers, channels = [], []
    for k, part in enumerate(parts):
        moves = poses[:, part.body]
        translation = moves[:, :3, 3].astype("<f4")
        quaternion = Rotation.from_matrix(moves[:, :3, :3]).as_quat()  # x, y, z, w
        for f in range(1, len(quaternion)):  # the shorter way between frames
            if quaternion[f] @ quaternion[f - 1] < 0:
                quaternion[f] = -quaternion[f]
        nodes[k]["translation"] = [float(v) for v in translation[0]]
        nodes[k]["rotation"] = [float(v) for v in quaternion[0]]
        for path, values, kind in (("translation", translation, "VEC3"),
                                   ("rotation", quaternion.astype("<f4"), "VEC4")):  # fmt: skip
            samplers.append({"input": time_accessor, "output": buffer.accessor(values, kind),
                             "interpolation": "LINEAR"})  # fmt: skip
            channels.append({"sampler": len(samplers) - 1, "target": {"node": k + 1, "path": path}})
    extras = {"frames": len(thetas), "seconds": seconds}
    document = _document(mechanism, gl_meshes, materials, nodes, buffer, extras)
    document["animations"] = [{"name": name, "samplers": samplers, "channels": channels}]
    return document, buffer.data()


def _document(mechanism: Mechanism, meshes, materials, nodes, buffer, extras: dict) -> dict:
    """The glTF document: one scene, a root node turning the base frame's Z up to glTF's
    Y up over the part nodes, the mechanism's name and length scale in ``extras``."""
    half = math.sqrt(0.5)
    root = {
        "name": mechanism.name,
        "rotation": [-half, 0.0, 0.0, half],  # base frame Z up -> glTF Y up
        "children": list(range(1, len(nodes) + 1)),
    }
    return {
        "asset": {"version": "2.0", "generator": "loopmodes"},
        "scene": 0,
        "scenes": [{"name": mechanism.title or mechanism.name, "nodes": [0]}],
        "nodes": [root, *nodes],
        "meshes": meshes,
        "materials": materials,
        "accessors": buffer.accessors,
        "bufferViews": buffer.views,
        "buffers": [{"byteLength": buffer.offset}],
        "extras": {"mechanism": mechanism.name, **extras, "length_scale": mechanism.length_scale},
    }


class _Buffer:
    """The binary buffer of a document being built: views and accessors, 4-byte aligned."""

    def __init__(self) -> None:
        self.views: list[dict] = []
        self.accessors: list[dict] = []
        self.chunks: list[bytes] = []
        self.offset = 0

    def view(self, data: bytes, target: int | None = None) -> int:
        entry = {"buffer": 0, "byteOffset": self.offset, "byteLength": len(data)}
        if target is not None:
            entry["target"] = target
        self.views.append(entry)
        self.chunks.append(data)
        self.offset += len(data)
        return len(self.views) - 1

    def accessor(self, values: np.ndarray, kind: str, *, target: int | None = None,
                 bounds: bool = False) -> int:  # fmt: skip
        values = np.ascontiguousarray(values)
        integer = values.dtype.kind in "ui"
        entry = {
            "bufferView": self.view(values.tobytes(), target),
            "componentType": _UINT if integer else _FLOAT,
            "count": len(values),
            "type": kind,
        }
        if bounds:
            flat = values.reshape(len(values), -1)
            cast = int if integer else float
            entry["min"] = [cast(v) for v in flat.min(axis=0)]
            entry["max"] = [cast(v) for v in flat.max(axis=0)]
        self.accessors.append(entry)
        return len(self.accessors) - 1

    def data(self) -> bytes:
        return b"".join(self.chunks)


def _mesh_entries(meshes, buffer: _Buffer) -> tuple[list, list, list]:
    """glTF meshes, materials and nodes (one each per part mesh), data into ``buffer``."""
    gl_meshes, materials, nodes = [], [], []
    for k, mesh in enumerate(meshes):
        positions = np.ascontiguousarray(mesh.vertices, dtype="<f4")
        indices = np.ascontiguousarray(mesh.faces.ravel(), dtype="<u4")
        position = buffer.accessor(positions, "VEC3", target=_ARRAY_BUFFER, bounds=True)
        index = buffer.accessor(indices, "SCALAR", target=_ELEMENT_ARRAY_BUFFER, bounds=True)
        metallic = 0.6 if mesh.kind in ("joint", "spherical") else 0.05
        materials.append(
            {
                "name": mesh.name,
                "pbrMetallicRoughness": {
                    "baseColorFactor": [float(c) for c in mesh.color],
                    "metallicFactor": metallic,
                    "roughnessFactor": 0.45,
                },
            }
        )
        gl_meshes.append(
            {
                "name": mesh.name,
                "primitives": [
                    {
                        "attributes": {"POSITION": position},
                        "indices": index,
                        "material": k,
                        "mode": _TRIANGLES,
                    }
                ],
            }
        )
        nodes.append({"name": mesh.name, "mesh": k, "extras": {"kind": mesh.kind}})
    return gl_meshes, materials, nodes


def write_gltf(
    mechanism: Mechanism,
    theta: np.ndarray,
    path: str | Path,
    *,
    style: SolidStyle | None = None,
    frames: bool = False,
) -> Path:
    """Write the solid model at a configuration as ``.glb`` or ``.gltf``.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint angles, radians.
    path : str or pathlib.Path
        Output file; its suffix (``.glb`` or ``.gltf``) chooses the container.
    style : SolidStyle, optional
    frames : bool
        Include the D-H frame triads.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ValueError
        If the suffix is neither ``.glb`` nor ``.gltf``.
    """
    _suffix(path)  # before the work
    document, buffer = gltf_document(mechanism, theta, style=style, frames=frames)
    return write_gltf_document(document, buffer, path)


def write_gltf_document(document: dict, buffer: bytes, path: str | Path) -> Path:
    """Write a glTF document and its buffer: ``.glb`` (binary container) or ``.gltf``
    (JSON, the buffer embedded as a base64 data URI).

    Raises
    ------
    ValueError
        If the suffix is neither ``.glb`` nor ``.gltf``.
    """
    path = Path(path)
    suffix = _suffix(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if suffix == ".gltf":
        uri = "data:application/octet-stream;base64," + base64.b64encode(buffer).decode("ascii")
        document = {**document, "buffers": [{**document["buffers"][0], "uri": uri}]}
        path.write_text(json.dumps(document, indent=1), encoding="utf-8")
    else:
        path.write_bytes(glb_bytes(document, buffer))
    return path


def _suffix(path: str | Path) -> str:
    """``.glb`` or ``.gltf`` (lower case); ValueError for any other suffix."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".glb", ".gltf"):
        raise ValueError(f"glTF file must end in .glb or .gltf, got {Path(path).name!r}")
    return suffix


def glb_bytes(document: dict, buffer: bytes) -> bytes:
    """Binary glTF container: 12-byte header, JSON chunk, BIN chunk.

    Parameters
    ----------
    document : dict
        glTF JSON (its buffer 0 without ``uri``).
    buffer : bytes
        Content of buffer 0.

    Returns
    -------
    bytes
    """
    text = json.dumps(document, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 4)
    binary = buffer + b"\0" * (-len(buffer) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return b"".join(
        [
            struct.pack("<III", _GLB_MAGIC, 2, total),
            struct.pack("<II", len(text), _GLB_JSON),
            text,
            struct.pack("<II", len(binary), _GLB_BIN),
            binary,
        ]
    )
