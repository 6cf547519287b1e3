"""The outline looks across the folded and crumpled patches of scans (core/geometry/folds.py).

Each defect of ``foldfixtures`` sits inside a flat sheet that also has a hill (a real
silhouette) and open edges (boundary lines). Without the look-across the silhouette shader
draws a dot around the defect; with it, the outline is the one the clean sheet draws, pixel
for pixel: no dot, and every silhouette and boundary pixel where it was.
"""

from __future__ import annotations

import numpy as np
import pytest
from foldfixtures import DEFECTS, VIEW, defect_cell, sheet, sheet_arrays
from scipy import ndimage

import celviewer.core.geometry.render_mesh as render_mesh
import celviewer.core.render.outline_pass as outline_pass
from celviewer.core.geometry.folds import patch_faces
from celviewer.core.render.camera import camera_matrices, project
from celviewer.core.render.offscreen import render_image
from celviewer.core.shading.outline import camera_centre, face_planes
from celviewer.options import CameraSettings, Settings

SIZE = (160, 120)
GREEN = (0.0, 1.0, 0.0, 1.0)
RED = (1.0, 0.0, 0.0, 1.0)
BLUE = (0.0, 0.0, 1.0, 1.0)
#: Half the side of the square around the defect where its dot would be, in pixels.
REACH = 6


def outline_settings() -> Settings:
    settings = Settings()
    settings.view.msaa = 0
    settings.shading.mode = "flat"
    settings.shading.base_color = GREEN
    settings.outline.color = BLUE
    settings.camera = CameraSettings(azimuth=VIEW[0], elevation=VIEW[1], distance=2.7)
    return settings


def draw(renderer, mesh, settings) -> np.ndarray:
    renderer.set_mesh(mesh)
    return render_image(settings, None, SIZE, renderer=renderer)


def outline_pixels(renderer, mesh, settings) -> np.ndarray:
    image = draw(renderer, mesh, settings)
    return (image[..., 2] > 200) & (image[..., 0] < 60) & (image[..., 1] < 60)


def crease_pixels(renderer, mesh, settings) -> np.ndarray:
    image = draw(renderer, mesh, settings)
    return (image[..., 0] > 200) & (image[..., 1] < 60) & (image[..., 2] < 60)


def defect_window(mesh, settings, defect: str) -> tuple[slice, slice]:
    """The pixels within REACH of the defect's faces."""
    _, _, faces = sheet_arrays(defect)
    matrices = camera_matrices(settings.camera, SIZE[0] / SIZE[1])
    points = project(mesh.positions[mesh.faces[faces].ravel()], matrices.view_projection, SIZE)
    (x0, y0), (x1, y1) = points.min(axis=0), points.max(axis=0)
    return (slice(max(int(y0) - REACH, 0), int(y1) + REACH + 1),
            slice(max(int(x0) - REACH, 0), int(x1) + REACH + 1))


@pytest.mark.parametrize("defect", DEFECTS)
def test_the_outline_draws_no_dot_around_a_scan_defect(renderer, monkeypatch, defect):
    settings = outline_settings()
    mesh = sheet(defect)
    # the view the test needs: the sheet faces the camera, the defect (one of the tent's two
    # slivers) faces away
    corners = mesh.positions[mesh.faces.astype(np.intp)]
    planes = face_planes(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]),
                         corners[:, 0])  # the faces' own: the build zeroes the patch's
    facing = planes @ camera_centre(
        camera_matrices(settings.camera, SIZE[0] / SIZE[1]).view_projection)
    _, _, defect_faces = sheet_arrays(defect)
    assert (facing[defect_faces] < 0).sum() == (1 if defect == "tent" else len(defect_faces))
    assert (np.delete(facing, defect_faces) > 0).mean() > 0.9
    assert set(patch_faces(mesh).tolist()) == set(defect_faces)

    window = defect_window(mesh, settings, defect)
    after = outline_pixels(renderer, mesh, settings)
    clean = outline_pixels(renderer, sheet(None), settings)
    with monkeypatch.context() as patch:
        patch.setattr(render_mesh, "look_across_folds", lambda *args: [])
        before = outline_pixels(renderer, sheet(defect), settings)

    assert before[window].sum() >= 4, "the defect should draw a dot without the look-across"
    assert after[window].sum() == 0
    assert clean[window].sum() == 0
    # everything else is the clean sheet's outline: the boundary all round and the hill's
    # silhouette inside the sheet
    np.testing.assert_array_equal(after, clean)
    sheet_pixels = ndimage.binary_fill_holes(ndimage.binary_closing(clean, iterations=3))
    inside = ndimage.binary_erosion(sheet_pixels, iterations=6)
    assert (clean & inside).sum() > 20, "the hill's silhouette"
    assert (clean & ~inside).sum() > 200, "the boundary lines"


@pytest.mark.parametrize("defect", DEFECTS)
def test_crease_lines_draw_no_dot_around_a_scan_defect(renderer, monkeypatch, defect):
    """A patch's edges are sharp (a flap's 180 degrees), but they are noise, not creases."""
    settings = outline_settings()
    settings.lines.crease = True
    settings.lines.crease_color = RED
    settings.lines.crease_angle = 30.0
    mesh = sheet(defect)
    window = defect_window(mesh, settings, defect)
    after = crease_pixels(renderer, mesh, settings)
    clean = crease_pixels(renderer, sheet(None), settings)
    real = render_mesh.look_across_folds

    def planes_kept(positions, faces, adjacency, planes, *rest):
        kept = planes.copy()
        patches = real(positions, faces, adjacency, planes, *rest)
        planes[:] = kept
        return patches

    with monkeypatch.context() as patch:  # the outline looks past the patch, the creases not
        patch.setattr(render_mesh, "look_across_folds", planes_kept)
        before = crease_pixels(renderer, sheet(defect), settings)
    if defect != "tilted":  # seen from its back, the tilted sliver's edges are not visible
        assert before[window].sum() >= 4, "the patch's edges are creases if not left out"
    assert after[window].sum() == 0
    np.testing.assert_array_equal(after, clean)


@pytest.mark.parametrize("method", ["silhouette", "backface"])
def test_the_candidate_short_cut_draws_what_every_face_draws(renderer, monkeypatch, method):
    """The faces whose rows look past a patch stay candidates from every view (folds.py
    zeroes the patch's planes), so drawing the candidates only changes no pixel."""
    rng = np.random.default_rng(11)
    for defect in DEFECTS:
        mesh = sheet(defect)
        for _ in range(8):
            settings = outline_settings()
            settings.outline.method = method
            settings.camera.azimuth = float(rng.uniform(0.0, 360.0))
            settings.camera.elevation = float(rng.uniform(-80.0, 80.0))
            short_cut = draw(renderer, mesh, settings)
            with monkeypatch.context() as patch:  # every face to the geometry shader
                patch.setattr(outline_pass, "outline_candidates",
                              lambda planes, *args: np.arange(len(planes)))
                every_face = draw(renderer, mesh, settings)
            assert np.array_equal(short_cut, every_face), (defect, method, settings.camera)


def test_the_defect_cell_is_inside_the_flat_part():
    positions, faces, defect_faces = sheet_arrays("flap")
    corners = positions[faces[defect_faces].ravel()]
    assert np.abs(corners[:, 2]).max() < 1e-3
    assert min(defect_cell(40)) > 3
