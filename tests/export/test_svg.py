"""SVG output: the visible strokes as paths, in the PNG's pixel frame.

The SVG is rasterised by resvg (``resvg-py`` in the test extra: a maintained SVG renderer,
not our own code reading our own paths) and its line pixels are compared with the PNG's:
at least 90 % of each set lie within 1 px of the other. A cube with a second box half
behind it and a real model (fandisk, creases and boundaries) are drawn; no stroke of the
SVG may lie where the PNG shows none (a hidden edge would be a long run of such pixels)."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
from PIL import Image
from scipy import ndimage

from celviewer.core.geometry import build_render_mesh
from celviewer.core.geometry.lines import prepare
from celviewer.core.io import load_mesh
from celviewer.core.meshdata import SourceMesh
from celviewer.core.render.offscreen import create_context, render_image
from celviewer.core.render.renderer import Renderer
from celviewer.export.svg import render_svg
from celviewer.options import Settings

from paths import DATA

resvg_py = pytest.importorskip("resvg_py")

pytestmark = pytest.mark.gl
SIZE = (240, 180)
RED = (1.0, 0.0, 0.0, 1.0)


def _mesh(shape: trimesh.Trimesh, name: str, frame: trimesh.Trimesh | None = None):
    """``shape`` scaled into the unit sphere as ``frame`` (itself by default) would be."""
    positions = np.asarray(shape.vertices, dtype=np.float64)
    around = np.asarray((frame or shape).vertices, dtype=np.float64)
    centre = (around.min(axis=0) + around.max(axis=0)) / 2
    scale = 1.0 / np.linalg.norm(around - centre, axis=1).max()
    source = SourceMesh(name=name, path=name, positions=((positions - centre) * scale)
                        .astype(np.float32), faces=np.asarray(shape.faces, dtype=np.uint32),
                        normals=None, uvs=None, colors=None, texture=None, texture_name=None,
                        center=centre, scale=float(scale))
    return build_render_mesh(source)


def boxes(alone: bool = False):
    """A cube, and a flat box behind it that it half hides (``alone``: the cube without it,
    placed as in the pair)."""
    front = trimesh.creation.box((1.0, 1.0, 1.0))
    back = trimesh.creation.box((2.2, 0.6, 0.4))
    back.apply_translation([0.6, 0.3, -1.2])
    both = trimesh.util.concatenate([front, back])
    return _mesh(front, "cube", both) if alone else _mesh(both, "boxes")


def _settings(**lines: object) -> Settings:
    settings = Settings()
    settings.view.msaa = 0
    settings.view.transparent = True
    settings.outline.color = RED
    settings.outline.width = 2.0
    settings.camera.azimuth, settings.camera.elevation = 35.0, 25.0
    for name, value in lines.items():
        setattr(settings.lines, name, value)
    return settings


def _png_lines(mesh, settings: Settings, renderer: Renderer) -> np.ndarray:
    image = render_image(settings, mesh, SIZE, renderer=renderer)
    red = image[..., :3].astype(int)
    return (red[..., 0] > 200) & (red[..., 1] < 60) & (red[..., 2] < 60)


def _svg_lines(text: str) -> np.ndarray:
    picture = Image.open(io.BytesIO(bytes(resvg_py.svg_to_bytes(svg_string=text))))
    rgba = np.asarray(picture.convert("RGBA"))
    assert rgba.shape[:2] == (SIZE[1], SIZE[0])
    return rgba[..., 3] > 127


def _near(pixels: np.ndarray, reach: int) -> np.ndarray:
    return ndimage.binary_dilation(pixels, structure=np.ones((3, 3), bool), iterations=reach)


def _overlap(svg: np.ndarray, png: np.ndarray) -> tuple[float, float]:
    return (float((svg & _near(png, 1)).sum() / max(svg.sum(), 1)),
            float((png & _near(svg, 1)).sum() / max(png.sum(), 1)))


@pytest.fixture(scope="module")
def renderer():
    ctx = create_context()
    made = Renderer(ctx)
    yield made
    made.release()
    ctx.release()


@pytest.mark.parametrize(("case", "lines"), [
    ("boxes", {"crease": True, "crease_angle": 30.0}),
    ("fandisk", {"crease": True, "crease_angle": 40.0}),
])
def test_the_svg_overlaps_the_pngs_lines_and_holds_no_hidden_edge(renderer, case, lines):
    mesh = boxes() if case == "boxes" else load_mesh(DATA / "meshes" / "fandisk.obj")
    settings = _settings(**lines)
    prepare(mesh, settings)
    renderer.set_mesh(mesh)
    png = _png_lines(mesh, settings, renderer)
    text = render_svg(renderer, settings, SIZE)
    svg = _svg_lines(text)
    assert png.sum() > 300 and svg.sum() > 300
    svg_in_png, png_in_svg = _overlap(svg, png)
    assert svg_in_png >= 0.9, f"{svg_in_png:.1%} of the SVG's line pixels near the PNG's"
    assert png_in_svg >= 0.9, f"{png_in_svg:.1%} of the PNG's line pixels near the SVG's"
    # a hidden edge drawn would be a run of line pixels where the picture has none
    stray, count = ndimage.label(svg & ~_near(png, 2), structure=np.ones((3, 3), bool))
    longest = max((int((stray == k).sum()) for k in range(1, count + 1)), default=0)
    assert longest <= 6, f"a stroke of {longest} px where the PNG draws no line"
    groups = {g.get("id") for g in ET.fromstring(text) if g.tag.endswith("g")}
    assert {"outline", "crease"} <= groups


def test_no_stroke_of_the_box_behind_shows_through_the_cube(renderer):
    """The back box's edges that pass behind the cube are cut where they go behind it."""
    settings = _settings(crease=True, crease_angle=30.0)
    pictures = {}
    for name, mesh in (("both", boxes()), ("cube", boxes(alone=True))):
        prepare(mesh, settings)
        renderer.set_mesh(mesh)
        pictures[name] = _svg_lines(render_svg(renderer, settings, SIZE))
        if name == "cube":
            covered = render_image(settings, mesh, SIZE, renderer=renderer)[..., 3] > 0
    # the cube's inside, away from its own lines: the back box's edges would cross it here
    inside = ndimage.binary_erosion(covered, iterations=3) & ~_near(pictures["cube"], 2)
    assert inside.sum() > 2000
    assert (pictures["both"] & inside).sum() == 0
    # and the SVG does draw the back box where it is in view
    assert (pictures["both"] & ~_near(covered, 3)).sum() > (pictures["cube"] &
                                                           ~_near(covered, 3)).sum() + 100


