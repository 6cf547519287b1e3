"""Each material's look: the settings one material of the mesh is drawn with.

:func:`material_look` is the one place the renderer reads a material's look; every pass
derives what it needs (program variant, uniforms, ramp, outline and line styles) from the
:class:`~frame.MaterialDraw` the frame holds for that material, never from the scene's
settings directly.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from celviewer.core.geometry.alpha_cut import cuts_holes
from celviewer.options import Color4, Settings, material_settings

if TYPE_CHECKING:
    from celviewer.core.meshdata import Material
    from celviewer.core.render.frame import MaterialDraw


def material_look(settings: Settings, name: str,
                  given: Mapping[str, Settings] | None = None) -> Settings:
    """The look material ``name`` draws with: the caller's resolved settings for it
    (``given``), else ``options.material_settings``: ``settings`` with that material's own
    values applied. A material without a look of its own draws with ``settings`` itself (no
    copy). The result is read, never changed: its sections may be the scene's own objects."""
    if given is not None:
        look = given.get(name)
        if look is not None:
            return look
    if name not in settings.materials:
        return settings
    return material_settings(settings, name)


def outline_drawn(look: Settings) -> bool:
    """Whether a look draws the outline: on, and wider than 0 (width 0 means off)."""
    return bool(look.outline.enabled) and float(look.outline.width) > 0.0


def line_setting(look: Settings, kind: str, name: str) -> object:
    """A line's own value of ``name`` ("taper", "width_by", "color_from_base"): the
    outline's for ``kind`` "outline", else the line type's, or the outline's where the type
    has none (None)."""
    own = getattr(look.outline, name) if kind == "outline" else \
        getattr(look.lines, f"{kind}_{name}")
    return getattr(look.outline, name) if own is None else own


def draws_strokes(look: Settings, kind: str) -> bool:
    """Whether ``look`` draws lines of ``kind`` as strokes (core/render/strokes.py): with a
    taper or a width curve. Only the silhouette method's outline is drawn from edges."""
    if kind == "outline" and look.outline.method != "silhouette":
        return False
    taper = float(line_setting(look, kind, "taper"))  # type: ignore[arg-type]
    curve = str(line_setting(look, kind, "width_by")).strip().lower()
    return taper > 0.0 or curve != "constant"


def stroke_pass_draws(draws: Sequence[MaterialDraw], kind: str) -> bool:
    """Whether the stroke pass (core/render/strokes.py) draws ``kind`` this frame rather than
    the line or outline pass: a material's look tapers it or gives it a width curve, or, for a
    line type, a MASK material cuts it at its holes (core/geometry/alpha_cut.py: the outline
    pass stops the outline there itself)."""
    return any(draws_strokes(draw.look, kind) or
               (kind != "outline" and cuts_holes(draw.part.material)) for draw in draws)


def base_color(look: Settings, scene: Settings, material: Material,
               vertex_colors: bool) -> Color4:
    """The base colour a material's lines take their colour from (``color_from_base``): its
    look's base colour where that is its own, else the file's material colour, or the
    scene's base colour for a mesh without colours of its own."""
    own = tuple(look.shading.base_color)
    if own != tuple(scene.shading.base_color) or not vertex_colors:
        return own  # type: ignore[return-value]
    return tuple(float(c) for c in material.color)  # type: ignore[return-value]


def line_color(look: Settings, kind: str, base: Color4 | None) -> Color4:
    """The colour of line ``kind`` ("outline" or a line type) in ``look``: a type's own
    colour, else the base colour darkened by its (or the outline's) factor, else the
    outline's colour."""
    own = None if kind == "outline" else getattr(look.lines, f"{kind}_color")
    if own is not None:
        return tuple(own)
    factor = line_setting(look, kind, "color_from_base")
    if factor is not None and base is not None:
        shade = float(factor)  # type: ignore[arg-type]
        return (base[0] * shade, base[1] * shade, base[2] * shade, 1.0)
    return tuple(look.outline.color)  # type: ignore[return-value]
