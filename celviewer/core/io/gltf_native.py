"""glTF documents read straight to ``Part``s with numpy, without trimesh.

Importing trimesh costs about 0.7 s, half of it scipy (``trimesh.convex``, ``trimesh.nsphere``),
which is most of a still's whole process for a small GLB. ``read_native`` reads the documents
it fully understands (untextured triangle meshes: nodes with matrix or TRS, meshes used by
several nodes, primitives with POSITION, NORMAL, TEXCOORD_0 and COLOR_0 in any component type,
materials' factors) into the ``Part``s trimesh's reading would give, in trimesh's order
(``scene.scene_parts``: its depth-first walk of the default scene). Every other document
(textures, skins, cameras, extensions, sparse accessors, other primitive modes, anything
broken or odd) returns None and goes to the trimesh path unchanged, which also names what is
wrong with a broken one. Unlike trimesh, normalized integer uvs and colours are scaled as
glTF says (trimesh keeps their raw integers).
"""

from __future__ import annotations

import base64
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.gltf_document import accessor_values
from celviewer.core.io.gltf_maps import EMISSIVE_STRENGTH, glb_binary_chunk
from celviewer.core.io.inputs import note_read
from celviewer.core.io.materials import gltf_document, material_of
from celviewer.core.io.references import inside
from celviewer.core.io.scene import (
    Loaded,
    Part,
    colors_to_float,
    material_info,
    moved,
    referenced_file_limit,
)
from celviewer.core.userfiles import read_user_file

#: Extensions whose presence changes nothing trimesh reads (attach_materials reads them).
HARMLESS_EXTENSIONS = frozenset({EMISSIVE_STRENGTH})
_ATTRIBUTES = frozenset({"POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0"})
_FLOAT, _UBYTE, _USHORT, _UINT = 5126, 5121, 5123, 5125
#: what a normalized unsigned component's largest value means: 1.0
_NORMALIZED = {_UBYTE: 255.0, _USHORT: 65535.0}
_MATERIAL_KEYS = frozenset({"name", "pbrMetallicRoughness", "emissiveFactor", "alphaMode",
                            "alphaCutoff", "doubleSided", "extensions", "extras"})
_PBR_KEYS = frozenset({"baseColorFactor", "metallicFactor", "roughnessFactor", "extras"})
_NODE_KEYS = frozenset({"name", "children", "matrix", "translation", "rotation", "scale",
                        "mesh", "weights", "extras"})
_EPS = np.finfo(float).eps * 4.0


class _Outside(Exception):
    """The document holds something only the trimesh path reads."""


def read_native(path: Path, glb: bool) -> Loaded | None:
    """The parts of a GLB (``glb``) or .gltf, or None where the trimesh path must read it."""
    document = gltf_document(path)
    try:
        if not document or not _in_scope(document):
            return None
        buffers = _buffers(path, document, glb_binary_chunk(path) if glb else None, glb)
        loaded = _Flattener(path.name, document, buffers).loaded()
    except MemoryError:
        raise
    except Exception:  # odd or broken: trimesh reads it and says what is wrong
        return None
    return loaded if loaded.parts else None


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _numbers(value: Any, count: int) -> bool:
    return isinstance(value, list) and len(value) == count and all(map(_is_number, value))


def _extensions_harmless(item: Any) -> bool:
    extensions = item.get("extensions", {}) if isinstance(item, dict) else {}
    return isinstance(extensions, dict) and set(extensions) <= HARMLESS_EXTENSIONS


