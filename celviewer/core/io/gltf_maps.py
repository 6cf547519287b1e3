"""What trimesh does not read of a glTF material, read from the document: the normal and
emissive maps (``normalTexture``, ``emissiveTexture``, ``emissiveFactor`` and
``KHR_materials_emissive_strength``), MToon (``VRMC_materials_mtoon``, in any glTF, and a VRM
0.x avatar's ``VRM/MToon`` material properties: ``core/io/mtoon.py``), and a VRM's kind.

A VRM 0.x avatar faces -Z, a VRM 1.0 one +Z (the front view): a 0.x model is turned half
round the up axis, as three-vrm's ``VRMUtils.rotateVRM0`` does, so both face the front view.
Skinned meshes are drawn in their bind pose: the vertices as stored, moved by their nodes
(trimesh does not skin).
"""

from __future__ import annotations

import base64
import io
import struct
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.io.mtoon import (
    MTOON,
    TEXTURES,
    as_dict,
    file_look,
    migrate_v0,
    mtoon_values,
    unread_v0_textures,
)
from celviewer.core.io.scene import Loaded
from celviewer.core.io.textures import image_to_array, texture_size_problem

_GLB_BIN = 0x004E4942
EMISSIVE_STRENGTH = "KHR_materials_emissive_strength"


def _items(document: dict[str, Any], key: str) -> list[Any]:
    value = document.get(key)
    return value if isinstance(value, list) else []


def vrm_kind(document: dict[str, Any]) -> str:
    """"vrm1" for a VRM 1.0 avatar (``VRMC_vrm``), "vrm0" for a VRM 0.x one (``VRM``), else
    ""."""
    extensions = as_dict(document.get("extensions"))
    if isinstance(extensions.get("VRMC_vrm"), dict):
        return "vrm1"
    if isinstance(extensions.get("VRM"), dict):
        return "vrm0"
    return ""


def glb_binary_chunk(path: Path) -> bytes | None:
    """The binary chunk of a GLB (None for a .gltf or a GLB without one)."""
    with path.open("rb") as handle:
        head = handle.read(20)
        if head[:4] != b"glTF":
            return None
        handle.seek(20 + int.from_bytes(head[12:16], "little"))
        header = handle.read(8)
        if len(header) < 8:
            return None
        length, kind = struct.unpack("<II", header)
        return handle.read(length) if kind == _GLB_BIN else None


class DocumentImages:
    """The document's images decoded on first use, by texture index, as (H, W, 4) uint8
    rows top-first; None (and a warning) for one that cannot be."""

    def __init__(self, name: str, document: dict[str, Any], binary: bytes | None,
                 read_uri: Callable[[str], bytes], warnings: list[str]) -> None:
        self.name, self.document, self.binary, self.read_uri = name, document, binary, read_uri
        self.warnings = warnings
        self._decoded: dict[int, np.ndarray | None] = {}

    def _bytes(self, image: dict[str, Any]) -> bytes:
        if isinstance(image.get("bufferView"), int):
            view = _items(self.document, "bufferViews")[image["bufferView"]]
            buffer = _items(self.document, "buffers")[view.get("buffer", 0)]
            data = self.binary if "uri" not in buffer else self._uri(buffer["uri"])
            if data is None:
                raise ValueError("its buffer is missing")
            start = int(view.get("byteOffset", 0))
            return data[start:start + int(view["byteLength"])]
        return self._uri(image["uri"])

    def _uri(self, uri: str) -> bytes:
        if uri.startswith("data:"):
            return base64.b64decode(uri.split(",", 1)[1])
        return self.read_uri(uri)

    def by_texture(self, texture: int, what: str) -> np.ndarray | None:
        try:
            source = _items(self.document, "textures")[texture].get("source")
        except (IndexError, AttributeError):
            source = None
        if not isinstance(source, int):
            self.warnings.append(f"{self.name}: its {what} names texture {texture}, which has "
                                 f"no image, so it is drawn without it.")
            return None
        if source not in self._decoded:
            self._decoded[source] = self._decode(source, what)
        return self._decoded[source]

    def _decode(self, source: int, what: str) -> np.ndarray | None:
        from PIL import Image

        try:
            image = _items(self.document, "images")[source]
            with Image.open(io.BytesIO(self._bytes(image))) as opened:
                problem = texture_size_problem(*opened.size)
                if problem:
                    raise ValueError(problem)
                opened.load()
                return image_to_array(opened)
        except Exception as error:  # any image trouble: the map is left out, and said so
            reason = str(error) or type(error).__name__
            self.warnings.append(f"{self.name}: its {what} (image {source}) cannot be read "
                                 f"({reason}), so it is drawn without it.")
            return None


