"""Line types beside the silhouette, widths that follow the image, smoothed shading normals.

Every fixture is made here in code: a box, two overlapping spheres, a strip of quads in two
materials, a noisy sphere. Lines are drawn red on a green fill so their pixels can be counted.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy import ndimage

from celviewer.core.geometry import build_render_mesh
from celviewer.core.geometry import intersections as intersections_module
from celviewer.core.geometry.intersections import intersection_segments
from celviewer.core.geometry.lines import line_edges, prepare
from celviewer.core.meshdata import Material, SourceMesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import CameraSettings, Light, Settings

from imagecompare import compare_to_baseline

RED = (1.0, 0.0, 0.0, 1.0)
BLUE = (0.0, 0.0, 1.0, 1.0)
GREEN = (0.0, 1.0, 0.0, 1.0)
SIZE = (160, 120)


def make_mesh(positions, faces, material_ids=None, name="fixture"):
    positions = np.asarray(positions, dtype=np.float64)
    center = (positions.min(axis=0) + positions.max(axis=0)) / 2
    scale = 1.0 / np.linalg.norm(positions - center, axis=1).max()
    source = SourceMesh(name=name, path=name, positions=((positions - center) * scale)
                        .astype(np.float32), faces=np.asarray(faces, dtype=np.uint32),
                        normals=None, uvs=None, colors=None, texture=None, texture_name=None,
                        center=center, scale=float(scale))
    if material_ids is not None:  # runs of equal ids, as the readers group faces
        ids = np.asarray(material_ids)
        starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
        counts = np.diff(np.r_[starts, len(ids)])
        source.materials = [Material(f"m{i}") for i in range(int(ids.max()) + 1)]
        source.material_spans = [(int(ids[s]), int(s), int(c))
                                 for s, c in zip(starts, counts, strict=True)]
    return build_render_mesh(source)


def box():
    shape = trimesh.creation.box((1.0, 1.0, 1.0))
    return make_mesh(shape.vertices, shape.faces, name="box")


def two_spheres():
    a = trimesh.creation.icosphere(3, radius=0.6)
    b = trimesh.creation.icosphere(3, radius=0.6)
    b.apply_translation([0.6, 0.1, 0.0])
    return make_mesh(np.vstack([a.vertices, b.vertices]),
                     np.vstack([a.faces, b.faces + len(a.vertices)]), name="spheres")


def quad_strip():
    """Four quads along x in the z = 0 plane, facing +z; the left two are material 0."""
    xs = np.linspace(-1.0, 1.0, 5)
    positions = [(x, y, 0.0) for x in xs for y in (-0.3, 0.3)]
    faces, materials = [], []
    for i in range(4):
        a, b, c, d = 2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1
        faces += [(a, b, c), (a, c, d)]
        materials += [0 if i < 2 else 1] * 2
    return make_mesh(positions, faces, materials, name="strip")


def noisy_sphere(seed=7):
    shape = trimesh.creation.icosphere(5)
    rng = np.random.default_rng(seed)
    vertices = shape.vertices * (1.0 + rng.normal(0.0, 0.004, (len(shape.vertices), 1)))
    return make_mesh(vertices, shape.faces, name="noisy")


def line_settings(**lines) -> Settings:
    settings = Settings()
    settings.view.msaa = 0
    settings.shading.mode = "flat"
    settings.shading.base_color = GREEN
    settings.outline.color = BLUE
    settings.camera = CameraSettings(azimuth=35.0, elevation=25.0)
    for kind in ("crease", "boundary", "material", "intersection"):
        setattr(settings.lines, kind, kind in lines)
        if kind in lines:
            setattr(settings.lines, f"{kind}_color", RED)
    for name, value in lines.items():
        if not isinstance(value, bool):
            setattr(settings.lines, name, value)
    return settings


def draw(renderer, mesh, settings, size=SIZE) -> np.ndarray:
    prepare(mesh, settings)
    renderer.set_mesh(mesh)
    return render_image(settings, None, size, renderer=renderer)


def red(image: np.ndarray) -> np.ndarray:
    return (image[..., 0] > 200) & (image[..., 1] < 60) & (image[..., 2] < 60)


def blue(image: np.ndarray) -> np.ndarray:
    return (image[..., 2] > 200) & (image[..., 0] < 60) & (image[..., 1] < 60)


# --- crease -------------------------------------------------------------------------------------


def test_a_box_has_crease_lines_on_its_inner_edges_and_none_above_90_degrees(renderer):
    mesh = box()
    assert len(line_edges(mesh, "crease", 60.0)) == 12  # the cube's edges, not its diagonals
    assert len(line_edges(mesh, "crease", 95.0)) == 0
    image = draw(renderer, mesh, line_settings(crease=True))
    # the three edges meeting at the front corner lie inside the silhouette (blue)
    inside = ndimage.binary_erosion(~np.all(image[..., :3] == image[0, 0, :3], axis=-1),
                                    iterations=5)
    assert (red(image) & inside).sum() > 60
    none = draw(renderer, mesh, line_settings(crease=True, crease_angle=95.0))
    assert red(none).sum() == 0
    compare_to_baseline("lines_crease_box", image)


def test_crease_lines_need_both_faces_visible(renderer):
    """Seen head-on, a box shows one face: its four edges are silhouette, not crease."""
    settings = line_settings(crease=True)
    settings.camera = CameraSettings(azimuth=0.0, elevation=0.0, projection="orthographic")
    assert red(draw(renderer, box(), settings)).sum() == 0


# --- intersection -------------------------------------------------------------------------------


def test_two_overlapping_spheres_have_an_intersection_line_only_with_the_flag(renderer):
    mesh = two_spheres()
    segments = intersection_segments(mesh.positions, mesh.faces)
    assert len(segments) > 50
    # every point lies on both (normalised) spheres: a circle in the plane between them
    points = segments.reshape(-1, 3)
    assert np.ptp(points @ np.array([0.6, 0.1, 0.0]) / np.hypot(0.6, 0.1)) < 0.02
    settings = line_settings(intersection=True)
    settings.camera = CameraSettings(azimuth=0.0, elevation=50.0)
    image = draw(renderer, mesh, settings)
    assert red(image).sum() > 40
    settings.lines.intersection = False
    assert red(draw(renderer, mesh, settings)).sum() == 0
    compare_to_baseline("lines_intersection_spheres", image)


def test_intersections_are_kept_in_the_prepared_mesh_cache(tmp_path, monkeypatch):
    # one cache (core/cache.py): the search runs once per mesh content, then a new process
    # (here: a fresh mesh of the same key) reads the segments back from disk
    monkeypatch.setenv("CELVIEWER_CACHE", "on")
    monkeypatch.setenv("CELVIEWER_CACHE_DIR", str(tmp_path))
    searches = []
    search = intersections_module.crossing_faces

    def counted(positions, faces):
        searches.append(len(faces))
        return search(positions, faces)

    monkeypatch.setattr(intersections_module, "crossing_faces", counted)
    mesh = two_spheres()
    mesh.cache_key = "two spheres"
    first = line_edges(mesh, "intersection")
    assert len(searches) == 1 and len(first) > 50
    assert list(tmp_path.glob("*.cvc"))
    again = two_spheres()
    again.cache_key = "two spheres"
    assert np.array_equal(line_edges(again, "intersection"), first)
    assert len(searches) == 1
    other = two_spheres()  # a mesh not read from a file has no key: searched, not kept
    assert np.array_equal(line_edges(other, "intersection"), first)
    assert len(searches) == 2


def test_one_sphere_does_not_cross_itself():
    shape = trimesh.creation.icosphere(3)
    assert len(intersection_segments(shape.vertices, shape.faces)) == 0


# --- material -----------------------------------------------------------------------------------


def test_material_lines_run_along_the_border_between_two_materials(renderer):
    mesh = quad_strip()
    assert len(line_edges(mesh, "material")) == 1
    settings = line_settings(material=True)
    settings.camera = CameraSettings(azimuth=0.0, elevation=0.0, projection="orthographic")
    settings.lines.material_width = 3.0
    image = draw(renderer, mesh, settings)
    columns = np.flatnonzero(red(image).any(axis=0))
    assert len(columns) == 3 and abs(columns.mean() - (SIZE[0] - 1) / 2) <= 1.0
    rows = np.flatnonzero(red(image).any(axis=1))
    assert len(rows) > 10
    compare_to_baseline("lines_material_strip", image)


def test_an_obj_with_two_usemtl_groups_has_material_lines(tmp_path):
    from celviewer.core.io import load_mesh

    (tmp_path / "two.mtl").write_text("newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 0 1\n")
    (tmp_path / "two.obj").write_text(
        "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n"
        "usemtl a\nf 1 2 5\nf 1 5 4\nusemtl b\nf 2 3 6\nf 2 6 5\n")
    mesh = load_mesh(tmp_path / "two.obj")
    assert len(mesh.source.materials) == 2
    assert len(line_edges(mesh, "material")) == 1


# --- boundary -----------------------------------------------------------------------------------


def test_boundary_lines_take_their_own_colour_or_go_off(renderer):
    mesh = quad_strip()
    settings = line_settings(boundary=True)
    settings.camera = CameraSettings(azimuth=0.0, elevation=0.0, projection="orthographic")
    assert red(draw(renderer, mesh, settings)).sum() > 100
    settings.lines.boundary = False
    image = draw(renderer, mesh, settings)
    assert red(image).sum() == 0 and blue(image).sum() == 0
    settings.lines.boundary = True
    settings.lines.boundary_color = None  # the outline's: drawn by the silhouette as before
    image = draw(renderer, mesh, settings)
    assert blue(image).sum() > 100 and red(image).sum() == 0
    compare_to_baseline("lines_boundary_strip", draw(renderer, mesh, line_settings(
        boundary=True, boundary_width=5.0)))


# --- widths that follow the image ---------------------------------------------------------------


def _outline_width(image: np.ndarray) -> int:
    """The outline's thickness on the middle row, at the left of the mesh."""
    row = blue(image)[image.shape[0] // 2].astype(int)
    edges = np.flatnonzero(np.diff(np.r_[0, row, 0]))
    return int(edges[1] - edges[0])


def test_a_3px_outline_is_about_6px_at_twice_the_reference_height(renderer):
    mesh = two_spheres()
    settings = line_settings()
    settings.outline.width = 3.0
    settings.lines.reference_height = 120.0
    settings.camera = CameraSettings(azimuth=0.0, elevation=0.0)
    at_reference = _outline_width(draw(renderer, mesh, settings, (160, 120)))
    twice = _outline_width(draw(renderer, mesh, settings, (320, 240)))
    assert at_reference in (3, 4)
    assert 5 <= twice <= 7
    settings.lines.reference_height = 0.0  # exact pixels again
    assert _outline_width(draw(renderer, mesh, settings, (320, 240))) == at_reference


# --- normal smoothing ---------------------------------------------------------------------------


def _band_islands(image: np.ndarray) -> int:
    """Connected regions of one colour, over every colour on the mesh."""
    colours = image[..., :3].reshape(-1, 3)
    keys = colours[:, 0].astype(int) << 16 | colours[:, 1].astype(int) << 8 | colours[:, 2]
    keys = keys.reshape(image.shape[:2])
    background = keys[0, 0]
    count = 0
    for key in np.unique(keys):
        if key != background:
            count += ndimage.label(keys == key)[1]
    return count


def test_normal_smoothing_removes_at_least_half_of_the_band_islands(renderer):
    mesh = noisy_sphere()
    settings = Settings()
    settings.view.msaa = 0
    settings.outline.enabled = False
    settings.lights = [Light(vector=(0.5, 0.6, 0.7))]
    noisy = _band_islands(draw(renderer, mesh, settings, (320, 240)))
    settings.smoothing.normals = 10
    image = draw(renderer, mesh, settings, (320, 240))
    smoothed = _band_islands(image)
    assert smoothed * 2 <= noisy, (noisy, smoothed)
    # geometry unchanged: the same pixels are mesh
    settings.smoothing.normals = 0
    plain = draw(renderer, mesh, settings, (320, 240))
    mesh_pixels = lambda i: np.any(i[..., :3] != i[0, 0, :3], axis=-1)  # noqa: E731
    assert np.array_equal(mesh_pixels(plain), mesh_pixels(image))


@pytest.mark.parametrize("steps", [0, 3])
def test_smoothed_normals_are_unit_and_kept_per_mesh(steps):
    from celviewer.core.geometry.smoothing import ready_normals, smooth_normals

    mesh = noisy_sphere()
    assert (ready_normals(mesh, steps) is None) == (steps > 0)
    normals = smooth_normals(mesh, steps)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
    assert smooth_normals(mesh, steps) is normals
