"""Materials as read through trimesh: glTF PBR materials and MTL materials become ``Material``s.

trimesh keeps a glTF material's ``alphaMode``, ``alphaCutoff`` and ``doubleSided`` but not its
sampler (``gltf_samplers`` reads those from the document); it keeps an MTL's ``d`` and ``map_d``
only as raw words, and hands the ``map_Kd`` options (``-s``, ``-o``, ``-clamp``) over as part of
the file name. An MTL ``d`` below 1 or a ``map_d`` makes a MASK material (cut at 0.5): OBJ has
no blending order to honour, and cut-outs are what real MTL alpha maps are used for.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.io.gltf_extensions import texture_transform
from celviewer.core.io.gltf_textures import image_label
from celviewer.core.io.textures import split_map_options
from celviewer.core.meshdata import Material

#: glTF sampler enums.
_WRAP = {33071: "clamp", 33648: "mirror", 10497: "repeat"}
_NEAREST = {9728, 9984, 9986}


def material_of(name: str, material: Any, image: Any, image_name: str | None,
                color: tuple[float, float, float, float] | None, resolver: Any,
                warnings: list[str]) -> tuple[Material | None, Any]:
    """The ``Material`` of a trimesh material and its (possibly alpha-merged) PIL image."""
    if material is None:
        return None, image
    label = str(getattr(material, "name", None) or "material")
    result = Material(label, color or (1.0, 1.0, 1.0, 1.0), texture_name=image_name)
    alpha_mode = getattr(material, "alphaMode", None)
    if isinstance(alpha_mode, str) and alpha_mode.upper() in ("MASK", "BLEND"):
        result.alpha_mode = alpha_mode.upper()
    cutoff = getattr(material, "alphaCutoff", None)
    if isinstance(cutoff, (int, float)) and np.isfinite(cutoff):
        result.alpha_cutoff = float(cutoff)
    if hasattr(material, "doubleSided"):  # glTF: single-sided unless it says otherwise
        result.double_sided = bool(material.doubleSided)
    kwargs = getattr(material, "kwargs", None)
    if isinstance(kwargs, dict):  # an MTL material
        image = _mtl_options(name, result, kwargs, image, resolver, warnings)
    return result, image


def _mtl_options(name: str, result: Material, kwargs: dict[str, Any], image: Any,
                 resolver: Any, warnings: list[str]) -> Any:
    file_path = (getattr(image, "info", {}) or {}).get("file_path") if image is not None else None
    if file_path:
        _, options = split_map_options(str(file_path))
        result.uv_scale = _pair(options.get("-s"), (1.0, 1.0))
        result.uv_offset = _pair(options.get("-o"), (0.0, 0.0))
        if [v.lower() for v in options.get("-clamp", [])] == ["on"]:
            result.wrap = ("clamp", "clamp")
    kd = kwargs.get("kd")
    if isinstance(kd, (list, tuple)) and len(kd) == 3 and all(
            isinstance(c, (int, float)) and np.isfinite(c) for c in kd):
        # trimesh rounds Kd to 8 bits; the MTL's own numbers are exact
        r, g, b = (float(np.clip(c, 0.0, 1.0)) for c in kd)
        result.color = (r, g, b, result.color[3])
    dissolve = _number(kwargs.get("d"))
    transparency = _number(kwargs.get("tr"))
    if dissolve is None and transparency is not None:
        # Tr is 1 - d, except in MTLs that mean it as opacity (scene.py's _note_mtl)
        dissolve = transparency if result.name in getattr(resolver, "tr_as_opacity", ()) \
            else 1.0 - transparency
    if dissolve is not None and dissolve < 1.0:
        result.alpha_mode = "MASK"
        r, g, b, _ = result.color
        result.color = (r, g, b, float(np.clip(dissolve, 0.0, 1.0)))
    words = kwargs.get("map_d")
    if words and resolver is not None:
        file, _ = split_map_options(" ".join(str(w) for w in words))
        try:
            from PIL import Image

            mask = Image.open(io.BytesIO(resolver.get(file)))
            mask.load()
        except Exception:
            warnings.append(f"{name}: the alpha map {file} of material {result.name} cannot be "
                            f"read, so the material is drawn without its cut-out.")
            return image
        result.alpha_mode = "MASK"
        gray = mask.convert("RGBA").getchannel("A") if mask.mode in ("RGBA", "LA", "PA") \
            else mask.convert("L")
        if image is None:
            base = Image.new("RGBA", gray.size, (255, 255, 255, 255))
        else:
            base = image.convert("RGBA")
            if gray.size != base.size:
                gray = gray.resize(base.size)
        base.putalpha(gray)
        base.info["file_path"] = (getattr(image, "info", {}) or {}).get("file_path") or file
        if not result.texture_name:
            result.texture_name = Path(file).name
        return base
    return image


def _number(words: Any) -> float | None:
    try:
        value = float(words[0] if isinstance(words, (list, tuple)) else words)
    except (TypeError, ValueError, IndexError):
        return None
    return value if np.isfinite(value) else None


def _pair(words: list[str] | None, default: tuple[float, float]) -> tuple[float, float]:
    if not words:
        return default
    try:
        values = [float(w) for w in words[:2]]
    except ValueError:
        return default
    if len(values) == 1:  # "-s 2": v scales as u does not; the MTL spec defaults v to 1
        values.append(default[1])
    return (values[0], values[1])


def gltf_document(path: Path) -> dict[str, Any]:
    """The JSON document of a .gltf or a GLB (empty when it cannot be read: trimesh has said
    why)."""
    try:
        with path.open("rb") as handle:
            head = handle.read(20)
            if head[:4] == b"glTF":  # only the JSON chunk, not the binary one
                document = json.loads(handle.read(int.from_bytes(head[12:16], "little")))
            else:
                document = json.loads((head + handle.read()).decode("utf-8-sig"))
    except Exception:
        return {}
    return document if isinstance(document, dict) else {}


def gltf_texture_materials(path: Path) -> dict[str, list[str]]:
    """Image URI -> the names of the materials whose base colour it is."""
    document = gltf_document(path)
    found: dict[str, list[str]] = {}
    try:
        images, textures = document.get("images", []), document.get("textures", [])
        for index, material in enumerate(document.get("materials", [])):
            info = (material.get("pbrMetallicRoughness") or {}).get("baseColorTexture")
            if not isinstance(info, dict) or "index" not in info:
                continue
            uri = images[textures[info["index"]]["source"]].get("uri")
            if isinstance(uri, str) and not uri.startswith("data:"):
                found.setdefault(uri, []).append(str(material.get("name") or f"#{index}"))
    except (AttributeError, IndexError, KeyError, TypeError):
        pass
    return found


def gltf_material_fields(path: Path) -> dict[str, dict[str, Any]]:
    """Material name -> what trimesh drops or rounds: ``color`` (baseColorFactor, which
    trimesh keeps in 8 bits), and the base-colour texture's name (``texture``: its file, or
    its image's name or number), ``wrap`` and ``filter`` and its ``uv_transform``
    (``KHR_texture_transform``, see ``gltf_extensions.texture_transform``;
    its ``texCoord``: ``gltf_document.select_uv_sets``); empty when the document cannot be
    read (trimesh has said why)."""
    document = gltf_document(path)
    found: dict[str, dict[str, Any]] = {}
    try:
        textures = document.get("textures", [])
        samplers = document.get("samplers", [])
        for index, material in enumerate(document.get("materials", [])):
            fields: dict[str, Any] = {}
            pbr = material.get("pbrMetallicRoughness") or {}
            factor = pbr.get("baseColorFactor")
            if isinstance(factor, list) and len(factor) == 4 and all(
                    isinstance(c, (int, float)) and np.isfinite(c) for c in factor):
                fields["color"] = tuple(float(np.clip(c, 0.0, 1.0)) for c in factor)
            info = pbr.get("baseColorTexture")
            if isinstance(info, dict) and "index" in info:
                source = textures[info["index"]].get("source")
                images = document.get("images", [])
                fields["texture"] = image_label(images[source], source) if \
                    isinstance(source, int) and 0 <= source < len(images) else \
                    f"texture {info['index']}"
                sampler_index = textures[info["index"]].get("sampler")
                sampler = samplers[sampler_index] if sampler_index is not None else {}
                fields["wrap"] = (_WRAP.get(sampler.get("wrapS", 10497), "repeat"),
                                  _WRAP.get(sampler.get("wrapT", 10497), "repeat"))
                fields["filter"] = "nearest" if sampler.get("magFilter") in _NEAREST \
                    else "linear"
                transform = texture_transform(info)
                if transform is not None:
                    fields["uv_transform"] = transform
            if not material.get("name"):
                fields["unnamed"] = True
            found[str(material.get("name") or f"material{index}")] = fields
    except (AttributeError, IndexError, KeyError, TypeError, ValueError):
        return found
    return found
