"""Each material draws with its own look (``Renderer.render(material_looks=...)``, or its
``settings.materials`` entry): a look set on one material changes that material's pixels
and leaves every other material's pixels exactly as the scene's look draws them.

The mesh: two spheres apart, the left in material m0, the right in m1, seen from the front,
so the left half of the picture is m0's and the right half m1's."""

from __future__ import annotations

import dataclasses

import moderngl
import numpy as np
import pytest
import trimesh
from test_lines import make_mesh, red

from celviewer.core.geometry.lines import prepare
from celviewer.core.render.material_looks import material_look
from celviewer.core.render.offscreen import render_image
from celviewer.core.shading.ramp import PRESETS
from celviewer.options import CameraSettings, Light, MaterialLook, Settings

SIZE = (160, 96)
RIM = (1.0, 0.0, 1.0, 1.0)
HIGHLIGHT = (0.0, 1.0, 1.0, 1.0)
SHADE = (0.1, 0.2, 0.9, 1.0)
#: m1's own ramp: black in the shadow (so the shade colour shows as itself), white lit.
TWO_TONES = [(0.0, 0.0, 0.0), (1.0, 1.0, 1.0)]


def spheres_apart(kind: str = "sphere"):
    make = (lambda: trimesh.creation.icosphere(3, radius=0.35)) if kind == "sphere" else \
        (lambda: trimesh.creation.box((0.55, 0.55, 0.55)))
    left, right = make(), make()
    left.apply_translation([-0.72, 0.0, 0.0])
    right.apply_translation([0.72, 0.0, 0.0])
    ids = [0] * len(left.faces) + [1] * len(right.faces)
    return make_mesh(np.vstack([left.vertices, right.vertices]),
                     np.vstack([left.faces, right.faces + len(left.vertices)]), ids,
                     name=f"two {kind}s")


def scene() -> Settings:
    settings = Settings()
    settings.view.msaa = 0
    settings.outline.enabled = False
    settings.lights = [Light(vector=(0.3, 0.6, 0.8))]
    settings.camera = CameraSettings(azimuth=0.0, elevation=0.0, distance=3.2)
    return settings


def look(settings: Settings, **sections: dict) -> Settings:
    """``settings`` with some of its sections' values changed: a material's resolved look."""
    changed = {name: dataclasses.replace(getattr(settings, name), **values)
               for name, values in sections.items()}
    return dataclasses.replace(settings, **changed)


@pytest.fixture(scope="module")
def spheres():
    return spheres_apart()


def draw(renderer, mesh, settings: Settings, **looks: Settings) -> np.ndarray:
    prepare(mesh, settings, looks.values())
    if renderer.mesh is not mesh:
        renderer.set_mesh(mesh)
    return render_image(settings, None, SIZE, renderer=renderer,
                        material_looks=looks or None)[..., :3].astype(int)