def _in_scope(document: dict[str, Any]) -> bool:
    """Whether every part of the document is one ``_Flattener`` reads as trimesh does."""
    for key in ("extensionsUsed", "extensionsRequired"):
        names = document.get(key, [])
        if not isinstance(names, list) or not set(names) <= HARMLESS_EXTENSIONS:
            return False
    if "extensions" in document or document.get("images") or document.get("textures"):
        return False
    version = document.get("asset", {}).get("version", "2.0") \
        if isinstance(document.get("asset"), dict) else None
    if not isinstance(version, str) or version.split(".")[0] != "2":
        return False
    scenes = document.get("scenes")
    if not isinstance(scenes, list) or not scenes:
        return False
    if not all(_material_in_scope(m) for m in document.get("materials", [])):
        return False
    if not all(_extensions_harmless(item) for key in ("accessors", "bufferViews", "buffers",
                                                       "meshes", "scenes")
               for item in document.get(key, [])):
        return False
    nodes = document.get("nodes", [])
    if not isinstance(nodes, list) or not all(
            isinstance(node, dict) and set(node) <= _NODE_KEYS for node in nodes):
        return False
    # each node in at most one place of the tree: trimesh's graph keeps one parent per node
    # (a node named twice, or a cycle, is read its own way there)
    placed: list[Any] = []
    for scene in scenes:
        if not isinstance(scene, dict) or not isinstance(scene.get("nodes", []), list):
            return False
    chosen = scenes[document.get("scene", 0)]
    placed.extend(chosen.get("nodes", []))
    for node in nodes:
        children = node.get("children", [])
        if not isinstance(children, list):
            return False
        placed.extend(children)
    return all(isinstance(n, int) and not isinstance(n, bool) for n in placed) and \
        len(placed) == len(set(placed))


def _material_in_scope(material: Any) -> bool:
    if not isinstance(material, dict) or not set(material) <= _MATERIAL_KEYS or \
            not _extensions_harmless(material):
        return False
    pbr = material.get("pbrMetallicRoughness", {})
    if not isinstance(pbr, dict) or not set(pbr) <= _PBR_KEYS:
        return False
    if "baseColorFactor" in pbr and not _numbers(pbr["baseColorFactor"], 4):
        return False
    if not all(_is_number(pbr.get(k, 0)) for k in ("metallicFactor", "roughnessFactor")):
        return False
    emissive = material.get("emissiveFactor", [0, 0, 0])
    if not _numbers(emissive, 3) or min(emissive) < 0:
        return False
    mode = material.get("alphaMode")
    if mode is not None and str(mode).upper().strip() not in ("OPAQUE", "MASK", "BLEND"):
        return False
    return _is_number(material.get("alphaCutoff", 0.5))


def _buffers(path: Path, document: dict[str, Any], binary: bytes | None,
             glb: bool) -> list[bytes]:
    """The document's buffers as trimesh gathers them: a GLB's binary chunk for its buffer 0,
    base64 data URIs decoded as trimesh decodes them, and files beside a .gltf read inside
    its folder (anything else, trimesh's resolver finds or reports)."""
    found = []
    for number, buffer in enumerate(document.get("buffers", [])):
        uri = buffer.get("uri")
        if uri is None:
            if not glb or number != 0 or binary is None:
                raise _Outside
            data = binary
        elif not isinstance(uri, str):
            raise _Outside
        elif "base64," in uri:
            data = base64.b64decode(uri[uri.find("base64,") + 7:])
        else:
            data = _beside(path, uri)
        found.append(data)
    return found


def _beside(path: Path, uri: str) -> bytes:
    """The file ``uri`` names exactly as written in the document's folder (or below it)."""
    if not uri or uri != uri.strip() or uri.startswith(("-", "/")) or "\\" in uri or \
            uri == "model.gltf" or ":" in uri:
        raise _Outside
    place = inside(path.parent, uri)  # ValueError outside the folder
    if not place.is_file():
        raise _Outside
    data = read_user_file(place, MeshLoadError, "glTF buffer",
                          max_bytes=referenced_file_limit(uri), empty="is empty")
    note_read(place, data)
    return data


def _node_matrix(node: dict[str, Any]) -> np.ndarray:
    """A node's local transform, composed as trimesh composes it: its matrix (column-major),
    then times translation x rotation x scale where given."""
    matrix = np.eye(4)
    if "matrix" in node:
        if not _numbers(node["matrix"], 16):
            raise _Outside
        matrix = np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T
    if "translation" in node:
        if not _numbers(node["translation"], 3):
            raise _Outside
        step = np.eye(4)
        step[:3, 3] = node["translation"]
        matrix = matrix @ step
    if "rotation" in node:
        if not _numbers(node["rotation"], 4):
            raise _Outside
        matrix = matrix @ _rotation(*node["rotation"])
    if "scale" in node:
        if not _numbers(node["scale"], 3):
            raise _Outside
        matrix = matrix @ np.diag([*map(float, node["scale"]), 1.0])
    return matrix


