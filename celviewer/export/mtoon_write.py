"""A material's celviewer look as MToon: the values of VRMC_materials_mtoon-1.0 (and the glTF
material's base and emissive colour) that a look stands for, and those values as a VRM 0.x
``VRM/MToon`` material's properties.

``mtoon_properties`` maps a resolved look to 1.0's values: colours decoded to linear light,
the ramp fitted to shading shift and toony (``core/shading/mtoon_ramp.fit_shading``; one
warning when it has more tones than MToon holds), a band rim as the parametric rim closest
to it, a pixel-wide outline as a share of the picture's height. A file is written with only
the properties whose values its look changed (``changed_properties`` compares the look the
file opens in with the look being written, both mapped this way), so what was not edited
is not touched, to the bit. ``to_v0`` turns 1.0's values back into 0.x's, the inverse of
UniVRM's migration (``core/io/mtoon.py``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from celviewer.core.io.mtoon import RECEIVE_SHADOW_V0
from celviewer.core.shading.colour import srgb_to_linear
from celviewer.core.shading.mtoon_ramp import fit_shading
from celviewer.core.shading.stops import from_stops
from celviewer.options import Settings

#: Where each written property lives: the MToon extension, or the glTF material.
MATERIAL_PROPERTIES = ("baseColorFactor", "emissiveFactor")
#: The look options MToon has no property for, named when a look sets them.
NOT_IN_MTOON = {"highlight.size": "a highlight", "shading.second_shade_color":
                "a second shade colour", "shading.band_softness": "soft band edges",
                # MToon mixes its lit and shade colours in linear light, always
                "shading.shade_mix": "shade mix in display values (sRGB)"}


def _linear(colour: tuple[float, ...]) -> list[float]:
    return [round(float(c), 6) for c in srgb_to_linear(colour[:3])]


def mtoon_properties(look: Settings, picture_height: int = 600) -> dict[str, Any]:
    """1.0's values (extension properties, and ``baseColorFactor``/``emissiveFactor`` of the
    glTF material) that ``look`` (a material's resolved settings) stands for, and under
    ``"_fit"`` the ramp's fit."""
    shading, rim, outline, uv = look.shading, look.rim, look.outline, look.uv_animation
    # the ramp as it is drawn: from its stops at full precision, or its texels (quantised,
    # or edited away from the stops)
    fit = fit_shading(look.ramp.texels, shading.ramp_domain,
                      look.ramp.stops if from_stops(look.ramp) else (), look.ramp.interpolation)
    base = tuple(shading.base_color)
    shade = shading.shade_color
    # celviewer's dark band: the lit colour times the darkest tone d (no shade colour), times
    # mix(shade, 1, d) (multiply), or mix(shade, lit, d) (replace). MToon's is its shade
    # colour times its shade texture: the lit colour's factor times that, with the base
    # colour texture as the shade texture where the look is textured (``"_shade_texture"``,
    # ``gltf_write``); a replaced shade over a texture is exact only where d is 0.
    multiplies = shade is None or shading.shade_mode == "multiply"
    if shade is None:
        shade_rgb = tuple(b * d for b, d in zip(base[:3], fit.dark, strict=True))
    elif multiplies:
        shade_rgb = tuple(b * (s + d * (1.0 - s))
                          for b, s, d in zip(base[:3], shade[:3], fit.dark, strict=True))
    elif shading.mode == "textured":
        shade_rgb = tuple(shade[:3])
    else:
        shade_rgb = tuple(s + d * (b - s)
                          for b, s, d in zip(base[:3], shade[:3], fit.dark, strict=True))
    values: dict[str, Any] = {
        "baseColorFactor": [*_linear(base), round(float(base[3]), 6)],
        "shadeColorFactor": _linear(shade_rgb),
        "shadingShiftFactor": fit.shift,
        "shadingToonyFactor": fit.toony,
        "rimLightingMixFactor": round(float(rim.light_mix), 6),
        "matcapFactor": _linear(rim.matcap_color),
        "outlineColorFactor": _linear(outline.color),
        "outlineLightingMixFactor": round(float(outline.lighting_mix), 6),
        "uvAnimationScrollXSpeedFactor": float(uv.scroll_x),
        "uvAnimationScrollYSpeedFactor": float(uv.scroll_y),
        "uvAnimationRotationSpeedFactor": float(uv.rotation),
        "_fit": fit,
        "_shade_texture": multiplies and shading.mode == "textured",
    }
    if rim.style == "fresnel":
        strength = float(rim.color[3])
        values["parametricRimColorFactor"] = [c * strength for c in _linear(rim.color)]
        values["parametricRimFresnelPowerFactor"] = float(rim.fresnel_power)
        values["parametricRimLiftFactor"] = float(rim.lift)
    elif float(rim.width) > 0.0:  # a band where N.V < width: saturate(1 - N.V + width)^20
        values["parametricRimColorFactor"] = _linear(rim.color)
        values["parametricRimFresnelPowerFactor"] = 20.0
        values["parametricRimLiftFactor"] = float(rim.width)
    else:
        values["parametricRimColorFactor"] = [0.0, 0.0, 0.0]
    if not (outline.enabled and (float(outline.width) > 0 or outline.width_mode != "pixels")):
        values["outlineWidthMode"] = "none"
    elif outline.width_mode == "world":
        values["outlineWidthMode"] = "worldCoordinates"
        values["outlineWidthFactor"] = float(outline.width_factor)
    elif outline.width_mode == "screen":
        values["outlineWidthMode"] = "screenCoordinates"
        values["outlineWidthFactor"] = float(outline.width_factor)
    else:  # pixels at the picture's height
        values["outlineWidthMode"] = "screenCoordinates"
        values["outlineWidthFactor"] = round(float(outline.width) / picture_height, 6)
    if shading.emissive_color is not None:
        values["emissiveFactor"] = _linear(shading.emissive_color)
    # 0.x's rate alone (no 1.0 property; its "_" keeps it out of a 1.0 extension)
    values[RECEIVE_SHADOW_V0] = round(float(look.shadows.receive), 6)
    return values


def changed_properties(written: dict[str, Any], opened: dict[str, Any]) -> dict[str, Any]:
    """The values of ``written`` that differ from ``opened``'s (the file's own look)."""
    return {key: value for key, value in written.items()
            if not key.startswith("_") and opened.get(key) != value}


def fit_warning(name: str, fit: Any) -> str | None:
    """One sentence where a ramp has more tones than MToon holds."""
    if fit.error <= 0.1:
        return None
    return (f"material {name}: its ramp has {fit.bands} tones, more than MToon holds (a lit "
            f"and a shade colour and one gradient between them), so it is written as the "
            f"closest: shading shift {fit.shift:g}, toony {fit.toony:g}.")


def to_v0(values: dict[str, Any]) -> tuple[dict[str, float], dict[str, list[float]]]:
    """1.0's values as a VRM 0.x material's float and vector properties (colours sRGB but
    the emission, 0.x's units): the inverse of UniVRM's migration."""
    from celviewer.core.shading.colour import linear_to_srgb

    floats: dict[str, float] = {}
    vectors: dict[str, list[float]] = {}

    def srgb(colour: list[float]) -> list[float]:
        return [*(round(float(c), 6) for c in linear_to_srgb(colour[:3])), 1.0]

    for key, value in values.items():
        if key == "shadeColorFactor":
            vectors["_ShadeColor"] = srgb(value)
        elif key == "baseColorFactor":
            vectors["_Color"] = [*srgb(value)[:3], float(value[3])]
        elif key == "parametricRimColorFactor":
            vectors["_RimColor"] = srgb(value)
        elif key == "outlineColorFactor":
            vectors["_OutlineColor"] = srgb(value)
        elif key == "emissiveFactor":
            vectors["_EmissionColor"] = [*(float(c) for c in value[:3]), 1.0]
        elif key == "parametricRimFresnelPowerFactor":
            floats["_RimFresnelPower"] = float(value)
        elif key == "parametricRimLiftFactor":
            floats["_RimLift"] = float(value)
        elif key == "rimLightingMixFactor":
            floats["_RimLightingMix"] = float(value)
        elif key == "outlineLightingMixFactor":
            floats["_OutlineLightingMix"] = float(value)
            floats["_OutlineColorMode"] = 1.0 if value > 0 else 0.0
        elif key == "uvAnimationScrollXSpeedFactor":
            floats["_UvAnimScrollX"] = float(value)
        elif key == "uvAnimationScrollYSpeedFactor":
            floats["_UvAnimScrollY"] = -float(value)
        elif key == "uvAnimationRotationSpeedFactor":
            floats["_UvAnimRotation"] = float(value) / (2.0 * math.pi)
    if "shadingShiftFactor" in values or "shadingToonyFactor" in values:
        shift, toony = values.get("shadingShiftFactor", 0.0), values.get("shadingToonyFactor", 0.9)
        low = -shift - (1.0 - toony)
        high = -shift + (1.0 - toony)
        floats["_ShadeShift"] = round(float(low), 6)
        floats["_ShadeToony"] = round(float(np.clip((1.0 - high) / (1.0 - low), 0.0, 1.0)
                                            if low < 1.0 else 1.0), 6)
    if "outlineWidthMode" in values or "outlineWidthFactor" in values:
        mode = values.get("outlineWidthMode", "none")
        floats["_OutlineWidthMode"] = {"none": 0.0, "worldCoordinates": 1.0,
                                       "screenCoordinates": 2.0}[mode]
        factor = float(values.get("outlineWidthFactor", 0.0))
        floats["_OutlineWidth"] = round(factor / (0.005 if mode == "screenCoordinates"
                                                  else 0.01), 6)
    return floats, vectors
