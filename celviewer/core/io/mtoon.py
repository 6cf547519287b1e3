"""MToon materials: VRMC_materials_mtoon-1.0 (a VRM 1.0 avatar's, or any glTF's) and VRM 0.x's
``VRM/MToon`` material properties, read as the look a material opens in.

A VRM 0.x material is first migrated to 1.0's values as UniVRM's MToon10 migration does
(``MigrationMToonMaterial.cs``, ``MToon10Migrator.cs``): its colours are sRGB-encoded
(``_Color``, ``_ShadeColor``, ``_RimColor``, ``_OutlineColor``; ``_EmissionColor`` is linear),
shading toony and shift become 1.0's by their range, ``_IndirectLightIntensity`` becomes
``1 - giEqualizationFactor``, the rim's lighting mix is 1, outline widths go from
centimetres to metres (world) and from a percentage of half the height to a share of the
height (screen), the scroll along v turns round, the rotation goes from turns to radians a
second, and a main texture without a shade texture is the shade texture too.

Then ``file_look`` turns 1.0's values into celviewer's options (``MTOON_OPTIONS`` names each
one's property): colours linear in the file are sRGB-encoded in the look, shading shift and
toony become a ramp (``core/shading/mtoon_ramp.py``), the outline an MToon outline. The
pre-1.0 name ``giIntensityFactor`` is read as ``giEqualizationFactor``.

MToon 1.0 dropped 0.x's ``_ReceiveShadowRate`` (UniVRM's migration and three-vrm's
v0compat plugin leave it out, and MToon 1.0 shadows whole), but a 0.x avatar's author set
it, so the migrated extension keeps it under its 0.x name (``RECEIVE_SHADOW_V0``: no 1.0
property starts with ``_``) and the look reads it as ``shadows.receive``, the share of a
cast shadow the material takes (0.x's ``lerp(1, attenuation, rate)``, on the light's value
after the ramp domain as celviewer shadows every material). Its ``_ReceiveShadowTexture``
(a per-texel rate) and ``_ShadingGradeTexture`` are not read: ``unread_v0_textures`` names
them, for the file's one warning line.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from celviewer.core.shading.colour import linear_to_srgb, srgb_to_linear
from celviewer.core.shading.mtoon_ramp import mtoon_stops
from celviewer.core.shading.stops import bake
from celviewer.options import MAX_TEXELS, spec

MTOON = "VRMC_materials_mtoon"

#: 1.0's defaults (the specification's tables).
DEFAULTS: dict[str, Any] = {
    "transparentWithZWrite": False, "renderQueueOffsetNumber": 0,
    "shadeColorFactor": [0.0, 0.0, 0.0], "shadingShiftFactor": 0.0, "shadingToonyFactor": 0.9,
    "giEqualizationFactor": 0.9, "matcapFactor": [1.0, 1.0, 1.0],
    "parametricRimColorFactor": [0.0, 0.0, 0.0], "parametricRimFresnelPowerFactor": 5.0,
    "parametricRimLiftFactor": 0.0, "rimLightingMixFactor": 1.0, "outlineWidthMode": "none",
    "outlineWidthFactor": 0.0, "outlineColorFactor": [0.0, 0.0, 0.0],
    "outlineLightingMixFactor": 1.0, "uvAnimationScrollXSpeedFactor": 0.0,
    "uvAnimationScrollYSpeedFactor": 0.0, "uvAnimationRotationSpeedFactor": 0.0,
}

#: Each MToon texture property and the slot of ``Material.maps`` it fills.
TEXTURES: dict[str, str] = {
    "shadeMultiplyTexture": "shade", "shadingShiftTexture": "shift", "matcapTexture": "matcap",
    "rimMultiplyTexture": "rim", "outlineWidthMultiplyTexture": "outline_width",
    "uvAnimationMaskTexture": "uv_mask",
}

#: celviewer's option -> the 1.0 property it is (a colour: sRGB in the look, linear in the
#: file). The ramp stands for shadingShiftFactor and shadingToonyFactor together.
MTOON_OPTIONS: dict[str, str] = {
    "shading.shade_color": "shadeColorFactor",
    "rim.color": "parametricRimColorFactor",
    "rim.fresnel_power": "parametricRimFresnelPowerFactor",
    "rim.lift": "parametricRimLiftFactor",
    "rim.light_mix": "rimLightingMixFactor",
    "rim.matcap_color": "matcapFactor",
    "outline.color": "outlineColorFactor",
    "outline.width_factor": "outlineWidthFactor",
    "outline.lighting_mix": "outlineLightingMixFactor",
    "uv_animation.scroll_x": "uvAnimationScrollXSpeedFactor",
    "uv_animation.scroll_y": "uvAnimationScrollYSpeedFactor",
    "uv_animation.rotation": "uvAnimationRotationSpeedFactor",
}
COLOUR_PROPERTIES = ("shadeColorFactor", "parametricRimColorFactor", "matcapFactor",
                     "outlineColorFactor")
#: VRM 0.x's receive-shadow rate, kept in the migrated extension (no 1.0 property).
RECEIVE_SHADOW_V0 = "_ReceiveShadowRate"
WIDTH_MODES = {"none": "pixels", "worldCoordinates": "world", "screenCoordinates": "screen"}


def as_dict(value: Any) -> dict[str, Any]:
    """``value`` where it is a JSON object, else an empty one."""
    return value if isinstance(value, dict) else {}


def as_list(value: Any) -> list[Any]:
    """``value`` where it is a JSON array, else an empty one."""
    return value if isinstance(value, list) else []


def _number(value: Any, default: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        return default
    return float(value)


def _colour(value: Any, default: list[float]) -> list[float]:
    if not isinstance(value, list) or len(value) < 3:
        return list(default)
    return [_number(v, d) for v, d in zip(value[:3], default, strict=False)]


def _texture_index(info: Any) -> int | None:
    index = info.get("index") if isinstance(info, dict) else None
    return index if isinstance(index, int) and not isinstance(index, bool) and index >= 0 \
        else None


def mtoon_values(extension: dict[str, Any]) -> dict[str, Any]:
    """A 1.0 extension's values with the defaults filled in and types checked (a value of
    the wrong type takes the default); ``giIntensityFactor`` read as giEqualizationFactor."""
    values = dict(DEFAULTS)
    for key, default in DEFAULTS.items():
        given = extension.get(key)
        if key == "giEqualizationFactor" and given is None:
            given = extension.get("giIntensityFactor")
        if isinstance(default, list):
            values[key] = _colour(given, default)
        elif isinstance(default, bool):
            values[key] = given if isinstance(given, bool) else default
        elif key == "outlineWidthMode":
            values[key] = given if given in WIDTH_MODES else default
        elif key == "renderQueueOffsetNumber":
            values[key] = int(_number(given, default))
        else:
            values[key] = _number(given, default)
    return values


def mtoon_textures(extension: dict[str, Any]) -> dict[str, int]:
    """Map slot -> glTF texture index of a 1.0 extension's textures."""
    found = {}
    for key, slot in TEXTURES.items():
        index = _texture_index(extension.get(key))
        if index is not None:
            found[slot] = index
    return found