def _texture(info: Any) -> int | None:
    index = info.get("index") if isinstance(info, dict) else None
    return index if isinstance(index, int) and not isinstance(index, bool) else None


def _number(value: Any, default: float) -> float:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) \
        and np.isfinite(value) else default


def effective_materials(document: dict[str, Any], kind: str) -> list[dict[str, Any]]:
    """The document's materials as 1.0 materials: a VRM 0.x avatar's ``VRM/MToon`` ones
    migrated (``mtoon.migrate_v0``), every other as it is."""
    materials = [m if isinstance(m, dict) else {} for m in _items(document, "materials")]
    if kind != "vrm0":
        return materials
    vrm = as_dict(as_dict(document.get("extensions")).get("VRM"))
    properties = _items(vrm, "materialProperties")
    migrated = list(materials)
    for index, entry in enumerate(properties[:len(materials)]):
        if isinstance(entry, dict) and entry.get("shader") == "VRM/MToon":
            migrated[index] = migrate_v0(entry, materials[index])
    return migrated


def attach_materials(path: Path, loaded: Loaded, document: dict[str, Any],
                     read_uri: Callable[[str], bytes]) -> None:
    """Give each part's material its maps, emission and MToon look from the document, and
    the mesh its VRM kind (a 0.x avatar turned to face the front view)."""
    if not document:
        return
    kind = loaded.kind = vrm_kind(document)
    materials = effective_materials(document, kind)
    by_name: dict[str, int] = {}
    for index, definition in enumerate(materials):
        by_name.setdefault(str(definition.get("name") or f"material{index}"), index)
    images = DocumentImages(path.name, document, glb_binary_chunk(path), read_uri,
                            loaded.warnings)
    done: set[int] = set()
    clipped: list[str] = []
    for part in loaded.parts:
        material = part.material
        if material is None or material.name not in by_name:
            continue
        index = by_name[material.name]
        material.index = index
        if id(material) in done:
            continue
        done.add(id(material))
        _attach(material, materials[index], images, part.uvs is not None, clipped,
                part.image is not None)
        if kind == "vrm0" and MTOON in as_dict(materials[index].get("extensions")):
            _migrated_base(part, materials[index], images)
    if clipped:
        loaded.warnings.append(f"{path.name}: MToon values beyond what celviewer draws were "
                               f"brought within range ({', '.join(dict.fromkeys(clipped))}).")
    if kind == "vrm0":
        unread = _unread_v0(document)
        if unread:
            loaded.warnings.append(f"{path.name}: {unread} not drawn.")
        for part in loaded.parts:  # half a turn round +Y: 0.x avatars face -Z
            part.vertices = part.vertices * np.array([-1.0, 1.0, -1.0])
            if part.normals is not None:
                part.normals = part.normals * np.array([-1.0, 1.0, -1.0])
            if part.tangents is not None:
                part.tangents = part.tangents * np.array([-1.0, 1.0, -1.0, 1.0],
                                                         dtype=part.tangents.dtype)


