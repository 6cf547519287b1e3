"""Outline normals baked for engines: the glTF names the attribute, and its values are the
averaged normals (every face around a position, across hard edges), in each convention's
encoding."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest
import trimesh

from celviewer.core.geometry.outline_normals import octahedron_decode, octahedron_encode
from celviewer.core.io import load_mesh
from celviewer.export.gltf_outline import outline_normals_glb

from paths import DATA


def _read(glb: bytes) -> tuple[dict, bytes]:
    magic, version, total = struct.unpack_from("<4sII", glb)
    assert (magic, version, total) == (b"glTF", 2, len(glb))
    length, kind = struct.unpack_from("<I4s", glb, 12)
    assert kind == b"JSON"
    document = json.loads(glb[20:20 + length])
    blength, bkind = struct.unpack_from("<I4s", glb, 20 + length)
    assert bkind == b"BIN\0"
    return document, glb[28 + length:28 + length + blength]


def _accessor(document: dict, binary: bytes, index: int) -> np.ndarray:
    accessor = document["accessors"][index]
    view = document["bufferViews"][accessor["bufferView"]]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[accessor["type"]]
    dtype = np.float32 if accessor["componentType"] == 5126 else np.uint32
    data = np.frombuffer(binary, dtype=dtype, count=accessor["count"] * width,
                         offset=view["byteOffset"])
    return data.reshape(accessor["count"], width)


def _expected(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The area-weighted mean of trimesh's face normals around each position, the mesh
    merged at equal positions (trimesh's merge, not ours)."""
    merged = trimesh.Trimesh(positions, faces, process=False)
    merged.merge_vertices(merge_tex=True, merge_norm=True)
    total = np.zeros((len(merged.vertices), 3))
    weighted = merged.face_normals * merged.area_faces[:, None]
    for corner in range(3):
        np.add.at(total, merged.faces[:, corner], weighted)
    total /= np.linalg.norm(total, axis=1, keepdims=True)
    index = {tuple(p): k for k, p in enumerate(np.asarray(merged.vertices).round(6))}
    return total[[index[tuple(p)] for p in positions.round(6)]]


@pytest.mark.parametrize(("convention", "attribute"), [
    ("tangent", "TANGENT"), ("color", "COLOR_0"), ("uv1", "TEXCOORD_1")])
def test_the_gltf_names_the_baked_attribute_and_holds_the_averaged_normals(convention,
                                                                          attribute):
    mesh = load_mesh(DATA / "meshes" / "fandisk.obj")  # hard edges: split render vertices
    assert len(mesh.positions) > len(np.unique(mesh.positions, axis=0))
    document, binary = _read(outline_normals_glb(mesh, convention))
    primitive = document["meshes"][0]["primitives"][0]
    assert attribute in primitive["attributes"]
    values = _accessor(document, binary, primitive["attributes"][attribute])
    positions = _accessor(document, binary, primitive["attributes"]["POSITION"])
    faces = _accessor(document, binary, primitive["indices"]).reshape(-1, 3)
    expected = _expected(positions.astype(np.float64), faces)
    if convention == "tangent":
        normals = values[:, :3]
        assert np.allclose(values[:, 3], 1.0)
    elif convention == "color":
        assert values.min() >= 0.0 and values.max() <= 1.0
        normals = values[:, :3] * 2.0 - 1.0
    else:
        assert values.shape[1] == 2
        normals = octahedron_decode(values)
    assert np.abs(normals - expected).max() < 1e-3
    # split copies of one position carry one outline normal: the hull does not crack
    _, first = np.unique(positions, axis=0, return_inverse=True)
    for group in np.unique(first.ravel())[:200]:
        rows = normals[first.ravel() == group]
        assert np.abs(rows - rows[0]).max() < 1e-6


def test_octahedron_round_trip() -> None:
    rng = np.random.default_rng(3)
    vectors = rng.normal(size=(1000, 3))
    vectors /= np.linalg.norm(vectors, axis=1, keepdims=True)
    assert np.abs(octahedron_decode(octahedron_encode(vectors)) - vectors).max() < 1e-5
