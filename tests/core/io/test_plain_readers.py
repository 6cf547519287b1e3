"""The readers that skip trimesh (core/io/ply.py ``read_plain_binary``, core/io/obj.py
``read_plain_obj``): every file they take reads exactly as through trimesh, and every file
they do not take falls through to it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import celviewer.core.io.obj as obj_module
import celviewer.core.io.ply as ply_module
from celviewer.core.io import read_mesh
from celviewer.core.meshdata import SourceMesh


def through_trimesh(monkeypatch: pytest.MonkeyPatch, path: Path) -> SourceMesh:
    with monkeypatch.context() as patch:
        patch.setattr(ply_module, "read_plain_binary", lambda path: None)
        patch.setattr(obj_module, "read_plain_obj", lambda data: None)
        return read_mesh(path)


def assert_same(a: SourceMesh, b: SourceMesh) -> None:
    for name in ("positions", "faces", "normals", "uvs", "colors", "center"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            assert x.dtype == y.dtype and np.array_equal(x, y), name
    assert (a.scale, a.warnings, a.vertex_colors, a.material_spans) == \
        (b.scale, b.warnings, b.vertex_colors, b.material_spans)
    assert [vars(m) for m in a.materials] == [vars(m) for m in b.materials]


def sphere(subdivisions: int = 2) -> trimesh.Trimesh:
    return trimesh.creation.icosphere(subdivisions)


def write_ply(path: Path, mesh: trimesh.Trimesh) -> Path:
    path.write_bytes(mesh.export(file_type="ply", encoding="binary", vertex_normal=True))
    return path


def hand_ply(path: Path, header_vertex: str, vertex_rows: np.ndarray, faces: np.ndarray,
             face_line: str = "property list uchar uint vertex_indices",
             extra: str = "") -> Path:
    rows = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<u4", (faces.shape[1],))])
    rows["n"], rows["i"] = faces.shape[1], faces
    header = (f"ply\nformat binary_little_endian 1.0\n{extra}element vertex "
              f"{len(vertex_rows)}\n{header_vertex}element face {len(faces)}\n{face_line}\n"
              "end_header\n")
    path.write_bytes(header.encode() + vertex_rows.tobytes() + rows.tobytes())
    return path


def test_plain_ply_files_read_as_through_trimesh(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(5)
    mesh = sphere()
    n = len(mesh.vertices)
    files = [write_ply(tmp_path / "plain.ply", trimesh.Trimesh(mesh.vertices, mesh.faces,
                                                               process=False))]
    for name, colours in [("rgba", rng.integers(0, 256, (n, 4))), ("grey", np.full((n, 4), 102)),
                          ("white", np.full((n, 4), 255))]:
        coloured = trimesh.Trimesh(mesh.vertices, mesh.faces, vertex_normals=mesh.vertex_normals,
                                   vertex_colors=colours.astype(np.uint8), process=False)
        files.append(write_ply(tmp_path / f"{name}.ply", coloured))
    rows = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("quality", "<f8"),
                              ("red", "u1"), ("green", "u1"), ("blue", "u1")])
    rows["x"], rows["y"], rows["z"] = mesh.vertices.T
    rows["red"], rows["blue"] = 200, rng.integers(0, 256, n)
    files.append(hand_ply(tmp_path / "hand.ply",
                          "property float x\nproperty float y\nproperty float z\n"
                          "property double quality\nproperty uchar red\nproperty uchar green\n"
                          "property uchar blue\n", rows, mesh.faces, extra="comment by hand\n"))
    doubles = np.zeros(n, dtype=[("x", "<f8"), ("y", "<f8"), ("z", "<f8")])
    doubles["x"], doubles["y"], doubles["z"] = mesh.vertices.T * 1e3 + 5e4
    files.append(hand_ply(tmp_path / "double.ply", "property double x\nproperty double y\n"
                          "property double z\n", doubles, mesh.faces,
                          "property list uint8 int32 vertex_index"))
    for path in files:
        assert ply_module.read_plain_binary(path) is not None, path.name
        assert_same(read_mesh(path), through_trimesh(monkeypatch, path))


def test_other_ply_files_go_through_trimesh(tmp_path: Path) -> None:
    mesh = sphere(1)
    n = len(mesh.vertices)
    xyz = "property float x\nproperty float y\nproperty float z\n"
    positions = np.ascontiguousarray(mesh.vertices, dtype="<f4")
    rows_uv = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("s", "<f4"),
                                 ("t", "<f4")])
    float_colour = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"),
                                      ("red", "<f4"), ("green", "<f4"), ("blue", "<f4")])
    quads = np.array([[0, 1, 2, 3]] * 4)
    cases = {
        "ascii": (tmp_path / "ascii.ply").write_bytes(mesh.export(file_type="ply",
                                                                  encoding="ascii")),
        "uv": hand_ply(tmp_path / "uv.ply", xyz + "property float s\nproperty float t\n",
                       rows_uv, mesh.faces),
        "float colour": hand_ply(tmp_path / "fc.ply", xyz + "property float red\n"
                                 "property float green\nproperty float blue\n", float_colour,
                                 mesh.faces),
        "quads": hand_ply(tmp_path / "quads.ply", xyz, positions, quads),
        "texture": hand_ply(tmp_path / "tex.ply", xyz, positions, mesh.faces,
                            extra="comment TextureFile skin.png\n"),
        "face colour": hand_ply(tmp_path / "facecolour.ply", xyz, positions, mesh.faces,
                                "property list uchar int vertex_indices\nproperty uchar red"),
        "big endian": (tmp_path / "be.ply").write_bytes(
            hand_ply(tmp_path / "x.ply", xyz, positions, mesh.faces).read_bytes().replace(
                b"binary_little_endian", b"binary_big_endian", 1)),
        "truncated": (tmp_path / "short.ply").write_bytes(
            hand_ply(tmp_path / "y.ply", xyz, positions, mesh.faces).read_bytes()[:-7]),
    }
    for name in cases:
        path = {"ascii": tmp_path / "ascii.ply", "big endian": tmp_path / "be.ply",
                "truncated": tmp_path / "short.ply"}.get(name) or cases[name]
        assert ply_module.read_plain_binary(Path(path)) is None, name


def obj_text(vertices: np.ndarray, faces: np.ndarray, style: int) -> str:
    newline = "\r\n" if style & 1 else "\n"
    sep = "  " if style & 2 else " "
    lines = ["# made by a test", ""] if style & 4 else []
    lines += [f"v{sep}{x!r}{sep}{y:.6e}{sep}{z}" for x, y, z in vertices.tolist()]
    lines += ["# the faces", "", "#"] if style & 4 else []
    lines += [f"f {a} {b} {c}" + (" " if style & 8 and i == 0 else "")
              for i, (a, b, c) in enumerate((faces + 1).tolist())]
    return newline.join(lines) + (newline if style & 16 else "")


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), style=st.integers(0, 31), stray=st.booleans())
def test_plain_obj_files_read_as_through_trimesh(tmp_path_factory, seed: int, style: int,
                                                 stray: bool) -> None:
    rng = np.random.default_rng(seed)
    count = int(rng.integers(4, 60))
    vertices = rng.normal(size=(count, 3)) * 10.0 ** rng.integers(-3, 4)
    faces = rng.integers(0, count - 1 if stray else count, size=(int(rng.integers(1, 80)), 3))
    path = tmp_path_factory.mktemp("obj") / "mesh.obj"
    path.write_text(obj_text(vertices, faces, style), newline="")
    assert obj_module.read_plain_obj(path.read_bytes()) is not None
    monkeypatch = pytest.MonkeyPatch()
    try:
        try:
            ours = read_mesh(path)
        except Exception as error:  # the same refusal both ways (all faces without area)
            with pytest.raises(type(error), match=str(error)[:40].replace("(", ".")):
                through_trimesh(monkeypatch, path)
            return
        assert_same(ours, through_trimesh(monkeypatch, path))
    finally:
        monkeypatch.undo()


@pytest.mark.parametrize("text", [
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1 2 3\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
    "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n",
    "o thing\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n",
    "v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nf 1 2 3\n",
    "v 0 0\nv 1 0 0 0\nv 0 1 0\nf 1 2 3\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\nf 1 2 3 1\n",
    "v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n",
    "v 0 0 0 1.5e308 0\nv 0\nv 1 0 0\nf 1 2 3\n",  # numbers that look like the row marks
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n",
    "v\t0 0 0\nv\t1 0 0\nv\t0 1 0\nf 1 2 3\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 # a comment trimesh reads as an index\n",
    "v 0 0 0\n v 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "",
])
def test_other_obj_files_go_through_trimesh(text: str) -> None:
    assert obj_module.read_plain_obj(text.encode()) is None
