"""Looks: the options with the ``look`` role (the shading, the ramp, the lights' colours,
the outline, highlight, rim, line types, normal smoothing and the material looks), without
the mesh, the camera and the scene's lights, as built-in presets and as versioned JSON files.

A look file::

    {"format": "celviewer-look", "version": 2,
     "shading": {"base_color": [...], "shade_color": [...] or null, "combine": "max", ...},
     "ramp": {"texels": [[r, g, b], ...], "source": "article", "stops": [...],
              "interpolation": "constant"},
     "lights": [{"color": [r, g, b], "intensity": 1.0}, ...],
     "outline": {...}, "highlight": {...}, "rim": {...}, "lines": {...}, "smoothing": {...},
     "materials": {"skin": {"rim": {"width": 0.2}}}}

Every key is optional: what a look leaves out, it leaves as it is (version 1, which had no
lines, smoothing or materials, reads as version 2). ``lights`` colours the scene's lights in
order (a light past the end of the list keeps its own); the lights' kinds and positions
belong to the scene. ``materials`` replaces the material looks. Each value is checked by its
declaration in ``celviewer.options``, with the sentence a session or the command line would
give.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import CelviewerError
from celviewer.core.files import atomic_write_text
from celviewer.core.shading.ramp import PRESETS as RAMP_PRESETS
from celviewer.core.shading.ramp import Ramp
from celviewer.core.shading.stops import apply_loaded, stops_of_ramp, sync_texels
from celviewer.core.userfiles import file_name, read_versioned_json
from celviewer.options import (
    MaterialLook,
    OptionError,
    RampSettings,
    Settings,
    apply_role_data,
    material_settings,
    role_data,
    spec,
)

LOOK_FORMAT = "celviewer-look"
#: 2 added the line types, normal smoothing and the material looks; a version-1 look leaves
#: them as they are. 3: ramps drawn from their stops at full precision (``ramp.quantize``);
#: an older look's ramps keep the texel grid they were drawn on.
LOOK_VERSION = 3
MAX_LOOK_BYTES = 16 * 1024 * 1024

Look = dict[str, Any]


class LookError(CelviewerError):
    """A look file or preset name is unusable."""


def _grey_texels(*runs: tuple[int, float]) -> list[list[float]]:
    return [[grey, grey, grey] for length, grey in runs for _ in range(length)]


def _three_js_tones(count: int) -> list[list[float]]:
    """three.js's generated gradient map of ``count`` texels: ``colors[c] = (c / count) * 256``
    in a Uint8Array, sampled nearest (examples/webgl_materials_variations_toon.html). The
    toon example webgl_materials_toon.html loads the same kind of map from
    textures/gradientMaps/threeTone.jpg (3x1) and fiveTone.jpg (5x1); those JPEGs' texel
    values could not be read where this was written, so the generated map stands in."""
    values = [int(c / count * 256) / 255.0 for c in range(count)]
    return [[v, v, v] for v in values]


def _look(*, texels: list[list[float]], source: str, shading: dict[str, Any] | None = None,
          highlight: dict[str, Any] | None = None, rim: dict[str, Any] | None = None,
          outline: dict[str, Any] | None = None) -> Look:
    """A preset: the tones of a style, whole. The shading, ramp, light colours, outline,
    highlight and rim it does not name take the defaults, so applying a preset replaces
    every part of them; the line types, normal smoothing and material looks belong to the
    asset being looked at and stay as they are. ``source`` names the ramp as the ramp editor
    shows it: a ramp preset's name where the texels are that preset's, else "look:NAME"."""
    base = look_of(Settings())
    texels = [list(t) for t in Ramp(np.asarray(texels)).to_settings()]  # as the ramp holds them
    return {
        "shading": {**base["shading"], **(shading or {})},
        "ramp": {"texels": texels, "source": source, "interpolation": "constant",
                 # the editor's stops: one constant stop per band, baking back to the texels
                 "stops": [[start, list(colour)] for start, colour
                           in stops_of_ramp(Ramp(np.asarray(texels)))]},
        "lights": base["lights"],
        "outline": {**base["outline"], **(outline or {})},
        "highlight": {**base["highlight"], **(highlight or {})},
        "rim": {**base["rim"], **(rim or {})},
    }


def _presets() -> dict[str, Look]:
    article = [list(t) for t in RAMP_PRESETS["article"].to_settings()]
    return {
        # The article (Hamlaoui, "Cel-Shading", 2.2.1): the 16-texel three-tone map, black
        # outline, no other terms. celviewer's defaults.
        "article": _look(texels=article, source="article"),
        # NeHe lesson 37's Shader.txt: 32 floats, 4 x 0.2, 10 x 0.5, 18 x 1.0; black outline
        # of width 3 (the lesson's glLineWidth).
        "nehe37": _look(texels=_grey_texels((4, 0.2), (10, 0.5), (18, 1.0)), source="nehe",
                        outline={"width": 3.0, "color": [0.0, 0.0, 0.0, 1.0]}),
        # three.js MeshToonMaterial with a three- and a five-texel gradientMap, nearest
        # sampled (see _three_js_tones for the values).
        "threejs-three-tone": _look(texels=_three_js_tones(3), source="look:threejs-three-tone"),
        "threejs-five-tone": _look(texels=_three_js_tones(5), source="look:threejs-five-tone"),
        # VRM MToon: lerp(shadeColorFactor, litColor, shading), with shadingToonyFactor 0.9
        # and shadingShiftFactor 0 putting one sharp edge just past N.L = 0: one dark texel,
        # one half-way texel, then lit. Shade colour: UniVRM's MToon default _ShadeColor
        # (0.97, 0.81, 0.86). Rim: a pale rimColor where 1 - N.V is large (fresnel power 5
        # reaches half at N.V ~ 0.13), mixed with the lighting (rimLightingMixFactor 1).
        "mtoon": _look(texels=_grey_texels((1, 0.0), (1, 0.5), (14, 1.0)), source="look:mtoon",
                       shading={"base_color": [1.0, 1.0, 1.0, 1.0],
                                "shade_color": [0.97, 0.81, 0.86, 1.0]},
                       rim={"width": 0.15, "color": [1.0, 0.95, 0.9, 1.0], "light_mix": 1.0}),
        # An anime look after Unity Toon Shader's base colour / 1st shade colour / high colour /
        # rim light: two tones (a cool shade colour below half, the lit colour above), a small
        # hard white highlight and a white rim on the lit side.
        "anime": _look(texels=_grey_texels((8, 0.0), (8, 1.0)), source="look:anime",
                       shading={"shade_color": [0.55, 0.45, 0.7, 1.0]},
                       highlight={"size": 0.015, "color": [1.0, 1.0, 1.0, 1.0]},
                       rim={"width": 0.3, "color": [1.0, 1.0, 1.0, 1.0], "light_mix": 1.0},
                       outline={"width": 2.0, "color": [0.15, 0.1, 0.2, 1.0]}),
    }


def before_shade_modes(data: dict[str, Any]) -> dict[str, Any]:
    """A session's or look's data as celviewer reads it: where its shading section has no
    ``shade_mode``, it was written before shade modes existed, when a shade colour replaced
    the lit colour (and its texture): it keeps ``replace``, so it draws what it drew (the
    default is now ``multiply``). Material looks inherit it."""
    shading = data.get("shading")
    if isinstance(shading, dict) and "shade_mode" not in shading:
        data = {**data, "shading": {**shading, "shade_mode": "replace"}}
    return data


def look_of(settings: Settings) -> Look:
    """The look of ``settings``: what ``save_look`` writes."""
    return role_data(settings, "look")


#: The built-in looks, by name, in the order the window lists them.
LOOK_PRESETS: dict[str, Look] = _presets()


def apply_look(settings: Settings, look: Look, name: str = "look") -> Settings:
    """A copy of ``settings`` with ``look`` applied; ``LookError`` naming ``name`` if any value
    is unusable (then nothing is applied)."""
    if not isinstance(look, dict):
        raise LookError(name, "is not a look (a JSON object)")
    ramp = look.get("ramp")
    if isinstance(ramp, dict) and "texels" in ramp and "stops" not in ramp:
        look = {**look, "ramp": {**ramp, "stops": []}}  # texels alone: an explicit texel list
    try:
        return apply_role_data(settings, look, "look")
    except OptionError as error:
        raise LookError(name, str(error)) from None


def ramp_given(ramp: RampSettings, name: str, value: Any) -> RampSettings:
    """``ramp`` with option ``name`` given ``value`` as a flag or a per-material key gives it:
    ``ramp.source`` loads the preset or file it names (any ramp type, at the ramp's texel
    count), ``ramp.stops`` makes the ramp the stops' (source "stops"), and the texels are
    baked again from the stops. ``RampError`` names a file that cannot be read."""
    from celviewer.core.shading.ggr import load_ramp_spec

    given = copy.deepcopy(ramp)
    key = name.split(".")[1]
    if key == "source":
        apply_loaded(given, load_ramp_spec(value, len(given.texels)), value)
        return given
    setattr(given, key, value)
    if key == "texels":
        given.stops = []  # an explicit texel list
    if key == "stops":
        given.source = "stops"
    if key in ("stops", "interpolation"):
        sync_texels(given)
    return given


def set_material_ramp(settings: Settings, material: str, ramp: RampSettings) -> None:
    """Give ``material`` its own ramp: every ramp option, so its texels and stops never
    come from two ramps. ``OptionError`` if the ramp is unusable."""
    look = copy.deepcopy(settings.materials.get(material) or MaterialLook())
    for item in dataclasses.fields(ramp):
        look.set(f"ramp.{item.name}", getattr(ramp, item.name))
    settings.materials[material] = look


def set_material_option(settings: Settings, material: str, name: str, value: Any) -> None:
    """Set option ``name`` for ``material`` (a ramp option gives it its whole ramp, see
    ``ramp_given``); ``OptionError`` or ``RampError`` leave the look unchanged."""
    if name.startswith("ramp."):
        ramp = material_settings(settings, material).ramp
        set_material_ramp(settings, material, ramp_given(ramp, name, value))
        return
    spec(name)  # an unknown name is a KeyError, as everywhere
    look = settings.materials.get(material) or MaterialLook()
    look.set(name, value)
    settings.materials[material] = look


def inherit_material_option(settings: Settings, material: str, name: str) -> None:
    """``material`` takes the scene's ``name`` again (a ramp option: the scene's whole ramp);
    a look left empty is removed."""
    look = settings.materials.get(material)
    if look is None:
        return
    names = [f"ramp.{item.name}" for item in dataclasses.fields(RampSettings)] \
        if name.startswith("ramp.") else [name]
    for each in names:
        look.unset(each)
    if not look:
        del settings.materials[material]


def quantise_older_ramps(data: dict[str, Any]) -> dict[str, Any]:
    """Look or session data written before ramps were drawn from their stops at full
    precision, with every ramp in it (the scene's and each material's) quantised, as it was
    drawn: an edge then snapped to the texel grid, and the file draws what it drew."""
    def quantised(section: Any) -> Any:
        if isinstance(section, dict) and isinstance(section.get("ramp"), dict):
            return {**section, "ramp": {"quantize": True, **section["ramp"]}}
        return section

    data = quantised(data)
    materials = data.get("materials")
    if isinstance(materials, dict):
        data["materials"] = {name: quantised(look) for name, look in materials.items()}
    return data


def look_to_json(look: Look) -> str:
    return json.dumps({"format": LOOK_FORMAT, "version": LOOK_VERSION, **look}, indent=2)


def save_look(settings: Settings, path: str | os.PathLike[str]) -> None:
    """Write the look of ``settings`` to ``path`` (atomically)."""
    atomic_write_text(Path(path), look_to_json(look_of(settings)) + "\n")


def load_look(path: str | os.PathLike[str]) -> Look:
    """A look file's look, its format and version checked; ``LookError`` naming the file.
    Its values are checked when it is applied (``apply_look``) or by ``check_look``."""
    document, version = read_versioned_json(path, LookError, format_key=LOOK_FORMAT,
                                            kind="look", current=LOOK_VERSION,
                                            max_bytes=MAX_LOOK_BYTES)
    look = before_shade_modes({key: value for key, value in document.items()
                               if key not in ("format", "version")})
    if version < 3:
        look = quantise_older_ramps(look)
    apply_look(Settings(), look, file_name(path))  # refuse a broken file when it is read
    return look


def look_from_spec(spec: str) -> tuple[str, Look]:
    """``--look NAME|FILE.json``: a preset by name, else a look file; returns (name, look)."""
    key = spec.strip().lower()
    if key in LOOK_PRESETS:
        return key, LOOK_PRESETS[key]
    if not spec.lower().endswith(".json") and not Path(spec).exists():
        names = ", ".join(LOOK_PRESETS)
        raise LookError(f"--look: {spec!r} is neither a look preset ({names}) nor a look file.")
    return file_name(spec), load_look(spec)
