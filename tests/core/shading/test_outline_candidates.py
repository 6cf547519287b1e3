"""The outline's candidate faces (core/outline.py): drawing only them gives the picture that
sending every face to the geometry shader gives, pixel for pixel, from outside the mesh and
with the camera inside it (vertices behind the camera)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import settings as hyp_settings
from hypothesis import strategies as st

import celviewer.core.render.outline_pass as outline_pass_module
from celviewer.core.io import SourceMesh, build_render_mesh, load_mesh
from celviewer.core.render.camera import camera_matrices
from celviewer.core.render.offscreen import render_image
from celviewer.core.render.renderer import Renderer
from celviewer.core.shading.outline import all_in_front, camera_centre, face_planes
from celviewer.options import CameraSettings, Settings

SIZE = (160, 120)


def every_face(patch: pytest.MonkeyPatch) -> None:
    """Make every face a candidate: the geometry shader then decides alone, the reference."""
    patch.setattr(outline_pass_module, "outline_candidates",
                  lambda planes, *args: np.arange(len(planes)))


def source(vertices: np.ndarray, faces: np.ndarray, name: str) -> SourceMesh:
    return SourceMesh(name=name, path=name, positions=np.ascontiguousarray(vertices, "f4"),
                      faces=np.ascontiguousarray(faces, "u4"), normals=None, uvs=None,
                      colors=None, texture=None, texture_name=None, center=np.zeros(3),
                      scale=1.0)


def awkward_meshes() -> dict[str, SourceMesh]:
    """Open rims, flipped windings, a non-manifold fin and zero-area faces."""
    sphere = trimesh.creation.icosphere(subdivisions=3)
    bowl = sphere.faces[sphere.triangles_center[:, 2] < 0.3]
    flipped = sphere.faces.copy()
    flipped[::7] = flipped[::7, ::-1]  # every seventh face wound the other way
    fin_vertices = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1],
                             [0.9, 0.1, 0.1]], dtype="f4")
    fin_vertices = (fin_vertices - fin_vertices.mean(axis=0)) * 0.9
    fin = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 5, 5], [2, 1, 4]])
    return {"bowl": source(sphere.vertices, bowl, "bowl"),
            "flipped": source(sphere.vertices, flipped, "flipped"),
            "fin": source(fin_vertices, fin, "fin")}


@pytest.fixture(scope="module")
def meshes(data_dir):
    found = {name: build_render_mesh(mesh) for name, mesh in awkward_meshes().items()}
    for name in ("fandisk.obj", "suzanne.obj", "spot.obj"):
        found[name] = load_mesh(data_dir / "meshes" / name)
    found["bunny.ply"] = load_mesh(data_dir / "golden" / "bunny.ply")
    return found


def poses(seed: int = 5, elevation: float = 70.0, distances: tuple[float, float] = (1.8, 4.0),
          inside: bool = False) -> list[CameraSettings]:
    """Six cameras round the mesh, every third orthographic; ``inside``: perspective cameras
    whose near plane cuts the mesh or that stand inside it, with a wide view."""
    rng = np.random.default_rng(seed)
    result = []
    for index in range(6):
        camera = CameraSettings()
        camera.azimuth = float(rng.uniform(0.0, 360.0))
        camera.elevation = float(rng.uniform(-elevation, elevation))
        camera.distance = float(rng.uniform(*distances))
        if inside:
            camera.fov = 90.0
        elif index % 3 == 2:
            camera.projection = "orthographic"
        result.append(camera)
    return result


@pytest.mark.parametrize("method", ["silhouette", "backface"])
def test_candidates_draw_what_every_face_draws(ctx, meshes, monkeypatch, method) -> None:
    renderer = Renderer(ctx)
    try:
        for name, mesh in meshes.items():
            renderer.set_mesh(mesh)
            outline_pixels = 0
            for camera in poses():
                settings = Settings()
                settings.camera = camera
                settings.view.msaa = 0
                settings.outline.method = method
                settings.outline.width = 3.0
                settings.outline.color = (1.0, 0.0, 0.0, 1.0)
                short_cut = render_image(settings, None, SIZE, renderer=renderer)
                with monkeypatch.context() as patch:
                    every_face(patch)
                    renderer.set_mesh(mesh)  # forget the cached candidates
                    reference = render_image(settings, None, SIZE, renderer=renderer)
                red = (reference[..., 0] > 200) & (reference[..., 1] < 50)
                outline_pixels += int(red.sum())
                assert np.array_equal(short_cut, reference), (name, method, camera)
                renderer.set_mesh(mesh)
            assert outline_pixels > 500, name  # there were outlines to compare
            # far fewer faces than the mesh has go to the geometry shader
            count = renderer._outline_faces(method, camera_matrices(poses()[0], 4 / 3)
                                            .view_projection)
            assert count < max(0.5 * mesh.triangle_count, 60), name
    finally:
        renderer.release()


@pytest.mark.parametrize("method", ["silhouette", "backface"])
def test_a_camera_inside_the_mesh_draws_what_every_face_draws(ctx, meshes, monkeypatch,
                                                               method) -> None:
    renderer = Renderer(ctx)
    try:
        outline_pixels = {}
        for name in ("bunny.ply", "fandisk.obj", "suzanne.obj", "spot.obj"):
            mesh = meshes[name]
            renderer.set_mesh(mesh)
            outline_pixels[name], sent = 0, []
            # some vertices have clip w <= 0: the plane test alone would be wrong there
            for camera in poses(9, 60.0, (0.05, 0.5), inside=True):
                settings = Settings()
                settings.camera = camera
                settings.view.msaa = 0
                settings.outline.method = method
                settings.outline.color = (1.0, 0.0, 0.0, 1.0)
                view_projection = camera_matrices(camera, SIZE[0] / SIZE[1]).view_projection
                w = mesh.positions @ view_projection[3, :3] + view_projection[3, 3]
                assert (w <= 0).any(), (name, camera)  # the case this test is about
                short_cut = render_image(settings, None, SIZE, renderer=renderer)
                sent.append(renderer._outline_faces(method, view_projection))
                with monkeypatch.context() as patch:
                    every_face(patch)
                    renderer.set_mesh(mesh)
                    reference = render_image(settings, None, SIZE, renderer=renderer)
                renderer.set_mesh(mesh)
                red = (reference[..., 0] > 200) & (reference[..., 1] < 50)
                outline_pixels[name] += int(red.sum())
                assert np.array_equal(short_cut, reference), (name, method, camera)
            assert np.median(sent) < 0.5 * mesh.triangle_count, (name, sent)
        assert min(outline_pixels.values()) > 200, outline_pixels  # outlines to compare
    finally:
        renderer.release()


coordinates = st.floats(-1.0, 1.0, allow_nan=False)


@hyp_settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), azimuth=st.floats(0.0, 360.0),
       elevation=st.floats(-85.0, 85.0), distance=st.floats(0.3, 6.0),
       orthographic=st.booleans())
def test_facing_and_front_tests_agree_with_the_projection(seed, azimuth, elevation, distance,
                                                          orthographic) -> None:
    """plane . E has the sign of the screen-space area of every triangle in front of the
    camera, and all_in_front never says so when a vertex has w <= 0."""
    camera = CameraSettings(azimuth=azimuth, elevation=elevation, distance=distance,
                            projection="orthographic" if orthographic else "perspective")
    view_projection = camera_matrices(camera, 1.5).view_projection
    rng = np.random.default_rng(seed)
    positions = rng.uniform(-1.0, 1.0, (60, 3)).astype("f4")
    faces = rng.integers(0, 60, (40, 3))
    p = positions.astype(np.float64)
    cross = np.cross(p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 0]])
    facing = face_planes(cross.astype("f4"), positions[faces[:, 0]]) @ \
        camera_centre(view_projection).astype("f4")
    clip = np.c_[p, np.ones(len(p))] @ view_projection.T
    corners = clip[faces]
    in_front = (corners[..., 3] > 0).all(axis=1)
    area = np.linalg.det(corners[..., [0, 1, 3]])
    clear = in_front & (np.abs(facing) > 1e-4)
    assert np.array_equal(np.sign(area[clear]), np.sign(facing[clear]))
    centre = p.mean(axis=0)
    radius = float(np.linalg.norm(p - centre, axis=1).max())
    if all_in_front(positions, view_projection, centre, radius):
        assert (clip[:, 3] > 0).all()
