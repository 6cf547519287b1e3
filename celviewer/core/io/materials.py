"""The material group of every face, for material lines.

Until faces carry materials of their own, a face's material is the part of the file it came
from: trimesh splits an OBJ at each ``usemtl`` and a glTF into its primitives, so the parts
are the material groups. This is the one place that decides it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def part_material_ids(face_counts: Sequence[int]) -> np.ndarray | None:
    """(F,) int32 material ids for parts of ``face_counts`` faces, in order; None for a single
    part (one material, no material lines)."""
    if len(face_counts) < 2:
        return None
    return np.repeat(np.arange(len(face_counts), dtype=np.int32), face_counts)