def shift_texture_scale(extension: dict[str, Any]) -> float:
    return _number(as_dict(extension.get("shadingShiftTexture")).get("scale"), 1.0)


# --- VRM 0.x ---------------------------------------------------------------------------------


def _v0_colour(vectors: dict[str, Any], key: str, default: list[float],
               srgb: bool) -> list[float]:
    colour = _colour(vectors.get(key), default)
    return [float(c) for c in srgb_to_linear(colour)] if srgb else colour


def migrate_v0(properties: dict[str, Any], material: dict[str, Any]) -> dict[str, Any]:
    """A VRM 0.x ``VRM/MToon`` material (its ``materialProperties`` entry and its glTF
    material) as a 1.0 material: the glTF material with 1.0's extension, as UniVRM migrates
    it (the values in linear light)."""
    floats = as_dict(properties.get("floatProperties"))
    vectors = as_dict(properties.get("vectorProperties"))
    textures = as_dict(properties.get("textureProperties"))

    def number(key: str, default: float) -> float:
        return _number(floats.get(key), default)

    def texture(key: str) -> dict[str, int] | None:
        index = textures.get(key)
        return {"index": index} if isinstance(index, int) and index >= 0 else None

    blend = int(number("_BlendMode", 0))
    migrated = {key: value for key, value in material.items()
                if key not in ("pbrMetallicRoughness", "extensions")}
    migrated["alphaMode"] = {1: "MASK", 2: "BLEND", 3: "BLEND"}.get(blend, "OPAQUE")
    migrated["alphaCutoff"] = number("_Cutoff", 0.5) if blend == 1 else 0.5
    migrated["doubleSided"] = int(number("_CullMode", 2)) != 2
    given = as_list(vectors.get("_Color"))
    alpha = _number(given[3], 1.0) if len(given) > 3 else 1.0
    pbr: dict[str, Any] = {"baseColorFactor": [*_v0_colour(vectors, "_Color", [1, 1, 1], True),
                                               alpha]}
    main, shade = texture("_MainTex"), texture("_ShadeTexture")
    if main is not None:
        pbr["baseColorTexture"] = main
    migrated["pbrMetallicRoughness"] = pbr
    bump = texture("_BumpMap")
    if bump is not None:
        migrated["normalTexture"] = {**bump, "scale": number("_BumpScale", 1.0)}
    migrated["emissiveFactor"] = _v0_colour(vectors, "_EmissionColor", [0, 0, 0], False)
    if texture("_EmissionMap") is not None:
        migrated["emissiveTexture"] = texture("_EmissionMap")
    toony0, shift0 = number("_ShadeToony", 0.9), number("_ShadeShift", 0.0)
    low, high = shift0, 1.0 + (shift0 - 1.0) * toony0  # MToon10Migrator's shading range
    width_mode = {1: "worldCoordinates", 2: "screenCoordinates"}.get(
        int(number("_OutlineWidthMode", 0)), "none")
    width = number("_OutlineWidth", 0.0)
    extension: dict[str, Any] = {
        "specVersion": "1.0",
        "transparentWithZWrite": blend == 3,
        "renderQueueOffsetNumber": 0,
        "shadeColorFactor": _v0_colour(vectors, "_ShadeColor", [0.97, 0.81, 0.86], True),
        "shadingShiftFactor": float(np.clip(-(high + low) * 0.5, -1.0, 1.0)),
        "shadingToonyFactor": float(np.clip((2.0 - (high - low)) * 0.5, 0.0, 1.0)),
        "giEqualizationFactor": float(np.clip(1.0 - number("_IndirectLightIntensity", 0.1),
                                              0.0, 1.0)),
        "matcapFactor": [1.0, 1.0, 1.0] if texture("_SphereAdd") else [0.0, 0.0, 0.0],
        "parametricRimColorFactor": _v0_colour(vectors, "_RimColor", [0, 0, 0], True),
        "parametricRimFresnelPowerFactor": number("_RimFresnelPower", 1.0),
        "parametricRimLiftFactor": number("_RimLift", 0.0),
        "rimLightingMixFactor": 1.0,
        "outlineWidthMode": width_mode,
        "outlineWidthFactor": width * 0.01 * (0.5 if width_mode == "screenCoordinates" else 1.0),
        "outlineColorFactor": _v0_colour(vectors, "_OutlineColor", [0, 0, 0], True),
        "outlineLightingMixFactor": number("_OutlineLightingMix", 1.0)
        if int(number("_OutlineColorMode", 0)) == 1 else 0.0,
        "uvAnimationScrollXSpeedFactor": number("_UvAnimScrollX", 0.0),
        "uvAnimationScrollYSpeedFactor": -number("_UvAnimScrollY", 0.0),
        "uvAnimationRotationSpeedFactor": number("_UvAnimRotation", 0.0) * 2.0 * math.pi,
    }
    for key, name in (("_ShadeTexture", "shadeMultiplyTexture"), ("_SphereAdd", "matcapTexture"),
                      ("_RimTexture", "rimMultiplyTexture"),
                      ("_OutlineWidthTexture", "outlineWidthMultiplyTexture"),
                      ("_UvAnimMaskTexture", "uvAnimationMaskTexture")):
        if texture(key) is not None:
            extension[name] = texture(key)
    if main is not None and shade is None:  # UniVRM: the main texture shades too
        extension["shadeMultiplyTexture"] = dict(main)
    receive = number(RECEIVE_SHADOW_V0, math.nan)  # only where the file gives one
    if math.isfinite(receive):
        extension[RECEIVE_SHADOW_V0] = receive
    migrated["extensions"] = {MTOON: extension}
    return migrated