def test_fills_are_flat_regions_under_the_strokes(renderer):
    mesh = boxes()
    settings = _settings(crease=True)
    settings.view.transparent = False
    renderer.set_mesh(mesh)
    text = render_svg(renderer, settings, SIZE, fills=True)
    root = ET.fromstring(text)
    ids = [child.get("id") for child in root]
    assert ids.index("fills") < ids.index("outline")
    fills = next(child for child in root if child.get("id") == "fills")
    colours = [path.get("fill") for path in fills]
    assert len(colours) == len(set(colours)) >= 2  # one path per band colour
    assert all(set(path.get("d")) <= set("Mhvz0123456789-,") for path in fills)
    # the fills alone (strokes dropped) give the PNG's fill back
    for group in [child for child in root if child.tag.endswith("g")
                  and child.get("id") != "fills"]:
        root.remove(group)
    plain = settings.copy()
    plain.outline.enabled = False
    plain.lines.crease = plain.lines.boundary = False
    expected = render_image(plain, mesh, SIZE, renderer=renderer)
    drawn = np.asarray(Image.open(io.BytesIO(bytes(resvg_py.svg_to_bytes(
        svg_string=ET.tostring(root, encoding="unicode"))))).convert("RGBA"))
    differ = np.abs(drawn.astype(int) - expected.astype(int)).max(axis=2) > 2
    assert differ.mean() < 0.002
