"""The window's still frame (the analytic anti-aliasing, ``view.window_aa``) draws Flight
Helmet's plinth outline as ``celviewer render`` (MSAA 4) does, not dashed.

Two causes, both of pixels a silhouette edge crosses without MSAA. (1) The line's coverage
counted only the share of such a pixel outside the edge, the rest being the fill's; but
where the pixel centre is outside the fill, the fill drew nothing there, and the background
showed between fill and line: a light dash wherever the slanting edge passed just inside a
pixel centre (the dark plinth's bottom edge against the grey). (2) The nameplate sits in a
recess, 1.5 mm behind its rim: the one depth test at each crossed pixel's centre met the rim
and dropped the pixel, where MSAA's samples on the plate's side keep the line."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.io import load_mesh
from celviewer.core.io.opening import Opening, apply_opening
from celviewer.core.render.camera import camera_matrices, project, reset
from celviewer.core.render.offscreen import render_image
from celviewer.options import Settings

from paths import DATA

HELMET = DATA / "gltf" / "flighthelmet" / "FlightHelmet.gltf"


@pytest.fixture(scope="module")
def helmet():
    return load_mesh(HELMET)


def _pictures(renderer, mesh, settings: Settings, size: tuple[int, int]):
    """(the CLI's MSAA 4 picture, the window's still frame) as grey levels."""
    renderer.set_mesh(mesh)
    settings.view.msaa = 4
    cli = render_image(settings, None, size, renderer=renderer)
    settings.view.msaa = 0
    window = render_image(settings, None, size, renderer=renderer, analytic=True)
    return (cli[..., :3].astype(float).mean(axis=2), window[..., :3].astype(float).mean(axis=2))


def test_the_plinth_outline_has_no_light_dashes_in_the_still_frame(renderer, helmet):
    size = (640, 480)
    settings = Settings()
    reset(settings.camera, size[0] / size[1])
    apply_opening(settings, helmet, size[0] / size[1], Opening())  # the first view, textured
    cli, window = _pictures(renderer, helmet, settings, size)
    plinth = slice(int(0.72 * size[1]), None)  # below the stand: the plinth
    lighter = (window[plinth] - cli[plinth]) > 60
    assert lighter.sum() <= 10, f"{lighter.sum()} pixels lighter than the CLI's"


def test_the_recessed_nameplate_keeps_its_bottom_outline(renderer, helmet):
    size = (920, 779)
    settings = Settings()
    settings.camera.azimuth, settings.camera.elevation, settings.camera.distance = -16, 4, 3.6
    cli, window = _pictures(renderer, helmet, settings, size)
    # the plate's bottom silhouette: the edges its front faces 41562 and 41606 share with the
    # faces below them, from one end to the other
    faces = helmet.faces
    ends = []
    for front, below in ((41562, 41571), (41606, 41609)):
        shared = [v for v in faces[front] if v in faces[below]]
        ends.append(project(helmet.positions[shared], camera_matrices(
            settings.camera, size[0] / size[1]).view_projection, size))
    start, end = min(np.vstack(ends), key=lambda p: p[0]), max(np.vstack(ends),
                                                                key=lambda p: p[0])

    def gaps(picture: np.ndarray) -> int:
        missing = 0
        for x in range(int(start[0]) + 3, int(end[0]) - 2):
            y = start[1] + (x + 0.5 - start[0]) / (end[0] - start[0]) * (end[1] - start[1])
            around = picture[int(y) - 2:int(y) + 3, x]
            missing += around.min() > 0.75 * picture[int(y) - 6, x]  # nothing darker: a gap
        return missing

    assert gaps(window) <= gaps(cli), (gaps(window), gaps(cli))
