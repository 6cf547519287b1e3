"""The simplified copy drawn while moving keeps every face's material: its spans cover its own
faces and each material draws its own colour (and, with meshoptimizer, its own texture)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from materialfixtures import png_bytes, solid
from test_materials import GREEN, RED, colour_share, flat_settings, halves
from test_render_spec import SIZE

from celviewer.core.geometry.render_mesh import build_render_mesh
from celviewer.core.geometry.simplify import reduced_source
from celviewer.core.io import load_mesh
from celviewer.core.meshdata import Material, SourceMesh
from celviewer.core.render.offscreen import render_image

CELLS = 24  # per side of each grid: 2 x 24 x 24 x 2 = 2304 triangles


def write_two_grids(folder: Path, textured: bool) -> Path:
    """Two bumpy grids side by side, ``usemtl left`` (red) and ``usemtl right`` (green); with
    ``textured`` their Kd is white and each has a one-colour map_Kd instead."""
    if textured:
        (folder / "red.png").write_bytes(png_bytes(solid(RED)))
        (folder / "green.png").write_bytes(png_bytes(solid(GREEN)))
        mtl = ("newmtl left\nKd 1 1 1\nmap_Kd red.png\n"
               "newmtl right\nKd 1 1 1\nmap_Kd green.png\n")
    else:
        mtl = "newmtl left\nKd 1 0 0\nnewmtl right\nKd 0 1 0\n"
    (folder / "grids.mtl").write_text(mtl)
    lines = ["mtllib grids.mtl"]
    n = CELLS + 1
    for x0 in (-1.05, 0.05):
        for j in range(n):
            for i in range(n):
                u, v = i / CELLS, j / CELLS
                z = 0.05 * np.sin(6 * u) * np.cos(5 * v)  # not flat: something to keep
                lines.append(f"v {x0 + u:.6f} {v - 0.5:.6f} {z:.6f}")
                lines.append(f"vt {u:.6f} {v:.6f}")
    for group, name in enumerate(("left", "right")):
        lines.append(f"usemtl {name}")
        base = group * n * n + 1
        for j in range(CELLS):
            for i in range(CELLS):
                a, b = base + j * n + i, base + j * n + i + 1
                c, d = b + n, a + n
                lines += [f"f {a}/{a} {b}/{b} {c}/{c}", f"f {a}/{a} {c}/{c} {d}/{d}"]
    path = folder / "grids.obj"
    path.write_text("\n".join(lines) + "\n")
    return path


def draw_moving(renderer, mesh, reduced, settings) -> np.ndarray:
    """A moving frame, the simplified copy standing in for ``mesh``; checked to look like
    the full mesh's frame but for a few pixels along the simplified edges."""
    renderer.set_mesh(mesh)
    renderer.set_reduced_mesh(reduced)
    assert renderer.reduced_mesh is reduced
    full = render_image(settings, None, SIZE, renderer=renderer)
    moving = render_image(settings, None, SIZE, renderer=renderer, reduced=True)
    assert np.mean(np.any(moving != full, axis=-1)) < 0.02
    return moving


def check_spans(source, copy, names_by_side) -> None:
    """The copy's spans cover its faces in order, and each face lies on its material's side."""
    spans = copy.spans()
    assert sum(count for _, _, count in spans) == len(copy.faces)
    assert [first for _, first, _ in spans] == list(np.cumsum([0] + [c for *_, c in spans])[:-1])
    assert copy.materials is source.materials
    for material, first, count in spans:
        centres = copy.positions[copy.faces[first:first + count]].mean(axis=1)
        side = names_by_side[material.name]
        assert count > 0 and np.all(np.sign(centres[:, 0]) == side), material.name


@pytest.mark.parametrize("backend", ["meshoptimizer", "fast-simplification"])
def test_reduced_copy_of_two_materials_keeps_each_face_s_colour(renderer, tmp_path: Path,
                                                                backend: str) -> None:
    pytest.importorskip(backend.replace("-", "_"))
    mesh = load_mesh(write_two_grids(tmp_path, textured=False))
    assert len(mesh.faces) == 4 * CELLS * CELLS
    copy = reduced_source(mesh.source, target=400, backend=backend)
    assert copy is not None and len(copy.faces) <= 0.25 * len(mesh.faces)
    check_spans(mesh.source, copy, {"left": -1, "right": 1})
    image = draw_moving(renderer, mesh, build_render_mesh(copy, 60.0), flat_settings("cel"))
    left, right = halves(image)
    assert colour_share(left, RED) > 0.2 and colour_share(left, GREEN) == 0
    assert colour_share(right, GREEN) > 0.2 and colour_share(right, RED) == 0


def test_reduced_copy_keeps_each_material_s_texture_with_meshoptimizer(renderer,
                                                                      tmp_path: Path) -> None:
    mesh = load_mesh(write_two_grids(tmp_path, textured=True))
    assert all(m.texture is not None for m in mesh.source.materials)
    copy = reduced_source(mesh.source, target=400, backend="meshoptimizer")
    assert copy is not None and copy.uvs is not None
    check_spans(mesh.source, copy, {"left": -1, "right": 1})
    image = draw_moving(renderer, mesh, build_render_mesh(copy, 60.0), flat_settings())
    left, right = halves(image)
    assert colour_share(left, RED) > 0.2 and colour_share(left, GREEN) == 0
    assert colour_share(right, GREEN) > 0.2 and colour_share(right, RED) == 0
    # the copy draws with the full mesh's GL textures, not copies of them
    assert renderer.drawn(reduced=1).textures == []


def test_a_vertex_shared_by_two_materials_is_split_between_them() -> None:
    # one bumpy grid over x in [-1, 1]; faces left of x = 0 are "left", the others "right",
    # and the middle column of vertices belongs to both
    n = 2 * CELLS + 1
    y, x = np.mgrid[0:n, 0:n] / (n - 1)
    positions = np.column_stack([2 * x.ravel() - 1, y.ravel() - 0.5,
                                 0.05 * np.sin(6 * x.ravel()) * np.cos(5 * y.ravel())])
    quads = [(j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i)
             for j in range(n - 1) for i in range(n - 1)]
    left = [q for q in quads if q[0] % n < CELLS]
    right = [q for q in quads if q[0] % n >= CELLS]
    faces = np.array([f for a, b, c, d in left + right for f in ((a, b, c), (a, c, d))])
    source = SourceMesh("shared", "shared", positions.astype(np.float32), faces, None, None,
                        None, None, None, np.zeros(3), 1.0,
                        materials=[Material("left", (1, 0, 0, 1)),
                                   Material("right", (0, 1, 0, 1))],
                        material_spans=[(0, 0, 2 * len(left)), (1, 2 * len(left), 2 * len(right))])
    copy = reduced_source(source, target=400)
    assert copy is not None and len(copy.faces) <= 0.25 * len(faces)
    check_spans(source, copy, {"left": -1, "right": 1})
