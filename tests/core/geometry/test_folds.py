"""Which patches of a scan the outline looks across (core/geometry/folds.py), and how.

The pictures are in tests/core/render/test_fold_outlines.py; here the geometry: each defect of
``foldfixtures`` is found as one patch of its own kind and nothing else is, real creases and
clean meshes hold none, and every rewritten adjacency slot looks at a triangle that faces as
its own face does.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from foldfixtures import DEFECTS, sheet, sheet_arrays
from hypothesis import given, settings
from hypothesis import strategies as st

from celviewer.core.geometry import build_render_mesh
from celviewer.core.geometry.folds import patch_faces
from celviewer.core.geometry.lines import line_edges
from celviewer.core.io import load_mesh
from celviewer.core.meshdata import SourceMesh


def from_arrays(positions: np.ndarray, faces: np.ndarray):
    return build_render_mesh(SourceMesh(
        name="t", path="t", positions=np.asarray(positions, dtype=np.float32),
        faces=np.asarray(faces, dtype=np.uint32), normals=None, uvs=None, colors=None,
        texture=None, texture_name=None, center=np.zeros(3), scale=1.0))


def unchanged_adjacency(mesh) -> np.ndarray:
    """The slots as the half-edge pairing left them: for a face's edge, the far corner of the
    neighbour across it (the face's own opposite corner where there is none)."""
    faces = mesh.faces.astype(np.intp)
    result = mesh.adjacency.copy()
    for f in range(len(faces)):
        for k in range(3):
            g = mesh.neighbours[f, k]
            if g < 0:
                continue
            edge = {faces[f, k], faces[f, (k + 1) % 3]}
            ends = {tuple(mesh.positions[v]) for v in edge}
            far = [v for v in faces[g] if tuple(mesh.positions[v]) not in ends]
            result[f, 2 * k + 1] = far[0]
    return result


def rewritten_slots_face_their_own_way(mesh) -> int:
    """Every slot that differs from the plain pairing makes, with its edge, a triangle facing
    as the face does; returns how many differ."""
    plain = unchanged_adjacency(mesh)
    rows, columns = np.nonzero(plain[:, 1::2] != mesh.adjacency[:, 1::2])
    for f, k in zip(rows.tolist(), columns.tolist(), strict=True):
        a = mesh.positions[mesh.faces[f, k]].astype(np.float64)
        b = mesh.positions[mesh.faces[f, (k + 1) % 3]].astype(np.float64)
        x = mesh.positions[mesh.adjacency[f, 2 * k + 1]].astype(np.float64)
        p0, p1, p2 = mesh.positions[mesh.faces[f]].astype(np.float64)
        assert np.cross(a - b, x - b) @ np.cross(p1 - p0, p2 - p0) > 0.0, (f, k)
    return len(rows)


@pytest.mark.parametrize("defect", DEFECTS)
def test_each_defect_is_one_patch_of_its_own_faces(defect):
    mesh = sheet(defect)
    _, _, defect_faces = sheet_arrays(defect)
    patches = mesh.fold_patches
    assert [sorted(p.tolist()) for p in patches] == [sorted(defect_faces.tolist())]
    # the patch's own slots and its neighbours' slots toward it, and no others
    changed = rewritten_slots_face_their_own_way(mesh)
    assert 0 < changed <= 3 * len(defect_faces) * 2
    rows = set(np.nonzero(unchanged_adjacency(mesh)[:, 1::2] != mesh.adjacency[:, 1::2])[0]
               .tolist())
    beside = set(mesh.neighbours[defect_faces].ravel().tolist()) | set(defect_faces.tolist())
    assert rows <= beside


def test_the_clean_sheet_and_real_shapes_hold_no_patch(meshes_dir):
    assert len(patch_faces(sheet(None))) == 0
    for shape in (trimesh.creation.box(), trimesh.creation.icosphere(1),
                  trimesh.creation.icosahedron(), trimesh.creation.cone(0.5, 1.0, sections=5),
                  trimesh.creation.cylinder(0.2, 2.0, sections=6)):
        mesh = from_arrays(shape.vertices, shape.faces)
        assert len(patch_faces(mesh)) == 0
    for name in ("fandisk.obj", "spot.obj", "suzanne.obj"):
        mesh = load_mesh(meshes_dir / name)
        assert len(patch_faces(mesh)) == 0, name


def test_a_thin_fin_is_a_real_edge_not_a_fold():
    """The faces along a sharp ridge (their normals 143 degrees apart) each keep two
    neighbours on their own side, so none is a patch: the ridge's outline stays."""
    positions, faces, _ = sheet_arrays(None, n=8)
    lifted = positions.copy()
    lifted[:, 2] = 3.0 * np.abs(positions[:, 0] - positions[:, 0].mean())  # a steep roof
    mesh = from_arrays(lifted, faces)
    normals = mesh.face_planes[:, :3]
    across = np.einsum("fj,fkj->fk", normals, normals[mesh.neighbours])
    assert ((across < -0.5) & (mesh.neighbours >= 0)).sum() >= 2 * 8  # the ridge's folds
    assert len(patch_faces(mesh)) == 0


def test_crease_lines_leave_a_patch_s_edges_out():
    for defect in DEFECTS:
        mesh = sheet(defect)
        _, _, defect_faces = sheet_arrays(defect)
        ends = {tuple(p) for p in mesh.positions[mesh.faces[defect_faces].ravel()].tolist()}
        creases = line_edges(mesh, "crease", 20.0)
        # primitives are (c1, a, b, c2): no crease edge ends on two of the patch's corners
        for primitive in creases.tolist():
            assert not {tuple(primitive[1]), tuple(primitive[2])} <= ends, defect


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(DEFECTS), st.integers(0, 2**32 - 1))
def test_defects_on_a_noisy_sheet_are_found_and_looked_across(defect, seed):
    """A sheet with scanner noise far smaller than its cells: the defect is still the one
    patch, and every rewritten slot faces its own face's way."""
    positions, faces, defect_faces = sheet_arrays(defect, n=12)
    rng = np.random.default_rng(seed)
    step = 2.0 / 12
    grid = (12 + 1) ** 2
    noisy = positions.copy()
    noisy[:grid, 2] += rng.normal(0.0, 0.002 * step, grid)
    mesh = from_arrays(noisy, faces)
    found = patch_faces(mesh).tolist()
    assert found == sorted(defect_faces.tolist())
    rewritten_slots_face_their_own_way(mesh)
