"""The look a file opens in: the one rule of the loading path, for the command line and the
window.

A material with MToon (VRMC_materials_mtoon, or a VRM 0.x avatar's ``VRM/MToon``) opens in
its MToon look (``Material.file_look``: ``core/io/mtoon.py``); a textured material in textured
cel mode (issue 28's case, added here by the daily-use branch); others in the default look.
A session wins (the caller does not ask when one is given), and so does an explicit flag:
an option the user gave is left out of every material's opening look, and a material's own
values (``--material``) are kept over it.
"""

from __future__ import annotations

from collections.abc import Collection

from celviewer.core.meshdata import SourceMesh
from celviewer.options import MaterialLook, Settings


def opening_look(settings: Settings, source: SourceMesh,
                 given: Collection[str] = ()) -> Settings:
    """``settings`` with the look each material of ``source`` opens in; ``given``: the
    options (dotted names) the user set explicitly, which win. A new Settings; ``settings``
    is left as it is."""
    opened = settings.copy()
    for material in source.materials:
        if not material.file_look:
            continue
        look = MaterialLook({name: value for name, value in material.file_look.items()
                             if name not in given})
        own = opened.materials.get(material.name)
        if own is not None:
            for name in own:
                look.set(name, own.get(name))  # --material values win
        if len(look):
            opened.materials[material.name] = look
    return opened
