"""Every material drawn with its own colour and texture, alpha cut-outs and blending,
single- and double-sided materials, and per-material outline overrides (real pixels)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from materialfixtures import Quad, checker, solid, write_glb, write_two_material_obj
from test_render_spec import BACKGROUND, draw, sphere_settings

from celviewer.core.io import load_mesh
from celviewer.options import LINE_TYPES, MaterialLook

#: What a material's "casts lines: no" was: no outline and no line type.
SILENT = {"outline.enabled": False, **{f"lines.{kind}": False for kind in LINE_TYPES}}

WHITE_RAMP = [(1.0, 1.0, 1.0)] * 4
RED, GREEN = (255, 0, 0, 255), (0, 255, 0, 255)
BLUE_BACKGROUND = tuple(round(c * 255) for c in BACKGROUND[:3])


def flat_settings(mode: str = "textured"):
    settings = sphere_settings()
    settings.shading.mode = mode
    settings.ramp.texels = list(WHITE_RAMP)
    return settings


def colour_share(image: np.ndarray, colour: tuple[int, ...], tolerance: int = 8) -> float:
    """Share of the image's pixels of ``colour``."""
    error = np.abs(image[..., :3].astype(int) - np.asarray(colour[:3])).max(axis=-1)
    return float((error <= tolerance).mean())


