"""glTF 2.0: a .gltf JSON document (with its buffers and images) or a binary .glb."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.format import Format
from celviewer.core.io.gltf_document import (
    densify,
    document_problem,
    glb_with_document,
    has_sparse,
    read_glb_parts,
    select_uv_sets,
)
from celviewer.core.io.gltf_maps import attach_materials
from celviewer.core.io.gltf_native import read_native
from celviewer.core.io.gltf_textures import texture_problems
from celviewer.core.io.materials import gltf_document, gltf_material_fields
from celviewer.core.io.mtoon import as_list
from celviewer.core.io.preflight import check_text_body, size_text
from celviewer.core.io.scene import Loaded, read_with_trimesh, resolver_for

GLB_LABEL = "a GLB file"
GLTF_LABEL = "a glTF file"


def _rewritten(text: bytes | None) -> bool:
    """Whether a document may need rewriting before trimesh reads it: a sparse accessor, a
    second uv set, tangents (parsed again only then: trimesh parses it anyway)."""
    return bool(text) and any(key in text  # type: ignore[operator]
                              for key in (b'"sparse"', b'"texCoord"', b'"TANGENT"'))


def with_tangents(document: Any, selected: dict[str, Any] | None) -> dict[str, Any] | None:
    """``selected`` (or a copy of ``document``) in which every primitive's TANGENT is also its
    ``_TANGENT``, an attribute trimesh keeps as it is (it drops TANGENT); None where no
    primitive has tangents and nothing else was changed."""
    meshes = document.get("meshes") if isinstance(document, dict) else None
    if not isinstance(meshes, list) or not any(
            isinstance(p, dict) and isinstance(p.get("attributes"), dict)
            and "TANGENT" in p["attributes"]
            for m in meshes if isinstance(m, dict)
            for p in as_list(m.get("primitives"))):
        return selected
    if selected is None:
        try:
            selected = json.loads(json.dumps(document))
        except (RecursionError, ValueError):
            return None
    assert selected is not None
    for mesh in selected["meshes"]:
        for primitive in mesh.get("primitives", []) if isinstance(mesh, dict) else []:
            attributes = primitive.get("attributes") if isinstance(primitive, dict) else None
            if isinstance(attributes, dict) and "TANGENT" in attributes:
                attributes["_TANGENT"] = attributes["TANGENT"]
    return selected


def _read_glb(path: Path) -> Loaded:
    native = read_native(path, glb=True)
    if native is not None:
        return _with_samplers(path, native, [])
    with path.open("rb") as handle:
        text, _, _ = read_glb_parts(handle, path.stat().st_size)
        document = _parse(text) if _rewritten(text) else None
        selected, missing = select_uv_sets(document)
        selected = with_tangents(document, selected)
        if has_sparse(document):
            handle.seek(20 + len(text or b""))
            header = handle.read(8)
            bin_chunk = handle.read(int.from_bytes(header[:4], "little")) if header else None
            return _with_samplers(path, _read_densified(path, GLB_LABEL, selected or document,
                                                        bin_chunk), missing)
    if selected is not None:
        data = glb_with_document(path.read_bytes(), selected)
        return _with_samplers(path, read_with_trimesh(path, "glb", label=GLB_LABEL, data=data),
                              missing)
    return _with_samplers(path, read_with_trimesh(path, "glb", label=GLB_LABEL), missing)


def _read_gltf(path: Path) -> Loaded:
    native = read_native(path, glb=False)
    if native is not None:
        return _with_samplers(path, native, [])
    data = path.read_bytes()
    document = _parse(data) if _rewritten(data) else None
    del data
    selected, missing = select_uv_sets(document)
    selected = with_tangents(document, selected)
    if has_sparse(document):
        return _with_samplers(path, _read_densified(path, GLTF_LABEL, selected or document,
                                                    None), missing)
    if selected is not None:
        return _with_samplers(path, read_with_trimesh(
            path, "gltf", label=GLTF_LABEL, json_problem=gltf_json_problem,
            data=json.dumps(selected).encode()), missing)
    return _with_samplers(path, read_with_trimesh(path, "gltf", label=GLTF_LABEL,
                                                  json_problem=gltf_json_problem), missing)


def _with_samplers(path: Path, loaded: Loaded, missing: list[tuple[Any, int]]) -> Loaded:
    """Give each material what trimesh does not keep: its sampler, exact base colour,
    texture transform and texture file name; warn of a texture that did not arrive (saying
    why: ``gltf_textures``) and of one placed by a uv set its mesh does not have
    (``select_uv_sets``)."""
    fields = gltf_material_fields(path)
    unnamed = [key for key in fields if fields[key].get("unnamed")]
    without: set[str] = set()
    for part in loaded.parts:
        material = part.material
        if material is not None and material.name == "material" and len(unnamed) == 1 and \
                "material" not in fields:
            material.name = unnamed[0]  # trimesh keeps no name, nor the material's number
        found = fields.get(material.name) if material is not None else None
        if material is None or found is None:
            continue
        if "texture" in found:
            if part.image is None:
                without.add(material.name)
            elif "(embedded in" in (part.image_name or "") and "." in found["texture"]:
                part.image_name = material.texture_name = found["texture"]  # its file's name
        material.color = found.get("color", material.color)
        material.wrap = found.get("wrap", material.wrap)
        material.filter = found.get("filter", material.filter)
        if "uv_transform" in found and part.uvs is not None:
            part.uvs = transformed_uvs(part.uvs, found["uv_transform"])
    read_uri = _reader(path)
    if without:
        problems = texture_problems(path, gltf_document(path), without, read_uri)
        for name, (texture, problem) in problems.items():
            loaded.warnings.append(f"{path.name}: the texture {texture} of material {name} "
                                   f"{problem}, so the material is drawn with its colour.")
    for name, number in missing:
        loaded.warnings.append(f"{path.name}: material {name} places its texture by texture "
                               f"coordinates {number} (TEXCOORD_{number}), which its mesh does "
                               f"not have; the first set (TEXCOORD_0) is used, so it may sit "
                               f"wrong.")
    attach_materials(path, loaded, gltf_document(path), read_uri)
    return loaded


def _reader(path: Path) -> Callable[[str], bytes]:
    """The folder-bound resolver's ``get``, made on first use: it imports trimesh, which a
    document read by ``read_native`` (which has no files to read here) need not."""
    resolver = None

    def read(uri: str) -> bytes:
        nonlocal resolver
        resolver = resolver or resolver_for(path)
        data: bytes = resolver.get(uri)
        return data

    return read


def transformed_uvs(uvs: np.ndarray, matrix: tuple[float, ...]) -> np.ndarray:
    """``uvs`` (trimesh's, v up: ``v = 1 - v_glTF``) moved by a ``KHR_texture_transform``
    matrix given in glTF's uv space. The texture's sampler wraps after the transform, as the
    extension says, and an affine map of the vertices' uvs is exactly the map of every
    pixel's interpolated uv, so applying it here equals applying it in the shader."""
    a, b, c, d, e, f = matrix
    u = uvs[:, 0].astype(np.float64)
    v = 1.0 - uvs[:, 1].astype(np.float64)
    out = np.empty((len(uvs), 2), dtype=np.float32)
    out[:, 0] = a * u + b * v + c
    out[:, 1] = 1.0 - (d * u + e * v + f)
    return out


def _parse(text: bytes | None) -> Any:
    if text is None:
        return None
    try:
        return json.loads(text.decode("utf-8-sig"))
    except (ValueError, RecursionError):  # trimesh's reading names what is wrong
        return None


def _read_densified(path: Path, label: str, document: dict[str, Any],
                    bin_chunk: bytes | None) -> Loaded:
    """A document with sparse accessors, read as the GLB ``densify`` makes of it."""
    try:
        data = densify(document, bin_chunk, resolver_for(path).get)
    except (ValueError, KeyError, TypeError, IndexError, AttributeError, OSError):
        # too broken to rewrite: trimesh reads it as it is and says what is wrong
        return read_with_trimesh(path, "glb" if label == GLB_LABEL else "gltf", label=label,
                                 json_problem=gltf_json_problem)
    return read_with_trimesh(path, "glb", label=label, data=data)


def _document_check(name: str, document: Any, size: int, bin_length: int | None,
                    glb: bool) -> None:
    problem = document_problem(document, size, bin_length, glb)
    if problem:
        raise MeshLoadError(name, problem)


def check_gltf(name: str, path: Path, head: bytes, size: int) -> str:
    check_text_body(name, path, size, GLTF_LABEL)
    if size <= 64 << 20:
        with path.open("rb") as handle:
            _document_check(name, _parse(handle.read(size)), size, None, glb=False)
    return ""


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
    with path.open("rb") as handle:
        text, bin_length, problem = read_glb_parts(handle, min(size, max(length, 20)))
    if problem:
        raise MeshLoadError(name, problem)
    _document_check(name, _parse(text), size, bin_length, glb=True)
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


VRM_LABEL = "a VRM file"


def check_vrm(name: str, path: Path, head: bytes, size: int) -> str:
    """A .vrm is a GLB (a VRM 0.x or 1.0 avatar, whose extensions the glTF reader reads)."""
    return check_glb(name, path, head, size)


# measured: 14.1 and 18.3 (GLB)
GLB = Format(".glb", GLB_LABEL, _read_glb, check_glb, {"": 21.0})
VRM = Format(".vrm", VRM_LABEL, _read_glb, check_vrm, {"": 21.0})
GLTF = Format(".gltf", GLTF_LABEL, _read_gltf, check_gltf, {"": 21.0})
