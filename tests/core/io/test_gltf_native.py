"""celviewer's own glTF reading (``gltf_native``) against trimesh's, and which one reads what.

Every document ``read_native`` takes must come out as the trimesh path makes it (vertices,
faces, normals, uvs, colours within 1/255, materials, warnings, part order); every other
document must go to the trimesh path; and a cold still of a GLB must not import trimesh.
Normalized integer attributes are compared with the same values written as floats (trimesh
keeps the raw integers of normalized ones, against glTF).
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hostilefixtures import glb
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from celviewer.core.io import gltf, gltf_native
from celviewer.core.io.scene import Loaded

from paths import DATA

_DTYPES = {5121: "<u1", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
_MAX = {5121: 255, 5123: 65535}


class Document:
    """A glTF document under construction, its buffer and the accessors it holds."""

    def __init__(self) -> None:
        self.blob = bytearray()
        self.doc: dict[str, Any] = {
            "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": []}], "nodes": [],
            "meshes": [], "materials": [], "accessors": [], "bufferViews": [],
            "buffers": [{"byteLength": 0}]}

    def _view(self, data: bytes, stride: int | None) -> int:
        self.blob += b"\0" * (-len(self.blob) % 4)
        view: dict[str, Any] = {"buffer": 0, "byteOffset": len(self.blob),
                                "byteLength": len(data)}
        if stride:
            view["byteStride"] = stride
        self.blob += data
        self.doc["bufferViews"].append(view)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, values: np.ndarray, component: int, kind: str, *,
                 normalized: bool = False, stride: int | None = None) -> int:
        """An accessor holding ``values`` (already integers for an integer component), each
        element ``stride`` bytes apart where given (the rest of each stride is junk)."""
        data = np.asarray(values).astype(_DTYPES[component]).reshape(len(values), -1)
        element = data.itemsize * data.shape[1]
        raw = data.tobytes()
        if stride:
            rows = bytearray(b"\xab" * (stride * len(data)))
            for i in range(len(data)):
                rows[i * stride:i * stride + element] = raw[i * element:(i + 1) * element]
            raw = bytes(rows)
        accessor: dict[str, Any] = {"bufferView": self._view(raw, stride),
                                    "componentType": component, "count": len(data),
                                    "type": kind}
        if normalized:
            accessor["normalized"] = True
        self.doc["accessors"].append(accessor)
        return len(self.doc["accessors"]) - 1

    def interleaved(self, columns: list[tuple[np.ndarray, str]]) -> list[int]:
        """Float accessors sharing one strided buffer view, each at its own byteOffset."""
        widths = [np.asarray(values).reshape(len(values), -1).shape[1] for values, _ in columns]
        stride = 4 * sum(widths)
        count = len(columns[0][0])
        rows = np.concatenate([np.asarray(v, "<f4").reshape(count, -1) for v, _ in columns],
                              axis=1)
        view = self._view(rows.tobytes(), stride)
        indices, offset = [], 0
        for (_, kind), width in zip(columns, widths, strict=True):
            self.doc["accessors"].append({"bufferView": view, "byteOffset": offset,
                                          "componentType": 5126, "count": count,
                                          "type": kind})
            indices.append(len(self.doc["accessors"]) - 1)
            offset += 4 * width
        return indices

    def add(self, key: str, item: dict[str, Any]) -> int:
        self.doc[key].append(item)
        return len(self.doc[key]) - 1

    def write(self, path: Path, how: str = "glb") -> Path:
        """The document as a GLB, a .gltf with a data URI, or a .gltf with a .bin beside."""
        document = json.loads(json.dumps(self.doc))
        document["buffers"][0]["byteLength"] = len(self.blob)
        if not document["materials"]:
            del document["materials"]
        if how == "glb":
            path = path.with_suffix(".glb")
            path.write_bytes(glb(document, bytes(self.blob)))
            return path
        path = path.with_suffix(".gltf")
        if how == "data":
            document["buffers"][0]["uri"] = ("data:application/octet-stream;base64,"
                                             + base64.b64encode(self.blob).decode())
        else:
            (path.parent / f"{path.stem}.bin").write_bytes(bytes(self.blob))
            document["buffers"][0]["uri"] = f"{path.stem}.bin"
        path.write_text(json.dumps(document))
        return path


def _read(path: Path) -> Loaded:
    return gltf._read_glb(path) if path.suffix == ".glb" else gltf._read_gltf(path)


def read_natively(path: Path, monkeypatch: pytest.MonkeyPatch) -> Loaded:
    """The file read by ``read_native``; fails if the trimesh path is asked."""
    with monkeypatch.context() as patch:
        def refused(*_: object, **__: object) -> None:
            raise AssertionError(f"{path.name} went to the trimesh path")

        patch.setattr(gltf, "read_with_trimesh", refused)
        return _read(path)


def read_by_trimesh(path: Path, monkeypatch: pytest.MonkeyPatch) -> Loaded:
    with monkeypatch.context() as patch:
        patch.setattr(gltf, "read_native", lambda *_, **__: None)
        return _read(path)


def went_to_trimesh(path: Path, monkeypatch: pytest.MonkeyPatch) -> bool:
    calls = []
    original = gltf.read_with_trimesh
    with monkeypatch.context() as patch:
        def spy(*args: Any, **kwargs: Any) -> Loaded:
            calls.append(args)
            return original(*args, **kwargs)

        patch.setattr(gltf, "read_with_trimesh", spy)
        with contextlib.suppress(Exception):  # a broken file: only the path taken matters
            _read(path)
    return bool(calls) and gltf_native.read_native(path, path.suffix != ".gltf") is None


def _material_fields(part: Any) -> tuple[Any, ...] | None:
    m = part.material
    if m is None:
        return None
    return (m.name, m.color, m.alpha_mode, m.alpha_cutoff, m.double_sided, m.texture_name,
            m.index, m.emissive, m.wrap, m.filter, m.uv_scale, m.uv_offset, sorted(m.maps))


def assert_same(native: Loaded, reference: Loaded) -> None:
    assert len(native.parts) == len(reference.parts)
    assert native.warnings == reference.warnings
    assert native.non_surfaces == reference.non_surfaces
    assert native.kind == reference.kind
    for ours, theirs in zip(native.parts, reference.parts, strict=True):
        np.testing.assert_allclose(ours.vertices, theirs.vertices, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(ours.faces, theirs.faces)
        for name in ("normals", "uvs", "tangents"):
            a, b = getattr(ours, name), getattr(theirs, name)
            assert (a is None) == (b is None), name
            if a is not None:
                np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-6, err_msg=name)
        assert (ours.colors is None) == (theirs.colors is None)
        if ours.colors is not None:
            np.testing.assert_allclose(ours.colors, theirs.colors, atol=1 / 255)
        assert ours.material_color == theirs.material_color
        assert ours.image is None and theirs.image is None
        assert _material_fields(ours) == _material_fields(theirs)


# --- generated documents covering each feature -------------------------------------------

_CUBE = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
_CUBE_FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def _quantised(values: np.ndarray, component: int) -> tuple[np.ndarray, np.ndarray]:
    """(what is stored, the floats it means) for ``values`` in 0..1 in ``component``."""
    if component == 5126:
        stored = np.asarray(values, np.float32)
        return stored, stored
    stored = np.round(np.asarray(values) * _MAX[component])
    return stored, (stored / _MAX[component]).astype(np.float32)


def feature_document(uv_component: int = 5126, color_component: int = 5126,
                     color_kind: str = "VEC4", index_component: int = 5125,
                     stride: int | None = None, as_float: bool = False) -> Document:
    """Two roots: a transformed parent (matrix) with a TRS child and a mirrored grandchild
    all showing one mesh (instancing) of three primitives: indexed with uvs, colours and a
    MASK material; unindexed with interleaved normals and a BLEND, double-sided material;
    and one without a material (its uvs dropped, as trimesh drops them). ``as_float``
    writes every normalized attribute as the floats it means (trimesh's reference)."""
    rng = np.random.default_rng(7)
    d = Document()
    width = 4 if color_kind == "VEC4" else 3
    uv_stored, uv_meant = _quantised(rng.random((8, 2)), uv_component)
    color_stored, color_meant = _quantised(rng.random((8, width)), color_component)

    def attribute(stored: np.ndarray, meant: np.ndarray, component: int, kind: str) -> int:
        if as_float or component == 5126:
            return d.accessor(meant, 5126, kind, stride=stride)
        return d.accessor(stored, component, kind, normalized=True, stride=stride)

    first = {"POSITION": d.accessor(_CUBE, 5126, "VEC3", stride=stride),
             "NORMAL": d.accessor(_CUBE / np.sqrt(3), 5126, "VEC3", stride=stride),
             "TEXCOORD_0": attribute(uv_stored, uv_meant, uv_component, "VEC2"),
             "COLOR_0": attribute(color_stored, color_meant, color_component, color_kind)}
    indices = d.accessor(_CUBE_FACES.reshape(-1, 1), index_component, "SCALAR")
    soup = _CUBE[_CUBE_FACES[:4].reshape(-1)] * 0.5 + 3.0
    position, normal = d.interleaved([(soup, "VEC3"), (np.tile([0.0, 0.0, 1.0], (12, 1)),
                                                       "VEC3")])
    d.add("materials", {"name": "cut", "alphaMode": "MASK", "alphaCutoff": 0.25,
                        "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.2, 0.1, 0.6],
                                                 "metallicFactor": 0.0}})
    d.add("materials", {"alphaMode": "BLEND", "doubleSided": True,
                        "emissiveFactor": [0.1, 0.0, 0.0],
                        "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 0.5]}})
    bare = d.accessor(_CUBE + np.array([0.0, 5.0, 0.0]), 5126, "VEC3")
    bare_uv = d.accessor(rng.random((8, 2)), 5126, "VEC2")
    mesh = d.add("meshes", {"name": "thing", "primitives": [
        {"attributes": first, "indices": indices, "material": 0},
        {"attributes": {"POSITION": position, "NORMAL": normal}, "material": 1, "mode": 4},
        {"attributes": {"POSITION": bare, "TEXCOORD_0": bare_uv}, "indices": indices}]})
    lone = d.add("meshes", {"primitives": [{"attributes": {"POSITION": bare}, "indices": indices,
                                            "material": 1}]})
    turn = [0.0, np.sin(0.4), 0.0, np.cos(0.4)]
    grandchild = d.add("nodes", {"mesh": mesh, "scale": [-1.0, 1.0, 2.0],
                                 "translation": [0.0, 1.0, 0.0]})
    child = d.add("nodes", {"name": "child", "mesh": mesh, "translation": [1.0, 2.0, 3.0],
                            "rotation": turn, "scale": [1.0, 0.5, 2.0],
                            "children": [grandchild]})
    matrix = np.eye(4)
    matrix[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    matrix[:3, 3] = [4.0, 0.0, -2.0]
    parent = d.add("nodes", {"matrix": matrix.T.reshape(-1).tolist(), "children": [child],
                             "translation": [0.0, 0.0, 1.0]})
    other = d.add("nodes", {"mesh": lone, "rotation": [0.3, 0.1, 0.0, 0.9]})
    d.doc["scenes"][0]["nodes"] = [parent, other]
    return d


@pytest.mark.parametrize("how", ["glb", "data", "bin"])
@pytest.mark.parametrize(("uv", "color", "kind", "index", "stride"), [
    (5126, 5126, "VEC4", 5125, None),
    (5121, 5121, "VEC4", 5121, 16),
    (5123, 5123, "VEC3", 5123, 20),
    (5126, 5121, "VEC3", 5125, 28),
])
def test_native_read_equals_trimesh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, how: str,
                                    uv: int, color: int, kind: str, index: int,
                                    stride: int | None) -> None:
    document = feature_document(uv, color, kind, index, stride)
    path = document.write(tmp_path / "native", how)
    reference_folder = tmp_path / "reference"
    reference_folder.mkdir()
    reference = feature_document(uv, color, kind, index, stride, as_float=True).write(
        reference_folder / "native", how)
    native = read_natively(path, monkeypatch)
    assert len(native.parts) == 7 and any(p.uvs is not None for p in native.parts)
    assert_same(native, read_by_trimesh(reference, monkeypatch))


def test_scene_choice_and_unnamed_material(tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """The default scene (not the first), and a single unnamed material: trimesh's name for
    it is replaced by the document's (``_with_samplers``) on both paths."""
    d = Document()
    cube = d.accessor(_CUBE, 5126, "VEC3")
    faces = d.accessor(_CUBE_FACES.reshape(-1, 1), 5123, "SCALAR")
    d.add("materials", {"pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.3, 0.9, 1.0]}})
    mesh = d.add("meshes", {"primitives": [{"attributes": {"POSITION": cube}, "indices": faces,
                                            "material": 0}]})
    d.add("nodes", {"mesh": mesh})
    d.add("nodes", {"mesh": mesh, "translation": [5.0, 0.0, 0.0]})
    d.doc["scenes"] = [{"nodes": [0]}, {"nodes": [1, 0]}]
    d.doc["scene"] = 1
    path = d.write(tmp_path / "scenes")
    native = read_natively(path, monkeypatch)
    assert [round(float(p.vertices[:, 0].mean())) for p in native.parts] == [0, 5]
    assert native.parts[0].material.name == "material0"
    assert_same(native, read_by_trimesh(path, monkeypatch))
    del d.doc["scene"]  # none named: the first, as trimesh reads it
    path = d.write(tmp_path / "first")
    assert_same(read_natively(path, monkeypatch), read_by_trimesh(path, monkeypatch))


_quaternions = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
    lambda q: sum(c * c for c in q) > 0.01)
_scales = st.lists(st.sampled_from([-2.0, -1.0, 0.5, 1.0, 3.0]), min_size=3, max_size=3)
_offsets = st.lists(st.floats(-3, 3), min_size=3, max_size=3)


def _affine(parts: tuple[list[float], list[float], list[float]]) -> list[float]:
    """A column-major matrix of a rotation, a scale (mirrors too) and an offset: invertible
    well enough that both readers' rounding agrees on mirrors and normals."""
    quaternion, scale, offset = parts
    matrix = gltf_native._rotation(*quaternion) @ np.diag([*scale, 1.0])
    matrix[:3, 3] = offset
    return [float(v) for v in matrix.T.reshape(-1)]


_transforms = st.fixed_dictionaries({}, optional={
    "translation": _offsets, "rotation": _quaternions, "scale": _scales,
    "matrix": st.tuples(_quaternions, _scales, _offsets).map(_affine)})


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(tree=st.lists(st.tuples(st.integers(0, 20), _transforms), min_size=1, max_size=7))
def test_node_trees_like_trimesh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                 tree: list[tuple[int, dict[str, Any]]]) -> None:
    """Random node trees (each node the child of an earlier one, or a root), each node's
    transform a random matrix and/or TRS with mirrors, every node showing one mesh: the parts
    and their order as trimesh's depth-first walk makes them."""
    d = Document()
    cube = d.accessor(_CUBE, 5126, "VEC3")
    normals = d.accessor(_CUBE / np.sqrt(3), 5126, "VEC3")
    faces = d.accessor(_CUBE_FACES.reshape(-1, 1), 5125, "SCALAR")
    mesh = d.add("meshes", {"primitives": [{"attributes": {"POSITION": cube, "NORMAL": normals},
                                            "indices": faces}]})
    for number, (parent, transform) in enumerate(tree):
        d.add("nodes", {"mesh": mesh, **transform})
        if number and parent % (number + 1) < number:
            d.doc["nodes"][parent % (number + 1)].setdefault("children", []).append(number)
        else:
            d.doc["scenes"][0]["nodes"].append(number)
    path = d.write(tmp_path / "tree")
    native = gltf_native.read_native(path, True)
    assert native is not None
    assert_same(native, read_by_trimesh(path, monkeypatch))


def _strip_textures(document: dict[str, Any]) -> None:
    """A real asset's document without its images, tangents and cameras: what
    ``read_native`` reads."""
    for key in ("images", "textures", "samplers", "extensionsUsed", "cameras"):
        document.pop(key, None)
    for node in document.get("nodes", []):
        node.pop("camera", None)
    for material in document.get("materials", []):
        for key in ("normalTexture", "occlusionTexture", "emissiveTexture", "extensions"):
            material.pop(key, None)
        pbr = material.get("pbrMetallicRoughness", {})
        for key in ("baseColorTexture", "metallicRoughnessTexture"):
            pbr.pop(key, None)
    for mesh in document.get("meshes", []):
        for primitive in mesh["primitives"]:
            primitive["attributes"].pop("TANGENT", None)


@pytest.mark.parametrize("asset", ["flighthelmet/FlightHelmet.gltf",
                                   "alphablend/AlphaBlendModeTest.glb"])
def test_real_assets_without_their_textures(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                            asset: str) -> None:
    source = DATA / "gltf" / asset
    assert went_to_trimesh(source, monkeypatch)  # as shipped: textured, trimesh's
    if source.suffix == ".glb":
        data = source.read_bytes()
        length = int.from_bytes(data[12:16], "little")
        document = json.loads(data[20:20 + length])
        _strip_textures(document)
        text = json.dumps(document).encode()
        text += b" " * (-len(text) % 4)
        rest = data[20 + length:]
        body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
        path = tmp_path / source.name
        path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
    else:
        document = json.loads(source.read_text())
        _strip_textures(document)
        path = tmp_path / source.name
        path.write_text(json.dumps(document))
        for buffer in document["buffers"]:
            shutil.copyfile(source.parent / buffer["uri"], tmp_path / buffer["uri"])
    native = read_natively(path, monkeypatch)
    assert len(native.parts) >= 5
    assert_same(native, read_by_trimesh(path, monkeypatch))


# --- what goes to trimesh -----------------------------------------------------------------

def _small(edit: Any) -> Document:
    d = Document()
    cube = d.accessor(_CUBE, 5126, "VEC3")
    faces = d.accessor(_CUBE_FACES.reshape(-1, 1), 5125, "SCALAR")
    d.add("meshes", {"primitives": [{"attributes": {"POSITION": cube}, "indices": faces}]})
    d.add("nodes", {"mesh": 0})
    d.doc["scenes"][0]["nodes"] = [0]
    edit(d)
    return d


def _set(path: str, value: Any) -> Any:
    def edit(d: Document) -> None:
        *keys, last = path.split("/")
        target: Any = d.doc
        for key in keys:
            target = target[int(key)] if key.isdigit() else target[key]
        target[last] = value
    return edit


@pytest.mark.parametrize("edit", [
    _set("meshes/0/primitives/0/mode", 1),  # lines
    _set("meshes/0/primitives/0/mode", 5),  # a triangle strip
    _set("meshes/0/primitives/0/attributes/TANGENT", 0),
    _set("meshes/0/primitives/0/attributes/JOINTS_0", 0),
    _set("meshes/0/primitives/0/targets", [{"POSITION": 0}]),
    _set("meshes/0/primitives/0/extensions", {"KHR_draco_mesh_compression": {}}),
    _set("nodes/0/skin", 0),
    _set("nodes/0/camera", 0),
    _set("accessors/0/sparse", {"count": 0}),
    _set("extensionsUsed", ["KHR_lights_punctual"]),
    _set("extensions", {"VRMC_vrm": {}}),
    _set("images", [{"uri": "a.png"}]),
    _set("scenes/0/nodes", [0, 0]),  # a node twice: trimesh's graph keeps it once
    _set("accessors/0/componentType", 5123),  # integer positions (quantization)
    _set("asset/version", "1.0"),
    _set("bufferViews/0/byteStride", 0),
    lambda d: d.add("meshes", {"primitives": [{"attributes": {}}]}),  # no node shows it
], ids=["lines", "strip", "tangents", "joints", "morph", "draco", "skin", "camera", "sparse",
        "extension", "vrm", "images", "node-twice", "integer-positions", "version",
        "stride-zero", "unused-broken-mesh"])
def test_documents_outside_the_scope_go_to_trimesh(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch,
                                                   edit: Any) -> None:
    path = _small(edit).write(tmp_path / "odd")
    assert went_to_trimesh(path, monkeypatch)


def test_a_plain_document_does_not(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The control for the test above: the same document unedited is read natively."""
    path = _small(lambda d: None).write(tmp_path / "plain")
    assert not went_to_trimesh(path, monkeypatch)


@pytest.mark.parametrize("asset", ["gltf/fox/Fox.glb",
                                   "gltf/texturetransform/TextureTransformTest.gltf",
                                   "vrm/three_vrm_mtoon_cube_gltf/cube_mtoon_packed.glb"])
def test_real_textured_skinned_and_vrm_assets_go_to_trimesh(
        asset: str, monkeypatch: pytest.MonkeyPatch) -> None:
    assert went_to_trimesh(DATA / asset, monkeypatch)


def test_a_buffer_outside_the_folder_goes_to_trimesh(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """Its error stays trimesh's path's sentence: the buffer is outside the folder."""
    folder = tmp_path / "model"
    folder.mkdir()
    path = _small(lambda d: None).write(folder / "outside", "bin")
    (folder / "outside.bin").rename(tmp_path / "outside.bin")
    document = json.loads(path.read_text())
    document["buffers"][0]["uri"] = "../outside.bin"
    path.write_text(json.dumps(document))
    assert gltf_native.read_native(path, False) is None
    from celviewer.core.errors import MeshLoadError

    with pytest.raises(MeshLoadError, match="outside its folder"):
        gltf._read_gltf(path)


# --- the cold still ---------------------------------------------------------------------

def test_a_cold_glb_still_imports_neither_trimesh_nor_scipy(tmp_path: Path) -> None:
    """The whole ``celviewer render`` of an untextured GLB, in a fresh process, with the
    modules it imported listed at exit."""
    path = feature_document().write(tmp_path / "still")
    script = ("import atexit, runpy, sys\n"
              "atexit.register(lambda: print('MODULES', sorted({m.split('.')[0] for m in "
              "sys.modules if m.split('.')[0] in ('trimesh', 'scipy')})))\n"
              f"sys.argv = ['celviewer', 'render', {str(path)!r}, '-o', "
              f"{str(tmp_path / 'still.png')!r}, '--size', '64x48']\n"
              "runpy.run_module('celviewer', run_name='__main__')\n")
    env = {**os.environ, "CELVIEWER_CACHE": "off"}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          env=env, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "still.png").stat().st_size > 0
    assert "MODULES []" in done.stdout, done.stdout


def test_a_buffer_file_is_recorded_as_the_trimesh_path_records_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The prepared-mesh cache trusts an entry only while the files read for it hold what
    they held: the .bin beside a .gltf must be among them on the native path too."""
    from celviewer.core.io.inputs import recording_inputs

    path = _small(lambda d: None).write(tmp_path / "beside", "bin")
    with recording_inputs() as native:
        read_natively(path, monkeypatch)
    with recording_inputs() as reference:
        read_by_trimesh(path, monkeypatch)
    assert str(tmp_path / "beside.bin") in native.read
    assert native.as_list() == reference.as_list()