def halves(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    middle = image.shape[1] // 2
    return image[:, :middle], image[:, middle:]


def near(image: np.ndarray, colour: tuple[float, ...], tolerance: int = 3) -> int:
    """How many pixels are ``colour``."""
    target = np.rint(np.asarray(colour[:3]) * 255).astype(int)
    return int((np.abs(image - target) <= tolerance).all(axis=-1).sum())


def test_the_issues_example_one_material_with_rim_highlight_shade_and_ramp(renderer, spheres):
    settings = scene()
    plain = draw(renderer, spheres, settings)
    own = look(settings, rim={"width": 0.6, "color": RIM},
               highlight={"size": 0.06, "color": HIGHLIGHT},
               # the flat shade colour, to find it (multiply: test_mtoon_terms)
               shading={"shade_color": SHADE, "shade_mode": "replace"},
               ramp={"texels": TWO_TONES})
    image = draw(renderer, spheres, settings, m1=own)
    assert np.array_equal(halves(image)[0], halves(plain)[0])  # m0: the scene's look
    right = halves(image)[1]
    for colour in (RIM, HIGHLIGHT, SHADE):
        assert near(right, colour) > 20, colour
        assert near(halves(image)[0], colour) == 0
    # lit and not rim or highlight: the two-tone ramp's white times the base colour; the
    # article ramp's middle tone is gone
    assert near(right, settings.shading.base_color) > 100
    middle = np.asarray(settings.shading.base_color[:3]) * settings.ramp.texels[8][0]
    assert near(halves(plain)[1], tuple(middle)) > 100 and near(right, tuple(middle)) == 0


@pytest.mark.parametrize(("term", "sections", "colour"), [
    ("rim", {"rim": {"width": 0.6, "color": RIM}}, RIM),
    ("highlight", {"highlight": {"size": 0.06, "color": HIGHLIGHT}}, HIGHLIGHT),
    ("shade colour", {"shading": {"shade_color": SHADE, "shade_mode": "replace"},
                      "ramp": {"texels": TWO_TONES}}, SHADE),
    ("base colour", {"shading": {"base_color": (0.2, 0.8, 0.3, 1.0), "mode": "flat"}},
     (0.2, 0.8, 0.3, 1.0)),
])
def test_each_term_on_one_material_only(renderer, spheres, term, sections, colour):
    settings = scene()
    plain = draw(renderer, spheres, settings)
    image = draw(renderer, spheres, settings, m1=look(settings, **sections))
    assert np.array_equal(halves(image)[0], halves(plain)[0]), term
    assert near(halves(image)[1], colour) > 20, term
    assert near(halves(plain)[1], colour) == 0, term
    # the same look on the other material shows there instead
    swapped = draw(renderer, spheres, settings, m0=look(settings, **sections))
    assert np.array_equal(halves(swapped)[1], halves(plain)[1]), term
    assert near(halves(swapped)[0], colour) > 20, term


def test_mode_ramp_and_band_softness_per_material(renderer, spheres):
    settings = scene()
    plain = draw(renderer, spheres, settings)
    tones = {tuple(c) for c in halves(plain)[1].reshape(-1, 3)}
    flat = draw(renderer, spheres, settings, m1=look(settings, shading={"mode": "flat"}))
    assert np.array_equal(halves(flat)[0], halves(plain)[0])
    assert len({tuple(c) for c in halves(flat)[1].reshape(-1, 3)}) == 2  # background + base
    warm = draw(renderer, spheres, settings,
                m1=look(settings, ramp={"texels": PRESETS["warm-cool"].to_settings()}))
    assert np.array_equal(halves(warm)[0], halves(plain)[0])
    assert {tuple(c) for c in halves(warm)[1].reshape(-1, 3)}.isdisjoint(tones - {
        tuple(plain[0, 0])})
    soft = draw(renderer, spheres, settings, m1=look(settings, shading={"band_softness": 3.0}))
    assert np.array_equal(halves(soft)[0], halves(plain)[0])
    assert len({tuple(c) for c in halves(soft)[1].reshape(-1, 3)}) > len(tones) + 4


def test_outline_per_material(renderer, spheres):
    settings = scene()
    settings.outline.enabled = True
    settings.outline.color = (0.0, 0.0, 0.0, 1.0)
    plain = draw(renderer, spheres, settings)
    black = (0.0, 0.0, 0.0, 1.0)
    wide = draw(renderer, spheres, settings,
                m1=look(settings, outline={"width": 7.0, "color": (1.0, 0.0, 0.0, 1.0)}))
    assert np.array_equal(halves(wide)[0], halves(plain)[0])
    assert red(halves(wide)[1].astype(np.uint8)).sum() > 2 * near(halves(plain)[1], black)
    off = draw(renderer, spheres, settings, m1=look(settings, outline={"enabled": False}))
    assert np.array_equal(halves(off)[0], halves(plain)[0])
    assert near(halves(off)[1], black) == 0 < near(halves(plain)[1], black)
    # the scene's outline off, one material's on
    settings.outline.enabled = False
    one = draw(renderer, spheres, settings, m0=look(settings, outline={"enabled": True}))
    assert near(halves(one)[0], black) > 50 and near(halves(one)[1], black) == 0


def test_line_types_per_material(renderer):
    boxes = spheres_apart("box")
    settings = scene()
    settings.shading.mode = "flat"
    settings.camera = CameraSettings(azimuth=30.0, elevation=25.0, distance=3.2)
    crease = {"crease": True, "crease_color": (1.0, 0.0, 0.0, 1.0)}
    plain = draw(renderer, boxes, settings)
    one = draw(renderer, boxes, settings, m1=look(settings, lines=crease))
    assert np.array_equal(halves(one)[0], halves(plain)[0])
    lines_right = red(halves(one)[1].astype(np.uint8)).sum()
    assert lines_right > 60
    # on in the scene, off on m1: the other way round
    settings.lines.crease, settings.lines.crease_color = True, (1.0, 0.0, 0.0, 1.0)
    other = draw(renderer, boxes, settings, m1=look(settings, lines={"crease": False}))
    assert red(halves(other)[1].astype(np.uint8)).sum() == 0
    assert red(halves(other)[0].astype(np.uint8)).sum() > 60
    # a crease angle of its own: the boxes' 90-degree edges are not sharper than 95
    blunt = draw(renderer, boxes, settings, m0=look(settings, lines={"crease_angle": 95.0}))
    assert red(halves(blunt)[0].astype(np.uint8)).sum() == 0
    assert red(halves(blunt)[1].astype(np.uint8)).sum() > 60
    # width and colour of its own
    blue = (0.0, 0.0, 1.0, 1.0)
    styled = draw(renderer, boxes, settings,
                  m1=look(settings, lines={"crease_color": blue, "crease_width": 6.0}))
    assert np.array_equal(halves(styled)[0], halves(other)[0])
    assert red(halves(styled)[1].astype(np.uint8)).sum() == 0
    assert near(halves(styled)[1], blue) > 2 * lines_right


def test_material_borders_drawn_for_the_material_that_turns_them_on(renderer):
    from test_lines import line_settings, quad_strip

    strip = quad_strip()
    settings = line_settings()  # no line types in the scene
    settings.camera = CameraSettings(azimuth=0.0, elevation=0.0)
    assert red(draw_rgba(renderer, strip, settings)).sum() == 0
    on = look(settings, lines={"material": True, "material_color": (1.0, 0.0, 0.0, 1.0)})
    assert red(draw_rgba(renderer, strip, settings, m0=on)).sum() > 10
    assert red(draw_rgba(renderer, strip, settings, m1=on)).sum() > 10


def draw_rgba(renderer, mesh, settings, **looks) -> np.ndarray:
    return draw(renderer, mesh, settings, **looks).astype(np.uint8)


def test_material_looks_draw_as_the_looks_they_resolve_to(renderer, spheres):
    """The fallback from ``settings.materials`` is the same look as one passed in."""
    settings = scene()
    settings.outline.enabled = True
    settings.materials = {"m1": MaterialLook({
        "ramp.source": "warm-cool", "ramp.texels": PRESETS["warm-cool"].to_settings(),
        "ramp.stops": [], "shading.shade_color": SHADE, "outline.width": 6.0,
        "outline.color": (1.0, 0.0, 0.0, 1.0)})}
    through_settings = draw(renderer, spheres, settings)
    given = {"m1": material_look(settings, "m1")}
    assert given["m1"].shading.shade_color == SHADE and given["m1"].materials == {}
    assert np.array_equal(through_settings, draw(renderer, spheres, settings, **given))
    assert material_look(settings, "m0") is settings


def test_an_unchanged_look_costs_nothing_per_frame(renderer, spheres, monkeypatch):
    """Equal looks (new objects every frame, as a window's edits make them) reuse every
    program, ramp texture and line buffer; a colour edit writes uniforms only."""
    settings = scene()
    settings.lines.crease = True
    settings.lines.crease_angle = 2.0

    def own(colour: tuple[float, ...]) -> Settings:
        return look(settings, rim={"width": 0.5, "color": colour},
                    ramp={"texels": [list(t) for t in TWO_TONES]},
                    lines={"crease_color": colour, "crease_width": 4.0})

    draw(renderer, spheres, settings, m1=own(RIM))
    made: list[str] = []
    for name in ("buffer", "texture", "program", "vertex_array"):
        real = getattr(moderngl.Context, name)

        def counting(self, *args, _real=real, _name=name, **kwargs):  # type: ignore[no-untyped-def]
            made.append(_name)
            return _real(self, *args, **kwargs)

        monkeypatch.setattr(moderngl.Context, name, counting)
    draw(renderer, spheres, settings, m1=own(RIM))
    draw(renderer, spheres, settings, m1=own(HIGHLIGHT))
    assert made == []
