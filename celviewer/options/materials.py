"""Per-material looks: which options a material may set, the old override keys, and
``material_settings``, the one way to read a material's effective look (the checks of a
``MaterialLook``'s values are the table's: ``table.material_value``)."""

from __future__ import annotations

import copy
import dataclasses

from celviewer.options.table import SPECS, keyed
from celviewer.options.tree import LINE_TYPES, Settings

#: The keys of the per-material overrides before the one look model (sessions version 2,
#: ``--material NAME:key=value``), read as the options they set. ``ramp`` also sets the
#: ramp's texels (and stops) from the preset or file it names, and ``outline_width`` 0 turns
#: the material's outline off, as they did.
ALIASES: dict[str, str] = {
    "ramp": "ramp.source",
    "ramp_texels": "ramp.texels",
    "shade_color": "shading.shade_color",
    "outline_color": "outline.color",
    "outline_width": "outline.width",
    "casts_lines": "outline.enabled",
}


#: What ``casts_lines`` (an override key before the one look model) switched: the
#: material's outline and every line type along its faces.
CASTS_LINES: tuple[str, ...] = ("outline.enabled", *(f"lines.{kind}" for kind in LINE_TYPES))


def material_options() -> tuple[str, ...]:
    """Every option a material may set, in declaration order."""
    return tuple(name for name, declared in SPECS.items()
                 if declared.roles and "material" in declared.roles)


def material_settings(settings: Settings, name: str) -> Settings:
    """Material ``name``'s effective look: ``settings`` with that material's values applied
    and no material looks inside. The one way the renderer, the exporters and the panels read
    a material's look. Sections the material does not change are shared with ``settings``
    (so this costs a few object copies per material): read the result, edit ``settings``."""
    resolved = copy.copy(settings)
    resolved.materials = {}
    look = settings.materials.get(name)
    if look:
        for section, values in look.sections().items():
            setattr(resolved, section, dataclasses.replace(getattr(settings, section),
                                                           **values))
    return resolved


def material_path(material: str, name: str) -> str:
    """How a material's option is named in sentences: ``materials["skin"].rim.width``."""
    return f"materials{keyed(material)}.{name}"
