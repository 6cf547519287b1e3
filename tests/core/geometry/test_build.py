"""The render-mesh build: crease splits, welding, adjacency, grouping kernels, strips."""


from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from celviewer.core.geometry import group_hashed, group_pairs
from celviewer.core.io import (
    RenderMesh,
    SourceMesh,
    build_render_mesh,
    load_mesh,
    read_mesh,
)
from celviewer.core.io.ply import strips_to_triangles

from meshcheck import assert_unit, welded_count


def source_from_arrays(vertices: np.ndarray, faces: np.ndarray, *, uvs: np.ndarray | None = None,
                       normals: np.ndarray | None = None, name: str = "test") -> SourceMesh:
    """A SourceMesh straight from arrays (no file), for the builder."""
    positions = np.ascontiguousarray(vertices, dtype=np.float32)
    return SourceMesh(name=name, path=name, positions=positions,
                      faces=np.ascontiguousarray(faces, dtype=np.uint32),
                      normals=None if normals is None else np.asarray(normals, np.float32),
                      uvs=None if uvs is None else np.asarray(uvs, np.float32), colors=None,
                      texture=None, texture_name=None, center=np.zeros(3), scale=1.0)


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
    # the outline's adjacency looks past folded and crumpled patches on purpose
    # (core/geometry/folds.py): on a patch's border and inside a pair, the far vertex may be any
    # vertex near the patch (of a face within two edges of it, not of the patch) that makes
    # the triangle across the edge face as the face itself does
    beside: dict[int, set] = defaultdict(set)
    for users in edge_faces.values():
        for face in users:
            beside[face] |= set(users)
    near: dict[int, set] = defaultdict(set)
    for patch in render.fold_patches:
        own = {positions[v] for v in render.faces[patch].ravel().tolist()}
        steps = {g for f in patch.tolist() for g in beside[f]}
        steps |= {h for g in steps for h in beside[g]}
        found = {positions[v] for g in steps for v in faces[g]} - own
        for face in patch.tolist():
            near[face] |= found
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
                given = positions[given_vertex]
                if given not in third:
                    assert given in (near[f] | near[other]) - {a, b}, (f, k)
                    across = np.cross(np.subtract(a, b), np.subtract(given, b))
                    p0, p1, p2 = (np.asarray(positions[v]) for v in tri)
                    assert float(across @ np.cross(p1 - p0, p2 - p0)) > 0.0, (f, k)
                with_neighbour += 1
            else:
                assert given_vertex == own_opposite, (f, k)
                without += 1
    return with_neighbour, without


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


def test_uv_seams_and_creases_do_not_break_adjacency(meshes_dir: Path) -> None:
    # spot is closed but has UV seams (duplicated vertices); fandisk is closed with split normals
    for name in ("spot.obj", "fandisk.obj"):
        render = load_mesh(meshes_dir / name)
        own = render.adjacency[:, [4, 0, 2]]
        assert (render.adjacency[:, 1::2] != own).all(), name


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


def test_group_hashed_survives_hash_collisions() -> None:
    rng = np.random.default_rng(3)
    keys = rng.integers(0, 40, 500).astype(np.uint64)
    for hashes in (np.zeros(500, np.uint64), keys % np.uint64(3), keys):
        order, new = group_hashed(hashes, (keys,))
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
    order, new = group_pairs(low, high - low, bits)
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
    triangles = strips_to_triangles(strips).tolist()
    assert triangles == [[0, 1, 2], [2, 1, 3], [4, 5, 6]]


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