#: VRM 0.x MToon textures the migration does not carry into the look.
UNREAD_V0_TEXTURES = ("_ReceiveShadowTexture", "_ShadingGradeTexture")


def unread_v0_textures(properties: dict[str, Any]) -> list[str]:
    """The textures a VRM 0.x ``VRM/MToon`` material gives that celviewer does not draw."""
    textures = as_dict(properties.get("textureProperties"))
    return [key for key in UNREAD_V0_TEXTURES
            if isinstance(textures.get(key), int) and textures[key] >= 0]


# --- the look a material opens in -------------------------------------------------------------


def _srgb(colour: list[float], alpha: float = 1.0) -> tuple[float, float, float, float]:
    red, green, blue = (float(np.clip(c, 0.0, 1.0)) for c in linear_to_srgb(colour))
    return (red, green, blue, alpha)


def _within(name: str, value: float, clipped: list[str]) -> float:
    low, high = spec(name).valid_range
    if not low <= value <= high:
        clipped.append(f"{name.split('.')[1]} {value:g}")
        return float(np.clip(value, low, high))
    return value


def mtoon_ramp(shift: float, toony: float) -> dict[str, Any]:
    """The ramp options that are MToon's shading of ``shift`` and ``toony``."""
    stops = mtoon_stops(shift, toony)
    return {"ramp.stops": stops, "ramp.interpolation": "linear",
            "ramp.texels": bake(stops, "linear", MAX_TEXELS).to_settings(),
            "ramp.source": f"MToon shift {shift:g}, toony {toony:g}"}


