"""Mesh geometry: welding, sort/grouping kernels, half-edge pairing, crease split, and the
render-mesh build that puts them together (``build_render_mesh``)."""

from celviewer.core.geometry.adjacency import HalfEdges, half_edges, pair_half_edges
from celviewer.core.geometry.creases import split_at_creases
from celviewer.core.geometry.render_mesh import build_render_mesh
from celviewer.core.geometry.sorting import bits_for, group_hashed, group_pairs, sort_packed
from celviewer.core.geometry.vectors import corner_sums, face_cross, unit_rows
from celviewer.core.geometry.weld import weld_positions

__all__ = [
    "HalfEdges", "bits_for", "build_render_mesh", "corner_sums", "face_cross", "group_hashed",
    "group_pairs", "half_edges", "pair_half_edges", "sort_packed", "split_at_creases",
    "unit_rows", "weld_positions",
]
