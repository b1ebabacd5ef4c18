"""Files for other tools: MuJoCo MJCF (`mjcf`) and glTF 2.0 (`gltf`).

Neither needs anything beyond numpy and the standard library; MuJoCo is only needed to
load the MJCF.
"""

from loopmodes.lazy import lazy_exports

__all__ = [
    "glb_bytes",
    "gltf_animation_document",
    "gltf_document",
    "mjcf_string",
    "polish",
    "write_gltf",
    "write_gltf_document",
    "write_mjcf",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "glb_bytes": "loopmodes.export.gltf",
        "gltf_animation_document": "loopmodes.export.gltf",
        "gltf_document": "loopmodes.export.gltf",
        "mjcf_string": "loopmodes.export.mjcf",
        "polish": "loopmodes.export.mjcf",
        "write_gltf": "loopmodes.export.gltf",
        "write_gltf_document": "loopmodes.export.gltf",
        "write_mjcf": "loopmodes.export.mjcf",
    },
)