def _rotation(x: float, y: float, z: float, w: float) -> np.ndarray:
    """The rotation of a glTF (x, y, z, w) quaternion, normalised first (as trimesh does;
    a quaternion of about zero length is no rotation)."""
    length = x * x + y * y + z * z + w * w
    matrix = np.eye(4)
    if length < _EPS:
        return matrix
    s = 2.0 / length
    matrix[:3, :3] = [
        [1.0 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
        [s * (x * y + z * w), 1.0 - s * (x * x + z * z), s * (y * z - x * w)],
        [s * (x * z - y * w), s * (y * z + x * w), 1.0 - s * (x * x + y * y)]]
    return matrix


@dataclass
class _Primitive:
    """A primitive's arrays as read, before any node moves them."""

    positions: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    uvs: np.ndarray | None
    colors: np.ndarray | None
    material: int | None


class _Flattener:
    """Reads what trimesh's glTF loader reads, in its order: every buffer view, accessor and
    mesh first (so a broken one that no node shows still goes to trimesh, which names it),
    then the default scene's nodes, making each primitive of each node a ``Part``."""

    def __init__(self, name: str, document: dict[str, Any], buffers: list[bytes]) -> None:
        self.name, self.document, self.buffers = name, document, buffers
        self.views = document.get("bufferViews", [])
        self.accessors = document.get("accessors", [])
        self.result = Loaded()
        view_bytes = [self._view(index) for index in range(len(self.views))]
        self._values = [self._decoded(accessor, view_bytes) for accessor in self.accessors]
        self._meshes = [self._mesh(mesh) for mesh in document.get("meshes", [])]

    def _view(self, index: int) -> memoryview:
        view = self.views[index]
        start, length = view.get("byteOffset", 0), view["byteLength"]
        data = memoryview(self.buffers[view["buffer"]])[start:start + length]
        if len(data) != length:  # trimesh stops on such a view
            raise _Outside
        return data

    def _decoded(self, accessor: dict[str, Any], view_bytes: list[memoryview]) -> np.ndarray:
        if "sparse" in accessor:
            raise _Outside
        stride = self.views[accessor["bufferView"]].get("byteStride", 1) \
            if "bufferView" in accessor else 1
        if not isinstance(stride, int) or isinstance(stride, bool) or stride <= 0:
            raise _Outside  # trimesh refuses it its own way
        return accessor_values(accessor, self.views, view_bytes.__getitem__)

    def _accessor(self, index: Any, types: tuple[str, ...],
                  components: tuple[int, ...]) -> tuple[np.ndarray, dict[str, Any]]:
        if not isinstance(index, int) or isinstance(index, bool):
            raise _Outside
        accessor = self.accessors[index]
        if accessor.get("type") not in types or accessor.get("componentType") not in components:
            raise _Outside
        return self._values[index], accessor

    def _scaled(self, index: Any, types: tuple[str, ...]) -> np.ndarray:
        """A float attribute, or a normalized unsigned one scaled to 0..1 as glTF says."""
        values, accessor = self._accessor(index, types, (_FLOAT, _UBYTE, _USHORT))
        kind = accessor["componentType"]
        if kind == _FLOAT:
            return values
        if accessor.get("normalized") is not True:
            raise _Outside  # integer values meant as they are: KHR_mesh_quantization
        return np.asarray(values / np.float32(_NORMALIZED[kind]))

    def loaded(self) -> Loaded:
        nodes = self.document.get("nodes", [])
        scene = self.document["scenes"][self.document.get("scene", 0)]
        # trimesh's walk: a stack of (parent, child) edges, the scene's roots pushed first
        stack: list[tuple[int | None, int]] = [(None, root) for root in scene.get("nodes", [])]
        world: dict[int | None, np.ndarray] = {None: np.eye(4)}
        while stack:
            parent, index = stack.pop()
            node = nodes[index]
            stack.extend((index, child) for child in node.get("children", []))
            world[index] = world[parent] @ _node_matrix(node)
            if "mesh" in node:
                for primitive in self._meshes[node["mesh"]]:
                    self._place(primitive, world[index])
        return self.result

    def _mesh(self, mesh: Any) -> list[_Primitive]:
        if not isinstance(mesh, dict) or set(mesh) - {"name", "primitives", "weights",
                                                      "extras"}:
            raise _Outside
        return [self._primitive(primitive) for primitive in mesh["primitives"]]

    def _primitive(self, primitive: dict[str, Any]) -> _Primitive:
        attributes = primitive["attributes"]
        if primitive.get("mode", 4) != 4 or set(primitive) - {"attributes", "indices",
                                                              "material", "mode", "extras"} \
                or not set(attributes) <= _ATTRIBUTES or "POSITION" not in attributes:
            raise _Outside
        positions, _ = self._accessor(attributes["POSITION"], ("VEC3",), (_FLOAT,))
        count = len(positions)
        if "indices" in primitive:
            indices, _ = self._accessor(primitive["indices"], ("SCALAR",),
                                        (_UBYTE, _USHORT, _UINT))
            if len(indices) % 3:
                raise _Outside
            faces = indices.reshape(-1, 3).astype(np.int64)
        else:
            if count % 3:
                raise _Outside
            faces = np.arange(count, dtype=np.int64).reshape(-1, 3)
        normals = colors = uvs = None
        if "NORMAL" in attributes:
            normals, _ = self._accessor(attributes["NORMAL"], ("VEC3",), (_FLOAT,))
            self._per_vertex(normals, count)
        if "COLOR_0" in attributes:
            colors = colors_to_float(self._per_vertex(
                self._scaled(attributes["COLOR_0"], ("VEC3", "VEC4")), count))
        material = primitive.get("material")
        if material is not None and (not isinstance(material, int) or
                                     isinstance(material, bool)):
            raise _Outside
        if material is not None and "TEXCOORD_0" in attributes:
            # without a material trimesh keeps no uvs
            uv = self._per_vertex(self._scaled(attributes["TEXCOORD_0"], ("VEC2",)), count)
            uvs = uv.astype(np.float32)  # trimesh's origin, lower left: v up
            uvs[:, 1] = 1.0 - uvs[:, 1]
        return _Primitive(positions, faces, normals, uvs, colors, material)

    def _place(self, primitive: _Primitive, transform: np.ndarray) -> None:
        """The part one node makes of a primitive (fresh arrays and material per part)."""
        if len(primitive.faces) == 0:
            if len(primitive.positions):
                self.result.non_surfaces.append("a point cloud")
            return
        material = color = None
        if primitive.material is not None:
            material, color = self._material(primitive.material)
        normals = None if primitive.normals is None else \
            primitive.normals.astype(np.float64)
        vertices, faces, normals = moved(self.name, transform,
                                         primitive.positions.astype(np.float64),
                                         primitive.faces.copy(), normals)
        self.result.parts.append(Part(
            vertices, faces, normals, None if primitive.uvs is None else primitive.uvs.copy(),
            None if primitive.colors is None else primitive.colors.copy(), None, None, color,
            None, material))

    @staticmethod
    def _per_vertex(values: np.ndarray, count: int) -> np.ndarray:
        if len(values) != count:  # trimesh drops these its own way
            raise _Outside
        return values

    def _material(self, number: int) -> tuple[Any, tuple[float, float, float, float] | None]:
        """A fresh ``Material`` (one per part, as trimesh's path makes) and the flat colour,
        made from the fields trimesh's PBRMaterial keeps, through the same functions."""
        definition = self.document["materials"][number]
        pbr = definition.get("pbrMetallicRoughness", {})
        factor = None
        if "baseColorFactor" in pbr:  # trimesh keeps it in 8 bits (``_with_samplers`` exact)
            rgba = np.array(pbr["baseColorFactor"], dtype=np.float64)
            rgba[~np.isfinite(rgba)] = 0.0
            factor = np.clip(rgba * 255.0, 0.0, 255.0).round().astype(np.uint8)
        mode = definition.get("alphaMode")
        cutoff = definition.get("alphaCutoff")
        like_trimesh = SimpleNamespace(
            name=definition.get("name"), baseColorFactor=factor, baseColorTexture=None,
            image=None, alphaMode=None if mode is None else str(mode).upper().strip(),
            alphaCutoff=None if cutoff is None else float(cutoff),
            doubleSided=bool(definition.get("doubleSided", False)))
        _, _, color = material_info(self.name, like_trimesh)
        material, _ = material_of(self.name, like_trimesh, None, None, color, None,
                                  self.result.warnings)
        if material is not None:
            material.texture_name = None
        return material, color
