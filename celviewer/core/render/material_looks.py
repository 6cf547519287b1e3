"""Each material's look: the settings one material of the mesh is drawn with.

:func:`material_look` is the one place the renderer reads a material's look; every pass
derives what it needs (program variant, uniforms, ramp, outline and line styles) from the
:class:`~frame.MaterialDraw` the frame holds for that material, never from the scene's
settings directly.
"""

from __future__ import annotations

from collections.abc import Mapping

from celviewer.options import Settings, material_settings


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
