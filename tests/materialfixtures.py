"""Multi-material fixtures the tests write themselves: GLB files built byte by byte (so every
material field, sampler and alpha mode is exactly what the test says) and OBJ/MTL sets."""

from __future__ import annotations

import io
import json
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


def png_bytes(rgba: np.ndarray) -> bytes:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgba, dtype=np.uint8)).save(out, "PNG")
    return out.getvalue()


def solid(color: tuple[int, int, int, int], size: int = 4) -> np.ndarray:
    return np.tile(np.asarray(color, dtype=np.uint8), (size, size, 1))


def checker(size: int = 8, cells: int = 2, on: tuple[int, ...] = (255, 255, 255, 255),
            off: tuple[int, ...] = (255, 255, 255, 0)) -> np.ndarray:
    """``cells`` x ``cells`` squares alternating ``on`` and ``off`` (half the area each)."""
    y, x = np.mgrid[0:size, 0:size] * cells // size
    pick = ((x + y) % 2 == 0)[..., None]
    return np.where(pick, np.asarray(on, np.uint8), np.asarray(off, np.uint8)).astype(np.uint8)


@dataclass
class Quad:
    """A unit quad facing +z at ``center`` (x, y, z), drawn with one material."""

    center: tuple[float, float, float]
    size: float = 1.0
    texture: np.ndarray | None = None
    color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    alpha_mode: str | None = None
    alpha_cutoff: float | None = None
    double_sided: bool | None = None
    name: str = ""
    sampler: dict = field(default_factory=dict)
    vertex_colors: tuple[float, float, float, float] | None = None
    flip: bool = False  # faces -z instead


def quad_arrays(quad: Quad) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    cx, cy, cz = quad.center
    h = quad.size / 2
    positions = np.array([[cx - h, cy - h, cz], [cx + h, cy - h, cz], [cx + h, cy + h, cz],
                          [cx - h, cy + h, cz]], dtype=np.float32)
    uvs = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], dtype=np.float32)  # glTF: v down
    faces = np.array([0, 1, 2, 0, 2, 3], dtype=np.uint16)
    if quad.flip:
        faces = faces.reshape(-1, 3)[:, ::-1].ravel().copy()
    return positions, uvs, faces


