"""glTF documents checked before trimesh reads them, and sparse accessors made dense for it.

trimesh indexes the document as it is: a scene naming a node that does not exist, or a binary
chunk cut short, comes out of it as "indices out of range", and an accessor declaring 10^9
elements with no data behind them as a 12 GB allocation. ``document_problem`` names each of
these first, in one sentence. trimesh also reads sparse accessors as their base values only (a
mesh whose positions live only in a sparse accessor collapses to a point): ``densify`` writes
such a document out again with every sparse accessor made an ordinary one.
"""

from __future__ import annotations

import base64
import json
import struct
from collections.abc import Callable
from typing import Any, TypeGuard

import numpy as np

from celviewer.core.io.gltf_extensions import required_problem, texture_coordinate_set
from celviewer.core.io.preflight import count_text, size_text

_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_COMPONENT_TYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4",
                    5126: "<f4"}
#: An accessor without a buffer view holds zeros (plus its sparse values): past this many bytes
#: decoded (and 64 times the file's size) it is taken for a corrupt count, not a real mesh.
_DATALESS_BYTES = 64 << 20
_GLB_JSON, _GLB_BIN = 0x4E4F534A, 0x004E4942


def _count(value: Any) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) and value >= 0 \
        else None


def _list(document: dict[str, Any], key: str) -> list[Any]:
    value = document.get(key)
    return value if isinstance(value, list) else []


def read_glb_parts(handle: Any, size: int) -> tuple[bytes | None, int | None, str | None]:
    """The JSON chunk (None past 64 MB), the binary chunk's length (None without one) and why
    the chunk layout is truncated, if it is, of an open GLB of ``size`` bytes whose 20-byte
    header was already checked."""
    handle.seek(12)
    json_length = int.from_bytes(handle.read(4), "little")
    after = 20 + json_length
    text = None
    if json_length <= 64 << 20:
        handle.seek(20)
        text = handle.read(json_length)
    rest = size - after
    if rest <= 0:
        return text, None, None
    if rest < 8:
        return text, None, (f"is truncated; the header of its binary chunk is cut short "
                            f"({rest} of its 8 bytes are there)")
    handle.seek(after)
    length, kind = struct.unpack("<II", handle.read(8))
    if kind != _GLB_BIN:
        return text, None, None  # an extension's chunk: trimesh ignores it, and so do we
    if length > rest - 8:
        return text, length, (f"is truncated; its binary chunk announces {size_text(length)}, "
                              f"but only {size_text(rest - 8)} follow its header")
    return text, length, None


