"""Looks: the shading, the ramp, the lights' colours and the outline, without the mesh and
the camera, as built-in presets and as versioned JSON files.

A look file::

    {"format": "celviewer-look", "version": 1,
     "shading": {"base_color": [...], "shade_color": [...] or null, "combine": "max", ...},
     "ramp": {"texels": [[r, g, b], ...], "source": "article", "stops": [...],
              "interpolation": "constant"},
     "lights": [{"color": [r, g, b], "intensity": 1.0}, ...],
     "outline": {...}, "highlight": {...}, "rim": {...}}

Every key is optional: what a look leaves out, it leaves as it is. ``lights`` colours the
scene's lights in order (a light past the end of the list keeps its own); the lights'
kinds and positions belong to the scene. Each value is checked by its declaration in
``celviewer.options``, with the sentence a session or the command line would give.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import CelviewerError
from celviewer.core.files import atomic_write_text
from celviewer.core.shading.ramp import PRESETS as RAMP_PRESETS
from celviewer.core.shading.ramp import Ramp
from celviewer.core.shading.stops import stops_of_ramp
from celviewer.core.userfiles import file_name, read_versioned_json
from celviewer.options import (
    HighlightSettings,
    OptionError,
    OutlineSettings,
    RimSettings,
    Settings,
    convert,
    dotted,
    settings_problem,
    to_dict,
)

LOOK_FORMAT = "celviewer-look"
LOOK_VERSION = 1
MAX_LOOK_BYTES = 16 * 1024 * 1024

#: The shading fields a look carries: the mode and the lighting path belong to the scene
#: (a textured mode needs a textured mesh; the path is a speed choice).
SHADING_KEYS = ("combine", "base_color", "band_softness", "shade_color")
#: The keys of each light a look carries.
LIGHT_KEYS = ("color", "intensity")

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
    """A complete look: what it does not name takes the defaults, so applying a preset
    replaces every part of the previous look. ``source`` names the ramp as the ramp editor
    shows it: a ramp preset's name where the texels are that preset's, else "look:NAME"."""
    base = to_dict(Settings())
    texels = [list(t) for t in Ramp(np.asarray(texels)).to_settings()]  # as the ramp holds them
    return {
        "shading": {**{key: base["shading"][key] for key in SHADING_KEYS}, **(shading or {})},
        "ramp": {"texels": texels, "source": source, "interpolation": "constant",
                 # the editor's stops: one constant stop per band, baking back to the texels
                 "stops": [[start, list(colour)] for start, colour
                           in stops_of_ramp(Ramp(np.asarray(texels)))]},
        "lights": [{"color": [1.0, 1.0, 1.0], "intensity": 1.0}],
        "outline": {**to_dict(OutlineSettings()), **(outline or {})},
        "highlight": {**to_dict(HighlightSettings()), **(highlight or {})},
        "rim": {**to_dict(RimSettings()), **(rim or {})},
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


#: The built-in looks, by name, in the order the window lists them.
LOOK_PRESETS: dict[str, Look] = _presets()


def look_of(settings: Settings) -> Look:
    """The look of ``settings``: what ``save_look`` writes."""
    data = to_dict(settings)
    return {
        "shading": {key: data["shading"][key] for key in SHADING_KEYS},
        "ramp": data["ramp"],
        "lights": [{key: light[key] for key in LIGHT_KEYS} for light in data["lights"]],
        "outline": data["outline"],
        "highlight": data["highlight"],
        "rim": data["rim"],
    }


def _sections() -> dict[str, tuple[str, ...] | None]:
    """Look key -> the keys it may hold (None: every field of that settings section)."""
    return {"shading": SHADING_KEYS, "ramp": None, "lights": LIGHT_KEYS, "outline": None,
            "highlight": None, "rim": None}


def apply_look(settings: Settings, look: Look, name: str = "look") -> Settings:
    """A copy of ``settings`` with ``look`` applied; ``LookError`` naming ``name`` if any value
    is unusable (then nothing is applied)."""
    if not isinstance(look, dict):
        raise LookError(name, "is not a look (a JSON object)")
    data = to_dict(settings)
    allowed = _sections()
    for section, value in look.items():
        if section not in allowed:
            raise LookError(name, f"has unknown key {section!r}")
        keys = allowed[section]
        if section == "lights":
            if not isinstance(value, list):
                raise LookError(name, "lights must be a list")
            for index, light in enumerate(value[:len(data["lights"])]):
                if not isinstance(light, dict):
                    raise LookError(name, f"lights[{index}] must be an object")
                _merge(data["lights"][index], light, LIGHT_KEYS, f"lights[{index}]", name)
            continue
        if not isinstance(value, dict):
            raise LookError(name, f"{section} must be an object")
        _merge(data[section], value, keys or tuple(data[section]), section, name)
    ramp = look.get("ramp")
    if isinstance(ramp, dict) and "texels" in ramp and "stops" not in ramp:
        data["ramp"]["stops"] = []  # texels without stops: an explicit texel list
    try:
        result = convert(data, Settings, "")
    except OptionError as error:
        raise LookError(name, str(error)) from None
    problem = settings_problem(result)
    if problem:
        raise LookError(name, f"{dotted(problem[0])} {problem[1]}")
    return result


def _merge(target: dict[str, Any], values: dict[str, Any], keys: tuple[str, ...], where: str,
           name: str) -> None:
    for key, value in values.items():
        if key not in keys:
            raise LookError(name, f"{where} has unknown key {key!r}")
        target[key] = value


def look_to_json(look: Look) -> str:
    return json.dumps({"format": LOOK_FORMAT, "version": LOOK_VERSION, **look}, indent=2)


def save_look(settings: Settings, path: str | os.PathLike[str]) -> None:
    """Write the look of ``settings`` to ``path`` (atomically)."""
    atomic_write_text(Path(path), look_to_json(look_of(settings)) + "\n")


def load_look(path: str | os.PathLike[str]) -> Look:
    """A look file's look, its format and version checked; ``LookError`` naming the file.
    Its values are checked when it is applied (``apply_look``) or by ``check_look``."""
    document, _version = read_versioned_json(path, LookError, format_key=LOOK_FORMAT,
                                             kind="look", current=LOOK_VERSION,
                                             max_bytes=MAX_LOOK_BYTES)
    look = {key: value for key, value in document.items() if key not in ("format", "version")}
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
