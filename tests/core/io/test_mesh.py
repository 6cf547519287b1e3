"""The mesh loader and the render-mesh builder: real models, formats, bad files, adjacency."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from PIL import Image

from celviewer.core.errors import MeshLoadError
from celviewer.core.io import (
    SUPPORTED_EXTENSIONS,
    build_render_mesh,
    load_mesh,
    read_mesh,
)

from meshcheck import assert_unit, welded_count

# --- helpers ---------------------------------------------------------------------------------


# --- real models -----------------------------------------------------------------------------


def test_suzanne_keeps_its_normals(meshes_dir: Path) -> None:
    source = read_mesh(meshes_dir / "suzanne.obj")
    assert source.name == "suzanne.obj"
    assert source.normals is not None and source.normals.shape == source.positions.shape
    render = build_render_mesh(source)
    # the file's normals are kept: no splitting, same normals (normalised)
    assert render.vertex_count == len(source.positions)
    expected = source.normals / np.linalg.norm(source.normals, axis=1, keepdims=True)
    np.testing.assert_allclose(render.normals, expected, atol=1e-5)
    assert_unit(render.smooth_normals)


def test_spot_with_texture(meshes_dir: Path) -> None:
    source = read_mesh(meshes_dir / "spot.obj", texture=meshes_dir / "spot_texture.png")
    assert source.uvs is not None and source.uvs.shape == (len(source.positions), 2)
    assert source.uvs.dtype == np.float32
    # the file's vt values as they are (OBJ is already OpenGL convention; a few leave 0..1)
    file_uvs = trimesh.load(meshes_dir / "spot.obj", process=False).visual.uv
    np.testing.assert_allclose(np.sort(source.uvs, axis=0), np.sort(file_uvs, axis=0), atol=1e-6)
    assert source.texture is not None and source.texture.shape == (1024, 1024, 4)
    assert source.texture.dtype == np.uint8
    assert source.texture_name == "spot_texture.png"
    render = build_render_mesh(source)
    assert render.uvs is not None and render.texture is source.texture
    # each corner keeps its uv through the split
    np.testing.assert_array_equal(render.uvs[render.faces], source.uvs[source.faces])
    # texture rows are top-first, as in the file
    image = np.asarray(Image.open(meshes_dir / "spot_texture.png").convert("RGBA"))
    np.testing.assert_array_equal(source.texture, image)


@pytest.mark.parametrize("name", ["suzanne.obj", "fandisk.obj", "spot.obj"])
def test_normalised_into_unit_sphere(meshes_dir: Path, name: str) -> None:
    source = read_mesh(meshes_dir / name)
    radius = np.linalg.norm(source.positions.astype(np.float64), axis=1)
    assert abs(radius.max() - 1.0) < 1e-5
    low, high = source.positions.min(axis=0), source.positions.max(axis=0)
    np.testing.assert_allclose((low + high) / 2, 0.0, atol=1e-6)
    assert source.positions.dtype == np.float32 and source.faces.dtype == np.uint32
    # original = positions / scale + center
    original = trimesh.load(meshes_dir / name, process=False)
    restored = source.positions.astype(np.float64) / source.scale + source.center
    np.testing.assert_allclose(np.sort(restored, axis=0), np.sort(original.vertices, axis=0),
                               atol=1e-5 * np.ptp(original.vertices))


# --- the builder on small meshes -------------------------------------------------------------


def test_mirrored_scene_node_keeps_faces_outward(tmp_path: Path) -> None:
    scene = trimesh.Scene()
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    mirror[:3, 3] = [3.0, 0.0, 0.0]
    scene.add_geometry(trimesh.creation.icosphere(subdivisions=2), transform=mirror)
    scene.add_geometry(trimesh.creation.icosphere(subdivisions=2))
    scene.export(tmp_path / "two.glb")
    render = load_mesh(tmp_path / "two.glb", crease_angle=0.0)
    assert render.triangle_count == 2 * 320
    # both spheres are there, side by side, and every normal points away from its centre
    centre = np.where(render.positions[:, :1] > 0, [[0.5, 0, 0]], [[-0.5, 0, 0]])
    outward = np.einsum("ij,ij->i", render.normals, render.positions - centre)
    assert (outward > 0).all()


# --- the grouping primitives (paths that real meshes rarely reach) ---------------------------


# --- formats ---------------------------------------------------------------------------------


def _box() -> trimesh.Trimesh:
    return trimesh.creation.box(extents=(2.0, 1.0, 0.5))


def _checker(width: int = 8, height: int = 4) -> Image.Image:
    rng = np.random.default_rng(5)
    return Image.fromarray(rng.integers(0, 255, (height, width, 3), dtype=np.uint8))


def _textured_box(image: Image.Image) -> trimesh.Trimesh:
    box = _box()
    uv = np.random.default_rng(6).random((len(box.vertices), 2))
    return trimesh.Trimesh(box.vertices, box.faces, process=False,
                           visual=trimesh.visual.TextureVisuals(uv=uv, image=image))


@pytest.mark.parametrize("suffix", [".stl", ".off", ".ply", ".obj", ".glb"])
def test_plain_formats_load(tmp_path: Path, suffix: str) -> None:
    box = _box()
    box.export(tmp_path / f"box{suffix}")
    source = read_mesh(tmp_path / f"box{suffix}")
    assert len(source.faces) == 12
    assert welded_count(source.positions) == 8
    assert abs(np.linalg.norm(source.positions, axis=1).max() - 1.0) < 1e-5
    render = build_render_mesh(source)
    assert render.vertex_count == 24 and render.triangle_count == 12


@pytest.mark.parametrize("suffix", [".ply", ".obj"])
def test_vertex_colours_survive(tmp_path: Path, suffix: str) -> None:
    box = _box()
    colors = np.random.default_rng(7).integers(0, 256, (8, 4), dtype=np.uint8)
    colors[:, 3] = 255
    box.visual.vertex_colors = colors
    box.export(tmp_path / f"painted{suffix}")
    source = read_mesh(tmp_path / f"painted{suffix}")
    assert source.colors is not None and source.colors.shape == (8, 4)
    assert source.colors.dtype == np.float32
    np.testing.assert_allclose(source.colors, colors / 255.0, atol=1 / 255)
    render = build_render_mesh(source)
    np.testing.assert_array_equal(render.colors[render.faces], source.colors[source.faces])


def test_no_colours_unless_the_file_has_them(tmp_path: Path) -> None:
    _box().export(tmp_path / "plain.ply")
    assert read_mesh(tmp_path / "plain.ply").colors is None


@pytest.mark.parametrize("suffix", [".glb", ".obj"])
def test_texture_survives(tmp_path: Path, suffix: str) -> None:
    image = _checker()
    box = _textured_box(image)
    box.export(tmp_path / f"textured{suffix}")
    source = read_mesh(tmp_path / f"textured{suffix}")
    assert source.texture is not None and source.texture.shape == (4, 8, 4)
    np.testing.assert_array_equal(source.texture[..., :3], np.asarray(image))
    assert source.uvs is not None
    # uvs keep the file's (OpenGL) convention: the same set as written
    np.testing.assert_allclose(np.sort(source.uvs, axis=0),
                               np.sort(box.visual.uv.astype(np.float32), axis=0), atol=1e-6)
    assert source.texture_name
    assert source.warnings == []


def test_an_embedded_texture_is_named_for_people(tmp_path: Path) -> None:
    _textured_box(_checker()).export(tmp_path / "crate.glb")
    name = read_mesh(tmp_path / "crate.glb").texture_name
    assert name is not None and name.endswith("(embedded in crate.glb)"), name


def test_obj_with_mtl_and_png_on_disk(tmp_path: Path) -> None:
    image = _checker()
    _textured_box(image).export(tmp_path / "model.obj")
    assert sorted(p.suffix for p in tmp_path.iterdir()) == [".mtl", ".obj", ".png"]
    source = read_mesh(tmp_path / "model.obj")
    assert source.texture_name is not None and source.texture_name.endswith(".png")
    assert source.texture is not None


def test_missing_texture_of_an_mtl_is_a_warning(tmp_path: Path) -> None:
    _textured_box(_checker()).export(tmp_path / "model.obj")
    for png in tmp_path.glob("*.png"):
        png.unlink()
    source = read_mesh(tmp_path / "model.obj")
    assert source.texture is None and source.uvs is not None
    assert len(source.warnings) == 1 and "model.obj" in source.warnings[0]
    assert "not found" in source.warnings[0]


def test_several_textures_are_all_kept(tmp_path: Path) -> None:
    scene = trimesh.Scene()
    big = trimesh.creation.icosphere(subdivisions=2)
    uv = np.random.default_rng(8).random((len(big.vertices), 2))
    big.visual = trimesh.visual.TextureVisuals(uv=uv, image=_checker(16, 16))
    small = _textured_box(_checker(8, 4))
    scene.add_geometry(big)
    transform = np.eye(4)
    transform[:3, 3] = [3, 0, 0]
    scene.add_geometry(small, transform=transform)
    scene.export(tmp_path / "parts.glb")
    source = read_mesh(tmp_path / "parts.glb")
    assert len(source.faces) == 320 + 12
    assert source.texture is not None and source.texture.shape == (16, 16, 4)
    # every material keeps its own texture now (the summary names the most used one)
    assert source.warnings == []
    shapes = sorted(m.texture.shape for m in source.materials if m.texture is not None)
    assert shapes == [(4, 8, 4), (16, 16, 4)]
    # node transforms are applied: the box sits to the right of the sphere
    assert np.ptp(source.positions[:, 0]) > 1.5 * np.ptp(source.positions[:, 1])


def test_multi_material_obj_without_textures_keeps_colours(tmp_path: Path) -> None:
    (tmp_path / "two.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n")
    (tmp_path / "two.obj").write_text(
        "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
        "usemtl red\nf 1 2 3\nusemtl blue\nf 2 4 3\n")
    source = read_mesh(tmp_path / "two.obj")
    assert source.colors is not None
    reds = source.colors[source.colors[:, 0] > 0.5]
    blues = source.colors[source.colors[:, 2] > 0.5]
    assert len(reds) == 3 and len(blues) == 3


def test_ply_triangle_strips(tmp_path: Path) -> None:
    # a quad as one strip: igea.ply and other scans store faces like this
    (tmp_path / "strip.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement tristrips 1\nproperty list int int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n4 0 1 2 3\n")
    source = read_mesh(tmp_path / "strip.ply")
    assert source.faces.tolist() == [[0, 1, 2], [2, 1, 3]]


def test_obj_that_is_not_utf8(tmp_path: Path) -> None:
    (tmp_path / "latin.obj").write_bytes(
        b"# mod\xe8le \xff\xfe\nmtllib latin.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl caf\xe9\n"
        b"f 1 2 3\n")
    (tmp_path / "latin.mtl").write_bytes(b"newmtl caf\xe9\nKd 1 0 0\n")
    source = read_mesh(tmp_path / "latin.obj")
    assert len(source.faces) == 1


def test_unreferenced_vertices_are_dropped(tmp_path: Path) -> None:
    (tmp_path / "stray.off").write_text("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n100 100 100\n3 0 1 2\n")
    source = read_mesh(tmp_path / "stray.off")
    assert len(source.positions) == 3
    assert np.linalg.norm(source.positions, axis=1).max() == pytest.approx(1.0, abs=1e-6)


def test_supported_extensions() -> None:
    assert set(SUPPORTED_EXTENSIONS) == {".obj", ".stl", ".ply", ".off", ".glb", ".gltf", ".vrm"}


def test_load_mesh_is_read_then_build(meshes_dir: Path) -> None:
    """The one-call path and its two steps agree (a consistency check; the next test says what
    either must produce)."""
    render = load_mesh(meshes_dir / "fandisk.obj", crease_angle=30.0)
    again = build_render_mesh(read_mesh(meshes_dir / "fandisk.obj"), 30.0)
    assert render.vertex_count == again.vertex_count
    np.testing.assert_array_equal(render.faces, again.faces)


def test_a_cube_loads_as_worked_out_by_hand(tmp_path: Path) -> None:
    """A 2-unit cube with a corner at (10, 0, 0): centred on (11, 1, 1) and scaled by
    1/sqrt(3), its corners land on (+-1/sqrt(3))^3. Every edge is a 90 degree crease, over
    30 degrees: each of the 6 sides gets its own 4 vertices (24) with the side's normal, 12
    triangles wound counter-clockwise seen from outside."""
    corners = [(10 + 2 * x, 2 * y, 2 * z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    # corner 4x + 2y + z; each side counter-clockwise seen from outside
    sides = [(4, 6, 7, 5), (0, 1, 3, 2), (2, 3, 7, 6), (0, 4, 5, 1), (1, 5, 7, 3), (0, 2, 6, 4)]
    lines = [f"v {x} {y} {z}" for x, y, z in corners]
    lines += [f"f {a + 1} {b + 1} {c + 1} {d + 1}" for a, b, c, d in sides]
    (tmp_path / "cube.obj").write_text("\n".join(lines) + "\n")
    cube = load_mesh(tmp_path / "cube.obj", crease_angle=30.0)
    third = 1 / math.sqrt(3)
    assert cube.vertex_count == 24 and cube.triangle_count == 12
    np.testing.assert_allclose(np.abs(cube.positions), third, atol=1e-6)
    # unit axis normals, each pointing out of its side: n . p = 1/sqrt(3)
    assert np.all(np.sort(np.abs(cube.normals), axis=1) == [0.0, 0.0, 1.0])
    np.testing.assert_allclose(np.einsum("ij,ij->i", cube.normals, cube.positions), third,
                               atol=1e-6)
    # four vertices per side normal
    _, counts = np.unique(cube.normals, axis=0, return_counts=True)
    assert list(counts) == [4] * 6
    # counter-clockwise from outside: the face normal (b - a) x (c - a) is the vertex normal
    a, b, c = (cube.positions[cube.faces[:, k]] for k in range(3))
    face_normals = np.cross(b - a, c - a)
    face_normals /= np.linalg.norm(face_normals, axis=1, keepdims=True)
    np.testing.assert_allclose(face_normals, cube.normals[cube.faces[:, 0]], atol=1e-6)


# --- bad input -------------------------------------------------------------------------------

_TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
_PLY_HEADER = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\n")

BAD_FILES: dict[str, tuple[str, bytes | str | None, str]] = {
    # id: (file name, content (None: do not create), words the message must contain)
    "missing": ("nothing.obj", None, "no such file"),
    "empty": ("empty.obj", b"", "empty"),
    "whitespace": ("blank.stl", " \n\t\r\n", "empty"),
    "unsupported": ("model.fbx", "data", ".obj"),
    "no extension": ("model", "data", "extension"),
    "garbage obj": ("noise.obj", bytes(range(256)) * 8, "no vertices"),
    "garbage ply": ("noise.ply", bytes(range(256)) * 8, "PLY"),
    "garbage glb": ("noise.glb", bytes(range(256)) * 8, "GLB"),
    "garbage off": ("noise.off", bytes(range(256)) * 8, "OFF"),
    "truncated stl": ("cut.stl", b"\0" * 80 + (1000).to_bytes(4, "little") + b"\0" * 500,
                      "1000 triangles"),
    "truncated ply": ("cut.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 100\n"
                      "property float x\nproperty float y\nproperty float z\nend_header\n"
                      "abc", "truncated"),
    "point cloud obj": ("cloud.obj", _TRI, "point cloud"),
    "point cloud ply": ("cloud.ply", _PLY_HEADER + "end_header\n0 0 0\n1 0 0\n0 1 0\n",
                        "point cloud"),
    "line set": ("lines.obj", _TRI + "l 1 2 3\n", "line set"),
    "nan": ("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", "NaN"),
    "infinite": ("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", "infinite"),
    "range obj": ("range.obj", _TRI + "f 1 2 9\n", "out of range"),
    "range off": ("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "out of range"),
    "range ply": ("range.ply", _PLY_HEADER + "element face 1\n"
                  "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                  "3 0 1 5\n", "out of range"),
    "no vertices": ("faces.obj", "f 1 2 3\n", "no vertices"),
    "one point": ("point.obj", "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3\n", "one point"),
    "gltf missing buffer": ("lost.gltf", '{"asset": {"version": "2.0"}, "buffers": '
                            '[{"uri": "lost.bin", "byteLength": 36}]}', "lost.bin"),
}


@pytest.mark.parametrize("case", list(BAD_FILES), ids=list(BAD_FILES))
def test_bad_files_give_one_clear_sentence(tmp_path: Path, case: str) -> None:
    file_name, content, words = BAD_FILES[case]
    path = tmp_path / file_name
    if isinstance(content, str):
        path.write_text(content)
    elif content is not None:
        path.write_bytes(content)
    with pytest.raises(MeshLoadError) as caught:
        read_mesh(path)
    message = str(caught.value)
    assert message.startswith(f"{file_name}: "), message
    assert words.lower() in message.lower(), message
    assert message.endswith(".") and "\n" not in message


def test_a_folder_is_not_a_mesh(tmp_path: Path) -> None:
    (tmp_path / "models.obj").mkdir()
    with pytest.raises(MeshLoadError, match=r"^models\.obj: is a folder"):
        read_mesh(tmp_path / "models.obj")


@pytest.fixture
def quad_obj(tmp_path: Path) -> Path:
    path = tmp_path / "quad.obj"
    path.write_text(_TRI + "v 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                    "f 1/1 2/2 3/3\nf 2/2 4/4 3/3\n")
    return path


def test_texture_option(quad_obj: Path, tmp_path: Path) -> None:
    # UVs without a material: trimesh's grey stand-in image is not a texture
    bare = read_mesh(quad_obj)
    assert bare.uvs is not None and bare.texture is None and bare.texture_name is None
    _checker().save(tmp_path / "skin.png")
    source = read_mesh(quad_obj, texture=tmp_path / "skin.png")
    assert source.texture is not None and source.texture.shape == (4, 8, 4)
    assert source.texture_name == "skin.png"


@pytest.mark.parametrize("case", ["missing", "folder", "corrupt", "truncated", "not an image"])
def test_bad_texture_names_the_image(quad_obj: Path, tmp_path: Path, case: str) -> None:
    texture = tmp_path / "skin.png"
    if case == "folder":
        texture.mkdir()
    elif case == "corrupt":
        texture.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 100)
    elif case == "truncated":
        buffer = tmp_path / "full.png"
        _checker(256, 256).save(buffer)
        texture.write_bytes(buffer.read_bytes()[:2000])
    elif case == "not an image":
        texture.write_text("hello")
    with pytest.raises(MeshLoadError, match=r"^skin\.png: "):
        read_mesh(quad_obj, texture=texture)


def test_texture_for_a_mesh_without_uvs(tmp_path: Path) -> None:
    (tmp_path / "bare.obj").write_text(_TRI + "f 1 2 3\n")
    _checker().save(tmp_path / "skin.png")
    with pytest.raises(MeshLoadError, match=r"^bare\.obj: .*UVs.*skin\.png"):
        read_mesh(tmp_path / "bare.obj", texture=tmp_path / "skin.png")


# --- property test ---------------------------------------------------------------------------


# --- fuzzing: a broken file is a MeshLoadError, never anything else --------------------------

_NUMBERS = st.sampled_from(["0", "1", "-1", "0.5", "2", "1e3", "nan", "inf", "-inf", "1e400",
                            "x", "", "3", "-2", "7"])
_INDICES = st.sampled_from(["1", "2", "3", "4", "-1", "-4", "0", "99", "1/1", "2/2/2", "3//1",
                            "1/9", "a", "", "4/4", "2/"])


@st.composite
def obj_texts(draw: st.DrawFn) -> str:
    lines = []
    for _ in range(draw(st.integers(0, 14))):
        kind = draw(st.sampled_from(["v", "v", "v", "vt", "vn", "f", "f", "l", "usemtl m",
                                     "mtllib none.mtl", "o part", "g group", "s 1", "#", "junk"]))
        if kind in ("v", "vt", "vn"):
            values = draw(st.lists(_NUMBERS, min_size=0, max_size=7))
        elif kind in ("f", "l"):
            values = draw(st.lists(_INDICES, min_size=0, max_size=5))
        else:
            values = []
        lines.append(" ".join([kind, *values]))
    return "\n".join(lines) + draw(st.sampled_from(["", "\n", "\r\n"]))


def _read_or_clean_error(path: Path) -> None:
    try:
        source = read_mesh(path)
    except MeshLoadError as error:
        assert str(error).startswith(f"{path.name}: "), str(error)
        return
    render = build_render_mesh(source)
    assert np.isfinite(render.normals).all() and np.isfinite(render.positions).all()


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=obj_texts())
def test_fuzzed_obj_loads_or_fails_cleanly(tmp_path: Path, text: str) -> None:
    path = tmp_path / "fuzz.obj"
    path.write_text(text)
    _read_or_clean_error(path)


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(suffix=st.sampled_from([".stl", ".ply", ".off", ".glb", ".gltf"]),
       cut=st.floats(0.0, 1.0), noise=st.binary(max_size=64))
def test_fuzzed_binary_files_fail_cleanly(tmp_path: Path, suffix: str, cut: float,
                                          noise: bytes) -> None:
    # a valid small file, cut short and with bytes spliced in
    good = tmp_path / f"good{suffix}"
    if suffix == ".gltf":
        trimesh.Scene(_textured_box(_checker())).export(good)
    else:
        _textured_box(_checker()).export(good)
    data = good.read_bytes()
    at = int(cut * len(data))
    path = tmp_path / f"fuzz{suffix}"
    path.write_bytes(data[:at] + noise + data[at + len(noise):])
    _read_or_clean_error(path)


@st.composite
def ascii_off_ply_texts(draw: st.DrawFn) -> tuple[str, str]:
    counts = " ".join(draw(st.lists(_NUMBERS, min_size=0, max_size=3)))
    rows = [" ".join(draw(st.lists(st.one_of(_NUMBERS, _INDICES), min_size=0, max_size=6)))
            for _ in range(draw(st.integers(0, 8)))]
    if draw(st.booleans()):
        return ".off", "\n".join(["OFF", counts, *rows]) + "\n"
    elements = draw(st.sampled_from([
        "element vertex {n}\nproperty float x\nproperty float y\nproperty float z\n",
        "element vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        "element face {m}\nproperty list uchar int vertex_indices\n",
        "element vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
        "element tristrips 1\nproperty list int int vertex_indices\n",
        "element face {m}\nproperty list uchar int vertex_indices\n"]))
    header = elements.format(n=draw(st.integers(0, 5)), m=draw(st.integers(0, 3)))
    return ".ply", "ply\nformat ascii 1.0\n" + header + "end_header\n" + "\n".join(rows) + "\n"


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=ascii_off_ply_texts())
# a strip list that makes no triangle (found by this test)
@example(case=(".ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
               "property float y\nproperty float z\nelement tristrips 1\n"
               "property list int int vertex_indices\nend_header\n0 0 0\n0\n"))
def test_fuzzed_off_and_ply_text_fail_cleanly(tmp_path: Path, case: tuple[str, str]) -> None:
    suffix, text = case
    path = tmp_path / f"fuzz{suffix}"
    path.write_text(text)
    _read_or_clean_error(path)