def document_problem(document: Any, file_size: int, bin_length: int | None,
                     glb: bool) -> str | None:
    """Why a parsed glTF document cannot be read, if something in it is plainly wrong: a
    reference to something that does not exist, an accessor or buffer view reaching past its
    data, an accessor declaring far more elements than the file could hold. Values of the wrong
    type are left to trimesh (which names them)."""
    if not isinstance(document, dict):
        return None
    required = required_problem(document)
    if required:
        return required
    tables = {key: _list(document, key) for key in
              ("scenes", "nodes", "meshes", "accessors", "bufferViews", "buffers", "materials")}
    singular = {"scenes": "scene", "nodes": "node", "meshes": "mesh", "accessors": "accessor",
                "bufferViews": "buffer view", "buffers": "buffer", "materials": "material"}

    def missing(owner: str, target: str, index: Any) -> str | None:
        # a negative index is no index either (Python would take it from the end)
        negative = isinstance(index, int) and not isinstance(index, bool) and index < 0
        number = index if negative else _count(index)
        if number is None or 0 <= number < len(tables[target]):
            return None
        have = len(tables[target])
        return (f"is corrupt; its {owner} refers to {singular[target]} {number}, which does not "
                f"exist (it has {have} {singular[target]}{'' if have == 1 else 's'})")

    checks: list[tuple[str, str, Any]] = []
    scene = document.get("scene")
    if scene is not None:
        checks.append(("default scene", "scenes", scene))
    for number, item in enumerate(tables["scenes"]):
        for node in item.get("nodes", []) if isinstance(item, dict) and \
                isinstance(item.get("nodes"), list) else []:
            checks.append((f"scene {number}", "nodes", node))
    for number, item in enumerate(tables["nodes"]):
        if not isinstance(item, dict):
            continue
        children = item.get("children")
        for child in children if isinstance(children, list) else []:
            checks.append((f"node {number}", "nodes", child))
        if "mesh" in item:
            checks.append((f"node {number}", "meshes", item["mesh"]))
    for number, item in enumerate(tables["meshes"]):
        primitives = item.get("primitives") if isinstance(item, dict) else None
        for primitive in primitives if isinstance(primitives, list) else []:
            if not isinstance(primitive, dict):
                continue
            attributes = primitive.get("attributes")
            for accessor in (attributes.values() if isinstance(attributes, dict) else []):
                checks.append((f"mesh {number}", "accessors", accessor))
            if "indices" in primitive:
                checks.append((f"mesh {number}", "accessors", primitive["indices"]))
            if "material" in primitive:
                checks.append((f"mesh {number}", "materials", primitive["material"]))
    for number, item in enumerate(tables["accessors"]):
        if isinstance(item, dict) and "bufferView" in item:
            checks.append((f"accessor {number}", "bufferViews", item["bufferView"]))
    for number, item in enumerate(tables["bufferViews"]):
        if isinstance(item, dict) and "buffer" in item:
            checks.append((f"buffer view {number}", "buffers", item["buffer"]))
    for owner, target, index in checks:
        problem = missing(owner, target, index)
        if problem:
            return problem
    return _size_problem(tables, file_size, bin_length, glb)


def _element_bytes(accessor: dict[str, Any]) -> int | None:
    dtype = _COMPONENT_TYPES.get(accessor.get("componentType"))  # type: ignore[arg-type]
    components = _COMPONENTS.get(accessor.get("type"))  # type: ignore[arg-type]
    if dtype is None or components is None:
        return None
    return np.dtype(dtype).itemsize * components


def _size_problem(tables: dict[str, list[Any]], file_size: int, bin_length: int | None,
                  glb: bool) -> str | None:
    buffers, views = tables["buffers"], tables["bufferViews"]
    for number, buffer in enumerate(buffers):
        if not isinstance(buffer, dict):
            continue
        length = _count(buffer.get("byteLength"))
        if glb and number == 0 and "uri" not in buffer and length:
            if bin_length is None:
                return (f"is truncated; its buffer 0 declares {size_text(length)}, but the "
                        "file has no binary chunk")
            if length > bin_length:
                return (f"is truncated or corrupt; its buffer 0 declares {size_text(length)}, "
                        f"but its binary chunk holds {size_text(bin_length)}")
    for number, view in enumerate(views):
        if not isinstance(view, dict):
            continue
        buffer = buffers[view["buffer"]] if _count(view.get("buffer")) is not None else None
        total = _count(buffer.get("byteLength")) if isinstance(buffer, dict) else None
        offset, length = _count(view.get("byteOffset", 0)), _count(view.get("byteLength"))
        if total is not None and offset is not None and length is not None \
                and offset + length > total:
            return (f"is truncated or corrupt; its buffer view {number} reaches byte "
                    f"{offset + length}, past the end of its {size_text(total)} buffer")
    for number, accessor in enumerate(tables["accessors"]):
        if not isinstance(accessor, dict):
            continue
        count, element = _count(accessor.get("count")), _element_bytes(accessor)
        if count is None or element is None:
            continue
        if "bufferView" not in accessor:
            needed = count * element
            if needed > max(_DATALESS_BYTES, 64 * file_size):
                return (f"is corrupt; its accessor {number} declares {count_text(count)} "
                        f"elements ({size_text(needed)}) but has no data behind them")
            continue
        view = views[accessor["bufferView"]] if _count(accessor["bufferView"]) is not None \
            else None
        if not isinstance(view, dict) or _count(view.get("byteLength")) is None:
            continue
        stride = _count(view.get("byteStride")) or element
        offset = _count(accessor.get("byteOffset", 0)) or 0
        needed = offset + stride * (count - 1) + element if count else 0
        if needed > view["byteLength"]:
            return (f"is truncated or corrupt; its accessor {number} declares "
                    f"{count_text(count)} elements ({size_text(needed)}), more than its buffer "
                    f"view's {size_text(view['byteLength'])}")
    return None


