"""The box a reduced frame is filtered up over holds every pixel the mesh can cover
(``app/viewport/reduced_resolution.py``): property tests over cameras and boxes."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from celviewer.app.viewport.reduced_resolution import covered_box, line_margin, reduced_size
from celviewer.core.render.camera import camera_matrices
from celviewer.options import Settings

SIZE = (920, 780)


@settings(max_examples=60, deadline=None)
@given(azimuth=st.floats(-180, 180), elevation=st.floats(-80, 80),
       distance=st.floats(1.5, 8.0), seed=st.integers(0, 2**16))
def test_every_point_of_the_mesh_is_inside_the_box(azimuth, elevation, distance, seed):
    camera = Settings().camera
    camera.azimuth, camera.elevation, camera.distance = azimuth, elevation, distance
    view_projection = camera_matrices(camera, SIZE[0] / SIZE[1]).view_projection
    points = np.random.default_rng(seed).uniform(-0.6, 0.6, (200, 3))
    low, high = points.min(axis=0), points.max(axis=0)
    box = covered_box(low, high, view_projection, SIZE, margin=3.0)
    clip = np.c_[points, np.ones(len(points))] @ view_projection.T
    if box is None:  # only when part of the box is behind the eye
        return
    assert (clip[:, 3] > 0).all()
    pixels = (clip[:, :2] / clip[:, 3:] * 0.5 + 0.5) * np.asarray(SIZE)
    x, y, width, height = box
    on_screen = ((pixels >= 0) & (pixels < np.asarray(SIZE))).all(axis=1)
    inside = ((pixels[:, 0] >= x + 3 - 1e-6) & (pixels[:, 0] <= x + width - 3 + 1e-6)
              & (pixels[:, 1] >= y + 3 - 1e-6) & (pixels[:, 1] <= y + height - 3 + 1e-6))
    assert inside[on_screen & (pixels[:, 0] > 3) & (pixels[:, 1] > 3)
                  & (pixels[:, 0] < SIZE[0] - 3) & (pixels[:, 1] < SIZE[1] - 3)].all()


def test_a_box_around_the_eye_covers_the_viewport():
    camera = Settings().camera
    camera.distance = 2.0
    matrices = camera_matrices(camera, SIZE[0] / SIZE[1])
    assert covered_box(matrices.eye - 0.5, matrices.eye + 0.5, matrices.view_projection,
                       SIZE, 3.0) is None


def test_the_margin_follows_the_widest_line_and_the_reference_height():
    look = Settings()
    look.outline.width, look.lines.crease_width = 3.0, 7.0
    assert line_margin(look, 780) == 4.0 + 14.0
    look.lines.reference_height = 390.0
    assert line_margin(look, 780) == 4.0 + 28.0
    assert reduced_size((921, 780)) == (460, 390)
