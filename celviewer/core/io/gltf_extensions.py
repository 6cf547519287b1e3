"""The glTF extensions celviewer reads, in one table, and what the file says of them.

glTF 2.0 (section 3.12) lets a file list in ``extensionsRequired`` the extensions it cannot
be drawn without (Draco or meshopt compressed geometry, KTX2 textures, ...), and requires a
reader that lacks one to refuse the file rather than draw it wrong: ``required_problem``
says so in one sentence naming the extension. An extension that is only used
(``extensionsUsed``) is read where it is in ``SUPPORTED`` and ignored otherwise.

Work on a new extension adds its entry to ``SUPPORTED`` where it is read.
"""

from __future__ import annotations

import math
from typing import Any

#: Every glTF extension celviewer reads, with what it takes from it.
SUPPORTED: dict[str, str] = {
    "KHR_texture_transform": "the base-colour texture's offset, rotation, scale and texCoord",
    "EXT_texture_webp": "WebP base-colour textures",
    "KHR_materials_emissive_strength": "the emissive colour's strength (gltf_maps.py)",
    "VRMC_materials_mtoon": "MToon materials (mtoon.py)",
    "VRMC_vrm": "a VRM 1.0 avatar: which way it faces, its meshes in their bind pose",
    "VRM": "a VRM 0.x avatar: its VRM/MToon materials, which way it faces",
}

#: What well-known extensions do, for the sentence refusing a file that requires one.
DESCRIBED: dict[str, str] = {
    "KHR_draco_mesh_compression": "Draco-compressed geometry",
    "EXT_meshopt_compression": "meshoptimizer-compressed buffers",
    "KHR_meshopt_compression": "meshoptimizer-compressed buffers",
    "KHR_mesh_quantization": "quantized vertex attributes",
    "KHR_texture_basisu": "KTX2 (Basis Universal) textures",
    "EXT_texture_avif": "AVIF textures",
    "EXT_mesh_gpu_instancing": "GPU-instanced nodes",
    "KHR_materials_pbrSpecularGlossiness": "specular-glossiness materials",
}

TRANSFORM = "KHR_texture_transform"


def required_problem(document: Any) -> str | None:
    """Why a glTF document cannot be drawn: the extensions it requires that celviewer does
    not read, named; None when it requires none (or only supported ones)."""
    required = document.get("extensionsRequired") if isinstance(document, dict) else None
    names = [name for name in required if isinstance(name, str) and name not in SUPPORTED] \
        if isinstance(required, list) else []
    if not names:
        return None
    shown = [f"{name} ({DESCRIBED[name]})" if name in DESCRIBED else name
             for name in dict.fromkeys(names)]
    which = (f"the glTF extension {shown[0]}" if len(shown) == 1 else
             f"the glTF extensions {', '.join(shown[:-1])} and {shown[-1]}")
    return (f"requires {which}, which celviewer does not read, and glTF forbids drawing the "
            f"file without it (celviewer reads {', '.join(SUPPORTED)})")


def _numbers(value: Any, count: int) -> list[float] | None:
    if not isinstance(value, list) or len(value) != count:
        return None
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
               for v in value):
        return None
    return [float(v) for v in value]


def texture_transform(info: Any) -> tuple[float, ...] | None:
    """The ``KHR_texture_transform`` of a textureInfo as the rows of its 2x3 matrix
    ``(a, b, c, d, e, f)``: ``u' = a u + b v + c``, ``v' = d u + e v + f``, in glTF's uv space
    (v down), which is translation x rotation x scale; None without one (or with no effect).
    Values of the wrong type keep their defaults."""
    extensions = info.get("extensions") if isinstance(info, dict) else None
    transform = extensions.get(TRANSFORM) if isinstance(extensions, dict) else None
    if not isinstance(transform, dict):
        return None
    offset = _numbers(transform.get("offset"), 2) or [0.0, 0.0]
    scale = _numbers(transform.get("scale"), 2) or [1.0, 1.0]
    rotation = transform.get("rotation", 0.0)
    if isinstance(rotation, bool) or not isinstance(rotation, (int, float)) or \
            not math.isfinite(rotation):
        rotation = 0.0
    cos, sin = math.cos(rotation), math.sin(rotation)
    # The rotation turns the image counter-clockwise as seen (v runs down): u' = cos u + sin v,
    # v' = -sin u + cos v, as three.js reads the extension and as Khronos's
    # TextureTransformTest checks (its arrow points at the green marker, not the red one).
    matrix = (cos * scale[0], sin * scale[1], offset[0], -sin * scale[0], cos * scale[1],
              offset[1])
    return None if matrix == (1.0, -0.0, 0.0, 0.0, 1.0, 0.0) or \
        matrix == (1.0, 0.0, 0.0, 0.0, 1.0, 0.0) else matrix


def texture_coordinate_set(info: Any) -> int:
    """The uv set a textureInfo samples: its ``KHR_texture_transform`` ``texCoord`` where it
    gives one (the extension overrides the textureInfo's), else its own ``texCoord``."""
    if not isinstance(info, dict):
        return 0
    extensions = info.get("extensions")
    transform = extensions.get(TRANSFORM) if isinstance(extensions, dict) else None
    for holder in (transform, info):
        number = holder.get("texCoord") if isinstance(holder, dict) else None
        if isinstance(number, int) and not isinstance(number, bool) and number >= 0:
            return number
    return 0