def halves(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    width = image.shape[1]
    return image[:, : width // 2], image[:, width // 2:]


def test_glb_with_red_and_green_textured_materials_shows_both(renderer, tmp_path: Path) -> None:
    path = write_glb(tmp_path / "two.glb", [Quad((-0.6, 0, 0), texture=solid(RED)),
                                            Quad((0.6, 0, 0), texture=solid(GREEN))])
    mesh = load_mesh(path)
    assert [m.name for m in mesh.source.materials] != []
    assert len(mesh.source.materials) == 2 and mesh.source.warnings == []
    left, right = halves(draw(renderer, mesh, flat_settings()))
    assert colour_share(left, RED) > 0.2 and colour_share(left, GREEN) == 0
    assert colour_share(right, GREEN) > 0.2 and colour_share(right, RED) == 0


def test_obj_with_two_usemtl_groups_and_two_map_kd_shows_both(renderer, tmp_path: Path) -> None:
    mesh = load_mesh(write_two_material_obj(tmp_path, solid(RED), solid(GREEN)))
    assert sorted(m.name for m in mesh.source.materials) == ["left", "right"]
    left, right = halves(draw(renderer, mesh, flat_settings()))
    assert colour_share(left, RED) > 0.2 and colour_share(left, GREEN) == 0
    assert colour_share(right, GREEN) > 0.2 and colour_share(right, RED) == 0


def test_base_colour_factor_multiplies_the_texture_and_vertex_colours(renderer,
                                                                      tmp_path: Path) -> None:
    # white texture x factor (1, 0.5, 1) x vertex colour (1, 1, 0.5) -> (255, 128, 128)
    path = write_glb(tmp_path / "factor.glb", [
        Quad((0, 0, 0), texture=solid((255, 255, 255, 255)), color=(1.0, 0.5, 1.0, 1.0),
             vertex_colors=(1.0, 1.0, 0.5, 1.0))])
    mesh = load_mesh(path)
    assert mesh.source.vertex_colors
    image = draw(renderer, mesh, flat_settings())
    assert colour_share(image, (255, 128, 128), tolerance=2) > 0.3
    # without a texture, in cel mode: factor x vertex colour too
    plain = write_glb(tmp_path / "plain.glb", [
        Quad((0, 0, 0), color=(1.0, 0.5, 1.0, 1.0), vertex_colors=(1.0, 1.0, 0.5, 1.0))])
    image = draw(renderer, load_mesh(plain), flat_settings("cel"))
    assert colour_share(image, (255, 128, 128), tolerance=2) > 0.3


@pytest.mark.parametrize("mode", ["textured", "cel", "flat"])
def test_mask_quad_with_half_transparent_checker_shows_the_background_through_half(
        renderer, tmp_path: Path, mode: str) -> None:
    path = write_glb(tmp_path / "mask.glb", [
        Quad((0, 0, 0), texture=checker(8, 2, on=RED, off=(255, 0, 0, 0)), alpha_mode="MASK",
             alpha_cutoff=0.5)])
    settings = flat_settings(mode)
    settings.shading.base_color = (1.0, 0.0, 0.0, 1.0)
    image = draw(renderer, load_mesh(path), settings)
    # the quad spans the unit square's diagonal: rows and columns 100 +- 57 pixels
    inside = image[50:150, 50:150]
    red, background = colour_share(inside, RED), colour_share(inside, BLUE_BACKGROUND)
    assert abs(red - 0.5) < 0.03 and abs(background - 0.5) < 0.03, (red, background)
    # OPAQUE ignores the texture's alpha
    opaque = write_glb(tmp_path / "opaque.glb", [
        Quad((0, 0, 0), texture=checker(8, 2, on=RED, off=(255, 0, 0, 0)))])
    inside = draw(renderer, load_mesh(opaque), settings)[50:150, 50:150]
    assert colour_share(inside, RED) > 0.95


def _left_border_lines(image: np.ndarray) -> tuple[int, int]:
    """Black outline pixels just left of the quad's left edge (x = 43), upper and lower half."""
    black = (image[..., :3].astype(int).max(axis=-1) < 40)
    band = black[:, 34:43]
    return int(band[50:96].sum()), int(band[105:151].sum())


def test_mask_stops_the_outline_at_the_holes(renderer, tmp_path: Path) -> None:
    """The silhouette method draws every boundary edge; along a cut-out material's border
    it draws only beside the opaque cells (one half of the left edge), not around holes."""
    texture = checker(8, 2, on=RED, off=(255, 0, 0, 0))
    settings = flat_settings()
    settings.outline.enabled = True
    settings.outline.method = "silhouette"
    settings.outline.color = (0.0, 0.0, 0.0, 1.0)
    settings.outline.width = 3.0
    opaque = write_glb(tmp_path / "opaque.glb", [Quad((0, 0, 0), texture=texture,
                                                      double_sided=True)])
    upper, lower = _left_border_lines(draw(renderer, load_mesh(opaque), settings))
    assert upper > 60 and lower > 60
    # clamped: at u = 0 a repeating texture would blend in the opposite column's texels
    masked = write_glb(tmp_path / "mask.glb", [Quad((0, 0, 0), texture=texture,
                                                    alpha_mode="MASK", double_sided=True,
                                                    sampler={"wrapS": 33071, "wrapT": 33071})])
    mesh = load_mesh(masked)
    for method in ("silhouette", "backface", "hull"):
        settings.outline.method = method
        image = draw(renderer, mesh, settings)
        # no line inside the quad, where the holes show the background
        assert colour_share(image[60:140, 60:140], (0, 0, 0)) == 0, method
    settings.outline.method = "silhouette"
    upper, lower = _left_border_lines(draw(renderer, mesh, settings))
    assert min(upper, lower) == 0 and max(upper, lower) > 60, (upper, lower)
    # the camera moved so that every face goes through the geometry shader: the same
    settings.camera.distance = 0.9
    settings.camera.projection = "perspective"
    draw(renderer, mesh, settings)


def test_blend_draws_after_the_opaque_parts_mixed_with_what_is_behind(renderer,
                                                                      tmp_path: Path) -> None:
    # a half-transparent green quad in front of an opaque red one, listed first in the file
    path = write_glb(tmp_path / "blend.glb", [
        Quad((0, 0, 0.2), texture=solid((0, 255, 0, 128)), alpha_mode="BLEND", name="glass"),
        Quad((0, 0, 0), size=2.0, texture=solid(RED), name="wall")])
    image = draw(renderer, load_mesh(path), flat_settings())
    assert colour_share(image, (127, 128, 0), tolerance=3) > 0.05
    assert colour_share(image, RED) > 0.2


@pytest.mark.parametrize("double_sided", [True, False])
def test_double_sided_draws_back_faces_and_single_sided_culls_them(renderer, tmp_path: Path,
                                                                   double_sided: bool) -> None:
    path = write_glb(tmp_path / "back.glb", [
        Quad((0, 0, 0), texture=solid(RED), flip=True, double_sided=double_sided)])
    image = draw(renderer, load_mesh(path), flat_settings())
    if double_sided:  # lit with the flipped normal, so as bright as a front face
        assert colour_share(image, RED) > 0.2
    else:
        assert colour_share(image, RED) == 0


def test_material_overrides_outline_colour_width_and_lines(renderer, tmp_path: Path) -> None:
    mesh = load_mesh(write_two_material_obj(tmp_path, solid(RED), solid(GREEN)))
    settings = flat_settings()
    settings.outline.enabled = True
    settings.outline.method = "silhouette"
    settings.outline.color = (0.0, 0.0, 0.0, 1.0)
    settings.outline.width = 3.0
    left, right = halves(draw(renderer, mesh, settings))
    assert colour_share(left, (0, 0, 0)) > 0.01 and colour_share(right, (0, 0, 0)) > 0.01
    settings.materials = {"left": MaterialLook(SILENT),
                          "right": MaterialLook({"outline.color": (1.0, 1.0, 1.0, 1.0),
                                                 "outline.width": 6.0})}
    left, right = halves(draw(renderer, mesh, settings))
    assert colour_share(left, (0, 0, 0)) == 0
    assert colour_share(right, (255, 255, 255)) > 2 * 0.01


def test_material_ramp_and_shade_colour_overrides(renderer, tmp_path: Path) -> None:
    mesh = load_mesh(write_two_material_obj(tmp_path, solid((255, 255, 255, 255)),
                                            solid((255, 255, 255, 255))))
    settings = flat_settings()
    settings.materials = {"left": MaterialLook({"ramp.texels": [(0.5, 0.5, 0.5)] * 4}),
                          "right": MaterialLook({"ramp.texels": [(0.0, 0.0, 0.0)] * 4,
                                                 "shading.shade_color": (0.0, 0.0, 1.0, 1.0)})}
    left, right = halves(draw(renderer, mesh, settings))
    assert colour_share(left, (128, 128, 128), tolerance=2) > 0.2
    # tone 0 with a blue shade colour: the shaded side is the shade colour
    assert colour_share(right, (0, 0, 255), tolerance=2) > 0.2


def test_mtl_scale_and_offset_options_place_the_texture(renderer, tmp_path: Path) -> None:
    # a left-half red, right-half green texture; -o 0.5 0 shifts it by half on the left quad:
    # its first quarter (u = 0.25) shows green, its last (u = 0.75, wrapping) red
    texture = np.zeros((4, 4, 4), np.uint8)
    texture[:, :2], texture[:, 2:] = RED, GREEN
    path = write_two_material_obj(tmp_path, texture, texture)
    mtl = (tmp_path / "two.mtl").read_text().replace("map_Kd left.png",
                                                     "map_Kd -o 0.5 0 0 -clamp off left.png")
    (tmp_path / "two.mtl").write_text(mtl)
    mesh = load_mesh(path)
    left = next(m for m in mesh.source.materials if m.name == "left")
    assert left.uv_offset == (0.5, 0.0) and left.texture is not None
    image = draw(renderer, mesh, flat_settings())
    row = image[100]
    assert tuple(row[45][:3]) == (0, 255, 0) and tuple(row[80][:3]) == (255, 0, 0)
    assert tuple(row[121][:3]) == (255, 0, 0) and tuple(row[155][:3]) == (0, 255, 0)


def test_nearest_sampler_keeps_texels_sharp(renderer, tmp_path: Path) -> None:
    texture = checker(2, 2, on=RED, off=GREEN)
    nearest = write_glb(tmp_path / "n.glb", [Quad((0, 0, 0), texture=texture,
                                                  sampler={"magFilter": 9728})])
    linear = write_glb(tmp_path / "l.glb", [Quad((0, 0, 0), texture=texture)])
    sharp = draw(renderer, load_mesh(nearest), flat_settings())[50:150, 50:150]
    soft = draw(renderer, load_mesh(linear), flat_settings())[50:150, 50:150]
    assert colour_share(sharp, RED, 0) + colour_share(sharp, GREEN, 0) > 0.99
    assert colour_share(soft, RED, 0) + colour_share(soft, GREEN, 0) < 0.5
