"""The mesh loader and the render-mesh builder: real models, formats, bad files, adjacency."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from celviewer.core import mesh as mesh_module
from celviewer.core.errors import MeshLoadError
from celviewer.core.mesh import (
    SUPPORTED_EXTENSIONS,
    RenderMesh,
    SourceMesh,
    build_render_mesh,
    load_mesh,
    read_mesh,
)

# --- helpers ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def meshes_dir(data_dir: Path) -> Path:
    return data_dir / "meshes"


def source_from_arrays(vertices: np.ndarray, faces: np.ndarray, *, uvs: np.ndarray | None = None,
                       normals: np.ndarray | None = None, name: str = "test") -> SourceMesh:
    """A SourceMesh straight from arrays (no file), for the builder."""
    positions = np.ascontiguousarray(vertices, dtype=np.float32)
    return SourceMesh(name=name, path=name, positions=positions,
                      faces=np.ascontiguousarray(faces, dtype=np.uint32),
                      normals=None if normals is None else np.asarray(normals, np.float32),
                      uvs=None if uvs is None else np.asarray(uvs, np.float32), colors=None,
                      texture=None, texture_name=None, center=np.zeros(3), scale=1.0)


def welded_count(positions: np.ndarray) -> int:
    return len(np.unique(positions, axis=0))


def assert_unit(vectors: np.ndarray) -> None:
    assert np.isfinite(vectors).all()
    np.testing.assert_allclose(np.linalg.norm(vectors, axis=1), 1.0, atol=1e-5)


def check_adjacency(render: RenderMesh) -> tuple[int, int]:
    """Check every adjacency entry against a slow reference over welded positions.

    Returns (edges with a neighbour, edges without).
    """
    positions = [tuple(p) for p in render.positions.tolist()]
    faces = render.faces.tolist()
    edge_faces: dict[frozenset, list[int]] = defaultdict(list)
    for f, tri in enumerate(faces):
        for k in range(3):
            edge = frozenset((positions[tri[k]], positions[tri[(k + 1) % 3]]))
            if len(edge) == 2:
                edge_faces[edge].append(f)
    with_neighbour = without = 0
    for f, tri in enumerate(faces):
        row = render.adjacency[f].tolist()
        assert row[0::2] == tri
        for k in range(3):
            a, b = positions[tri[k]], positions[tri[(k + 1) % 3]]
            given_vertex = row[2 * k + 1]
            own_opposite = tri[(k + 2) % 3]
            users = edge_faces.get(frozenset((a, b)), [])
            if len(users) == 2 and users[0] != users[1]:
                other = users[0] if users[1] == f else users[1]
                third = {positions[v] for v in faces[other]} - {a, b}
                assert positions[given_vertex] in third, (f, k)
                with_neighbour += 1
            else:
                assert given_vertex == own_opposite, (f, k)
                without += 1
    return with_neighbour, without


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


def test_fandisk_splits_normals_at_creases(meshes_dir: Path) -> None:
    source = read_mesh(meshes_dir / "fandisk.obj")
    assert source.normals is None
    welded = welded_count(source.positions)
    sharp = build_render_mesh(source, crease_angle=60.0)
    assert sharp.vertex_count > welded
    assert_unit(sharp.normals)
    # render vertices that share a position across a sharp crease have different normals
    _, first, counts = np.unique(sharp.positions, axis=0, return_index=True, return_counts=True)
    split_positions = sharp.positions[first[counts > 1]]
    assert len(split_positions) > 50
    probe = split_positions[0]
    at_probe = np.flatnonzero((sharp.positions == probe).all(axis=1))
    angles = np.degrees(np.arccos(np.clip(sharp.normals[at_probe] @ sharp.normals[at_probe].T,
                                          -1, 1)))
    assert angles.max() > 60.0
    # ...while the hull normals there are one
    assert np.ptp(sharp.smooth_normals[at_probe], axis=0).max() < 1e-6

    smooth = build_render_mesh(source, crease_angle=0.0)
    assert smooth.vertex_count == welded
    assert_unit(smooth.normals)
    np.testing.assert_allclose(smooth.normals, smooth.smooth_normals, atol=1e-6)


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


def test_uv_seams_and_creases_do_not_break_adjacency(meshes_dir: Path) -> None:
    # spot is closed but has UV seams (duplicated vertices); fandisk is closed with split normals
    for name in ("spot.obj", "fandisk.obj"):
        render = load_mesh(meshes_dir / name)
        own = render.adjacency[:, [4, 0, 2]]
        assert (render.adjacency[:, 1::2] != own).all(), name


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


def test_cube_crease_angle() -> None:
    cube = trimesh.creation.box()
    source = source_from_arrays(cube.vertices / math.sqrt(0.75), cube.faces)
    split = build_render_mesh(source, crease_angle=60.0)
    assert split.vertex_count == 24
    # every normal is one of the six axis directions
    assert np.allclose(np.abs(split.normals).max(axis=1), 1.0)
    assert np.allclose(np.abs(split.normals).sum(axis=1), 1.0)
    for angle in (0.0, -5.0, 100.0, 180.0):
        smooth = build_render_mesh(source, crease_angle=angle)
        assert smooth.vertex_count == 8
        # area-weighted over the corner's triangles: diagonal-ish, pointing out of the corner
        assert (smooth.normals * smooth.positions > 0.1).all()
    with pytest.raises(ValueError):
        build_render_mesh(source, crease_angle=float("nan"))


def test_triangle_soup_is_welded_for_drawing() -> None:
    cube = trimesh.creation.box()
    soup = cube.vertices[cube.faces.ravel()]  # what an STL holds: 36 separate corners
    source = source_from_arrays(soup, np.arange(36).reshape(12, 3))
    assert build_render_mesh(source, 60.0).vertex_count == 24
    assert build_render_mesh(source, 0.0).vertex_count == 8
    render = build_render_mesh(source, 60.0)
    np.testing.assert_array_equal(render.positions[render.faces], source.positions[source.faces])


def test_adjacency_closed_icosphere() -> None:
    sphere = trimesh.creation.icosphere(subdivisions=2)
    render = build_render_mesh(source_from_arrays(sphere.vertices, sphere.faces))
    with_neighbour, without = check_adjacency(render)
    assert without == 0 and with_neighbour == 3 * len(sphere.faces)
    # the neighbour across every edge is a different vertex from the own opposite one
    assert (render.adjacency[:, 1::2] != render.adjacency[:, [4, 0, 2]]).all()


def test_adjacency_open_mesh_uses_own_opposite() -> None:
    sphere = trimesh.creation.icosphere(subdivisions=2)
    keep = sphere.triangles_center[:, 2] < 0.3  # cut the cap off: a bowl with a rim
    render = build_render_mesh(source_from_arrays(sphere.vertices, sphere.faces[keep]))
    with_neighbour, without = check_adjacency(render)
    assert without > 0 and with_neighbour > 0


def test_adjacency_non_manifold_and_degenerate() -> None:
    # three triangles on one edge (a fin) and one zero-area triangle
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1],
                         [2, 0, 0]], dtype=np.float32)
    faces = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 5, 5]])
    render = build_render_mesh(source_from_arrays(vertices, faces))
    assert_unit(render.normals)
    # the fin's shared edge 0-1 has three faces: no neighbour for any of them
    for f in range(3):
        row = render.adjacency[f]
        tri = render.faces[f]
        k = next(k for k in range(3) if {render.source.faces[f][k],
                                         render.source.faces[f][(k + 1) % 3]} == {0, 1})
        assert row[2 * k + 1] == tri[(k + 2) % 3]
    check_adjacency(render)


def test_uv_seam_keeps_positions_welded_for_adjacency_and_hull() -> None:
    # a closed cube whose vertices are duplicated per face, as a UV-mapped cube is
    cube = trimesh.creation.box()
    corners = cube.vertices[cube.faces.ravel()]
    uvs = np.random.default_rng(1).random((36, 2))
    source = source_from_arrays(corners, np.arange(36).reshape(12, 3), uvs=uvs)
    render = build_render_mesh(source, crease_angle=0.0)
    assert render.vertex_count == 36  # uvs differ, so no corner is merged
    # the hull normals are welded: equal at every copy of a corner, pointing out of it
    _, welded = np.unique(render.positions, axis=0, return_inverse=True)
    for corner in range(8):
        at = render.smooth_normals[welded.ravel() == corner]
        assert np.ptp(at, axis=0).max() < 1e-6
    assert (render.smooth_normals * render.positions > 0.1).all()
    assert (render.adjacency[:, 1::2] != render.adjacency[:, [4, 0, 2]]).all()


def test_file_normals_that_are_zero_do_not_make_nan() -> None:
    sphere = trimesh.creation.icosphere(subdivisions=1)
    normals = np.array(sphere.vertex_normals)
    normals[:5] = 0.0
    render = build_render_mesh(source_from_arrays(sphere.vertices, sphere.faces, normals=normals))
    assert_unit(render.normals)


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


def test_group_hashed_survives_hash_collisions() -> None:
    rng = np.random.default_rng(3)
    keys = rng.integers(0, 40, 500).astype(np.uint64)
    for hashes in (np.zeros(500, np.uint64), keys % np.uint64(3), keys):
        order, new = mesh_module._group_hashed(hashes, (keys,))
        sorted_keys = keys[order]
        assert sorted(order.tolist()) == list(range(500))
        # equal keys are contiguous and each new key is flagged
        np.testing.assert_array_equal(new[1:], sorted_keys[1:] != sorted_keys[:-1])
        assert new.sum() == len(np.unique(keys))


@pytest.mark.parametrize("case", ["small", "near", "far", "collide"])
def test_group_pairs_exact_and_hashed(case: str) -> None:
    # "near": 32-bit ids whose differences fit beside them in the sorted word, so the order is
    # exact; "far" and "collide" do not fit, and "collide" makes differences that are equal in
    # the 22 bits the sort keeps (1000 pairs of 32-bit ids) for one low end
    rng = np.random.default_rng(4)
    bits = 6 if case == "small" else 32
    low = rng.integers(0, 2**(bits - 1), 1000)
    spread = {"small": 2**5, "near": 2**8, "far": 2**31}.get(case, 1)
    high = low + rng.integers(0, spread, 1000)
    if case == "collide":
        low[:300] = low[0]
        high[:300] = low[0] + rng.integers(0, 4, 300) * 2**22
    low, high = low.astype(np.uint32), high.astype(np.uint32)
    low[500:] = low[:500]
    high[500:] = high[:500]
    given = list(zip(low.tolist(), high.tolist(), strict=True))
    order, new = mesh_module._group_pairs(low, high - low, bits)
    assert sorted(order.tolist()) == list(range(1000))
    pairs = [given[i] for i in order.tolist()]
    # equal pairs are contiguous and each new one is flagged
    distinct = len(set(pairs))
    assert new.sum() == distinct
    assert len({p for p, n in zip(pairs, new, strict=True) if n}) == distinct
    if case in ("small", "near"):
        assert order.tolist() == sorted(range(1000), key=lambda i: (given[i], i))


def test_strips_to_triangles() -> None:
    strips = np.array([0, 1, 2, 3, -1, 4, 5, 6, 6, 7])
    triangles = mesh_module._strips_to_triangles(strips).tolist()
    assert triangles == [[0, 1, 2], [2, 1, 3], [4, 5, 6]]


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


def test_several_textures_keep_the_most_used(tmp_path: Path) -> None:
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
    assert len(source.warnings) == 1 and "2 textures" in source.warnings[0]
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
    assert set(SUPPORTED_EXTENSIONS) == {".obj", ".stl", ".ply", ".off", ".glb", ".gltf"}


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


@st.composite
def small_meshes(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, float]:
    count = draw(st.integers(3, 24))
    # coordinates on a coarse grid, so duplicates, slivers and zero-area faces happen often
    coords = draw(st.lists(st.integers(-3, 3), min_size=3 * count, max_size=3 * count))
    vertices = np.array(coords, dtype=np.float32).reshape(count, 3)
    face_count = draw(st.integers(1, 40))
    indices = draw(st.lists(st.integers(0, count - 1), min_size=3 * face_count,
                            max_size=3 * face_count))
    faces = np.array(indices, dtype=np.uint32).reshape(face_count, 3)
    uvs = None
    if draw(st.booleans()):
        uvs = np.array(draw(st.lists(st.floats(0, 1), min_size=2 * count, max_size=2 * count)),
                       dtype=np.float32).reshape(count, 2)
    crease = draw(st.sampled_from([-1.0, 0.0, 1.0, 30.0, 60.0, 89.9, 90.0, 135.0, 180.0, 400.0]))
    return vertices, faces, uvs, crease


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_meshes())
def test_random_meshes_build_sound_render_meshes(case) -> None:
    vertices, faces, uvs, crease = case
    source = source_from_arrays(vertices, faces, uvs=uvs)
    render = build_render_mesh(source, crease)
    assert_unit(render.normals)
    assert_unit(render.smooth_normals)
    assert render.faces.dtype == np.uint32 and render.adjacency.dtype == np.uint32
    assert render.faces.shape == faces.shape and render.adjacency.shape == (len(faces), 6)
    assert render.faces.max() < render.vertex_count
    assert render.adjacency.max() < render.vertex_count
    assert len(render.normals) == len(render.smooth_normals) == render.vertex_count
    # the geometry (and the uvs) every corner shows is the source's
    np.testing.assert_array_equal(render.positions[render.faces], source.positions[source.faces])
    if uvs is not None:
        np.testing.assert_array_equal(render.uvs[render.faces], source.uvs[source.faces])
    check_adjacency(render)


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
def test_fuzzed_off_and_ply_text_fail_cleanly(tmp_path: Path, case: tuple[str, str]) -> None:
    suffix, text = case
    path = tmp_path / f"fuzz{suffix}"
    path.write_text(text)
    _read_or_clean_error(path)


def test_roof_ridge_splits_into_the_two_plane_normals() -> None:
    # two planes meeting at a 90 degree ridge along x, each made of two triangles
    vertices = np.array([[0, -1, 0], [2, -1, 0], [0, 0, 1], [2, 0, 1], [1, 0, 1],
                         [0, 1, 0], [2, 1, 0]], dtype=np.float32)
    faces = np.array([[0, 1, 4], [0, 4, 2], [1, 3, 4], [2, 4, 5], [4, 6, 5], [4, 3, 6]])
    source = source_from_arrays(vertices, faces)
    render = build_render_mesh(source, crease_angle=60.0)
    left, right = np.array([0, -1, 1]) / math.sqrt(2), np.array([0, 1, 1]) / math.sqrt(2)
    for f, tri in enumerate(render.faces):
        side = left if f < 3 else right
        np.testing.assert_allclose(render.normals[tri], np.tile(side, (3, 1)), atol=1e-6)
    # ridge vertices (3 of them) are split in two; the rest are not
    assert render.vertex_count == 7 + 3
    smooth = build_render_mesh(source, crease_angle=95.0)
    assert smooth.vertex_count == 7