def has_sparse(document: Any) -> TypeGuard[dict[str, Any]]:
    return isinstance(document, dict) and any(
        isinstance(a, dict) and isinstance(a.get("sparse"), dict)
        for a in _list(document, "accessors"))


def accessor_values(accessor: dict[str, Any], views: list[Any],
                    view_bytes: Callable[[int], bytes | memoryview]) -> np.ndarray:
    """The (count, components) values of an accessor as stored (its ``componentType``, not
    normalized; sparse values left out), read through its buffer view's ``byteStride``;
    zeros without a buffer view. ``view_bytes`` gives a buffer view's bytes. Raises
    ``ValueError`` (or ``KeyError``) for an accessor reaching past its view."""
    dtype = np.dtype(_COMPONENT_TYPES[accessor["componentType"]])
    width = _COMPONENTS[accessor["type"]]
    count = _count(accessor["count"])
    if count is None:
        raise ValueError("an accessor's count is not a count")
    if "bufferView" not in accessor or count == 0:
        return np.zeros((count, width), dtype)
    view = views[accessor["bufferView"]]
    element = dtype.itemsize * width
    stride = view.get("byteStride") or element
    begin = accessor.get("byteOffset", 0)
    raw = np.frombuffer(view_bytes(accessor["bufferView"]), np.uint8)
    if _count(stride) is None or stride < element or _count(begin) is None or \
            begin + stride * (count - 1) + element > len(raw):
        raise ValueError("an accessor reaches past its buffer view")
    rows = np.lib.stride_tricks.as_strided(raw[begin:], shape=(count, element),
                                           strides=(stride, 1))
    return np.ascontiguousarray(rows).view(dtype).reshape(count, width)


