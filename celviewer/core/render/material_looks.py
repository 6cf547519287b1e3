"""Each material's look: the settings one material of the mesh is drawn with.

:func:`material_look` is the one place the renderer reads a material's look; every pass
derives what it needs (program variant, uniforms, ramp, outline and line styles) from the
:class:`~frame.MaterialDraw` the frame holds for that material, never from the scene's
settings directly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from celviewer.options import LINE_TYPES, Settings


def material_look(settings: Settings, name: str,
                  given: Mapping[str, Settings] | None = None) -> Settings:
    """The look material ``name`` draws with: the caller's resolved settings for it
    (``given``), else ``settings`` with that material's own values applied.

    Today the own values are ``settings.materials``' ``MaterialOverride``; a material
    without one draws with ``settings`` itself (no copy). The result is read, never
    changed: its sections may be the scene's own objects."""
    if given is not None:
        look = given.get(name)
        if look is not None:
            return look
    override = next((o for o in settings.materials if o.name == name), None)
    if override is None:
        return settings
    shading, ramp, outline, lines = settings.shading, settings.ramp, settings.outline, \
        settings.lines
    if override.shade_color is not None:
        shading = replace(shading, shade_color=override.shade_color)
    if override.ramp_texels:
        ramp = replace(ramp, texels=list(override.ramp_texels),
                       source=override.ramp or ramp.source)
    if override.outline_color is not None:
        outline = replace(outline, color=override.outline_color)
    if override.outline_width is not None:
        outline = replace(outline, width=float(override.outline_width))
    if not override.casts_lines:
        # "casts no lines": no outline and none of the line types beside its faces
        outline = replace(outline, enabled=False)
        lines = replace(lines)
        for kind in LINE_TYPES:
            setattr(lines, kind, False)
    return replace(settings, shading=shading, ramp=ramp, outline=outline, lines=lines,
                   materials=[])


def outline_drawn(look: Settings) -> bool:
    """Whether a look draws the outline: on, and wider than 0 (width 0 means off)."""
    return bool(look.outline.enabled) and float(look.outline.width) > 0.0
