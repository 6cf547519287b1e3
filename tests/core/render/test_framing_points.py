"""Framing looks at a mesh's convex hull only where the mesh is large (``HULL_FROM``): the
hull and the vertices give the same framing, so a plain mesh's still need not import scipy."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.render.framing import frame_points, frame_turn, hull_points
from celviewer.options import CameraSettings


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
@pytest.mark.parametrize("seed", range(5))
def test_the_hull_frames_as_the_vertices_do(seed, projection):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(2000, 3)) * rng.uniform(0.2, 1.0, size=3)
    hull = hull_points(points)
    assert len(hull) < len(points)
    azimuth = float(rng.uniform(0, 360))
    for frame in (lambda camera, p: frame_points(camera, p, 1.5),
                  lambda camera, p: frame_turn(camera, p, 1.5, [0.0, 90.0, 180.0, 270.0])):
        framed = []
        for each in (points, hull):
            camera = CameraSettings(azimuth=azimuth, elevation=20.0, projection=projection)
            frame(camera, each)
            framed.append(camera)
        assert framed[0].distance == pytest.approx(framed[1].distance, rel=1e-9)
        assert np.allclose(framed[0].target, framed[1].target, atol=1e-9)
