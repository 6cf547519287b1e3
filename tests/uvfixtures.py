"""A textured glTF quad the tests write byte by byte with the texture coordinates they choose:
several uv sets (TEXCOORD_0, TEXCOORD_1, ...), the set the base-colour texture names, and its
sampler. As a GLB (everything embedded) or a .gltf with its buffer and image beside it."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
from materialfixtures import png_bytes

#: The quad's corners (bottom-left, bottom-right, top-right, top-left), facing +z.
POSITIONS = np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]],
                     dtype=np.float32)
#: glTF uvs (v down) putting the image upright on the quad, once.
UPRIGHT = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], dtype=np.float32)


def quadrants(top_left, top_right, bottom_left, bottom_right, size: int = 4) -> np.ndarray:
    """An (size, size, 4) image of four colours, one a quarter (rows top-first)."""
    image = np.zeros((size, size, 4), np.uint8)
    half = size // 2
    image[:half, :half], image[:half, half:] = top_left, top_right
    image[half:, :half], image[half:, half:] = bottom_left, bottom_right
    return image


def write_uv_quad(path: Path, texture: np.ndarray, uv_sets: list[np.ndarray],
                  tex_coord: int | None = None, sampler: dict | None = None,
                  name: str = "quad", material: dict | None = None,
                  info_extensions: dict | None = None) -> Path:
    """One quad, one material ``name`` whose baseColorTexture is ``texture`` placed by
    TEXCOORD_``tex_coord`` (None: the texCoord field left out); ``uv_sets`` are the
    primitive's TEXCOORD_0, TEXCOORD_1, ... A ``.gltf`` path also writes ``quad.bin`` and
    ``quad.png`` beside it. ``material`` adds fields to the material ("alphaMode": ...);
    ``info_extensions`` are the base-colour textureInfo's extensions (and extensionsUsed)."""
    gltf = path.suffix.lower() == ".gltf"
    blob = bytearray()
    views: list[dict] = []
    accessors: list[dict] = []

    def add(data: bytes) -> int:
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        blob.extend(data)
        return len(views) - 1

    def accessor(array: np.ndarray, kind: str, component: int, **extra: object) -> int:
        accessors.append({"bufferView": add(array.tobytes()), "componentType": component,
                          "count": len(array), "type": kind, **extra})
        return len(accessors) - 1

    attributes = {"POSITION": accessor(POSITIONS, "VEC3", 5126, min=POSITIONS.min(0).tolist(),
                                       max=POSITIONS.max(0).tolist())}
    for number, uvs in enumerate(uv_sets):
        attributes[f"TEXCOORD_{number}"] = accessor(np.asarray(uvs, np.float32), "VEC2", 5126)
    indices = accessor(np.array([0, 1, 2, 0, 2, 3], np.uint16), "SCALAR", 5123)
    info: dict = {"index": 0}
    if tex_coord is not None:
        info["texCoord"] = tex_coord
    if info_extensions:
        info["extensions"] = info_extensions
    texture_entry: dict = {"source": 0}
    if sampler is not None:
        texture_entry["sampler"] = 0
    if gltf:
        (path.parent / "quad.png").write_bytes(png_bytes(texture))
        image: dict = {"uri": "quad.png"}
    else:
        image = {"bufferView": add(png_bytes(texture)), "mimeType": "image/png"}
    while len(blob) % 4:
        blob.append(0)
    buffer: dict = {"byteLength": len(blob)}
    if gltf:
        (path.parent / "quad.bin").write_bytes(bytes(blob))
        buffer["uri"] = "quad.bin"
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": indices,
                                    "material": 0}]}],
        "materials": [{"name": name, "pbrMetallicRoughness": {
            "baseColorTexture": info, "metallicFactor": 0.0}, **(material or {})}],
        "textures": [texture_entry], "images": [image], "accessors": accessors,
        "bufferViews": views, "buffers": [buffer]}
    if sampler is not None:
        document["samplers"] = [sampler]
    if info_extensions:
        document["extensionsUsed"] = list(info_extensions)
    text = json.dumps(document).encode()
    if gltf:
        path.write_bytes(text)
        return path
    text += b" " * (-len(text) % 4)
    body = (struct.pack("<II", len(text), 0x4E4F534A) + text
            + struct.pack("<II", len(blob), 0x004E4942) + bytes(blob))
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
    return path
