"""Valid files that look odd must load, with a warning where something was ignored; numbers at
the edge of what floats hold give one sentence or load, never numpy's RuntimeWarnings; OBJ
relative indices are read as the format says.

The generators vary what makes each file odd (how many bytes pad a binary STL, how much
whitespace follows a text STL, where an OFF file puts its counts, which accessor is sparse), so
the tests cover the class rather than one example.
"""

from __future__ import annotations

import base64
import json
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest

from celviewer.core.errors import MeshLoadError, SessionError
from celviewer.core.io import load_mesh, read_mesh
from celviewer.options import Settings, cli_options
from celviewer.session import load_session, save_session

TRIANGLES = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0.5], [0, 1, 0]]],
                     "<f4")


def binary_stl(triangles: np.ndarray) -> bytes:
    rows = b"".join(b"\0" * 12 + t.tobytes() + b"\0\0" for t in triangles)
    return b"exported".ljust(80, b"\0") + struct.pack("<I", len(triangles)) + rows


def text_stl(triangles: np.ndarray) -> str:
    facets = "".join("facet normal 0 0 1\n outer loop\n" + "".join(
        f"  vertex {x} {y} {z}\n" for x, y, z in t) + " endloop\nendfacet\n" for t in triangles)
    return f"solid part\n{facets}endsolid part\n"


def _extent(path: Path) -> tuple[int, np.ndarray]:
    source = read_mesh(path)
    return len(source.faces), np.ptp(source.positions, axis=0)


@pytest.mark.parametrize("extra", [1, 2, 49, 51, 4096])
def test_binary_stl_with_bytes_after_the_last_triangle(tmp_path: Path, extra: int) -> None:
    path = tmp_path / "padded.stl"
    path.write_bytes(binary_stl(TRIANGLES) + bytes(range(256)) * (extra // 256) + b"\n" * (
        extra % 256))
    source = read_mesh(path)
    assert len(source.faces) == 2
    plural = "byte" if extra == 1 else "bytes"
    assert source.warnings == [f"padded.stl: has {extra} {plural} after its last triangle, "
                               f"which were ignored."]


@pytest.mark.parametrize("padding", [" " * 8192, "\n" * 5000, "\r\n\t " * 30_000])
def test_text_stl_with_whitespace_after_endsolid(tmp_path: Path, padding: str) -> None:
    path = tmp_path / "padded.stl"
    path.write_text(text_stl(TRIANGLES) + padding)
    source = read_mesh(path)
    assert len(source.faces) == 2 and source.warnings == []


@pytest.mark.parametrize("header", ["OFF 4 2 0\n", "OFF 4 2 0 # counts here\n",
                                    "# made by hand\nOFF\t4 2 0\n", "COFF 4 2 0\n"])
def test_off_with_its_counts_on_the_keyword_line(tmp_path: Path, header: str) -> None:
    colour = " 255 0 0 255" if header.startswith("C") else ""
    body = "".join(f"{x} {y} {z}{colour}\n" for x, y, z in
                   [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0.5)])
    path = tmp_path / "counts.off"
    path.write_text(header + body + "3 0 1 2\n3 1 3 2\n")
    plain = tmp_path / "plain.off"
    keyword = "COFF" if header.startswith("C") else "OFF"
    plain.write_text(f"{keyword}\n4 2 0\n" + body + "3 0 1 2\n3 1 3 2\n")
    count, extent = _extent(path)
    assert count == 2 and (count, extent.tolist()) == (_extent(plain)[0],
                                                       _extent(plain)[1].tolist())


def _sparse_gltf(base: bool, glb: bool) -> bytes:
    """A triangle whose positions come from a sparse accessor: over no buffer view (all zeros
    plus the sparse values) or over a base view of wrong values."""
    positions = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0]], "<f4").tobytes()
    wrong = np.zeros((3, 3), "<f4").tobytes()
    indices = np.array([0, 1, 2], "<u2").tobytes() + b"\0\0"
    order = np.array([1, 2], "<u1").tobytes() + b"\0\0"  # only vertices 1 and 2 are set
    blob = indices + order + positions[12:] + wrong
    accessor = {"componentType": 5126, "count": 3, "type": "VEC3", "max": [2, 3, 0],
                "min": [0, 0, 0], "sparse": {"count": 2, "indices": {
                    "bufferView": 1, "componentType": 5121}, "values": {"bufferView": 2}}}
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": 6},
             {"buffer": 0, "byteOffset": 8, "byteLength": 2},
             {"buffer": 0, "byteOffset": 12, "byteLength": 24},
             {"buffer": 0, "byteOffset": 36, "byteLength": 36}]
    if base:
        accessor["bufferView"] = 3
    document = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
                "nodes": [{"mesh": 0}], "meshes": [{"primitives": [
                    {"attributes": {"POSITION": 1}, "indices": 0}]}],
                "accessors": [{"bufferView": 0, "componentType": 5123, "count": 3,
                               "type": "SCALAR"}, accessor],
                "bufferViews": views, "buffers": [{"byteLength": len(blob)}]}
    if not glb:
        document["buffers"][0]["uri"] = ("data:application/octet-stream;base64,"
                                         + base64.b64encode(blob).decode())
        return json.dumps(document).encode()
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    body = (struct.pack("<II", len(text), 0x4E4F534A) + text
            + struct.pack("<II", len(blob), 0x004E4942) + blob)
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