def _unread_v0(document: dict[str, Any]) -> str | None:
    """What a VRM 0.x avatar's MToon materials give that is not drawn, in words ("MToon
    0.x's _ReceiveShadowTexture (materials Face, Body) is"), or None."""
    vrm = as_dict(as_dict(document.get("extensions")).get("VRM"))
    found: dict[str, list[str]] = {}
    for index, entry in enumerate(_items(vrm, "materialProperties")):
        if isinstance(entry, dict) and entry.get("shader") == "VRM/MToon":
            for key in unread_v0_textures(entry):
                found.setdefault(key, []).append(str(entry.get("name") or f"material{index}"))
    if not found:
        return None
    parts = [f"{key} (material{'s' if len(names) > 1 else ''} {', '.join(names)})"
             for key, names in found.items()]
    return f"MToon 0.x's {' and '.join(parts)} {'are' if len(parts) > 1 else 'is'}"


def _attach(material: Any, definition: dict[str, Any], images: DocumentImages, has_uvs: bool,
            clipped: list[str], textured: bool) -> None:
    label = f"material {material.name}'s"
    normal = as_dict(definition.get("normalTexture"))
    normal_index = _texture(normal)
    if normal_index is not None:
        array = images.by_texture(normal_index, f"{label} normal map")
        if array is not None:
            material.maps["normal"] = array
            material.normal_scale = _number(normal.get("scale"), 1.0)
    factor = definition.get("emissiveFactor")
    emissive = [_number(c, 0.0) for c in factor[:3]] if isinstance(factor, list) and \
        len(factor) >= 3 else [0.0, 0.0, 0.0]
    extensions = as_dict(definition.get("extensions"))
    strength = extensions.get(EMISSIVE_STRENGTH)
    if isinstance(strength, dict):
        emissive = [c * _number(strength.get("emissiveStrength"), 1.0) for c in emissive]
    emissive_texture = _texture(definition.get("emissiveTexture"))
    if emissive_texture is not None and any(emissive):
        array = images.by_texture(emissive_texture, f"{label} emissive map")
        if array is not None:
            material.maps["emissive"] = array
    material.emissive = (emissive[0], emissive[1], emissive[2])
    mtoon = extensions.get(MTOON)
    if not isinstance(mtoon, dict):
        return
    values = mtoon_values(mtoon)
    material.z_write = bool(values["transparentWithZWrite"])
    material.render_queue = int(values["renderQueueOffsetNumber"])
    material.alpha_mode = definition.get("alphaMode", material.alpha_mode) \
        if definition.get("alphaMode") in ("OPAQUE", "MASK", "BLEND") else material.alpha_mode
    material.alpha_cutoff = _number(definition.get("alphaCutoff"), material.alpha_cutoff)
    if isinstance(definition.get("doubleSided"), bool):
        material.double_sided = definition["doubleSided"]
    for key, slot in TEXTURES.items():
        index = _texture(mtoon.get(key))
        if index is None or (not has_uvs and slot != "matcap"):
            continue
        array = images.by_texture(index, f"{label} MToon {key}")
        if array is not None:
            material.maps[slot] = array
    look = file_look(definition, textured, clipped)
    material.color = look["shading.base_color"]
    material.file_look = look


def _migrated_base(part: Any, definition: dict[str, Any], images: DocumentImages) -> None:
    """A VRM 0.x material's main texture, where it is not the glTF material's base colour
    texture trimesh read."""
    wanted = _texture(as_dict(definition.get("pbrMetallicRoughness")).get("baseColorTexture"))
    if wanted is None:
        return
    array = images.by_texture(wanted, f"material {part.material.name}'s main texture")
    if array is None:
        return
    from PIL import Image

    current = np.asarray(part.image.convert("RGBA")) if part.image is not None else None
    if current is None or current.shape != array.shape or not np.array_equal(current, array):
        part.image = Image.fromarray(array)
        part.image_key = f"vrm main texture {wanted}"
