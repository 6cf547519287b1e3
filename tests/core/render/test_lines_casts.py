"""A material whose look turns every line type off draws none of its crease, material or
intersection lines; the other materials' lines stay."""

from __future__ import annotations

import numpy as np
import trimesh
from test_lines import draw, line_settings, make_mesh, quad_strip, red

from celviewer.options import LINE_TYPES, MaterialLook


def silence(settings, *names):
    settings.materials = {name: MaterialLook({f"lines.{kind}": False for kind in LINE_TYPES})
                          for name in names}
    return settings


def two_material_box():
    """The top in m1, the sides and bottom in m0."""
    shape = trimesh.creation.box((1.0, 1.0, 1.0))
    ids = (shape.vertices[shape.faces][:, :, 1].min(axis=1) > 0.4).astype(int)
    return make_mesh(shape.vertices, shape.faces, ids, name="box2")


def two_material_spheres():
    a = trimesh.creation.icosphere(3, radius=0.6)
    b = trimesh.creation.icosphere(3, radius=0.6)
    b.apply_translation([0.6, 0.1, 0.0])
    ids = [0] * len(a.faces) + [1] * len(b.faces)
    return make_mesh(np.vstack([a.vertices, b.vertices]),
                     np.vstack([a.faces, b.faces + len(a.vertices)]), ids, name="spheres2")


def test_a_silent_material_draws_none_of_its_creases(renderer):
    mesh = two_material_box()
    every = red(draw(renderer, mesh, line_settings(crease=True))).sum()
    some = red(draw(renderer, mesh, silence(line_settings(crease=True), "m1"))).sum()
    none = red(draw(renderer, mesh, silence(line_settings(crease=True), "m0", "m1"))).sum()
    assert every > some > 0
    assert none == 0


def test_a_silent_material_draws_no_material_border(renderer):
    mesh = quad_strip()
    assert red(draw(renderer, mesh, line_settings(material=True))).sum() > 10
    assert red(draw(renderer, mesh, silence(line_settings(material=True), "m1"))).sum() == 0
    # a name the mesh does not have changes nothing
    assert red(draw(renderer, mesh, silence(line_settings(material=True), "other"))).sum() > 10


def test_a_silent_material_draws_no_intersection(renderer):
    mesh = two_material_spheres()
    assert red(draw(renderer, mesh, line_settings(intersection=True))).sum() > 20
    assert red(draw(renderer, mesh,
                    silence(line_settings(intersection=True), "m0"))).sum() == 0


def test_a_silent_material_draws_no_open_edges_in_a_style_of_their_own(renderer):
    from celviewer.options import CameraSettings

    mesh = quad_strip()
    settings = line_settings(boundary=True)
    settings.camera = CameraSettings(azimuth=0.0, elevation=0.0, projection="orthographic")
    every = red(draw(renderer, mesh, settings)).sum()
    some = red(draw(renderer, mesh, silence(settings, "m1"))).sum()
    assert every > some > 0
    assert red(draw(renderer, mesh, silence(settings, "m0", "m1"))).sum() == 0
