"""Strokes: tapered ends, width curves, line colour from the base colour, screen-space edges.

Lines are drawn red on the default fill so their pixels can be counted; golden images keep
the taper, the distance curve and the screen outline."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from celviewer.core.geometry import build_render_mesh
from celviewer.core.geometry.strokes import chain
from celviewer.core.meshdata import SourceMesh
from celviewer.core.render.offscreen import create_context, render_image
from celviewer.core.render.renderer import Renderer
from celviewer.core.render.strokes import StrokeInputs, frame_strokes
from celviewer.options import Settings

from imagecompare import compare_to_baseline

pytestmark = pytest.mark.gl
SIZE = (160, 120)
RED = (1.0, 0.0, 0.0, 1.0)


def _mesh(shape: trimesh.Trimesh, name: str):
    positions = np.asarray(shape.vertices, dtype=np.float64)
    centre = (positions.min(axis=0) + positions.max(axis=0)) / 2
    scale = 1.0 / np.linalg.norm(positions - centre, axis=1).max()
    return build_render_mesh(SourceMesh(
        name=name, path=name, positions=((positions - centre) * scale).astype(np.float32),
        faces=np.asarray(shape.faces, dtype=np.uint32), normals=None, uvs=None, colors=None,
        texture=None, texture_name=None, center=centre, scale=float(scale)))


def bowl():
    """The lower part of a sphere: a silhouette and an open rim, which meet in two ends."""
    sphere = trimesh.creation.icosphere(4)
    return _mesh(trimesh.Trimesh(sphere.vertices, sphere.faces[
        sphere.triangles_center[:, 1] < 0.3], process=False), "bowl")


def strip():
    """A long flat strip seen from the front: one open stroke round its border."""
    box = trimesh.creation.box((3.0, 0.2, 0.2))
    return _mesh(box, "strip")


def _red(image: np.ndarray) -> np.ndarray:
    rgb = image[..., :3].astype(int)
    return (rgb[..., 0] > 200) & (rgb[..., 1] < 60) & (rgb[..., 2] < 60)


@pytest.fixture(scope="module")
def renderer():
    ctx = create_context()
    made = Renderer(ctx)
    yield made
    made.release()
    ctx.release()


def _settings(**outline: object) -> Settings:
    settings = Settings()
    settings.view.msaa = 0
    settings.outline.color = RED
    settings.camera.elevation = 20.0
    for name, value in outline.items():
        setattr(settings.outline, name, value)
    return settings


def test_an_open_tapered_stroke_narrows_to_nothing_at_its_ends(renderer):
    mesh = bowl()
    renderer.set_mesh(mesh)
    plain = _settings(width=8.0)
    tapered = _settings(width=8.0, taper=60.0)
    frame = renderer.frame(tapered, SIZE)
    strokes = frame_strokes(frame, "outline", StrokeInputs())
    assert strokes is not None
    open_ends = ~strokes.chains.closed
    ends = strokes.chains.end_distances(np.linalg.norm(
        strokes.screen[:, 1] - strokes.screen[:, 0], axis=1))
    at_end = ends <= 1e-6
    assert open_ends.any() and at_end.any()
    assert strokes.widths[at_end].max() < 1.0  # under a pixel at the very end
    assert strokes.widths.max() == pytest.approx(8.0)  # full width away from the ends
    before = _red(render_image(plain, mesh, SIZE, renderer=renderer)).sum()
    after_image = render_image(tapered, mesh, SIZE, renderer=renderer)
    after = _red(after_image).sum()
    assert after < 0.9 * before, (before, after)
    compare_to_baseline("stroke-taper", after_image)


def test_a_one_edge_stroke_still_draws_its_middle(renderer):
    """A stroke of one edge is cut into parts, so its taper has a middle to rise to."""
    box = _mesh(trimesh.creation.box((1.0, 1.0, 1.0)), "box")
    renderer.set_mesh(box)
    settings = _settings()
    settings.camera.azimuth, settings.camera.elevation = 35.0, 25.0
    settings.lines.crease = True
    settings.lines.crease_color = (0.0, 0.0, 1.0, 1.0)
    settings.lines.crease_width = 6.0
    settings.lines.crease_taper = 40.0
    image = render_image(settings, box, SIZE, renderer=renderer)
    blue = (image[..., 2] > 200) & (image[..., 0] < 60)
    assert blue.sum() > 60


def test_near_lines_are_wider_than_far_ones_with_the_distance_curve(renderer):
    mesh = strip()
    renderer.set_mesh(mesh)
    settings = _settings(width_by="distance:8,1")
    settings.camera.azimuth, settings.camera.elevation = 70.0, 10.0  # the strip recedes
    frame = renderer.frame(settings, SIZE)
    strokes = frame_strokes(frame, "outline", StrokeInputs())
    assert strokes is not None
    distance = np.linalg.norm(strokes.edges.points - frame.camera.eye, axis=2)
    near, far = distance <= np.percentile(distance, 10), distance >= np.percentile(distance, 90)
    assert strokes.widths[near].mean() > 2 * strokes.widths[far].mean()
    image = render_image(settings, mesh, SIZE, renderer=renderer)
    lines = _red(image)
    columns = lines.sum(axis=0)
    # the strip's near end (right, azimuth 70) has taller line columns than its far end
    seen = np.flatnonzero(columns)
    third = max(len(seen) // 3, 1)
    assert columns[seen[-third:]].mean() > 1.5 * columns[seen[:third]].mean()
    compare_to_baseline("stroke-distance", image)


def test_line_colour_from_the_base_colour(renderer):
    box = _mesh(trimesh.creation.box((1.0, 1.0, 1.0)), "box")
    renderer.set_mesh(box)
    settings = _settings(color_from_base=0.5)
    settings.shading.base_color = (0.2, 0.8, 0.4, 1.0)
    image = render_image(settings, box, SIZE, renderer=renderer)
    darker = np.all(np.abs(image[..., :3].astype(int) - [26, 102, 51]) <= 2, axis=2)
    assert darker.sum() > 100 and _red(image).sum() == 0


@pytest.mark.parametrize("msaa", [0, 4])
def test_screen_edges_outline_the_silhouette(renderer, msaa):
    mesh = bowl()
    renderer.set_mesh(mesh)
    silhouette, screen = _settings(), _settings(method="screen")
    silhouette.view.msaa = screen.view.msaa = msaa
    drawn = _red(render_image(screen, mesh, SIZE, renderer=renderer))
    outline = _red(render_image(silhouette, mesh, SIZE, renderer=renderer))
    bare = silhouette.copy()
    bare.outline.enabled = False
    bare.lines.boundary = False
    plain = render_image(bare, mesh, SIZE, renderer=renderer)
    mesh_pixels = np.any(plain[..., :3] != plain[0, 0, :3], axis=2)
    # the silhouette: every background pixel beside the mesh has a screen line within 2 px
    from scipy import ndimage
    rim = ndimage.binary_dilation(mesh_pixels, iterations=1) & ~mesh_pixels
    near = ndimage.binary_dilation(drawn, iterations=2)
    assert drawn.sum() > 200
    assert (rim & near).sum() >= 0.95 * rim.sum()
    assert (drawn & ndimage.binary_dilation(outline | mesh_pixels, iterations=2)).sum() \
        == drawn.sum()
    if msaa == 0:
        compare_to_baseline("screen-edges", render_image(screen, mesh, SIZE,
                                                         renderer=renderer))


def test_chains_follow_edges_in_any_order():
    points = np.array([[[i, 0.0, 0.0], [i + 1, 0.0, 0.0]] for i in range(5)])
    points[[1, 3]] = points[[1, 3]][:, ::-1]
    shuffled = points[[3, 0, 4, 1, 2]]
    chains = chain(shuffled, shuffled[:, :, :2] * 10.0)
    assert len(set(chains.stroke)) == 1 and not chains.closed.any()
    assert sorted(chains.position) == [0, 1, 2, 3, 4]
    assert chains.length[0] == pytest.approx(50.0)
    ring = np.array([[[np.cos(a), np.sin(a), 0], [np.cos(b), np.sin(b), 0]] for a, b in
                     zip(np.linspace(0, 6, 8), np.r_[np.linspace(0, 6, 8)[1:], 0.0],
                         strict=True)])
    ring[-1, 1] = ring[0, 0]
    assert chain(ring, ring[:, :, :2] * 40).closed.all()


# --- every line type tapers ----------------------------------------------------------------


def quads(*corners) -> trimesh.Trimesh:
    """Flat quads (four corners each, two triangles), not welded to anything."""
    positions = np.array(corners, dtype=np.float64).reshape(-1, 3)
    faces = [[4 * q + a for a in triangle] for q in range(len(positions) // 4)
             for triangle in ((0, 1, 2), (0, 2, 3))]
    return trimesh.Trimesh(positions, faces, process=False)


def grid(columns: int, rows: int) -> trimesh.Trimesh:
    """A flat plate in y = 0 of welded quads, x in [-1.5, 1.5], z in [-0.6, 0.6], its faces
    row by row from -z (so those in front of z = 0 come first)."""
    xs, zs = np.linspace(-1.5, 1.5, columns + 1), np.linspace(-0.6, 0.6, rows + 1)
    positions = np.array([(x, 0.0, z) for z in zs for x in xs])
    faces = []
    for j in range(rows):
        for i in range(columns):
            a, b = j * (columns + 1) + i, (j + 1) * (columns + 1) + i
            faces += [(a, b, b + 1), (a, b + 1, a + 1)]
    return trimesh.Trimesh(positions, faces, process=False)


def _open_stroke_scene(kind: str):
    """A mesh with open strokes of ``kind`` from the test's camera, and what the look needs
    beside the line itself to draw them."""
    if kind == "outline":
        return bowl(), {}
    if kind == "crease":  # a cube's edges: three meet at each corner, so each is a stroke
        return _mesh(trimesh.creation.box((1.0, 1.0, 1.0)), "box"), {}
    if kind == "boundary":  # a flat plate's border, cut at its corners by the split angle
        plate = quads((-1.5, 0, -0.4), (1.5, 0, -0.4), (1.5, 0, 0.4), (-1.5, 0, 0.4))
        return _mesh(plate.subdivide().subdivide(), "plate"), {"split_angle": 60.0}
    if kind == "material":  # a plate of two materials: their border ends at its sides
        return _two_materials(_mesh(grid(12, 4), "plate")), {}
    if kind == "intersection":  # a plate through a ball, its edge inside: an open arc
        ball = trimesh.creation.icosphere(3)
        plate = quads((0.0, 0.2, -1.2), (0.0, 0.2, 1.2), (1.2, 0.2, 1.2), (1.2, 0.2, -1.2))
        return _mesh(trimesh.util.concatenate([ball, plate.subdivide().subdivide()]),
                     "ball and plate"), {}
    raise AssertionError(f"no scene with an open {kind} stroke")


def _two_materials(mesh):
    """``mesh`` with its faces in front of z = 0 in one material and the rest in another."""
    from dataclasses import replace

    from celviewer.core.meshdata import Material

    centres = mesh.positions.take(mesh.faces.astype(np.intp), axis=0).mean(axis=1)
    front = centres[:, 2] < 0
    left = int(np.count_nonzero(front))
    assert front[:left].all()  # the plate's front faces come first
    source = replace(mesh.source, materials=[Material("front"), Material("back")],
                     material_spans=[(0, 0, left), (1, left, len(centres) - left)])
    return build_render_mesh(source)


def _line_look(kind: str, taper: float, extra: dict) -> Settings:
    settings = _settings(width=6.0)
    settings.camera.elevation, settings.camera.azimuth = 35.0, 20.0
    settings.lines.boundary = kind == "boundary"
    if kind != "outline":
        settings.outline.enabled = False
        setattr(settings.lines, kind, True)
        setattr(settings.lines, f"{kind}_color", RED)
        setattr(settings.lines, f"{kind}_width", 6.0)
        setattr(settings.lines, f"{kind}_taper", taper)
    else:
        settings.outline.taper = taper
    for name, value in extra.items():
        setattr(settings.lines, name, value)
    return settings


def test_every_taper_the_options_declare_is_a_stroke_kind():
    from celviewer.core.render.strokes import STROKE_KINDS
    from celviewer.options import SPECS

    declared = {name for name in SPECS if name.endswith("taper")}
    assert declared == {"outline.taper"} | {f"lines.{kind}_taper" for kind in STROKE_KINDS[1:]}


@pytest.mark.parametrize("kind", ["outline", "crease", "boundary", "material", "intersection"])
def test_every_line_type_tapers_to_nothing_at_its_open_ends(renderer, kind):
    from celviewer.core.geometry.lines import prepare

    mesh, extra = _open_stroke_scene(kind)
    plain, tapered = _line_look(kind, 0.0, extra), _line_look(kind, 20.0, extra)
    prepare(mesh, tapered)
    renderer.set_mesh(mesh)
    strokes = frame_strokes(renderer.frame(tapered, SIZE), kind, StrokeInputs())
    assert strokes is not None, f"{kind}: a taper draws no strokes"
    ends = strokes.chains.end_distances(np.linalg.norm(
        strokes.screen[:, 1] - strokes.screen[:, 0], axis=1))
    at_end = (ends <= 1e-6) & ~strokes.chains.closed[:, None]
    assert at_end.any(), f"{kind}: no open stroke"
    assert strokes.widths[at_end].max() < 1.0  # under a pixel at the very ends
    assert strokes.widths.max() == pytest.approx(6.0)  # full width away from them
    before = _red(render_image(plain, None, SIZE, renderer=renderer)).sum()
    after = _red(render_image(tapered, None, SIZE, renderer=renderer)).sum()
    assert before > 100, (kind, before)
    assert after < 0.9 * before, (kind, before, after)


def test_a_material_without_the_line_cuts_its_strokes_and_the_cut_ends_taper(renderer):
    # Line Art's material mask: a material whose look turns a line type off draws none of it,
    # and a stroke running into that material ends at the border, tapering there as at any end
    from celviewer.core.geometry.lines import prepare
    from celviewer.options import MaterialLook

    mesh = _two_materials(_mesh(grid(12, 4), "plate"))
    settings = _line_look("boundary", 20.0, {"split_angle": 60.0})
    renderer.set_mesh(mesh)
    whole = frame_strokes(renderer.frame(settings, SIZE), "boundary", StrokeInputs())
    settings.materials["back"] = MaterialLook({"lines.boundary": False})
    prepare(mesh, settings)
    renderer.set_mesh(mesh)
    cut = frame_strokes(renderer.frame(settings, SIZE), "boundary", StrokeInputs())
    assert whole is not None and cut is not None
    front = mesh.positions.take(mesh.faces.astype(np.intp), axis=0).mean(axis=1)[:, 2] < 0
    assert front.take(cut.edges.faces).all()  # none on the back material
    assert len(cut.edges) < len(whole.edges)
    # the plate's two short sides now end at the border (z = 0), tapered to under a pixel
    ends = cut.chains.end_distances(np.linalg.norm(cut.screen[:, 1] - cut.screen[:, 0], axis=1))
    at_border = np.abs(cut.edges.points[:, :, 2]) < 1e-6
    assert (at_border & (ends <= 1e-6)).sum() == 2
    assert cut.widths[at_border & (ends <= 1e-6)].max() < 1.0
    plain = settings.copy()
    plain.lines.boundary_taper = 0.0
    pixels = _red(render_image(plain, None, SIZE, renderer=renderer)).sum()
    assert _red(render_image(settings, None, SIZE, renderer=renderer)).sum() < pixels


def _lace_plate(alpha_mode: str):
    """The plate of ``grid`` in one material whose texture is cut out (alpha 0) in its lower
    half (v < 0.5) for u in [0.375, 0.625): the plate's long side at v = 0 (z < 0, the far one
    from the test's camera) runs through the hole, the other one does not."""
    from celviewer.core.meshdata import Material

    shape = grid(12, 4)
    positions = np.asarray(shape.vertices, dtype=np.float64)
    uvs = np.stack([(positions[:, 0] + 1.5) / 3.0, (positions[:, 2] + 0.6) / 1.2], axis=1)
    texture = np.full((16, 16, 4), 255, dtype=np.uint8)
    texture[8:, 6:10, 3] = 0  # rows top-first: the image's lower half
    lace = Material("lace", texture=texture, alpha_mode=alpha_mode, filter="nearest")
    scale = 1.0 / np.linalg.norm(positions, axis=1).max()
    faces = np.asarray(shape.faces, dtype=np.uint32)
    return build_render_mesh(SourceMesh(
        name="lace", path="lace", positions=(positions * scale).astype(np.float32),
        faces=faces, normals=None, uvs=uvs.astype(np.float32), colors=None, texture=texture,
        texture_name="lace.png", center=np.zeros(3), scale=float(scale), materials=[lace],
        material_spans=[(0, 0, len(faces))]))


