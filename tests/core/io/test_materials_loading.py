"""Loading materials: every material of a GLB/OBJ with its own colour, texture, alpha mode,
sidedness, sampler and MTL options; warnings that name the material and the file; and the
memory estimate counting every texture and external buffer."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from materialfixtures import Quad, checker, png_bytes, solid, write_glb, write_two_material_obj

from celviewer.core.errors import MeshLoadError
from celviewer.core.io import preflight, read_mesh
from celviewer.core.io.assets import BYTES_PER_PIXEL, companion_bytes

RED, GREEN = (255, 0, 0, 255), (0, 255, 0, 255)


def test_glb_materials_keep_their_own_fields(tmp_path: Path) -> None:
    path = write_glb(tmp_path / "m.glb", [
        Quad((-1, 0, 0), texture=solid(RED), name="skin", color=(1.0, 0.5, 0.25, 1.0),
             double_sided=True, sampler={"wrapS": 33071, "wrapT": 33648, "magFilter": 9728}),
        Quad((1, 0, 0), texture=checker(), name="lace", alpha_mode="MASK", alpha_cutoff=0.3),
        Quad((0, 1, 0), name="glass", alpha_mode="BLEND", color=(0.2, 0.4, 0.6, 0.5))])
    source = read_mesh(path)
    by_name = {m.name: m for m in source.materials}
    assert set(by_name) == {"skin", "lace", "glass"}
    skin, lace, glass = by_name["skin"], by_name["lace"], by_name["glass"]
    assert skin.color == (1.0, 0.5, 0.25, 1.0) and skin.double_sided
    assert skin.wrap == ("clamp", "mirror") and skin.filter == "nearest"
    assert skin.texture is not None and (skin.texture[..., :3] == (255, 0, 0)).all()
    assert lace.alpha_mode == "MASK" and lace.alpha_cutoff == pytest.approx(0.3)
    assert not lace.double_sided and lace.wrap == ("repeat", "repeat")
    assert glass.alpha_mode == "BLEND" and glass.texture is None
    # faces are grouped by material: the runs cover every face once, in order
    spans = source.material_spans
    assert sum(count for _, _, count in spans) == len(source.faces)
    assert [first for _, first, _ in spans] == [0, 2, 4]


def test_obj_materials_take_kd_map_kd_d_and_map_d(tmp_path: Path) -> None:
    alpha = np.zeros((4, 4, 4), np.uint8)
    alpha[..., 3] = 255
    alpha[:, :2] = (255, 255, 255, 255)
    (tmp_path / "alpha.png").write_bytes(png_bytes(alpha[..., :3]))
    path = write_two_material_obj(tmp_path, solid(RED), solid(GREEN), name="cut")
    mtl = (tmp_path / "cut.mtl").read_text()
    mtl = mtl.replace("newmtl right\nKd 1 1 1", "newmtl right\nKd 0.5 1 1\nd 0.4") \
        .replace("map_Kd left.png", "map_Kd -s 2 3 left.png\nmap_d alpha.png")
    (tmp_path / "cut.mtl").write_text(mtl)
    source = read_mesh(path)
    left, right = sorted(source.materials, key=lambda m: m.name)
    assert left.alpha_mode == "MASK" and left.uv_scale == (2.0, 3.0)
    assert left.texture is not None and left.texture[0, 0, 3] == 255 and \
        left.texture[0, 3, 3] == 0 and (left.texture[..., :3] == (255, 0, 0)).all()
    assert right.alpha_mode == "MASK" and right.color == pytest.approx((0.5, 1.0, 1.0, 0.4))
    # d 0.4 is below the cut-off: that material is not drawn, and the warning says so
    assert source.warnings == ["cut.obj: the alpha of material right (alpha 0.4, below its "
                               "cut-off 0.5) cuts away all of its faces, so they are not "
                               "drawn."]


def test_unreadable_textures_warn_with_the_material_and_the_file(tmp_path: Path) -> None:
    path = write_two_material_obj(tmp_path, solid(RED), solid(GREEN), name="broken")
    (tmp_path / "right.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    (tmp_path / "left.png").unlink()
    source = read_mesh(path)
    text = " ".join(source.warnings)
    assert "left.png was not found" in text and "material left is drawn with its colour" in text
    assert "right.png is not a readable image" in text
    assert "material right is drawn with its colour" in text
    assert all(m.texture is None for m in source.materials)


def test_gltf_missing_image_names_its_material(tmp_path: Path) -> None:
    buffer = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<6f", 0, 0, 1, 0, 0, 1)
    (tmp_path / "tri.bin").write_bytes(buffer)
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1},
                                    "material": 0}]}],
        "materials": [{"name": "paint", "pbrMetallicRoughness": {
            "baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0}], "images": [{"uri": "gone.png"}],
        "buffers": [{"uri": "tri.bin", "byteLength": len(buffer)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}]}
    (tmp_path / "tri.gltf").write_text(json.dumps(document))
    source = read_mesh(tmp_path / "tri.gltf")
    assert any("gone.png was not found" in w and "material paint" in w for w in source.warnings)


def test_memory_estimate_counts_textures_and_external_buffers(tmp_path: Path,
                                                              monkeypatch) -> None:
    big = solid(RED, size=256)
    path = write_two_material_obj(tmp_path, big, big, name="big")
    extra = companion_bytes(path, ".obj", path.read_bytes())
    assert extra >= 2 * BYTES_PER_PIXEL * 256 * 256
    glb = write_glb(tmp_path / "big.glb", [Quad((0, 0, 0), texture=big)])
    assert companion_bytes(glb, ".glb", b"") >= BYTES_PER_PIXEL * 256 * 256
    # the file alone fits in what is free; with its two textures it does not
    room = int(path.stat().st_size * 9.0 + extra / 2)
    monkeypatch.setattr(preflight, "available_memory", lambda: room)
    with pytest.raises(MeshLoadError, match="with its textures and buffers"):
        read_mesh(path)
