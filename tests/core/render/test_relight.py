"""A light drag's frames relit from kept surfaces (core/render/relight.py) are the forward
frames of the same state: the fills drawn by ``Renderer.draw`` with the lights moved.

Tolerance: without band-edge blending (``view.msaa`` 0) the relit frame is the forward frame
to the bit. With it (the window's default), a band edge's blend width is a screen derivative,
which at a surface's border the relight takes across the neighbouring pixel's surface where
the fill took the triangle's extrapolation (and where a quad of pixels spans two triangles,
the neighbour's own value where the fill extrapolated the triangle's): at most 6 % of the
mesh's pixels may differ by more than 2 levels of 255, the mean difference over the mesh
stays under 0.75 of a level (measured: 1-2 % and 0.1-0.2 for the textured look, 4.8 % and
0.47 for the several lights' at 360x300: the blends of band edges, coloured lights' three
per channel).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from celviewer.core.io import load_mesh
from celviewer.core.render.frame import FrameLayer
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.shading.ramp import PRESETS
from celviewer.options import Light, MaterialLook, Settings

SIZE = (360, 300)
FILLS = FrameLayer(lines=False)
#: Where the lights start (the surfaces are kept) and the moves the drag makes.
MOVES = ([0.4, 0.35, 0.7], [-0.5, 0.6, 0.4], [0.8, -0.2, 0.9])


@pytest.fixture
def helmet(renderer, data_dir):
    """Flight Helmet: six textured materials (one blended, drawn forward over the relit)."""
    renderer.set_mesh(load_mesh(data_dir / "gltf" / "flighthelmet" / "FlightHelmet.gltf"))
    return renderer


def _textured(msaa: int | None) -> Settings:
    settings = Settings()
    settings.shading.mode = "textured"
    settings.lights = [Light(kind="point", vector=MOVES[0], radius=4.0)]
    return replace(settings, view=replace(settings.view, msaa=msaa))


def _several_lights(msaa: int | None) -> Settings:
    """A look with three lights (directional, two positional with radii, coloured),
    combined by the brightest, a highlight, a rim and a shade colour, and per-material
    ramps: one material's own ramp, another's in the half-Lambert domain."""
    settings = _textured(msaa)
    settings.lights = [Light(kind="point", vector=MOVES[0], radius=2.5, color=(1.0, 0.8, 0.6)),
                       Light(kind="directional", vector=(-0.6, 0.3, 0.5), intensity=0.7),
                       Light(kind="point", vector=(0.2, -0.4, 1.1), radius=1.5,
                             color=(0.5, 0.7, 1.0))]
    settings.shading.combine = "max"
    settings.highlight = replace(settings.highlight, size=0.08)
    settings.rim = replace(settings.rim, width=0.25)
    settings.shading.shade_color = (0.25, 0.1, 0.35, 1.0)
    settings.materials["LeatherPartsMat"] = MaterialLook({
        "ramp.source": "warm-cool", "ramp.texels": PRESETS["warm-cool"].to_settings()})
    settings.materials["RubberWoodMat"] = MaterialLook({"shading.ramp_domain": "half-lambert"})
    return settings


def _compare(renderer, settings: Settings) -> list[tuple[np.ndarray, np.ndarray]]:
    """The relit and the forward fills of each move of the drag's first light."""
    relit, forward = OffscreenTarget(renderer.ctx, SIZE), OffscreenTarget(renderer.ctx, SIZE)
    found = []
    try:
        assert renderer.keep_surfaces(settings, SIZE, "view") is None
        for move in MOVES[1:]:
            settings.lights[0].vector = move
            assert renderer.relight(relit.framebuffer, settings, SIZE, "view") is None
            renderer.draw(forward.framebuffer, settings, SIZE, moving=True, layer=FILLS)
            found.append((relit.read(), forward.read()))
    finally:
        relit.release()
        forward.release()
    return found


def _mesh_pixels(image: np.ndarray, background: np.ndarray) -> np.ndarray:
    return (image[..., :3] != background[..., :3]).any(axis=2)


@pytest.mark.parametrize("look", [_textured, _several_lights], ids=["textured", "several"])
def test_a_relit_frame_is_the_forward_frame_to_the_bit_without_band_blends(helmet, look):
    settings = look(0)
    for step, (relit, forward) in enumerate(_compare(helmet, settings)):
        drawn = _mesh_pixels(forward, forward[0, 0])
        assert drawn.sum() > 3000, "the helmet is in the frame"
        assert np.array_equal(relit, forward), \
            f"move {step}: {(relit != forward).any(axis=2).sum()} pixels differ"
    # the moves change the picture: equal frames are not equal by accident
    first, last = _compare(helmet, look(0))[0][1], _compare(helmet, look(0))[-1][1]
    assert (first != last).any(axis=2).sum() > 500


@pytest.mark.parametrize("look", [_textured, _several_lights], ids=["textured", "several"])
def test_a_relit_frame_with_band_blends_is_the_forward_frame_within_the_tolerance(
        helmet, look):
    for step, (relit, forward) in enumerate(_compare(helmet, look(None))):
        drawn = _mesh_pixels(forward, forward[0, 0])
        difference = np.abs(relit.astype(int) - forward.astype(int))[..., :3].max(axis=2)
        far = (difference > 2) & drawn
        assert far.sum() <= 0.06 * drawn.sum(), f"move {step}: {far.sum()} of {drawn.sum()}"
        assert difference[drawn].mean() < 0.75, f"move {step}: {difference[drawn].mean():.2f}"


def test_what_a_relight_cannot_draw_is_refused_and_left_to_the_forward_path(helmet):
    settings = _textured(0)
    assert helmet.keep_surfaces(settings, SIZE, "view") is None
    target = OffscreenTarget(helmet.ctx, SIZE)
    try:
        # other surfaces, or a view the surfaces were not kept for
        assert helmet.relight(target.framebuffer, settings, SIZE, "other view") is not None
        assert helmet.relight(target.framebuffer, settings, (120, 100), "view") is not None
        refused = {
            "shadows": replace(settings, shadows=replace(settings.shadows, enabled=True)),
            "per-vertex lighting": replace(settings, shading=replace(settings.shading,
                                                                     lighting="vertex")),
            "flat colours": replace(settings, shading=replace(settings.shading, mode="flat")),
            "multisampling": replace(settings, view=replace(settings.view, msaa=4)),
        }
        for name, drawn in refused.items():
            assert helmet.keep_surfaces(drawn, SIZE, name) is not None, name
            assert helmet.relight(target.framebuffer, drawn, SIZE, name) is not None, name
    finally:
        target.release()
