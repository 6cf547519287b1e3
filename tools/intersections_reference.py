"""Record the intersection search's answer on two small meshes, for the equality test.

    python tools/intersections_reference.py

Writes ``tests/data/meshes/intersections_reference.npz``: per case (two overlapping
icospheres on a thin box, a random soup of triangles with a few many cells wide) its
positions, faces, and the segments and face pairs ``crossing_faces`` finds, sorted by pair.
``tests/core/geometry/test_intersections.py`` checks that the search still gives exactly
these segments. The committed file was made by the search before its rewrite for speed
(issue 26); remake it only where the answer is meant to change, and say why in the commit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from celviewer.bench.meshes import triangle_soup
from celviewer.core.geometry.intersections import crossing_faces

OUT = Path(__file__).resolve().parent.parent / "tests/data/meshes/intersections_reference.npz"


def cases() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    spheres = trimesh.util.concatenate([
        trimesh.creation.icosphere(3),
        trimesh.creation.icosphere(3).apply_translation([0.7, 0.2, 0.1]),
        trimesh.creation.box(extents=[8.0, 0.1, 8.0]).apply_translation([0.0, -0.5, 0.0]),
    ])
    rng = np.random.default_rng(2026)
    sizes = rng.uniform(0.05, 0.4, size=400)
    sizes[rng.choice(400, 6, replace=False)] *= 30
    return {"spheres": (spheres.vertices.astype(np.float32), np.asarray(spheres.faces)),
            "soup": triangle_soup(rng, 400, 4.0, sizes)}


def main() -> None:
    arrays = {}
    for name, (positions, faces) in cases().items():
        segments, pairs = crossing_faces(positions, faces)
        order = np.lexsort((pairs[:, 1], pairs[:, 0]))
        arrays[f"{name}_positions"] = positions
        arrays[f"{name}_faces"] = faces.astype(np.int32)
        arrays[f"{name}_segments"] = segments[order]
        arrays[f"{name}_pairs"] = pairs[order].astype(np.int32)
        print(f"{name}: {len(faces)} faces, {len(segments)} segments")
    np.savez_compressed(OUT, **arrays)


if __name__ == "__main__":
    main()
