"""A look written onto a GLB or VRM: the same file with only its materials' edited values
changed.

The binary chunk (and any chunk after it) is copied byte for byte; only an image a look
names (a shade texture, a shading shift texture, a matcap) is appended to it, with the
buffer view, image and texture that name it. The JSON is the file's, parsed and written
again, with the values of ``mtoon_write.changed_properties`` set: in a material's
VRMC_materials_mtoon (a VRM 1.0 avatar or any glTF; added whole to a material that had none,
where its look was edited), or in a VRM 0.x avatar's ``VRM/MToon`` material properties (the
same VRM version is written back).
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from celviewer.core.errors import CelviewerError
from celviewer.core.files import atomic_write_bytes
from celviewer.core.io.mtoon import MTOON, RECEIVE_SHADOW_V0, as_dict, as_list
from celviewer.core.meshdata import Material, SourceMesh
from celviewer.core.render.fill_pass import own_color
from celviewer.core.userfiles import read_user_file
from celviewer.export.mtoon_write import (
    MATERIAL_PROPERTIES,
    NOT_IN_MTOON,
    changed_properties,
    fit_warning,
    mtoon_properties,
    to_v0,
)
from celviewer.options import Settings, material_settings

_JSON, _BIN = 0x4E4F534A, 0x004E4942


class ExportError(CelviewerError):
    """A look that cannot be written onto this file."""


@dataclass
class GlbParts:
    document: dict[str, Any]
    #: Everything after the JSON chunk, as it is (the binary chunk first, where there is one).
    rest: bytes


def read_glb(path: Path) -> GlbParts:
    data = read_user_file(path, ExportError, "GLB file")
    if data[:4] != b"glTF" or len(data) < 20:
        raise ExportError(path.name, "is not a GLB file (a .glb or .vrm)")
    length = int.from_bytes(data[12:16], "little")
    try:
        document = json.loads(data[20:20 + length].decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise ExportError(path.name, "is a corrupt GLB file; its JSON chunk is not JSON") \
            from None
    return GlbParts(document, data[20 + length:])


def glb_bytes(parts: GlbParts) -> bytes:
    text = json.dumps(parts.document, ensure_ascii=False, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), _JSON) + text + parts.rest
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def _append_image(parts: GlbParts, path: str) -> int:
    """Append the image file at ``path`` to the binary chunk; the index of a new texture
    showing it."""
    data = read_user_file(Path(path), ExportError, "texture image")
    document, rest = parts.document, parts.rest
    if len(rest) >= 8 and struct.unpack("<I", rest[4:8])[0] == _BIN:
        length = struct.unpack("<I", rest[:4])[0]
        binary, after = bytearray(rest[8:8 + length]), rest[8 + length:]
    else:
        binary, after = bytearray(), rest
        document.setdefault("buffers", []).insert(0, {"byteLength": 0})
        for view in document.get("bufferViews", []):
            view["buffer"] = view.get("buffer", 0) + 1
    binary += b"\0" * (-len(binary) % 4)
    offset = len(binary)
    binary += data
    binary += b"\0" * (-len(binary) % 4)
    document["buffers"][0]["byteLength"] = len(binary)
    views = document.setdefault("bufferViews", [])
    views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data)})
    mime = "image/png" if data[:4] == b"\x89PNG" else "image/jpeg"
    images = document.setdefault("images", [])
    images.append({"bufferView": len(views) - 1, "mimeType": mime, "name": Path(path).name})
    textures = document.setdefault("textures", [])
    textures.append({"source": len(images) - 1})
    parts.rest = struct.pack("<II", len(binary), _BIN) + bytes(binary) + after
    return len(textures) - 1


#: Look options naming an image, and the MToon texture property it becomes.
_IMAGES = {("shading", "shade_texture"): "shadeMultiplyTexture",
           ("shading", "shift_texture"): "shadingShiftTexture",
           ("rim", "matcap"): "matcapTexture"}


def drawn_base(look: Settings, scene: Settings, material: Material) -> Settings:
    """``look`` (a material's resolved settings, a copy) with the base colour celviewer draws
    the material in: its look's own, else the file's colour (the scene's base colour colours
    only meshes without colours of their own). MToon's baseColorFactor is that colour, so
    the written file opens as the look was drawn."""
    own = own_color(look, scene)
    colour = material.color if own is None else (*own[:3], material.color[3])
    look.shading.base_color = (float(colour[0]), float(colour[1]), float(colour[2]),
                               float(colour[3]))
    return look


def write_look(source: Path, output: Path, settings: Settings, opened: Settings,
               mesh: SourceMesh, target: str, force: bool = False) -> list[str]:
    """Write ``source`` with its materials' looks in ``settings`` to ``output``; ``opened``
    is the look it opens in (what was not edited). ``target`` "vrm" keeps a VRM 0.x avatar's
    0.x properties; "gltf" writes VRMC_materials_mtoon. The warnings, one sentence each."""
    parts = read_glb(source)
    document = parts.document
    warnings: list[str] = []
    materials = as_list(document.get("materials"))
    kind = mesh.kind
    v0_properties: list[Any] = []
    if kind == "vrm0" and target == "vrm":
        vrm = as_dict(as_dict(document.get("extensions")).get("VRM"))
        v0_properties = as_list(vrm.get("materialProperties"))
    height = int(settings.export.size[1])
    for material in mesh.materials:
        index = material.index
        if index is None or index >= len(materials):
            continue
        look = drawn_base(material_settings(settings, material.name), settings, material)
        file_look = drawn_base(material_settings(opened, material.name), opened, material)
        written = mtoon_properties(look, height)
        opened_values = mtoon_properties(file_look, height)
        changes = changed_properties(written, opened_values)
        receive = written[RECEIVE_SHADOW_V0] != opened_values[RECEIVE_SHADOW_V0]
        images = {prop: getattr(getattr(look, section), key)
                  for (section, key), prop in _IMAGES.items()
                  if getattr(getattr(look, section), key)
                  != getattr(getattr(file_look, section), key)
                  and getattr(getattr(look, section), key)}
        left_out = [what for name, what in NOT_IN_MTOON.items()
                    if _value(look, name) != _value(file_look, name)]
        if left_out:
            warnings.append(f"material {material.name}: MToon has no {', '.join(left_out)}, "
                            f"so the file is written without it.")
        if not changes and not images and not receive:
            continue
        if "shadingShiftFactor" in changes or "shadingToonyFactor" in changes:
            changes["shadingShiftFactor"] = written["shadingShiftFactor"]
            changes["shadingToonyFactor"] = written["shadingToonyFactor"]
            warning = fit_warning(material.name, written["_fit"])
            if warning:
                warnings.append(warning)
        if "outlineWidthMode" in changes or "outlineWidthFactor" in changes:
            changes["outlineWidthMode"] = written["outlineWidthMode"]
            changes["outlineWidthFactor"] = written.get("outlineWidthFactor", 0.0)
        entry = materials[index]
        if v0_properties and index < len(v0_properties) and \
                v0_properties[index].get("shader") == "VRM/MToon":
            _write_v0(v0_properties[index], changes)
            # the glTF material is the file's look for programs without MToon (Blender's
            # importer): its base and emissive colours follow the edit, in linear light
            _write_v1_material(entry, changes)
            if receive:
                v0_properties[index].setdefault("floatProperties", {})[RECEIVE_SHADOW_V0] = \
                    written[RECEIVE_SHADOW_V0]
            if images:
                warnings.append(f"material {material.name}: a VRM 0.x file takes no new "
                                f"texture here, so its {', '.join(images)} is left as it is.")
            continue
        if v0_properties:
            warnings.append(f"material {material.name} is not an MToon material of this VRM "
                            f"0.x file, so its look is not written.")
            continue
        if receive:
            warnings.append(f"material {material.name}: MToon 1.0 has no shadow receive rate "
                            f"(VRM 0.x's _ReceiveShadowRate), so the file is written without "
                            f"it.")
        if not changes and not images:
            continue
        _write_v1(entry, written, changes, material.file_look is not None or
                  MTOON in (entry.get("extensions") or {}))
        extension = entry["extensions"][MTOON]
        base_texture = as_dict(entry.get("pbrMetallicRoughness")).get("baseColorTexture")
        if written["_shade_texture"] and "shadeMultiplyTexture" not in extension and \
                isinstance(base_texture, dict) and "shadeMultiplyTexture" not in images:
            # the dark band is the texture times the shade colour, as celviewer draws it
            extension["shadeMultiplyTexture"] = dict(base_texture)
        for prop, path in images.items():
            info: dict[str, Any] = {"index": _append_image(parts, path)}
            if prop == "shadingShiftTexture":
                info["scale"] = float(look.shading.shift_scale)
            extension[prop] = info
        used = document.setdefault("extensionsUsed", [])
        if MTOON not in used:
            used.append(MTOON)
    try:
        atomic_write_bytes(output, glb_bytes(parts), overwrite=force)
    except FileExistsError:
        raise ExportError(output.name, "already exists; give --force to overwrite it") \
            from None
    return warnings


def _value(look: Settings, name: str) -> Any:
    section, key = name.split(".")
    return getattr(getattr(look, section), key)


def _write_v1(entry: dict[str, Any], written: dict[str, Any], changes: dict[str, Any],
              has_mtoon: bool) -> None:
    """Set the changed values in a glTF material and its MToon extension (all of them in a
    new extension)."""
    extensions = entry.setdefault("extensions", {})
    if not has_mtoon or not isinstance(extensions.get(MTOON), dict):
        extensions[MTOON] = {"specVersion": "1.0"}
        changes = {key: value for key, value in written.items() if not key.startswith("_")}
    extension = extensions[MTOON]
    _write_v1_material(entry, changes)
    for key, value in changes.items():
        if key not in MATERIAL_PROPERTIES:
            extension[key] = value


def _write_v1_material(entry: dict[str, Any], changes: dict[str, Any]) -> None:
    """Set the changed values that glTF's material itself holds (base and emissive colour)."""
    for key, value in changes.items():
        if key == "baseColorFactor":
            entry.setdefault("pbrMetallicRoughness", {})["baseColorFactor"] = value
        elif key == "emissiveFactor":
            entry["emissiveFactor"] = value
            strength = as_dict(entry.get("extensions")).get("KHR_materials_emissive_strength")
            if isinstance(strength, dict):
                strength["emissiveStrength"] = 1.0


def _write_v0(properties: dict[str, Any], changes: dict[str, Any]) -> None:
    floats, vectors = to_v0(changes)
    properties.setdefault("floatProperties", {}).update(floats)
    properties.setdefault("vectorProperties", {}).update(vectors)