def densify(document: dict[str, Any], bin_chunk: bytes | None,
            read_uri: Callable[[str], bytes]) -> bytes:
    """A GLB of ``document`` in which every sparse accessor is an ordinary one holding its
    values (base values, or zeros, with the sparse ones written over them). The buffers are
    gathered into the one binary chunk: ``bin_chunk`` for a GLB's buffer 0, data URIs decoded,
    other URIs through ``read_uri`` (the folder-bound resolver). Raises ``ValueError`` or
    ``KeyError`` on a document too broken to rewrite (trimesh then reports it as it is)."""
    document = json.loads(json.dumps(document))
    blobs = []
    for number, buffer in enumerate(_list(document, "buffers")):
        uri = buffer.get("uri")
        if uri is None:
            data = bin_chunk if number == 0 and bin_chunk is not None else b""
        elif uri.startswith("data:"):
            data = base64.b64decode(uri.split(",", 1)[1])
        else:
            data = read_uri(uri)
        blobs.append(data[: buffer.get("byteLength", len(data))])
    starts, blob = [], bytearray()
    for data in blobs:
        starts.append(len(blob))
        blob += data + b"\0" * (-len(data) % 8)
    views = _list(document, "bufferViews")
    original = len(views)

    def view_bytes(index: int) -> bytes:
        view = views[index]
        begin = starts[view["buffer"]] + view.get("byteOffset", 0)
        return bytes(blob[begin:begin + view["byteLength"]])

    for accessor in _list(document, "accessors"):
        sparse = accessor.get("sparse")
        if not isinstance(sparse, dict):
            continue
        dtype = np.dtype(_COMPONENT_TYPES[accessor["componentType"]])
        width = _COMPONENTS[accessor["type"]]
        count = accessor["count"]
        values = accessor_values(accessor, views, view_bytes).copy()
        indices_info, values_info = sparse["indices"], sparse["values"]
        index_type = np.dtype(_COMPONENT_TYPES[indices_info["componentType"]])
        changed = sparse["count"]
        indices = np.frombuffer(view_bytes(indices_info["bufferView"]), np.uint8)[
            indices_info.get("byteOffset", 0):][: changed * index_type.itemsize].view(index_type)
        new = np.frombuffer(view_bytes(values_info["bufferView"]), np.uint8)[
            values_info.get("byteOffset", 0):][: changed * width * dtype.itemsize].view(dtype)
        if len(indices) < changed or len(new) < changed * width or \
                (changed and int(indices.max()) >= count):
            raise ValueError("a sparse accessor reaches past its data")
        values[indices.astype(np.int64)] = new.reshape(changed, width)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": values.nbytes})
        blob += values.tobytes() + b"\0" * (-values.nbytes % 8)
        for key in ("sparse", "byteOffset"):
            accessor.pop(key, None)
        accessor["bufferView"] = len(views) - 1
    for view in views[:original]:  # into the one buffer (the new views already are)
        view["byteOffset"] = starts[view["buffer"]] + view.get("byteOffset", 0)
        view["buffer"] = 0
    document["bufferViews"] = views
    document["buffers"] = [{"byteLength": len(blob)}]
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    body = (struct.pack("<II", len(text), _GLB_JSON) + text
            + struct.pack("<II", len(blob), _GLB_BIN) + bytes(blob))
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def base_color_sets(document: Any) -> dict[int, int]:
    """Material index -> the uv set (``texCoord``) its baseColorTexture names, where not 0."""
    found: dict[int, int] = {}
    for index, material in enumerate(_list(document, "materials") if isinstance(document, dict)
                                     else []):
        pbr = material.get("pbrMetallicRoughness") if isinstance(material, dict) else None
        info = pbr.get("baseColorTexture") if isinstance(pbr, dict) else None
        number = texture_coordinate_set(info)
        if number:
            found[index] = number
    return found


def select_uv_sets(document: Any) -> tuple[dict[str, Any] | None, list[tuple[Any, int]]]:
    """trimesh reads only TEXCOORD_0: a copy of ``document`` in which every primitive whose
    material's base-colour texture names another set has that set as its TEXCOORD_0 (the
    base-colour texture, and its alpha, are all celviewer samples), or None when none does.
    Also the (material name, set) of primitives that lack the set they name, which keep
    their TEXCOORD_0."""
    sets = base_color_sets(document)
    if not sets:
        return None, []
    try:
        document = json.loads(json.dumps(document))
    except (RecursionError, ValueError):  # too deep to copy: trimesh reads it as it is
        return None, []
    materials = _list(document, "materials")
    changed, missing = False, []
    for mesh in _list(document, "meshes"):
        primitives = mesh.get("primitives") if isinstance(mesh, dict) else None
        for primitive in primitives if isinstance(primitives, list) else []:
            if not isinstance(primitive, dict) or not isinstance(primitive.get("attributes"),
                                                                 dict):
                continue
            index = primitive.get("material")
            if not isinstance(index, int) or index not in sets:
                continue
            number = sets[index]
            attributes = primitive["attributes"]
            if f"TEXCOORD_{number}" in attributes:
                attributes["TEXCOORD_0"] = attributes[f"TEXCOORD_{number}"]
                changed = True
            else:
                missing.append((materials[index].get("name") or f"material{index}", number))
    return (document if changed else None), list(dict.fromkeys(missing))


def glb_with_document(data: bytes, document: dict[str, Any]) -> bytes:
    """The GLB ``data`` with its JSON chunk replaced by ``document`` (other chunks kept)."""
    json_length = int.from_bytes(data[12:16], "little")
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + json_length:]
    body = struct.pack("<II", len(text), _GLB_JSON) + text + rest
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body