def write_glb(path: Path, quads: list[Quad]) -> Path:
    """A GLB with one mesh primitive (and material) per quad, textures embedded as PNG."""
    blob = bytearray()
    views: list[dict] = []
    accessors: list[dict] = []

    def add(data: bytes, target: int | None = None) -> int:
        while len(blob) % 4:
            blob.append(0)
        view = {"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)}
        if target:
            view["target"] = target
        blob.extend(data)
        views.append(view)
        return len(views) - 1

    def accessor(array: np.ndarray, kind: str, component: int, bounds: bool = False) -> int:
        view = add(array.tobytes(), 34963 if component == 5123 else 34962)
        item = {"bufferView": view, "componentType": component,
                "count": int(len(array) if array.ndim > 1 else array.size), "type": kind}
        if bounds:
            item["min"] = array.min(axis=0).tolist()
            item["max"] = array.max(axis=0).tolist()
        accessors.append(item)
        return len(accessors) - 1

    meshes, nodes, materials, images, textures, samplers = [], [], [], [], [], []
    for index, quad in enumerate(quads):
        positions, uvs, faces = quad_arrays(quad)
        attributes = {"POSITION": accessor(positions, "VEC3", 5126, bounds=True),
                      "TEXCOORD_0": accessor(uvs, "VEC2", 5126)}
        if quad.vertex_colors is not None:
            colors = np.tile(np.asarray(quad.vertex_colors, np.float32), (4, 1))
            attributes["COLOR_0"] = accessor(colors, "VEC4", 5126)
        primitive = {"attributes": attributes, "indices": accessor(faces, "SCALAR", 5123),
                     "material": index}
        pbr: dict = {"baseColorFactor": list(quad.color), "metallicFactor": 0.0}
        if quad.texture is not None:
            images.append({"bufferView": add(png_bytes(quad.texture)), "mimeType": "image/png"})
            texture = {"source": len(images) - 1}
            if quad.sampler:
                samplers.append(quad.sampler)
                texture["sampler"] = len(samplers) - 1
            textures.append(texture)
            pbr["baseColorTexture"] = {"index": len(textures) - 1}
        material: dict = {"name": quad.name or f"material{index}", "pbrMetallicRoughness": pbr}
        if quad.alpha_mode:
            material["alphaMode"] = quad.alpha_mode
        if quad.alpha_cutoff is not None:
            material["alphaCutoff"] = quad.alpha_cutoff
        if quad.double_sided is not None:
            material["doubleSided"] = quad.double_sided
        materials.append(material)
        meshes.append({"primitives": [primitive]})
        nodes.append({"mesh": index})
    while len(blob) % 4:
        blob.append(0)
    document = {"asset": {"version": "2.0"}, "scene": 0,
                "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes,
                "meshes": meshes, "materials": materials, "accessors": accessors,
                "bufferViews": views, "buffers": [{"byteLength": len(blob)}]}
    for key, value in (("images", images), ("textures", textures), ("samplers", samplers)):
        if value:
            document[key] = value
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    body = (struct.pack("<II", len(text), 0x4E4F534A) + text
            + struct.pack("<II", len(blob), 0x004E4942) + bytes(blob))
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
    return path


def write_two_material_obj(folder: Path, first: np.ndarray, second: np.ndarray,
                           mtl_extra: str = "", name: str = "two") -> Path:
    """Two quads side by side, ``usemtl left`` and ``usemtl right``, each with its map_Kd."""
    (folder / "left.png").write_bytes(png_bytes(first))
    (folder / "right.png").write_bytes(png_bytes(second))
    (folder / f"{name}.mtl").write_text(
        "newmtl left\nKd 1 1 1\nmap_Kd left.png\n"
        "newmtl right\nKd 1 1 1\nmap_Kd right.png\n" + mtl_extra)
    lines = [f"mtllib {name}.mtl"]
    for x in (-1.05, 0.05):
        lines += [f"v {x} -0.5 0", f"v {x + 1} -0.5 0", f"v {x + 1} 0.5 0", f"v {x} 0.5 0"]
    lines += ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
    lines += ["usemtl left", "f 1/1 2/2 3/3", "f 1/1 3/3 4/4",
              "usemtl right", "f 5/1 6/2 7/3", "f 5/1 7/3 8/4"]
    path = folder / f"{name}.obj"
    path.write_text("\n".join(lines) + "\n")
    return path


#: A GIMP gradient of two flat segments: tone 0.3 below N.L = 0.5, 0.9 above.
TWO_TONE_GGR = b"""GIMP Gradient
Name: two tones
2
0.0 0.25 0.5 0.3 0.3 0.3 1.0 0.3 0.3 0.3 1.0 0 0 0 0
0.5 0.75 1.0 0.9 0.9 0.9 1.0 0.9 0.9 0.9 1.0 0 0 0 0
"""


def write_sphere_halves(path: Path, materials: tuple[str, str], rings: int, segments: int,
                        uvs: bool) -> Path:
    """A UV sphere of radius 1 as OBJ: faces at x < 0 in ``materials[0]``, at x > 0 in
    ``materials[1]`` (the MTL, ``path`` with ``.mtl``, is the caller's), with normals and,
    with ``uvs``, texture coordinates."""
    lines = [f"mtllib {path.stem}.mtl"]
    for i in range(rings + 1):
        theta = np.pi * i / rings
        for j in range(segments + 1):
            phi = 2 * np.pi * j / segments
            x, y, z = np.sin(theta) * np.sin(phi), np.cos(theta), np.sin(theta) * np.cos(phi)
            lines += [f"v {x:.6f} {y:.6f} {z:.6f}", f"vn {x:.6f} {y:.6f} {z:.6f}"]
            if uvs:
                lines.append(f"vt {j / segments:.6f} {1 - i / rings:.6f}")
    faces: dict[str, list[str]] = {name: [] for name in materials}
    corner = "{0}/{0}/{0}" if uvs else "{0}//{0}"
    for i in range(rings):
        for j in range(segments):
            a, b = i * (segments + 1) + j + 1, i * (segments + 1) + j + 2
            c, d = a + segments + 1, b + segments + 1
            side = materials[1] if j < segments // 2 else materials[0]  # sin(phi) > 0: x > 0
            for tri in ((a, c, d), (a, d, b)):
                if len(set(tri)) == 3:
                    faces[side].append("f " + " ".join(corner.format(k) for k in tri))
    for name, rows in faces.items():
        lines += [f"usemtl {name}", *rows]
    path.write_text("\n".join(lines) + "\n")
    return path