def test_strokes_stop_at_a_mask_materials_holes_and_taper_there(renderer):
    settings = _line_look("boundary", 12.0, {"split_angle": 60.0})
    settings.camera.azimuth, settings.camera.elevation = 0.0, 50.0
    found = {}
    for mode in ("OPAQUE", "MASK"):
        mesh = _lace_plate(mode)
        renderer.set_mesh(mesh)
        strokes = frame_strokes(renderer.frame(settings, SIZE), "boundary", StrokeInputs())
        assert strokes is not None
        image = render_image(settings, None, SIZE, renderer=renderer)
        found[mode] = strokes, _red(image), mesh
    (whole, whole_pixels, _), (cut, cut_pixels, mesh) = found["OPAQUE"], found["MASK"]
    u = (cut.edges.points[:, :, 0] / mesh.source.scale + 1.5) / 3.0  # (S, 2) along the plate
    middle, far = u.mean(axis=1), cut.edges.points[:, :, 2].mean(axis=1) < 0
    over = (middle > 0.375 + 1e-3) & (middle < 0.625 - 1e-3)
    assert not (over & far).any() and (over & ~far).any()  # the hole's side only
    # the far side is two strokes now, ending at the hole's rims, tapered to under a pixel
    ends = cut.chains.end_distances(np.linalg.norm(cut.screen[:, 1] - cut.screen[:, 0], axis=1))
    rim = ((np.abs(u - 0.375) < 0.02) | (np.abs(u - 0.625) < 0.02)) & (ends <= 1e-6)
    assert rim.sum() == 2
    assert cut.widths[rim].max() < 1.0
    assert len(set(cut.chains.stroke.tolist())) == len(set(whole.chains.stroke.tolist())) + 1
    assert cut_pixels.sum() < whole_pixels.sum()
    # no line pixel in the columns of the hole, away from its rims, on its side (the upper
    # half of the picture: the camera looks down on the plate from +z)
    rows = np.flatnonzero(whole_pixels.any(axis=1))
    columns = np.flatnonzero(whole_pixels.any(axis=0))
    span = columns.max() - columns.min()
    hole = (slice(None, int((rows.min() + rows.max()) / 2)),
            slice(int(columns.min() + 0.42 * span), int(columns.min() + 0.58 * span)))
    assert whole_pixels[hole].sum() > 10 and cut_pixels[hole].sum() == 0
    # and without a taper too (the line type is then drawn as strokes all the same): only the
    # full-width ends' caps reach over the rims
    plain = settings.copy()
    plain.lines.boundary_taper = 0.0
    untapered = _red(render_image(plain, None, SIZE, renderer=renderer))[hole].sum()
    assert untapered < 0.1 * whole_pixels[hole].sum(), (untapered, whole_pixels[hole].sum())
