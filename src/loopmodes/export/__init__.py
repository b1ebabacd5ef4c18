"""Files for other tools: MuJoCo MJCF (`mjcf`) and glTF 2.0 (`gltf`).

Neither needs anything beyond numpy and the standard library; MuJoCo is only needed to
load the MJCF.
"""

from loopmodes.export.gltf import glb_bytes, gltf_document, write_gltf
from loopmodes.export.mjcf import mjcf_string, polish, write_mjcf

__all__ = ["glb_bytes", "gltf_document", "mjcf_string", "polish", "write_gltf", "write_mjcf"]