def file_look(material: dict[str, Any], textured: bool,
              clipped: list[str] | None = None) -> dict[str, Any]:
    """The options (by dotted name) a 1.0 MToon material opens in; ``textured``: its base
    colour texture arrived. Values beyond what an option accepts are clipped to it, and
    named in ``clipped``."""
    clipped = clipped if clipped is not None else []
    extension = as_dict(as_dict(material.get("extensions")).get(MTOON))
    values = mtoon_values(extension)
    pbr = as_dict(material.get("pbrMetallicRoughness"))
    factor = pbr.get("baseColorFactor") if isinstance(pbr.get("baseColorFactor"), list) else None
    base = _colour(factor, [1.0, 1.0, 1.0])
    alpha = _number(factor[3], 1.0) if factor is not None and len(factor) > 3 else 1.0
    mode = WIDTH_MODES[values["outlineWidthMode"]]
    width = _within("outline.width_factor", values["outlineWidthFactor"], clipped)
    look: dict[str, Any] = {
        "shading.mode": "textured" if textured else "cel",
        "shading.base_color": _srgb(base, alpha),
        "shading.shade_color": _srgb(values["shadeColorFactor"]),
        "shading.shade_mode": "replace",
        "shading.shade_mix": "linear",
        "shading.ramp_domain": "half-lambert",
        "shading.shift_scale": _within("shading.shift_scale", shift_texture_scale(extension),
                                       clipped),
        **mtoon_ramp(values["shadingShiftFactor"], values["shadingToonyFactor"]),
        "highlight.size": 0.0,
        "rim.style": "fresnel",
        "rim.color": _srgb(values["parametricRimColorFactor"]),
        "rim.fresnel_power": _within("rim.fresnel_power",
                                     values["parametricRimFresnelPowerFactor"], clipped),
        "rim.lift": _within("rim.lift", values["parametricRimLiftFactor"], clipped),
        "rim.light_mix": _within("rim.light_mix", values["rimLightingMixFactor"], clipped),
        "rim.matcap_color": _srgb(values["matcapFactor"]),
        "outline.enabled": mode != "pixels" and width > 0.0,
        "outline.width_mode": "screen" if mode == "pixels" else mode,
        "outline.width_factor": width,
        "outline.color": _srgb(values["outlineColorFactor"]),
        "outline.lighting_mix": _within("outline.lighting_mix",
                                        values["outlineLightingMixFactor"], clipped),
        "uv_animation.scroll_x": _within("uv_animation.scroll_x",
                                         values["uvAnimationScrollXSpeedFactor"], clipped),
        "uv_animation.scroll_y": _within("uv_animation.scroll_y",
                                         values["uvAnimationScrollYSpeedFactor"], clipped),
        "uv_animation.rotation": _within("uv_animation.rotation",
                                         values["uvAnimationRotationSpeedFactor"], clipped),
        # MToon draws no line types
        "lines.boundary": False,
    }
    if RECEIVE_SHADOW_V0 in extension:  # a VRM 0.x material's (see the module's docstring)
        look["shadows.receive"] = _within("shadows.receive",
                                          _number(extension[RECEIVE_SHADOW_V0], 1.0), clipped)
    return look
