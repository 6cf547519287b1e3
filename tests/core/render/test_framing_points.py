"""Framing looks at a mesh's convex hull only where the mesh is large (``HULL_FROM``): the
hull and the vertices give the same framing, so a plain mesh's still need not import scipy."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.render import framing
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


def test_qhull_never_takes_more_than_a_block_of_points(monkeypatch):
    """Qhull holds about 600 bytes a point while it works: on a 10M-triangle sphere (every
    vertex on its hull) it took 1 GB, the render's peak. Points all on a sphere are framed
    as they are, each of them kept, and Qhull sees at most ``HULL_BLOCK`` points at once."""
    import scipy.spatial

    taken: list[int] = []
    qhull = scipy.spatial.ConvexHull

    def counting(points, *args, **kwargs):
        taken.append(len(points))
        return qhull(points, *args, **kwargs)

    monkeypatch.setattr(scipy.spatial, "ConvexHull", counting)
    monkeypatch.setattr(framing, "HULL_BLOCK", 1000)
    rng = np.random.default_rng(3)
    sphere = rng.normal(size=(5000, 3)).astype(np.float32)
    sphere /= np.linalg.norm(sphere, axis=1)[:, None]
    kept = hull_points(sphere)
    assert taken and max(taken) <= 1000
    assert len(kept) == len(sphere)
    blob = rng.normal(size=(5000, 3)) * [1.0, 0.5, 0.3]
    taken.clear()
    assert len(hull_points(blob)) < 200 and max(taken) <= 1000
    for points, each in ((sphere, kept), (blob, hull_points(blob))):
        framed = []
        for chosen in (points, each):
            camera = CameraSettings(azimuth=30.0, elevation=20.0)
            frame_points(camera, chosen, 16 / 9)
            framed.append(camera)
        assert framed[0].distance == pytest.approx(framed[1].distance, rel=1e-9)
        assert np.allclose(framed[0].target, framed[1].target, atol=1e-9)
