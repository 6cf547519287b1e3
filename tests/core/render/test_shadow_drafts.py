"""Shadows while a light is dragged (issue 24): a moving frame whose light moved draws a
draft map (``shadow_pass.DRAFT_MAP_SIZE``) beside the whole maps and looks it up at the
vertices of fine materials; the still frame after the drag is the picture a fresh render
gives, and an orbit (no light moved) draws with the whole maps."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_shadows import (
    SIZE,
    floor_expectation,
    judged,
    picture_bands,
    scene_settings,
    sphere_caster,
)

from celviewer.core.render.offscreen import render_image
from celviewer.core.render.shadow_pass import DRAFT_MAP_SIZE, vertex_shadows
from celviewer.options import Light

START = Light(vector=(-0.8, 1.0, 0.3))
MOVED = Light(vector=(0.7, 1.0, -0.4))


def test_a_drag_draws_a_draft_and_the_still_frame_after_it_the_whole_map(renderer,
                                                                          sphere_floor) -> None:
    """Planted: the still frame after the drag keeping the draft (its picture differs from a
    fresh render's)."""
    renderer.set_mesh(sphere_floor.mesh)
    settings = scene_settings([START])
    render_image(settings, None, SIZE, renderer=renderer)
    drawn = renderer.drawn(0)
    whole, draws = drawn.shadows, renderer.shadows.draws
    settings.lights = [MOVED]
    render_image(settings, None, SIZE, renderer=renderer, moving=True)
    assert renderer.shadows.draws == draws + 1
    assert drawn.draft_shadows is not None and drawn.draft_shadows.draft
    assert max(drawn.draft_shadows.atlas.size) == DRAFT_MAP_SIZE
    assert drawn.shadows is whole and whole.key != drawn.draft_shadows.key  # kept as it was
    after = render_image(settings, None, SIZE, renderer=renderer)
    assert renderer.shadows.draws == draws + 2
    renderer.set_mesh(sphere_floor.mesh)
    assert np.array_equal(after, render_image(settings, None, SIZE, renderer=renderer))


@pytest.mark.parametrize("lighting", ["pixel", "vertex"])
@pytest.mark.parametrize("light", [MOVED, Light(kind="point", vector=(-0.35, 0.45, 0.1),
                                                radius=4.0)],
                         ids=["directional", "cube-map-inside"])
def test_a_drafts_shadow_falls_where_the_moved_light_puts_it(renderer, sphere_floor, light,
                                                             lighting) -> None:
    """The moving frame is the still frame of the moved light but for a few pixels at the
    shadow's edges (the draft is coarser): on the floor, whose large faces look the draft up
    per pixel, and on the ball, which looks it up at its vertices. Planted: the draft not
    redrawn when the light moves (the shadow stays where the first light put it)."""
    renderer.set_mesh(sphere_floor.mesh)
    settings = scene_settings([START])
    settings.shading.lighting = lighting
    render_image(settings, None, SIZE, renderer=renderer)
    for step in (Light(vector=(0.0, 1.0, 0.8)), light):  # two steps of a drag
        settings.lights = [step]
        moving = picture_bands(render_image(settings, None, SIZE, renderer=renderer,
                                            moving=True))
    still = picture_bands(render_image(settings, None, SIZE, renderer=renderer))
    expected, floor = floor_expectation(sphere_floor, settings, light,
                                        sphere_caster(sphere_floor))
    shadow = judged(expected, floor) & (expected == 0)
    assert shadow.sum() > 300
    assert (moving[shadow] == 0).mean() > 0.97
    drawn = still >= 0
    assert drawn.sum() > 10_000
    assert (moving[drawn] != still[drawn]).mean() < 0.03
    mesh = renderer.drawn(0)
    fine = {part.material.name: vertex_shadows(mesh, part) for part in mesh.passes}
    assert fine == {"ball": True, "floor": False}


def test_an_orbit_draws_with_the_whole_maps(renderer, sphere_floor) -> None:
    """A moving frame whose lights did not move draws no map and the still frame's picture."""
    renderer.set_mesh(sphere_floor.mesh)
    settings = scene_settings([START])
    render_image(settings, None, SIZE, renderer=renderer)
    draws = renderer.shadows.draws
    settings.camera = dataclasses.replace(settings.camera, azimuth=60.0)
    moving = render_image(settings, None, SIZE, renderer=renderer, moving=True)
    assert renderer.shadows.draws == draws
    assert np.array_equal(moving, render_image(settings, None, SIZE, renderer=renderer))
