"""What a freshly opened file gets once it has been read: the look it opens in
(``opening_look``, the one rule) and its first view (framed by its projected bounds, with the
default key light from the camera). The window's loading path and ``celviewer render``'s
jobs both call ``apply_opening`` with what the user left to the file (an ``Opening``), so a
file opens the same way in both."""

from __future__ import annotations

from collections.abc import Sequence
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

    #: The opening look (``opening_look``): off where a session gave the look.
    look: bool = True
    #: Whether the opening look may set the shading mode: off where ``--mode`` was given.
    mode: bool = True
    #: Frame the mesh's projected bounds from the camera's direction, then come closer by
    #: this factor (``--zoom``); None keeps the camera (a session's).
    zoom: float | None = 1.0
    #: The default key light from the camera (after the view the user asked for): off where
    #: a session or ``--light`` gave the lights.
    key_light: bool = True


#: A session's scene: nothing changes when its mesh arrives.
KEEP = Opening(look=False, mode=False, zoom=None, key_light=False)


def _textured(source: SourceMesh, material: Material) -> bool:
    if source.uvs is None:
        return False
    # a mesh read without materials carries its (attached) texture itself
    return material.textured or (not source.materials and source.texture is not None)


def opening_look(settings: Settings, source: SourceMesh, *, mode: bool = True) -> None:
    """The one rule for the look a file opens in: a textured material opens in textured cel
    mode, every other material in the default look; a session or ``--mode`` wins (a session
    keeps its look: this is not called; ``--mode`` given: ``mode`` is False). A material
    whose look the user set (``--material NAME:mode=...``) keeps it.

    The scene's mode is textured where any material is, so switching the scene's mode
    switches the file's textures; an untextured material beside them then keeps the default
    mode as a look of its own."""
    if not mode:
        return
    default = spec("shading.mode").default
    drawn = [material for material, _first, count in source.spans() if count]
    textured = {id(material) for material in drawn if _textured(source, material)}
    settings.shading.mode = "textured" if textured else default
    if not textured:
        return
    for material in drawn:
        if id(material) in textured:
            continue
        look = settings.materials.setdefault(material.name, MaterialLook())
        if "shading.mode" not in look:
            look.set("shading.mode", default)


def apply_opening(settings: Settings, mesh: RenderMesh, aspect: float, opening: Opening,
                  turntable: Sequence[float] | None = None) -> None:
    """Give ``settings`` what ``opening`` leaves to the file ``mesh`` was read from: its
    opening look, its framing (once for every azimuth offset of ``turntable``, so the object
    does not breathe) and the key light from the camera."""
    if opening.look:
        opening_look(settings, mesh.source, mode=opening.mode)
    if opening.zoom is not None:
        if turntable:
            frame_turn(settings.camera, framing_points(mesh), aspect, turntable)
        else:
            frame_points(settings.camera, framing_points(mesh), aspect)
        settings.camera.distance /= opening.zoom
    if opening.key_light:
        settings.lights = [Light(vector=key_light_vector(settings.camera))]
