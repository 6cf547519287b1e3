"""Remake the outward-facing MToon spheres in ``tests/data/vrm/mtoon_outward/``.

    python tools/mtoon_outward.py

The conformance sweep's sphere (``vrmmetalkit_mtoon_conformance/mtoon_default.vrm``) is wound
inside out: its triangles run clockwise seen from outside while its normals point out, and its
material is single-sided, so a renderer that follows glTF (counter-clockwise triangles face
front; ``doubleSided`` false culls the back) draws the inside of the sphere's far half. Every
visible normal there faces away from the camera: MToon's rim, saturate(1 - N.V + lift) ^
power, is 1 all over whatever its power and lift, and the lit side is where the far half
faces the light. So that sweep says nothing about the rim's shape or the front's shading.

Each case here is the same sphere with its triangles turned to face out (each triangle's
last two corners swapped: the normals, positions and uvs are the file's) and a few of its
MToon values set, to draw one group of terms on the side a viewer sees: ``shading`` (a
shading shift and toony that put a wide gradient across the front, a coloured shade) and
``rim`` (a parametric rim with a power and a lift over a dark base). three-vrm's pictures of
them are made by ``tools/threevrm_reference.py``; commit both.
"""

from __future__ import annotations

import copy
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "tests" / "data" / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"
OUT = ROOT / "tests" / "data" / "vrm" / "mtoon_outward"

#: case -> (baseColorFactor, the MToon extension's values set over the source's)
CASES: dict[str, tuple[list[float], dict[str, Any]]] = {
    "shading": ([0.8, 0.8, 0.8, 1.0], {
        "shadeColorFactor": [0.05, 0.05, 0.3], "shadingShiftFactor": -0.4,
        "shadingToonyFactor": 0.7}),
    "rim": ([0.1, 0.1, 0.1, 1.0], {
        "shadeColorFactor": [0.02, 0.02, 0.02], "parametricRimColorFactor": [0.0, 0.8, 0.2],
        "parametricRimFresnelPowerFactor": 3.0, "parametricRimLiftFactor": 0.15,
        "rimLightingMixFactor": 0.0}),
}


def outward(rest: bytes, document: dict[str, Any]) -> bytes:
    """The binary chunk with every triangle's last two corners swapped."""
    data = bytearray(rest)
    for mesh in document["meshes"]:
        for primitive in mesh["primitives"]:
            accessor = document["accessors"][primitive["indices"]]
            view = document["bufferViews"][accessor["bufferView"]]
            dtype = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32}[accessor["componentType"]]
            # rest starts with the binary chunk's 8-byte header
            start = 8 + view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
            size = accessor["count"] * np.dtype(dtype).itemsize
            triangles = np.frombuffer(bytes(data[start:start + size]), dtype).reshape(-1, 3)
            data[start:start + size] = triangles[:, [0, 2, 1]].tobytes()
    return bytes(data)


def main() -> int:
    sys.path.insert(0, str(ROOT))
    from celviewer.export.gltf_write import GlbParts, glb_bytes, read_glb

    parts = read_glb(SOURCE)
    rest = outward(parts.rest, parts.document)
    OUT.mkdir(parents=True, exist_ok=True)
    for name, (base, values) in CASES.items():
        document = copy.deepcopy(parts.document)
        material = document["materials"][0]
        material["name"] = f"mtoon_outward_{name}"
        material["pbrMetallicRoughness"]["baseColorFactor"] = base
        material["extensions"]["VRMC_materials_mtoon"].update(values)
        document["extensions"]["VRMC_vrm"]["meta"]["name"] = f"mtoon_outward_{name}"
        path = OUT / f"mtoon_outward_{name}.vrm"
        path.write_bytes(glb_bytes(GlbParts(document, rest)))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
