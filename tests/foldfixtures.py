"""Sheets with the defects of scanned meshes that core/geometry/folds.py looks across.

A sheet is an n x n grid over [-1, 1]^2 in the z = 0 plane, facing +z, with a smooth hill in
one corner (a real silhouette from a view above it) and open edges all round (boundary lines).
A defect replaces the upper triangle of one cell, away from the hill and the border, by thin
triangles along the cell's diagonal, as scans have them:

- ``flap``: one sliver folded over (its far vertex pushed across the diagonal);
- ``pair``: two slivers that share an edge, folded over together;
- ``crumple``: one sliver whose far vertex is pushed across the diagonal and lifted, so that it
  stands at about 100 degrees to the sheet (not folded flat: cosine -0.2);
- ``tilted``: one sliver lifted on its own side to 60 degrees (it turns away only from a view
  leaning the other way, :data:`VIEW`);
- ``tent``: two slivers on their own side, the far corner they share lifted, so that they
  stand at about 70 degrees to the sheet, leaning opposite ways: a pair folded along the edge
  they share (a tiny ridge).

``None`` gives the clean sheet: the same grid with the cell cut into slivers that lie flat, so
the outline it draws is the one a defect-free scan would have.
"""

from __future__ import annotations

import numpy as np

from celviewer.core.geometry import build_render_mesh
from celviewer.core.meshdata import RenderMesh, SourceMesh

DEFECTS = ("flap", "pair", "crumple", "tilted", "tent")


def defect_cell(n: int) -> tuple[int, int]:
    """The grid cell that holds the defect (column, row), well inside the flat part."""
    return 3 * n // 10, 2 * n // 5


#: Across the cell's diagonal a -> b, toward the lower triangle's corner (p10).
ACROSS = np.array([1.0, -1.0, 0.0]) / np.sqrt(2.0)
#: Where a single sliver's far vertex goes, in cell widths: across the diagonal (negative: on
#: its own side), and up.
_SLIVERS = {None: (-0.03, 0.0), "flap": (0.03, 0.0), "crumple": (0.03, 0.16),
            "tilted": (-0.03, 0.052)}
#: (azimuth, elevation) of the view: from above-left, 45 degrees off the sheet's normal, so the
#: sheet and the hill's far slope are in sight and every defect, leaning toward the diagonal's
#: far side or folded flat, faces away.
VIEW = (-35.3, 30.0)


def _hill(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return 0.5 * np.exp(-((x - 0.35) ** 2 + (y - 0.35) ** 2) / 0.05)


def sheet_arrays(defect: str | None, n: int = 40) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions, faces, defect faces) of the sheet with ``defect`` (module docstring)."""
    xs = np.linspace(-1.0, 1.0, n + 1)
    gx, gy = np.meshgrid(xs, xs, indexing="xy")
    positions = [np.stack([gx.ravel(), gy.ravel(), _hill(gx, gy).ravel()], axis=1)]
    count = (n + 1) ** 2

    def vid(i: int, j: int) -> int:
        return j * (n + 1) + i

    faces = []
    defect_faces: list[int] = []
    step = xs[1] - xs[0]
    for j in range(n):
        for i in range(n):
            p00, p10, p11, p01 = vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)
            faces.append((p00, p10, p11))  # below the diagonal a -> b, with d = p10
            if (i, j) != defect_cell(n):
                faces.append((p00, p11, p01))
                continue
            a, b, c = p00, p11, p01
            middle = (positions[0][a] + positions[0][b]) / 2
            if defect in ("pair", "tent"):  # v and w at a third and two thirds
                v, w = count + len(positions) - 1, count + len(positions)
                third = (positions[0][b] - positions[0][a]) / 3
                pair = np.stack([positions[0][a] + third, middle + third / 2])
                if defect == "pair":  # both across
                    positions.append(pair + ACROSS * 0.03 * step)
                else:  # on their own side, w lifted
                    positions.append(pair - ACROSS * 0.03 * step + [[0, 0, 0], [0, 0, 0.1 * step]])
                faces += [(a, v, c), (v, w, c), (w, b, c)]
                defect_faces += [len(faces), len(faces) + 1]
                faces += [(a, b, w), (a, w, v)]
                continue
            across, lift = _SLIVERS[defect]
            v = count + len(positions) - 1
            positions.append((middle + ACROSS * across * step + [0.0, 0.0, lift * step])[None])
            faces += [(a, v, c), (v, b, c)]
            defect_faces.append(len(faces))
            faces.append((a, b, v))
    return (np.concatenate(positions).astype(np.float32), np.array(faces, dtype=np.uint32),
            np.array(defect_faces, dtype=np.intp))


def sheet(defect: str | None, n: int = 40) -> RenderMesh:
    """The sheet as a render mesh, centred and scaled into the unit sphere as the readers do."""
    positions, faces, _ = sheet_arrays(defect, n)
    centre = (positions.min(axis=0) + positions.max(axis=0)) / 2
    scale = 1.0 / float(np.linalg.norm(positions - centre, axis=1).max())
    source = SourceMesh(name=f"sheet-{defect}", path=f"sheet-{defect}",
                        positions=((positions - centre) * scale).astype(np.float32),
                        faces=faces, normals=None, uvs=None, colors=None, texture=None,
                        texture_name=None, center=centre, scale=scale)
    return build_render_mesh(source)
