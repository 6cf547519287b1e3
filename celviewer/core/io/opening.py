"""What a freshly read file opens in: the one rule of the loading path, for ``celviewer
render`` and ``export``'s jobs and the window.

The look (``open_look``): a material with MToon (VRMC_materials_mtoon, or a VRM 0.x avatar's
``VRM/MToon``) opens in its MToon look (``Material.file_look``: ``core/io/mtoon.py``); a
textured material in textured cel mode; others in the default look. A session wins (the
opening is then ``KEEP``), and so does an explicit flag: an option the user gave is left out
of every material's opening look (``--mode`` leaves the mode as it is), and a material's own
values (``--material``) are kept over it.

The first view (``apply_opening``): the camera keeps its direction and frames the mesh's
projected bounds (``core/render/framing.py``; a turntable once for the whole turn, so the
object does not breathe), and the default key light comes from the camera the user asked for
(``--view`` included).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from celviewer.core.render.camera import key_light_vector
from celviewer.core.render.framing import frame_points, frame_turn, framing_points
from celviewer.options import Light, MaterialLook, Settings, spec

if TYPE_CHECKING:
    from celviewer.core.meshdata import Material, RenderMesh, SourceMesh


@dataclass(frozen=True)
class Opening:
    """What is decided when a mesh arrives; what the user or a session gave stays."""

    #: The options (dotted names) the user gave explicitly, which win over the look the file
    #: opens in; None: no opening look (a session gave the look, which wins whole).
    given: tuple[str, ...] | None = ()
    #: Whether materials with a look of their file's own (MToon) take it; off where the mesh
    #: is read again with a texture attached, whose look stays but for the textured mode.
    file_looks: bool = True
    #: Frame the mesh's projected bounds from the camera's direction, then come closer by
    #: this factor (``--zoom``); None keeps the camera (a session's).
    zoom: float | None = 1.0
    #: The default key light from the camera (after the view the user asked for): off where
    #: a session or ``--light`` gave the lights.
    key_light: bool = True


#: A session's scene: nothing changes when its mesh arrives.
KEEP = Opening(given=None, zoom=None, key_light=False)


def _textured(source: SourceMesh, material: Material) -> bool:
    if source.uvs is None:
        return False
    # a mesh read without materials carries its (attached) texture itself
    return material.textured or (not source.materials and source.texture is not None)


def open_look(settings: Settings, source: SourceMesh, given: Collection[str] = (), *,
              own: Mapping[str, MaterialLook] | None = None,
              file_looks: bool = True) -> list[str]:
    """Put ``settings`` in the look ``source`` opens in, in place; returns the names of the
    materials that took a look of their file's own.

    Such a material's look is its file's (less the options in ``given``) with the values
    of ``own`` (the user's ``--material`` looks; by default those ``settings`` holds) over
    it, in place of what was set under its name: an earlier file's or an edit's. Unless
    ``shading.mode`` is given, the scene's mode is textured where any material drawn is
    (so switching the scene's mode switches the file's textures), and an untextured
    material beside them keeps the default mode as a look of its own."""
    named = _file_looks(settings, source, given, own) if file_looks else []
    if "shading.mode" in given:
        return named
    default = spec("shading.mode").default
    drawn = [material for material, _first, count in source.spans() if count]
    textured = {id(material) for material in drawn if _textured(source, material)}
    settings.shading.mode = "textured" if textured else default
    if textured:
        for material in drawn:
            if id(material) in textured:
                continue
            look = settings.materials.setdefault(material.name, MaterialLook())
            if "shading.mode" not in look:
                look.set("shading.mode", default)
    return named


def _file_looks(settings: Settings, source: SourceMesh, given: Collection[str],
                own: Mapping[str, MaterialLook] | None) -> list[str]:
    own = settings.materials if own is None else own
    named = []
    for material in source.materials:
        if not material.file_look:
            continue
        named.append(material.name)
        look = MaterialLook({name: value for name, value in material.file_look.items()
                             if name not in given})
        mine = own.get(material.name)
        if mine is not None:
            for name in mine:
                look.set(name, mine.get(name))  # --material values win
        if len(look):
            settings.materials[material.name] = look
        else:
            settings.materials.pop(material.name, None)
    return named


def opening_look(settings: Settings, source: SourceMesh,
                 given: Collection[str] = ()) -> Settings:
    """A copy of ``settings`` in the look ``source`` opens in (``open_look``), the options
    in ``given`` left as they are; ``settings`` is left as it is."""
    opened = settings.copy()
    open_look(opened, source, given)
    return opened


def apply_opening(settings: Settings, mesh: RenderMesh, aspect: float, opening: Opening,
                  turntable: Sequence[float] | None = None, *,
                  own: Mapping[str, MaterialLook] | None = None) -> list[str]:
    """Give ``settings`` what ``opening`` leaves to the file ``mesh`` was read from: its
    opening look (``open_look``, with ``own``), its framing (once for every azimuth offset of
    ``turntable``, so the object does not breathe) and the key light from the camera.
    Returns the materials that took a look of their file's own."""
    named: list[str] = []
    if opening.given is not None:
        named = open_look(settings, mesh.source, opening.given, own=own,
                          file_looks=opening.file_looks)
    if opening.zoom is not None:
        if turntable:
            frame_turn(settings.camera, framing_points(mesh), aspect, turntable)
        else:
            frame_points(settings.camera, framing_points(mesh), aspect)
        settings.camera.distance /= opening.zoom
    if opening.key_light:
        settings.lights = [Light(vector=key_light_vector(settings.camera))]
    return named
