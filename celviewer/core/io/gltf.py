"""glTF 2.0: a .gltf JSON document (with its buffers and images) or a binary .glb."""

from __future__ import annotations

import json
from pathlib import Path

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.format import Format, no_check
from celviewer.core.io.materials import gltf_material_fields
from celviewer.core.io.preflight import size_text
from celviewer.core.io.scene import Loaded, read_with_trimesh

GLB_LABEL = "a GLB file"
GLTF_LABEL = "a glTF file"


def _read_glb(path: Path) -> Loaded:
    return _with_samplers(path, read_with_trimesh(path, "glb", label=GLB_LABEL))


def _read_gltf(path: Path) -> Loaded:
    return _with_samplers(path, read_with_trimesh(path, "gltf", label=GLTF_LABEL,
                                                  json_problem=gltf_json_problem))


def _with_samplers(path: Path, loaded: Loaded) -> Loaded:
    """Give each material what trimesh does not keep: its sampler and exact base colour."""
    fields = gltf_material_fields(path)
    for part in loaded.parts:
        material = part.material
        found = fields.get(material.name) if material is not None else None
        if material is None or found is None:
            continue
        material.color = found.get("color", material.color)
        material.wrap = found.get("wrap", material.wrap)
        material.filter = found.get("filter", material.filter)
        coordinates = found.get("texcoord", 0)
        if coordinates != 0:
            warning = (f"{path.name}: material {material.name} places its texture by texture "
                       f"coordinates {coordinates}; celviewer reads the first set (TEXCOORD_0) "
                       f"only, so it may sit wrong.")
            if warning not in loaded.warnings:
                loaded.warnings.append(warning)
    return loaded


def check_glb(name: str, path: Path, head: bytes, size: int) -> str:
    if len(head) < 20:
        raise MeshLoadError(name, f"is not a complete GLB file; it is {size} bytes, shorter "
                            "than the 20-byte GLB header")
    version, length, json_length = (int.from_bytes(head[i:i + 4], "little") for i in (4, 8, 12))
    if version != 2:
        raise MeshLoadError(name, f"is a GLB file of version {version}; celviewer reads "
                            "glTF 2.0")
    if head[16:20] != b"JSON":
        raise MeshLoadError(name, "is a corrupt GLB file; its first chunk is not the JSON "
                            "chunk")
    if length > size or 20 + json_length > size:
        claimed = max(length, 20 + json_length)
        raise MeshLoadError(name, f"is truncated or corrupt; its GLB header announces "
                            f"{size_text(claimed)}, but the file is {size_text(size)}")
    return ""


def gltf_json_problem(path: Path) -> str:
    """Why a .gltf file's text is not JSON (for the message when trimesh gives up on it)."""
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError:
        return "it is not text"
    except OSError as error:
        return f"it cannot be read ({error.strerror})"
    try:
        json.loads(text)
    except json.JSONDecodeError as error:
        return f"line {error.lineno}: {error.msg}"
    except (RecursionError, ValueError):
        return "it is nested too deeply or holds a number too long"
    return "it is not a glTF 2.0 document"


# measured: 14.1 and 18.3 (GLB)
GLB = Format(".glb", GLB_LABEL, _read_glb, check_glb, {"": 21.0})
GLTF = Format(".gltf", GLTF_LABEL, _read_gltf, no_check, {"": 21.0})
