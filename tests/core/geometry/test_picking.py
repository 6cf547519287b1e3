"""The face a ray meets first (``core.geometry.picking``), for Alt+click's material."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from celviewer.core.geometry.picking import first_face

# Two unit quads facing +z: one at z=0 (faces 0 and 1), one in front at z=0.5 shifted
# right by 0.5 (faces 2 and 3).
POSITIONS = np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0],
                      [0, -0.5, 0.5], [1, -0.5, 0.5], [1, 0.5, 0.5], [0, 0.5, 0.5]],
                     dtype=np.float32)
FACES = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
DOWN = np.array([0.0, 0.0, -1.0])


def test_the_nearest_face_along_the_ray_wins():
    assert first_face(POSITIONS, FACES, np.array([-0.25, 0.25, 2.0]), DOWN) == 1
    assert first_face(POSITIONS, FACES, np.array([0.25, 0.0, 2.0]), DOWN) in (2, 3)  # in front
    assert first_face(POSITIONS, FACES, np.array([0.25, 0.0, 0.25]), DOWN) in (0, 1)  # between
    assert first_face(POSITIONS, FACES, np.array([0.25, 0.0, -1.0]), -DOWN) in (0, 1)  # behind
    assert first_face(POSITIONS, FACES, np.array([2.0, 0.0, 2.0]), DOWN) is None
    assert first_face(POSITIONS, FACES, np.array([0.0, 0.0, 2.0]), -DOWN) is None  # away


@settings(max_examples=60, deadline=None)
@given(st.floats(-0.45, 0.95), st.floats(-0.45, 0.45))
def test_a_ray_straight_down_meets_the_upper_quad_wherever_it_is(x, y):
    face = first_face(POSITIONS, FACES, np.array([x, y, 3.0]), DOWN)
    assert face is not None
    assert (face >= 2) == (x > 0.0 + 1e-6) or abs(x) < 1e-5