@pytest.mark.parametrize("base", [False, True], ids=["zeros", "base view"])
@pytest.mark.parametrize("glb", [True, False], ids=["glb", "gltf"])
def test_gltf_positions_from_a_sparse_accessor(tmp_path: Path, base: bool, glb: bool) -> None:
    path = tmp_path / ("sparse.glb" if glb else "sparse.gltf")
    path.write_bytes(_sparse_gltf(base, glb))
    source = read_mesh(path)
    assert len(source.faces) == 1
    original = source.positions / source.scale + source.center
    assert np.allclose(sorted(map(tuple, original)), [(0, 0, 0), (0, 3, 0), (2, 0, 0)],
                       atol=1e-5)


def test_a_session_with_a_byte_order_mark(tmp_path: Path) -> None:
    settings = Settings()
    settings.camera.fov = 33.0
    save_session(settings, tmp_path / "s.json")
    data = (tmp_path / "s.json").read_bytes()
    (tmp_path / "bom.json").write_bytes(b"\xef\xbb\xbf" + data)
    assert load_session(tmp_path / "bom.json").camera.fov == 33.0


@pytest.mark.parametrize("scale", [1e-40, 1e-300, 1e-12, 1e30])
def test_tiny_and_huge_coordinates_load_silently(tmp_path: Path, scale: float) -> None:
    path = tmp_path / "scaled.obj"
    path.write_text("".join(f"v {x * scale!r} {y * scale!r} {z * scale!r}\n"
                            for x, y, z in TRIANGLES.reshape(-1, 3).tolist())
                    + "f 1 2 3\nf 4 5 6\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any RuntimeWarning fails the test
        mesh = load_mesh(path)
    assert np.isfinite(mesh.positions).all() and mesh.triangle_count == 2
    assert np.linalg.norm(mesh.positions, axis=1).max() == pytest.approx(1.0, abs=1e-5)


def test_coordinates_too_small_to_tell_apart_give_one_sentence(tmp_path: Path) -> None:
    path = tmp_path / "dust.obj"
    path.write_text("v 0 0 0\nv 1e-320 0 0\nv 0 1e-320 0\nf 1 2 3\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(Exception) as caught:
            load_mesh(path)
    assert str(caught.value).startswith("dust.obj: ") and "\n" not in str(caught.value)


@pytest.mark.parametrize(("text", "expected"), [
    # relative indices count back from the face's own line, even when vertices follow it
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 9 9 9\nv 9 8 9\nv 8 9 9\n", [(0, 1, 2)]),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3/-1 -2/-1 -1/-1\nvt 0 0\nv 5 5 5\n", [(0, 1, 2)]),
])
def test_relative_obj_indices_are_read_as_the_format_says(tmp_path: Path, text: str,
                                                          expected: list) -> None:
    if "vt" in text:
        text = "vt 0 0\n" + text
    path = tmp_path / "relative.obj"
    path.write_text(text)
    source = read_mesh(path)
    original = source.positions / source.scale + source.center
    corners = {tuple(np.round(original[i], 3)) for i in source.faces[0]}
    assert corners == {(0, 0, 0), (1, 0, 0), (0, 1, 0)}, corners
    assert source.warnings == []


@pytest.mark.parametrize("reach", [3, 4, 6])
def test_a_relative_index_pointing_forward_warns(tmp_path: Path, reach: int) -> None:
    path = tmp_path / "forward.obj"
    path.write_text(f"v 0 0 0\nv 1 0 0\nf -1 -2 -{reach}\nv 0 1 0\nv 2 2 0\nv 3 0 1\n"
                    "v 0 0 4\n")
    source = read_mesh(path)
    assert len(source.warnings) == 1 and source.warnings[0].startswith(
        "forward.obj: line 3 uses a relative (negative) index"), source.warnings


def _every_number_field() -> list[tuple[str, ...]]:
    numbers = []
    for option in cli_options():
        if option.type in (int, float, int | None, float | None):
            numbers.append(option.path)
    return numbers


@pytest.mark.parametrize("path", _every_number_field(), ids=".".join)
def test_a_session_integer_too_large_for_a_float(tmp_path: Path, path: tuple[str, ...]) -> None:
    document: dict = {"format": "celviewer-session", "version": 1}
    node = document
    for key in path[:-1]:
        node = node.setdefault(key, {})
    node[path[-1]] = 10**400
    file = tmp_path / "s.json"
    file.write_text(json.dumps(document))
    try:
        load_session(file)
    except SessionError as error:
        message = str(error)
        assert message.startswith("s.json: ") and len(message) < 200, message


def test_an_mtl_with_a_byte_order_mark_keeps_its_first_material(tmp_path: Path) -> None:
    (tmp_path / "bom.mtl").write_bytes(b"\xef\xbb\xbfnewmtl red\nKd 1 0 0\n")
    (tmp_path / "bom.obj").write_text("mtllib bom.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                      "f 1 2 3\nusemtl other\nv 5 5 5\nv 6 5 5\nv 5 6 5\n"
                                      "f 4 5 6\n")
    source = read_mesh(tmp_path / "bom.obj")
    assert source.colors is not None
    assert any(np.allclose(row, (1, 0, 0, 1)) for row in source.colors)


# --- OBJ/MTL as real exporters write them --------------------------------------------------

QUAD_OBJ = ("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "usemtl {first}\nf 1/1 2/2 3/3\nusemtl {second}\nf 1/1 3/3 4/4\n")


def _two_materials(folder: Path, mtl: str) -> Path:
    (folder / "model.mtl").write_text(mtl)
    path = folder / "model.obj"
    path.write_text("mtllib model.mtl\n" + QUAD_OBJ.format(first="a", second="b"))
    return path


@pytest.mark.parametrize(("mtl", "alphas", "warned"), [
    # MeshLab: Tr 1 (meant as opacity) on every material, no d
    ("newmtl a\nKd 1 0 0\nTr 1.000000\nnewmtl b\nKd 0 1 0\nTr 1.000000\n", (1.0, 1.0), None),
    ("newmtl a\nKd 1 0 0\nTr 1\nnewmtl b\nKd 0 1 0\nTr 1\nillum 2\n", (1.0, 1.0), None),
    # the MTL specification's Tr (1 - d): opaque, and a half transparent one
    ("newmtl a\nTr 0\nnewmtl b\nTr 0.0\n", (1.0, 1.0), None),
    ("newmtl a\nTr 0.4\nnewmtl b\nTr 0\n", (0.6, 1.0), None),
    # Tr 1 beside a material it does not make transparent: read as the specification says,
    # and the material it cuts away is named
    ("newmtl a\nTr 1\nnewmtl b\nTr 0.2\n", (0.0, 0.8), "material a (alpha 0"),
    # d is preferred where both are given
    ("newmtl a\nd 1\nTr 1\nnewmtl b\nd 1\nTr 1\n", (1.0, 1.0), None),
    # d 0 everywhere: nothing is drawn, and the warning says why
    ("newmtl a\nd 0\nnewmtl b\nd 0.1\n", (0.0, 0.1), "cuts away every face"),
], ids=["meshlab", "meshlab-illum", "spec-opaque", "spec-partial", "mixed", "d-wins",
        "all-gone"])
def test_mtl_tr_survives_both_conventions(tmp_path: Path, mtl: str,
                                          alphas: tuple[float, float], warned: str | None
                                          ) -> None:
    source = read_mesh(_two_materials(tmp_path, mtl))
    by_name = {material.name: material for material in source.materials}
    assert (by_name["a"].color[3], by_name["b"].color[3]) == pytest.approx(alphas)
    for material in source.materials:
        assert material.alpha_mode == ("OPAQUE" if material.color[3] == 1.0 else "MASK")
    if warned is None:
        assert source.warnings == []
    else:
        assert len(source.warnings) == 1 and warned in source.warnings[0], source.warnings
        assert source.warnings[0].startswith("model.obj: the alpha of ")


def _texture(path: Path, colour: tuple[int, int, int]) -> None:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", (4, 4), colour).save(path)


@pytest.mark.parametrize(("written", "stored"), [
    (".\\skin.png", "skin.png"),
    ("maps\\skin.png", "maps/skin.png"),
    (".\\maps\\skin.png", "maps/skin.png"),
    ("SKIN.PNG", "skin.png"),
    ("Maps\\Skin.png", "maps/skin.png"),
    ("C:\\Users\\artist\\Desktop\\model\\maps\\skin.png", "maps/skin.png"),
    ("/home/artist/model/Maps/Skin.png", "maps/skin.png"),
    ("-s 1 1 maps\\skin.png", "maps/skin.png"),
])
def test_texture_paths_from_windows_and_other_cases_find_the_file(tmp_path: Path, written: str,
                                                                   stored: str) -> None:
    _texture(tmp_path / stored, (200, 40, 40))
    (tmp_path / "MODEL.MTL").write_text(f"newmtl a\nKd 1 1 1\nmap_Kd {written}\n")
    path = tmp_path / "model.obj"
    path.write_text("mtllib model.mtl\n" + QUAD_OBJ.format(first="a", second="a"))
    source = read_mesh(path)
    assert source.warnings == []
    texture = source.materials[0].texture
    assert texture is not None and tuple(texture[0, 0, :3]) == (200, 40, 40)
    assert source.materials[0].texture_name == "skin.png" or \
        source.materials[0].texture_name.lower().endswith("skin.png")


def test_a_windows_path_out_of_the_folder_is_not_followed(tmp_path: Path) -> None:
    _texture(tmp_path / "private" / "photo.png", (1, 2, 3))
    folder = tmp_path / "model"
    folder.mkdir()
    (folder / "model.mtl").write_text("newmtl a\nmap_Kd ..\\private\\photo.png\n")
    path = folder / "model.obj"
    path.write_text("mtllib model.mtl\n" + QUAD_OBJ.format(first="a", second="a"))
    source = read_mesh(path)
    assert source.materials[0].texture is None
    assert len(source.warnings) == 1 and "photo.png" in source.warnings[0]


# --- tiny but legal geometry -----------------------------------------------------------------


def _small_triangles(count: int, size: float, seed: int) -> list[str]:
    rng = np.random.default_rng(seed)
    lines = []
    for corner in rng.random((count, 3)):
        for step in ((0, 0, 0), (size, 0, 0), (0, size, size / 2)):
            x, y, z = corner + step
            lines.append(f"v {x:.12g} {y:.12g} {z:.12g}")
    return lines


@pytest.mark.parametrize(("size", "specks", "far"), [
    (1e-4, 0, 1.0), (1e-4, 2, 1.0), (1e-6, 3, 1.0), (1e-2, 2, 1e4), (1e-3, 7, 1e3)])
def test_small_faces_load_and_only_faces_of_no_area_are_dropped(tmp_path: Path, size: float,
                                                                specks: int, far: float) -> None:
    """Many small triangles over a unit box, plus ``specks`` faces of no area (three equal
    corners, or three on a line) up to ``far`` away: the small ones are the mesh."""
    count = 50
    lines = _small_triangles(count, size, seed=specks)
    faces = [f"f {3 * k + 1} {3 * k + 2} {3 * k + 3}" for k in range(count)]
    for k in range(specks):
        base = len(lines)
        point = (far * (1 + k), -far, far / 2)
        if k % 2:  # on a line
            lines += [f"v {point[0] + t} {point[1]} {point[2]}" for t in (0, 1, 2)]
        else:  # at one point
            lines += [f"v {point[0]} {point[1]} {point[2]}"] * 3
        faces.append(f"f {base + 1} {base + 2} {base + 3}")
    path = tmp_path / "small.obj"
    path.write_text("\n".join(lines + faces) + "\n")
    source = read_mesh(path)
    assert len(source.faces) == count
    # the small faces set the scale: they span the unit sphere, the specks are gone
    assert np.ptp(source.positions, axis=0).max() > 1.0
    if specks:
        assert source.warnings == [f"small.obj: {specks} of its {count + specks} faces have no "
                                   f"area (their corners are on one line or at one point), so "
                                   f"they were left out."]
    else:
        assert source.warnings == []


def test_faces_that_all_have_no_area_are_still_refused(tmp_path: Path) -> None:
    path = tmp_path / "lines.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 5 5 5\nf 1 2 3\nf 4 4 4\n")
    with pytest.raises(MeshLoadError, match="all 2 of its faces have zero area"):
        read_mesh(path)
