"""The intersection search against every pair: the grid, its levels and the cheap tests keep
exactly the crossings the exact test finds over all pairs that share no vertex position."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from celviewer.bench.meshes import triangle_soup
from celviewer.core.geometry import intersections
from celviewer.core.geometry.intersections import crossing_faces, triangle_segments
from celviewer.core.geometry.weld import weld_positions


def every_pair(positions: np.ndarray, faces: np.ndarray) -> set[tuple[int, int]]:
    """The crossing pairs of faces, from the exact test over all pairs (no grid)."""
    positions = np.asarray(positions, dtype=np.float32).astype(np.float64)
    welded = weld_positions(positions.astype(np.float32))[0].take(faces)
    first, second = np.triu_indices(len(faces), 1)
    shared = (welded[first][:, :, None] == welded[second][:, None, :]).any(axis=(1, 2))
    first, second = first[~shared], second[~shared]
    triangles = positions[faces]
    _, ok = intersections._crossings(triangles[first], triangles[second])
    return set(zip(first[ok].tolist(), second[ok].tolist(), strict=True))


def found(positions: np.ndarray, faces: np.ndarray) -> set[tuple[int, int]]:
    segments, pairs = crossing_faces(positions, faces)
    assert len(segments) == len(pairs)
    result = {(int(a), int(b)) for a, b in pairs}
    assert len(result) == len(pairs), "a pair found twice"
    return result


#: The answer of the search before its rewrite for speed (tools/intersections_reference.py).
REFERENCE = Path(__file__).resolve().parents[2] / "data/meshes/intersections_reference.npz"


def canonical(segments: np.ndarray, pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Segments sorted by their pair, each with its ends in lexicographic order (which
    triangle of a pair the search takes first may swap a segment's ends)."""
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    segments, pairs = segments[order], pairs[order]
    ends = np.array([sorted(map(tuple, segment)) for segment in segments.tolist()],
                    dtype=segments.dtype)
    return ends.reshape(-1, 2, 3), pairs


@pytest.mark.parametrize("case", ["spheres", "soup"])
def test_the_segments_are_the_recorded_ones(case):
    # bit for bit the segments the search gave before it was rewritten for speed (and, for a
    # planted bug in the exact test or a prefilter that drops a pair, not these)
    recorded = np.load(REFERENCE)
    segments, pairs = crossing_faces(recorded[f"{case}_positions"], recorded[f"{case}_faces"])
    got_segments, got_pairs = canonical(segments, pairs)
    want_segments, want_pairs = canonical(recorded[f"{case}_segments"],
                                          recorded[f"{case}_pairs"].astype(np.int64))
    assert len(want_pairs) > 400
    assert np.array_equal(got_pairs, want_pairs)
    assert got_segments.dtype == np.float32
    assert np.array_equal(got_segments, want_segments)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(2, 160),
       big=st.integers(0, 6), spread=st.floats(0.5, 6.0))
def test_the_grid_finds_what_every_pair_finds(seed, count, big, spread):
    rng = np.random.default_rng(seed)
    sizes = rng.uniform(0.05, 0.4, size=count)
    # a few triangles many cells wide go to coarser levels, where the small ones are guests
    sizes[rng.choice(count, size=min(big, count), replace=False)] *= rng.uniform(4, 60)
    positions, faces = triangle_soup(rng, count, spread, sizes)
    assert found(positions, faces) == every_pair(positions, faces)


def test_overlapping_spheres_and_a_ground_plane_match_every_pair():
    spheres = trimesh.util.concatenate([
        trimesh.creation.icosphere(2),
        trimesh.creation.icosphere(2).apply_translation([0.7, 0.2, 0.1]),
        trimesh.creation.box(extents=[8.0, 0.1, 8.0]).apply_translation([0.0, -0.5, 0.0]),
    ])
    positions, faces = spheres.vertices, spheres.faces
    expected = every_pair(positions, faces)
    assert len(expected) > 100
    assert found(positions, faces) == expected


def test_segments_lie_on_both_triangles():
    first = np.array([[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]])
    second = np.array([[[0.5, 0.5, -1.0], [0.5, 0.5, 1.0], [3.0, 0.5, 0.0]]])
    (segment,) = triangle_segments(first, second)
    assert np.allclose(sorted(segment[:, 0]), [0.5, 2.0 - 0.5], atol=1e-9)
    assert np.allclose(segment[:, 1:], [[0.5, 0.0], [0.5, 0.0]])


@pytest.mark.parametrize("scale", [0.5, 2.0])
def test_the_answer_does_not_depend_on_the_cell_size(monkeypatch, scale):
    rng = np.random.default_rng(5)
    positions, faces = triangle_soup(rng, 300, 3.0, rng.uniform(0.05, 0.3, size=300))
    expected = found(positions, faces)
    monkeypatch.setattr(intersections, "_CELL_SCALE", scale)
    monkeypatch.setattr(intersections, "_PAIR_BLOCK", 97)  # many blocks
    assert found(positions, faces) == expected


def test_corners_a_rounding_away_from_a_plane_are_decided_in_float64():
    # a corner of the second triangle a hair below the first's plane (its other two well
    # above), far from the origin: float32 plane distances put many such corners on the wrong
    # side; the margin sends them to the float64 test, so the answer is every pair's
    rng = np.random.default_rng(11)
    positions, faces = [], []
    for trial in range(300):
        centre = rng.uniform(-300.0, 300.0, size=3)
        first = centre + rng.normal(size=(3, 3))
        normal = np.cross(first[1] - first[0], first[2] - first[0])
        normal /= np.linalg.norm(normal)
        inside = first.mean(axis=0)
        near = inside - normal * rng.uniform(0.0, 3e-5)
        second = np.array([near, inside + normal + rng.normal(size=3) * 0.2,
                           inside + normal + rng.normal(size=3) * 0.2])
        positions += [first, second]
        faces += [[6 * trial + k for k in range(3)], [6 * trial + 3 + k for k in range(3)]]
    positions = np.concatenate(positions).astype(np.float32)
    faces = np.array(faces)
    expected = every_pair(positions, faces)
    assert 10 < len(expected) < 290  # some cross, some round onto the plane
    assert found(positions, faces) == expected
