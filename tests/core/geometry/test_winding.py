"""Pieces wound against the file's normals are turned round by the build (geometry/winding.py)."""

from __future__ import annotations

import numpy as np
import trimesh

from celviewer.core.io import SourceMesh, build_render_mesh, read_mesh
from celviewer.core.meshdata import Material


def sphere_arrays(offset: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.4)
    positions = np.asarray(sphere.vertices, np.float32) + np.float32([offset, 0, 0])
    return positions, np.asarray(sphere.faces, np.uint32), \
        np.asarray(sphere.vertex_normals, np.float32)


def source(positions, faces, normals, name="pair.obj") -> SourceMesh:
    return SourceMesh(name=name, path=name, positions=np.ascontiguousarray(positions),
                      faces=np.ascontiguousarray(faces, dtype=np.uint32),
                      normals=None if normals is None else np.ascontiguousarray(normals),
                      uvs=None, colors=None, texture=None, texture_name=None,
                      center=np.zeros(3), scale=1.0)


def agreeing(mesh) -> np.ndarray:
    """Per face of a built mesh, whether its winding agrees with its normals."""
    p = mesh.positions[mesh.faces]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    summed = mesh.normals[mesh.faces].sum(axis=1)
    return np.einsum("ij,ij->i", cross, summed) > 0


def drag_past_a_neighbour(positions: np.ndarray, faces: np.ndarray) -> None:
    """Vertex 0 dragged past a neighbour: two faces around it fold over, wound as the rest."""
    ring = np.setdiff1d(faces[(faces == 0).any(axis=1)], [0])
    positions[0] += 2.0 * (positions[ring[0]] - positions[0])


def test_a_half_reversed_mesh_is_turned_only_where_it_is_wrong():
    left, faces, normals = sphere_arrays(-0.5)
    right, _, _ = sphere_arrays(0.5)
    drag_past_a_neighbour(left, faces)  # the left piece has a fold: it stays
    nf, nv = len(faces), len(left)
    both = source(np.vstack([left, right]), np.vstack([faces, faces[:, ::-1] + nv]),
                  np.vstack([normals, normals]))
    mesh = build_render_mesh(both)
    assert agreeing(mesh)[nf:].all() and (~agreeing(mesh)[:nf]).sum() == 2
    # the right piece is turned, the left one drawn exactly as the file winds it
    assert np.array_equal(mesh.faces[:nf], faces)
    assert not np.array_equal(mesh.faces[nf:], both.faces[nf:])
    assert both.warnings == [f"pair.obj: {nf} of its {2 * nf} faces are wound against their "
                             "normals; they are drawn turned to face the way the normals say."]
    # a rebuild (another crease angle, another up axis) does not say it again
    build_render_mesh(both, 30.0)
    assert len(both.warnings) == 1


def test_a_fold_inside_an_agreeing_piece_stays():
    positions, faces, normals = sphere_arrays()
    drag_past_a_neighbour(positions, faces)
    mesh = build_render_mesh(source(positions, faces, normals, "fold.obj"))
    assert (~agreeing(mesh)).sum() == 2
    assert np.array_equal(mesh.faces, faces)
    assert mesh.source.warnings == []


def test_a_mesh_without_normals_is_untouched():
    positions, faces, _ = sphere_arrays()
    inside_out = source(positions, faces[:, ::-1], None, "cow.obj")
    mesh = build_render_mesh(inside_out, 0.0)
    assert np.array_equal(mesh.faces, faces[:, ::-1])
    assert inside_out.warnings == []


def test_a_correctly_wound_mesh_says_nothing(meshes_dir):
    suzanne = read_mesh(meshes_dir / "suzanne.obj")
    mesh = build_render_mesh(suzanne)
    assert np.array_equal(mesh.faces, suzanne.faces)
    assert suzanne.warnings == []


def test_a_single_sided_material_keeps_the_files_winding():
    """glTF's doubleSided false: the winding's front is the side drawn (three-vrm draws the
    same), so only the double-sided material's piece is turned."""
    left, faces, normals = sphere_arrays(-0.5)
    right, _, _ = sphere_arrays(0.5)
    nf, nv = len(faces), len(left)
    both = source(np.vstack([left, right]), np.vstack([faces[:, ::-1], faces[:, ::-1] + nv]),
                  np.vstack([normals, normals]))
    both.materials = [Material("culled", double_sided=False), Material("both sides")]
    both.material_spans = [(0, 0, nf), (1, nf, nf)]
    mesh = build_render_mesh(both)
    assert np.array_equal(mesh.faces[:nf], both.faces[:nf])
    assert agreeing(mesh)[nf:].all()
    assert len(both.warnings) == 1 and f" {nf} of its {2 * nf} faces" in both.warnings[0]


def test_a_piece_that_mostly_disagrees_turns_whole():
    """Normals turned inward over most of one sphere: the piece (the whole sphere) mostly
    disagrees, so all of it turns, the agreeing cap with it (a piece is never split)."""
    positions, faces, normals = sphere_arrays()
    inward = positions[:, 0] > -0.25
    normals[inward] *= -1
    mesh = build_render_mesh(source(positions, faces, normals, "cap.obj"))
    assert np.array_equal(mesh.faces, faces[:, [0, 2, 1]])
    assert mesh.source.warnings[0].startswith(f"cap.obj: {len(faces):,} of its {len(faces):,}")
