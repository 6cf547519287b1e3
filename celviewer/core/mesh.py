"""Meshes: read a file into a normalised ``SourceMesh``, then build the ``RenderMesh`` to draw.

Reading goes through one loader table (extension -> reader). Every reader uses trimesh with
``process=False`` (trimesh's processing merges vertices and validates faces, which costs about as
much as parsing again; we weld once ourselves), flattens scenes applying their node transforms,
and hands back plain numpy "parts" that are concatenated here. Everything a user can get wrong
with a file becomes a ``MeshLoadError`` with one sentence that names the file.

Building is vectorised numpy/scipy: a few sorts over the 3F half-edges, bincounts and one
connected-components pass restricted to the corners near a crease, so it stays a small fraction
of the parse time on multi-million-triangle meshes.
"""

from __future__ import annotations

import functools
import io
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError, first_line
from celviewer.core.outline import face_planes
from celviewer.core.preflight import check_mesh_file, gltf_json_problem, texture_size_problem

# trimesh (about 0.7 s to import) and scipy are imported when a mesh is first read or built, so
# the window can list SUPPORTED_EXTENSIONS at start-up without paying for them.

# --- public data -------------------------------------------------------------------------------


@dataclass
class SourceMesh:
    """What was read from disk, normalised into the unit sphere.

    ``positions`` are centred on the bounding-box centre and scaled so the farthest vertex is at
    radius 1: ``original = positions / scale + center``. Vertices no face uses are dropped.
    ``uvs`` follow the OpenGL convention (v = 0 at the bottom of the image); ``texture`` rows are
    top-first as stored in the image file, so the renderer flips it on upload. ``warnings`` holds
    one sentence per thing that was read but cannot be shown (extra textures, a missing image).
    """

    name: str
    path: str
    positions: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    uvs: np.ndarray | None
    colors: np.ndarray | None
    texture: np.ndarray | None
    texture_name: str | None
    center: np.ndarray
    scale: float
    warnings: list[str] = field(default_factory=list)


@dataclass
class RenderMesh:
    """What the GPU draws; see ``build_render_mesh`` for how each array is made.

    Arrays may be shared with ``source`` (positions, uvs, colours, faces, texture when nothing
    was split or welded): treat both as read-only.
    """

    name: str
    positions: np.ndarray
    normals: np.ndarray
    smooth_normals: np.ndarray
    uvs: np.ndarray | None
    colors: np.ndarray | None
    texture: np.ndarray | None
    faces: np.ndarray
    adjacency: np.ndarray
    #: (F, 4) float32 face planes and (F, 3) int32 neighbour faces (-1: none of the same
    #: winding), for finding the triangles that can draw an outline (core/outline.py).
    face_planes: np.ndarray
    neighbours: np.ndarray
    source: SourceMesh

    @property
    def triangle_count(self) -> int:
        return len(self.faces)

    @property
    def vertex_count(self) -> int:
        return len(self.positions)


# --- reading: the loader table -----------------------------------------------------------------


@dataclass
class _Part:
    """One mesh of a file (a scene node), already moved by its node transform."""

    vertices: np.ndarray  # (n, 3) float64
    faces: np.ndarray  # (m, 3) int64 into vertices
    normals: np.ndarray | None  # (n, 3) from the file
    uvs: np.ndarray | None  # (n, 2) float32
    colors: np.ndarray | None  # (n, 4) float32
    image: Any | None  # PIL image of the base-colour texture
    image_name: str | None
    material_color: tuple[float, float, float, float] | None
    # what tells textures apart: the file name, or the image object for embedded ones
    image_key: str | None = None


@dataclass
class _Loaded:
    parts: list[_Part] = field(default_factory=list)
    non_surfaces: list[str] = field(default_factory=list)  # "a point cloud", "a line set"
    warnings: list[str] = field(default_factory=list)


_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tga", ".tif", ".tiff", ".gif", ".webp")


def _resolver(path: Path) -> Any:
    """A trimesh file resolver for ``path`` (see ``_resolver_class``)."""
    return _resolver_class()(str(path))


@functools.cache
def _resolver_class() -> type:
    """A trimesh file resolver that remembers what it could not find and re-encodes MTL files.

    trimesh swallows a missing MTL or texture silently; recording the names lets us tell the user.
    MTL text that is not UTF-8 would make trimesh reach for ``charset_normalizer`` (not installed)
    and drop every material, so it is handed over re-encoded from Latin-1.
    Only files in the mesh's folder (and below it) are read: a file the user opened must not make
    celviewer read others elsewhere (``../secret.bin``, ``/etc/passwd``); such names are recorded
    in ``outside``. (trimesh still tries the bare file name inside the folder first, which finds
    textures that an exporter named by an absolute path on its own machine.) trimesh's fallback
    of reading ``model.gltf`` when a .gltf file is not JSON is refused too (``not_json``), and
    images too large to decode safely are not handed over (``too_large``).
    """
    from trimesh.resolvers import FilePathResolver

    class RecordingResolver(FilePathResolver):
        def __init__(self, source: str) -> None:
            super().__init__(source, allow_anywhere=False)
            self.missing: list[str] = []
            self.undecodable: list[str] = []
            self.outside: list[str] = []
            self.too_large: list[tuple[str, str]] = []
            self.not_json = False

        def get(self, name: str) -> bytes:
            if name == "model.gltf":  # only ever asked for when the picked file is not JSON
                self.not_json = True
                raise FileNotFoundError(name)
            try:
                data = super().get(name)
            except ValueError:  # trimesh: the name escapes the folder
                self.outside.append(name.strip())
                raise
            except Exception:
                self.missing.append(name.strip())
                raise
            lower = name.strip().lower()
            if lower.endswith(".mtl"):
                try:
                    data.decode("utf-8")
                except UnicodeDecodeError:
                    data = data.decode("latin-1").encode("utf-8")
            elif lower.endswith(_IMAGE_SUFFIXES):
                try:
                    from PIL import Image

                    # header only: cheap, and trimesh hides failures
                    problem = texture_size_problem(*Image.open(io.BytesIO(data)).size)
                except Image.DecompressionBombError:
                    problem = "is far too large an image to decode safely"
                except Exception:
                    self.undecodable.append(name.strip())
                    problem = None
                if problem:
                    self.too_large.append((name.strip(), problem))
                    raise ValueError(f"{name} {problem}")
            return data

    return RecordingResolver


def _format_label(file_type: str) -> str:
    """"an OBJ file", "a glTF file": for messages."""
    label = {"gltf": "glTF", "glb": "GLB"}.get(file_type, file_type.upper())
    return f"{'an' if label[0] in 'AEIOS' else 'a'} {label} file"


def _describe(error: BaseException) -> str:
    text = first_line(error, "")
    text = text if len(text) <= 120 else text[:117] + "..."
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def _binary_stl_problem(path: Path) -> str | None:
    """Why a file is not a complete binary STL, if its header says it is one."""
    try:
        size = path.stat().st_size
        with path.open("rb") as handle:
            head = handle.read(84)
    except OSError:
        return None
    if len(head) < 84:
        return f"it is {size} bytes, shorter than the 84-byte header of a binary STL"
    count = int(np.frombuffer(head[80:84], dtype="<u4")[0])
    expected = 84 + 50 * count
    if size < expected:
        return (f"its header announces {count} triangles ({expected} bytes) but the file is "
                f"{size} bytes")
    return None


def _load_scene(name: str, file_obj: Any, file_type: str, resolver: Any,
                path: Path | None = None) -> Any:
    import trimesh

    try:
        # corrupt numbers make trimesh's own arithmetic warn; the checks here report them
        with np.errstate(all="ignore"):
            return trimesh.load_scene(file_obj, file_type=file_type, resolver=resolver,
                                      process=False)
    except MemoryError:
        raise MeshLoadError(name, "is too large to load into memory") from None
    except Exception as error:
        # a missing MTL or texture never stops trimesh; a missing buffer (glTF .bin) does
        outside = [m for m in getattr(resolver, "outside", [])
                   if m and not m.lower().endswith((".mtl", *_IMAGE_SUFFIXES))]
        if outside:
            raise MeshLoadError(name, f"refers to {outside[0]}, which is outside its folder; "
                                f"celviewer reads only files in the folder of the file you "
                                f"opened (or below it)") from None
        if getattr(resolver, "not_json", False) and path is not None:
            raise MeshLoadError(name, f"is not a valid glTF file; its text is not JSON "
                                f"({gltf_json_problem(path)})") from None
        missing = [m for m in getattr(resolver, "missing", [])
                   if m and not m.lower().endswith((".mtl", *_IMAGE_SUFFIXES))]
        if missing:
            raise MeshLoadError(name, f"refers to {missing[0]}, which was not found "
                                f"next to it") from None
        message = str(error)
        if isinstance(error, IndexError) or "outside the range" in message:
            # trimesh indexes its vertex array with the face indices as read
            raise MeshLoadError(name, "has faces that refer to vertices that do not exist "
                                "(indices out of range)") from None
        if isinstance(error, (UnicodeDecodeError, ImportError)):
            # trimesh fell back to decoding binary data as text (and to charset_normalizer)
            if file_type == "stl" and path is not None:
                problem = _binary_stl_problem(path)
                if problem:
                    raise MeshLoadError(name, f"is not a complete STL file; {problem}") from None
            raise MeshLoadError(name, f"could not be read as {_format_label(file_type)}; "
                                f"it is neither valid text nor a valid binary file") from None
        raise MeshLoadError(name, f"could not be read as {_format_label(file_type)}; it "
                            f"looks truncated or corrupt ({_describe(error)})") from None


def _read_with_trimesh(path: Path, file_type: str) -> _Loaded:
    resolver = _resolver(path)
    scene = _load_scene(path.name, str(path), file_type, resolver, path)
    loaded = _scene_parts(path.name, scene)
    _resolver_warnings(path.name, resolver, loaded)
    return loaded


def _read_obj(path: Path) -> _Loaded:
    """OBJ: decoded here so a file that is not UTF-8 (Latin-1 comments or names are common)
    still loads; trimesh would otherwise need ``charset_normalizer``, which is not installed."""
    try:
        data = path.read_bytes()
    except OSError as error:
        raise MeshLoadError(path.name, f"cannot be read ({error.strerror})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    del data
    resolver = _resolver(path)
    scene = _load_scene(path.name, _TextFile(text), "obj", resolver, path)
    loaded = _scene_parts(path.name, scene)
    if not loaded.parts and loaded.non_surfaces and _has_obj_lines(text):
        loaded.non_surfaces[0] = "a line set"
    del text
    _resolver_warnings(path.name, resolver, loaded)
    return loaded


class _TextFile:
    """The least file-like object trimesh's OBJ reader needs: ``read()`` hands over the decoded
    text itself. ``io.StringIO`` would copy 50 MB of text twice, which costs a third of a
    second on a million-triangle OBJ."""

    def __init__(self, text: str) -> None:
        self._text = text

    def read(self, *_: Any) -> str:
        text, self._text = self._text, ""
        return text


def _has_obj_lines(text: str) -> bool:
    return text.startswith("l ") or "\nl " in text


def _read_ply(path: Path) -> _Loaded:
    """PLY, plus faces stored as a ``tristrips`` element (trimesh reads those as a point cloud)."""
    resolver = _resolver(path)
    scene = _load_scene(path.name, str(path), "ply", resolver, path)
    loaded = _scene_parts(path.name, scene)
    if not loaded.parts:
        for geometry in scene.geometry.values():
            part = _tristrip_part(path.name, geometry)
            if part is not None:
                loaded.parts.append(part)
                loaded.non_surfaces.clear()
    _resolver_warnings(path.name, resolver, loaded)
    return loaded


def _tristrip_part(name: str, geometry: Any) -> _Part | None:
    raw = getattr(geometry, "metadata", {}).get("_ply_raw") or {}
    strips = raw.get("tristrips")
    if not strips or "vertex" not in raw:
        return None
    try:
        data = strips["data"]
        field_name = next(iter(strips["properties"]))
        rows = data[field_name]
        if rows.dtype.names:  # binary: (count, values) records
            indices = np.concatenate([np.asarray(r[1], dtype=np.int64).ravel() for r in rows])
        else:  # ascii: one object array per strip
            indices = np.concatenate([np.asarray(r, dtype=np.int64).ravel() for r in rows])
        vertex = raw["vertex"]["data"]
        vertices = np.column_stack([np.asarray(vertex[c], dtype=np.float64) for c in "xyz"])
    except Exception as error:
        raise MeshLoadError(name, f"has triangle strips that could not be read "
                            f"({_describe(error)})") from None
    faces = _strips_to_triangles(indices)
    return _Part(vertices, faces, None, None, None, None, None, None)


def _strips_to_triangles(indices: np.ndarray) -> np.ndarray:
    """Triangle strips (``-1`` restarts a strip) to triangles, with the strip's alternating
    winding undone and the degenerate triangles that stitch strips together dropped."""
    n = len(indices)
    if n < 3:
        return np.zeros((0, 3), dtype=np.int64)
    is_restart = indices < 0
    # position of each index inside its strip, to know which triangles are flipped
    strip_start = np.maximum.accumulate(np.where(is_restart, np.arange(n) + 1, 0))
    local = np.arange(n) - strip_start
    tri = np.column_stack([indices[:-2], indices[1:-1], indices[2:]])
    odd = (local[:-2] % 2) == 1
    tri[odd] = tri[odd][:, [1, 0, 2]]
    valid = ((tri >= 0).all(axis=1) & (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2])
             & (tri[:, 0] != tri[:, 2]))
    return tri[valid]


def _resolver_warnings(name: str, resolver: Any, loaded: _Loaded) -> None:
    shown = {p.image_name for p in loaded.parts if p.image is not None}
    for outside in dict.fromkeys(resolver.outside):
        if outside.lower().endswith(".mtl"):
            loaded.warnings.append(f"{name}: its material file {outside} is outside the mesh's "
                                   f"folder, so it was not read and the mesh is shown without "
                                   f"its materials.")
        else:
            loaded.warnings.append(f"{name}: its texture {outside} is outside the mesh's folder, "
                                   f"so it was not read and the mesh is shown without it (attach "
                                   f"it yourself to use it).")
    for image, problem in dict.fromkeys(resolver.too_large):
        loaded.warnings.append(f"{name}: its texture {image} {problem}, so the mesh is shown "
                               f"without it.")
    for missing in dict.fromkeys(resolver.missing):
        what = "material file" if missing.lower().endswith(".mtl") else "file"
        if missing.lower().endswith(_IMAGE_SUFFIXES):
            what = "texture"
        loaded.warnings.append(f"{name}: its {what} {missing} was not found, so it is shown "
                               f"without it.")
    for bad in dict.fromkeys(resolver.undecodable):
        if bad not in shown:
            loaded.warnings.append(f"{name}: its texture {bad} is not a readable image, so it is "
                                   f"shown without it.")


def _scene_parts(name: str, scene: Any) -> _Loaded:
    """Every mesh instance of a trimesh scene, moved by its node transform."""
    import trimesh

    loaded = _Loaded()
    graph = scene.graph
    for node in graph.nodes_geometry:
        transform, geometry_name = graph[node]
        geometry = scene.geometry.get(geometry_name)
        if isinstance(geometry, trimesh.Trimesh):
            if len(geometry.faces) == 0:
                if len(geometry.vertices):
                    loaded.non_surfaces.append("a point cloud")
                continue
            loaded.parts.append(_part_from_trimesh(name, geometry, transform, loaded.warnings))
        elif isinstance(geometry, trimesh.PointCloud):
            loaded.non_surfaces.append("a point cloud")
        elif geometry is not None:
            loaded.non_surfaces.append("a line set")
    return loaded


def _part_from_trimesh(name: str, mesh: Any, transform: np.ndarray,
                       warnings: list[str]) -> _Part:
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    if vertices.ndim != 2 or vertices.shape[1] not in (2, 3):
        raise MeshLoadError(name, "has vertices that do not have three coordinates (x y z)")
    if vertices.shape[1] == 2:  # a flat drawing: put it in the z = 0 plane
        vertices = np.column_stack([vertices, np.zeros(len(vertices))])
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise MeshLoadError(name, "has faces that are not triangles or polygons")
    # trimesh keeps normals read from the file in its cache; reading the ``vertex_normals``
    # property instead would compute them when the file had none.
    normals = mesh._cache.cache.get("vertex_normals")
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64)
        if normals.shape != vertices.shape:
            normals = None

    transform = np.asarray(transform, dtype=np.float64)
    if not np.isfinite(transform).all():
        raise MeshLoadError(name, "has a scene node whose transform is not finite numbers")
    if not np.allclose(transform, np.eye(4)):
        rotation, offset = transform[:3, :3], transform[:3, 3]
        vertices = vertices @ rotation.T + offset
        if normals is not None:
            try:  # normals move with the inverse transpose
                normals = normals @ np.linalg.inv(rotation)
            except np.linalg.LinAlgError:
                normals = None
        if np.linalg.det(rotation) < 0:  # a mirror turns the faces inside out
            faces = faces[:, ::-1]

    uvs = colors = image = image_name = material_color = None
    visual = mesh.visual
    kind = getattr(visual, "kind", None)
    if kind == "texture":
        uv = getattr(visual, "uv", None)
        if uv is not None and len(uv) == len(vertices) and np.ndim(uv) == 2:
            with np.errstate(over="ignore", invalid="ignore"):  # checked in _combine
                uvs = np.asarray(uv, dtype=np.float32)[:, :2]
            if uvs.shape[1] != 2:
                uvs = None
        image, image_name, material_color = _material_info(name, visual.material)
        vertex_color = mesh.vertex_attributes.get("color")
        if vertex_color is not None and len(vertex_color) == len(vertices):
            colors = _colors_to_float(vertex_color)
    elif kind == "vertex":
        colors = _colors_to_float(visual.vertex_colors)
    elif kind == "face":
        warnings.append(f"{name}: has per-face colours, which celviewer does not show.")
    if image is not None and uvs is None:
        image = image_name = None  # a texture without coordinates cannot be placed
    image_key = None
    if image is not None:
        file_path = (getattr(image, "info", {}) or {}).get("file_path")
        image_key = str(file_path) if file_path else f"embedded {id(image)}"
    return _Part(vertices, faces, normals, uvs, colors, image, image_name, material_color,
                 image_key)


def _colors_to_float(colors: Any) -> np.ndarray | None:
    array = np.asarray(colors)
    if array.ndim != 2 or array.shape[1] not in (3, 4):
        return None
    scale = 255.0 if array.dtype.kind in "ui" else 1.0
    out = np.ones((len(array), 4), dtype=np.float32)
    with np.errstate(over="ignore", invalid="ignore"):
        out[:, : array.shape[1]] = array / np.float32(scale)
    return np.clip(np.nan_to_num(out, nan=1.0), 0.0, 1.0)


def _material_info(name: str, material: Any) -> tuple[Any | None, str | None,
                                                     tuple[float, float, float, float] | None]:
    """(base-colour image, its name, flat base colour) of a trimesh material."""
    if material is None:
        return None, None, None
    image = getattr(material, "baseColorTexture", None)
    if image is None:
        image = getattr(material, "image", None)
    if image is not None and _is_placeholder(image):
        image = None
    color = getattr(material, "baseColorFactor", None)
    if color is None:
        color = getattr(material, "diffuse", None)
    flat = None
    if color is not None:
        raw = np.asarray(color).ravel()
        rgba = raw.astype(np.float64) / (255.0 if raw.dtype.kind in "ui" else 1.0)
        if rgba.size in (3, 4) and np.isfinite(rgba).all():
            flat = tuple(float(c) for c in np.clip(np.append(rgba, 1.0)[:4], 0.0, 1.0))
    image_name = None
    if image is not None:
        info = getattr(image, "info", {}) or {}
        image_name = info.get("file_path") or getattr(image, "filename", None) or None
        if image_name:
            image_name = os.path.basename(str(image_name))
        else:
            label = getattr(material, "name", None) or "texture"
            image_name = f"{label} (embedded in {name})"
    return image, image_name, flat


def _is_placeholder(image: Any) -> bool:
    """trimesh gives UVs without a material a 2x2 grey stand-in image; that is no texture."""
    try:
        if image.size != (2, 2) or (getattr(image, "info", {}) or {}).get("file_path"):
            return False
        return bool((np.asarray(image.convert("RGBA")) == (100, 100, 100, 255)).all())
    except Exception:
        return False


_READERS: dict[str, Callable[[Path], _Loaded]] = {
    ".obj": _read_obj,
    ".stl": functools.partial(_read_with_trimesh, file_type="stl"),
    ".ply": _read_ply,
    ".off": functools.partial(_read_with_trimesh, file_type="off"),
    ".glb": functools.partial(_read_with_trimesh, file_type="glb"),
    ".gltf": functools.partial(_read_with_trimesh, file_type="gltf"),
}

#: File extensions ``read_mesh`` understands (lower case, with the dot), for file dialogs.
SUPPORTED_EXTENSIONS: tuple[str, ...] = tuple(_READERS)


# --- reading: checks and normalisation ---------------------------------------------------------


def _check_file(path: Path) -> None:
    name = path.name or str(path)
    if not path.exists():
        raise MeshLoadError(name, "no such file")
    if path.is_dir():
        raise MeshLoadError(name, "is a folder, not a mesh file")
    suffix = path.suffix.lower()
    if suffix not in _READERS:
        kind = f"'{path.suffix}' files" if path.suffix else "files without an extension"
        raise MeshLoadError(name, f"celviewer cannot read {kind}; it reads "
                            f"{', '.join(SUPPORTED_EXTENSIONS)}")
    try:
        size = path.stat().st_size
        if size == 0:
            raise MeshLoadError(name, "the file is empty")
        with path.open("rb") as handle:
            head = handle.read(1 << 16)
            # only whitespace? Stop at the first chunk with content (the first one, for real files).
            chunk = head
            while not chunk.strip():
                chunk = handle.read(1 << 16)
                if not chunk:
                    raise MeshLoadError(name, "the file is empty (it holds only whitespace)")
        check_mesh_file(path, suffix, head, size)
    except OSError as error:
        raise MeshLoadError(name, f"cannot be read ({error.strerror or error})") from None


def _combine(name: str, loaded: _Loaded) -> tuple[dict[str, Any], list[str]]:
    """Concatenate the parts into one set of arrays, checking each part's faces."""
    warnings = list(loaded.warnings)
    parts = loaded.parts
    if not parts:
        if loaded.non_surfaces:
            what = loaded.non_surfaces[0]
            raise MeshLoadError(name, f"has no faces (it is {what}); celviewer shows surfaces")
        raise MeshLoadError(name, "contains no vertices or faces; it may not be a mesh file")
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts])
    for part in parts:
        count = len(part.vertices)
        if count == 0:
            raise MeshLoadError(name, "has faces but no vertices")
        low, high = int(part.faces.min()), int(part.faces.max())
        if low < 0 or high >= count:
            bad = high if high >= count else low
            raise MeshLoadError(name, f"has faces that refer to vertex {bad}, but there are "
                                f"only {count} vertices (indices out of range)")
    if len(parts) == 1:
        vertices, faces = parts[0].vertices, parts[0].faces
    else:
        vertices = np.concatenate([p.vertices for p in parts])
        faces = np.concatenate([p.faces + o for p, o in zip(parts, offsets[:-1], strict=True)])

    normals = None
    if all(p.normals is not None for p in parts):
        normals = np.concatenate([p.normals for p in parts])  # type: ignore[misc]

    # One texture only: keep the one most faces use.
    texture_faces: dict[str, int] = {}
    images: dict[str, Any] = {}
    image_names: dict[str, str | None] = {}
    for part in parts:
        if part.image is not None:
            key = part.image_key or str(id(part.image))
            texture_faces[key] = texture_faces.get(key, 0) + len(part.faces)
            images[key] = part.image
            image_names[key] = part.image_name
    image = image_name = None
    if texture_faces:
        kept = max(texture_faces, key=lambda k: texture_faces[k])
        # the name to show ("skin.png", "texture (embedded in cow.glb)"), not the key
        image, image_name = images[kept], image_names[kept] or kept
        if len(texture_faces) > 1:
            share = 100.0 * texture_faces[kept] / len(faces)
            warnings.append(f"{name}: uses {len(texture_faces)} textures but celviewer shows one, "
                            f"so only {image_name} (on {share:.0f}% of the faces) is kept.")

    uvs = None
    if any(p.uvs is not None for p in parts):
        uvs = np.concatenate([p.uvs if p.uvs is not None
                              else np.zeros((len(p.vertices), 2), np.float32) for p in parts])

    if uvs is not None and not np.isfinite(uvs).all():
        broken = ~np.isfinite(uvs).all(axis=1)
        uvs[broken] = 0.0
        warnings.append(f"{name}: {int(broken.sum())} texture coordinates are not finite numbers "
                        f"and were set to 0.")

    colors = None
    material_colors = {p.material_color for p in parts}
    if any(p.colors is not None for p in parts) or (
            image is None and len(parts) > 1 and len(material_colors) > 1):
        # parts without vertex colours take their material's colour, so a multi-material
        # model without textures keeps its look
        def fill(part: _Part) -> np.ndarray:
            if part.colors is not None:
                return part.colors
            rgba = part.material_color or (1.0, 1.0, 1.0, 1.0)
            return np.tile(np.asarray(rgba, dtype=np.float32), (len(part.vertices), 1))

        colors = np.concatenate([fill(p) for p in parts])
    return ({"vertices": vertices, "faces": faces, "normals": normals, "uvs": uvs,
             "colors": colors, "image": image, "image_name": image_name}, warnings)


def _image_to_array(image: Any) -> np.ndarray:
    """A PIL image as (H, W, 4) uint8, rows top-first."""
    if image.mode not in ("RGBA", "RGB", "L", "LA", "P", "PA", "CMYK", "YCbCr", "1"):
        # 16-bit and float images: scale down to 8 bits before adding channels
        array = np.asarray(image, dtype=np.float64)
        top = array.max() if array.size else 1.0
        array = np.clip(array / (top if top > 0 else 1.0) * 255.0, 0, 255).astype(np.uint8)
        from PIL import Image

        image = Image.fromarray(array)
    return np.ascontiguousarray(np.asarray(image.convert("RGBA"), dtype=np.uint8))


def _read_texture(texture: str | os.PathLike[str]) -> tuple[np.ndarray, str]:
    path = Path(texture)
    name = path.name or str(path)
    if not path.exists():
        raise MeshLoadError(name, "no such texture image")
    if path.is_dir():
        raise MeshLoadError(name, "is a folder, not a texture image")
    try:
        from PIL import Image

        with Image.open(path) as image:
            problem = texture_size_problem(*image.size)
            if problem:
                raise MeshLoadError(name, f"{problem}")
            image.load()
            return _image_to_array(image), name
    except MeshLoadError:
        raise
    except Image.DecompressionBombError:
        raise MeshLoadError(name, "is far too large an image to use as a texture") from None
    except MemoryError:
        raise MeshLoadError(name, "the texture image is too large to load") from None
    except Image.UnidentifiedImageError:
        raise MeshLoadError(name, "is not an image (or not in a format celviewer "
                            "reads)") from None
    except Exception as error:
        raise MeshLoadError(name, f"is not a readable image ({_describe(error)})") from None


_CHUNK = 1 << 14  # rows per block in _normalise: small enough to stay in the CPU cache


def _normalise(name: str, vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """float32 positions centred on the bounding-box centre and scaled into the unit sphere,
    with that centre and scale. Centring happens in float64, so a model far from the origin keeps
    its detail. Works in blocks: on millions of vertices, whole-array temporaries cost more in
    memory traffic than the arithmetic."""
    n = len(vertices)
    low = np.full(3, np.inf)
    high = np.full(3, -np.inf)
    for begin in range(0, n, _CHUNK):
        block = vertices[begin:begin + _CHUNK]
        for c in range(3):  # per column: axis-0 reductions of (n, 3) are ten times slower
            column = block[:, c]
            low[c] = min(low[c], column.min())
            high[c] = max(high[c], column.max())
    # min and max propagate NaN and reach any infinity, so this checks every coordinate
    if not (np.isfinite(low).all() and np.isfinite(high).all()):
        raise MeshLoadError(name, "has vertices with NaN or infinite coordinates")
    center = (low + high) * 0.5
    # centre in float64, store float32, then scale the float32 copy in place: one pass less
    # than scaling in float64, at the cost of a second rounding (about 1e-7 relative)
    positions = np.empty((n, 3), dtype=np.float32)
    largest = 0.0
    with np.errstate(over="ignore", invalid="ignore"):
        for begin in range(0, n, _CHUNK):
            block = vertices[begin:begin + _CHUNK] - center
            largest = max(largest, float(np.einsum("ij,ij->i", block, block).max()))
            positions[begin:begin + _CHUNK] = block
    radius = math.sqrt(largest)
    if not radius < 1e37:  # float32 tops out near 3e38; also catches inf and NaN
        raise MeshLoadError(name, "has coordinates too large to handle")
    if radius == 0.0 or not math.isfinite(1.0 / radius):
        raise MeshLoadError(name, "all vertices are at one point (the mesh has zero size)")
    scale = 1.0 / radius
    positions *= np.float32(scale)
    positions += np.float32(0.0)  # -0.0 becomes 0.0, so welding by bit pattern joins them
    return positions, center, scale


def _has_area(positions: np.ndarray, faces: np.ndarray) -> bool:
    """Whether any face has an area that could cover a pixel (in the unit sphere, 1e-6 is a
    fraction of a pixel at any window size). Stops at the first block that has one, so on a real
    mesh this looks at a few thousand faces."""
    for begin in range(0, len(faces), _CHUNK):
        cross = _face_cross(positions, faces[begin:begin + _CHUNK].T)
        if max(float(cross.max()), -float(cross.min())) > 1e-6:
            return True
    return False


def read_mesh(path: str | os.PathLike[str],
              texture: str | os.PathLike[str] | None = None) -> SourceMesh:
    """Read a mesh file (and optionally a texture image for a mesh with UVs) into a SourceMesh.

    Raises ``MeshLoadError`` with one sentence naming the file for anything wrong with it.
    Textures a file refers to but that are missing or broken do not stop loading: the mesh is
    shown untextured and ``warnings`` says why. A ``texture=`` the user named must load.
    """
    source_path = Path(path)
    name = source_path.name or str(source_path)
    if texture is not None and not str(texture).strip():
        texture = None  # an empty setting means "no texture", not the current folder
    _check_file(source_path)
    loaded = _READERS[source_path.suffix.lower()](source_path)
    arrays, warnings = _combine(name, loaded)
    vertices: np.ndarray = arrays["vertices"]
    faces: np.ndarray = arrays["faces"]

    used = np.zeros(len(vertices), dtype=bool)
    used[faces] = True
    keep = None
    if not used.all():
        # stray vertices would shift the centre and shrink the model without being drawn
        keep = np.flatnonzero(used)
        remap = np.full(len(vertices), -1, dtype=np.int64)
        remap[keep] = np.arange(len(keep))
        vertices = np.take(vertices, keep, axis=0)
        faces = remap.take(faces)
    positions, center, scale = _normalise(name, vertices)
    if not _has_area(positions, faces):
        raise MeshLoadError(name, f"all {len(faces)} of its faces have zero area (they are "
                            f"lines or points), so there is nothing to draw")

    def pick(array: np.ndarray | None) -> np.ndarray | None:
        if array is None:
            return None
        return np.ascontiguousarray(array if keep is None else array[keep], dtype=np.float32)

    normals = pick(arrays["normals"])
    uvs = pick(arrays["uvs"])
    colors = pick(arrays["colors"])

    texture_array = None
    texture_name = arrays["image_name"]
    if texture is not None:
        if uvs is None:
            texture_label = Path(texture).name or str(texture)
            raise MeshLoadError(name, f"has no texture coordinates (UVs), so the texture "
                                f"{texture_label} cannot be applied")
        texture_array, texture_name = _read_texture(texture)
    elif arrays["image"] is not None and texture_size_problem(*arrays["image"].size):
        # embedded in a GLB: refused before it is decoded
        which = ("embedded texture" if "(embedded in" in str(texture_name)
                 else f"texture {texture_name}")
        warnings.append(f"{name}: its {which} {texture_size_problem(*arrays['image'].size)}, "
                        f"so the mesh is shown without it.")
        texture_name = None
    elif arrays["image"] is not None:
        try:
            texture_array = _image_to_array(arrays["image"])
        except MemoryError:
            raise MeshLoadError(name, f"its texture {texture_name} is too large to "
                                f"load") from None
        except Exception:
            warnings.append(f"{name}: its texture {texture_name} is not a readable image, so it "
                            f"is shown without it.")
            texture_name = None

    return SourceMesh(
        name=name,
        path=str(source_path),
        positions=positions,
        faces=np.ascontiguousarray(faces, dtype=np.uint32),
        normals=normals,
        uvs=uvs,
        colors=colors,
        texture=texture_array,
        texture_name=texture_name,
        center=center,
        scale=scale,
        warnings=warnings,
    )


# --- building the render mesh ------------------------------------------------------------------

# Squared lengths below this count as zero: above float32's smallest normal number, so making a
# unit vector stays accurate, and far below any real triangle of a mesh that fills the unit sphere.
_TINY = 1e-30
_Z = np.array([0.0, 0.0, 1.0], dtype=np.float32)


def _bits_for(count: int) -> int:
    """Bits needed for the numbers 0 .. count - 1."""
    return max(1, (count - 1).bit_length())


_INDEX_BLOCK = 1 << 20  # indices packed per block in _sort_packed


def _sort_packed(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Argsort of uint64 keys that leave room for the element index in their top bits.

    Key and index are packed into one uint64 and sorted with ``np.sort``, several times faster
    than ``np.argsort`` on millions of elements; equal keys come out in index order.
    Returns the order and the sorted keys, which are ``keys`` itself, overwritten: packing in
    place (and the index a block at a time) keeps the largest arrays of a build from doubling.
    """
    n = len(keys)
    shift = np.uint64(_bits_for(n))
    packed = keys
    packed <<= shift
    for begin in range(0, n, _INDEX_BLOCK):
        packed[begin:begin + _INDEX_BLOCK] |= np.arange(begin, min(begin + _INDEX_BLOCK, n),
                                                        dtype=np.uint64)
    packed.sort()
    order = (packed & ((np.uint64(1) << shift) - np.uint64(1))).view(np.intp)
    packed >>= shift
    return order, packed


def _starts(*sorted_columns: np.ndarray) -> np.ndarray:
    """True where a sorted key differs from the one before it."""
    n = len(sorted_columns[0])
    new = np.ones(n, dtype=bool)
    if n > 1:
        same = np.ones(n - 1, dtype=bool)
        for column in sorted_columns:
            same &= column[1:] == column[:-1]
        new[1:] = ~same
    return new


def _group_hashed(hashes: np.ndarray, exact: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """An order that puts equal keys next to each other, and where each new key starts.

    For keys too wide to pack with an index (``exact`` are the key's columns, ``hashes`` a uint64
    hash of them): the top bits of the hash are sorted instead. Hash collisions show up as equal
    hashes with different keys side by side; only those runs are re-sorted exactly.
    """
    n = len(hashes)
    if n == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=bool)
    bits = _bits_for(n)
    order, truncated = _sort_packed(hashes >> np.uint64(bits))
    new = _starts(*(column.take(order) for column in exact))
    new_hash = _starts(truncated)
    collided = new & ~new_hash
    if collided.any():
        run = np.cumsum(new_hash) - 1
        bad_run = np.zeros(int(run[-1]) + 1, dtype=bool)
        bad_run[run[collided]] = True
        where = np.flatnonzero(bad_run[run])
        sub = order[where]
        # lexsort's last key is primary: runs stay in place and are sorted by key inside
        keys = [column[sub] for column in reversed(exact)] + [run[where]]
        resorted = np.lexsort(keys)
        order[where] = sub.take(resorted)
        # only those runs change; each starts a new hash, so what is before it does not matter
        new[where] = new_hash.take(where) | _starts(*(key.take(resorted) for key in keys[:-1]))
    return order, new


def _group_pairs(low: np.ndarray, delta: np.ndarray,
                 bits: int) -> tuple[np.ndarray, np.ndarray]:
    """An order that puts equal (low, high) pairs next to each other, and where each new pair
    starts; ``low`` and ``delta = high - low`` are uint32, ``high`` is below ``2**bits``.

    One sort of (low, delta, index) packed into a uint64. On a mesh whose vertex order has
    any locality the differences are small enough to fit and the order is exactly by (low, high);
    when they are not (a shuffled mesh of millions of triangles) only their low bits are sorted and
    the rare runs where that puts different pairs together are sorted exactly (``_group_hashed``).
    Either way the order follows ``low``, so the gathers that follow stay local. This is about
    three times faster than two exact passes (a radix sort) over the half-edges.
    """
    n = len(low)
    if n == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=bool)
    index_bits = _bits_for(n)
    kept = 64 - index_bits - bits  # bits left for delta (bits and index_bits are <= 32)
    exact = int(delta.max()) < 1 << kept
    keys = low.astype(np.uint64)
    keys <<= np.uint64(kept)
    if exact:
        keys |= delta
        order, keys = _sort_packed(keys)
        return order, _starts(keys)
    keys |= delta & np.uint32((1 << kept) - 1)  # kept < 32 here, as delta < 2**32
    keys <<= np.uint64(index_bits)  # _group_hashed sorts hashes >> index_bits
    return _group_hashed(keys, (low, delta))


def _weld(positions: np.ndarray) -> tuple[np.ndarray, int, np.ndarray]:
    """Welded id per vertex (bit-identical positions share one), the number of ids, and the
    first vertex of each id.

    Ids are numbered in order of first appearance, so a mesh without duplicates gets the
    identity and later gathers keep the file's memory locality.
    """
    nv = len(positions)
    bits = np.ascontiguousarray(positions, dtype=np.float32).view(np.uint32).astype(np.uint64)
    high = (bits[:, 0] << np.uint64(32)) | bits[:, 1]
    low = bits[:, 2]
    del bits
    mixed = (high * np.uint64(0x9E3779B97F4A7C15)) ^ (low * np.uint64(0xC2B2AE3D27D4EB4F))
    mixed ^= mixed >> np.uint64(31)
    mixed *= np.uint64(0xBF58476D1CE4E5B9)
    order, new = _group_hashed(mixed, (high, low))
    count = int(new.sum())
    if count == nv:
        identity = np.arange(nv, dtype=np.intp)
        return identity, nv, identity
    first = order.compress(new)  # one vertex per group, in hash order
    is_first = np.zeros(nv, dtype=bool)
    is_first[first] = True
    rank = np.cumsum(is_first) - 1
    labels = np.empty(nv, dtype=np.intp)
    labels[order] = rank.take(first).take(np.cumsum(new) - 1)
    return labels, count, np.flatnonzero(is_first)


def _unit(vectors: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Rows scaled to unit length as float32; zero-length rows take ``fallback`` (a row or one
    row per vector)."""
    squared = np.einsum("ij,ij->i", vectors, vectors)
    ok = squared > _TINY
    inverse = np.zeros(len(vectors), dtype=vectors.dtype)
    np.sqrt(squared, out=inverse, where=ok)
    np.divide(1.0, inverse, out=inverse, where=ok)
    out = (vectors * inverse[:, None]).astype(np.float32)
    if not ok.all():
        bad = ~ok
        out[bad] = fallback.compress(bad, axis=0) if fallback.ndim == 2 else fallback
    return out


def _face_cross(positions: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Per face (p1 - p0) x (p2 - p0), with ``corners[k]`` the vertex of corner k of every face:
    the normal times twice the area, so sums of it are area-weighted. (``np.take`` and the cross
    product written out are about twice as fast as fancy indexing and ``np.cross``.)"""
    origin = np.take(positions, corners[0], axis=0)
    a = np.take(positions, corners[1], axis=0)
    a -= origin
    b = np.take(positions, corners[2], axis=0)
    b -= origin
    del origin
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _corner_sums(corner_ids: np.ndarray, rows: np.ndarray, count: int) -> np.ndarray:
    """``out[corner_ids[k, f]] += rows[f]`` for the three corners k of every face f, in float64.

    Corner k is a sparse matrix with a single 1 in each face's column (as CSC it needs no sorting
    to build), and one product adds all three components along it. That adds in the same order
    as a bincount per corner and component (faces in order, from 0), so the sums are the same
    to the bit, in about half the time; ``np.add.at`` is an order of magnitude slower.
    """
    from scipy.sparse import csc_matrix

    nf = len(rows)
    ones = np.ones(nf)
    face_starts = np.arange(nf + 1, dtype=corner_ids.dtype)
    values = rows.astype(np.float64)
    out = np.zeros((count, 3), dtype=np.float64)
    for k in range(3):
        out += csc_matrix((ones, corner_ids[k], face_starts), shape=(count, nf)) @ values
    return out


def _pair_half_edges(start: np.ndarray, end: np.ndarray,
                     nw: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pair the half-edges across welded edges.

    Half-edge ``h = 3 f + k`` runs from corner k to corner k + 1 of face f; ``start``/``end``
    are its welded vertex ids (uint32). Exactly two half-edges on one welded edge are
    neighbours; an edge with one (boundary) or three or more (non-manifold) has none, nor has an
    edge whose ends weld together (a degenerate face) or a face folded onto itself.

    Returns the neighbouring pairs as two arrays of half-edges, and the non-manifold half-edges.
    """
    proper = start != end
    subset = None if proper.all() else np.flatnonzero(proper)
    if subset is not None:
        start, end = start.take(subset), end.take(subset)
    low = np.minimum(start, end)
    delta = np.maximum(start, end)
    delta -= low
    order, new = _group_pairs(low, delta, _bits_for(nw))
    del low, delta
    if subset is not None:
        order = subset.take(order)
    # same[j]: key j equals key j - 1; a pair is a run of exactly two
    same = ~new
    same = np.append(same, False)
    pair_at = np.flatnonzero(same[1:-1] & ~same[:-2] & ~same[2:])
    a, b = order.take(pair_at), order.take(pair_at + 1)
    if subset is not None:  # only a face with two corners welded together can fold onto itself
        different_faces = a // 3 != b // 3
        a, b = a.compress(different_faces), b.compress(different_faces)
    if (same[1:-1] & same[:-2]).any():  # runs of three or more: non-manifold edges
        run_starts = np.flatnonzero(new)
        lengths = np.diff(np.append(run_starts, len(order)))
        non_manifold = order.compress(np.repeat(lengths > 2, lengths))
    else:
        non_manifold = np.zeros(0, dtype=np.intp)
    return a, b, non_manifold


def build_render_mesh(source: SourceMesh, crease_angle: float = 60.0) -> RenderMesh:
    """The arrays the GPU draws, from a SourceMesh.

    Normals: a file's own normals are kept as they are (only normalised; no crease splitting),
    because the author chose them, e.g. to make a low-poly model look round or to mark hard
    edges already. Otherwise the corners around each welded position are grouped across edges
    whose dihedral angle is at most ``crease_angle`` degrees, each group gets the area-weighted
    normal of its faces, and there is one render vertex per (file vertex, group) pair, which keeps
    the file vertex's uv and colour. ``crease_angle <= 0`` means no splitting (fully smooth).
    Zero-area faces never join groups and take the smooth normal, so they cannot make NaNs.
    A mesh with nothing per vertex but positions (an STL triangle soup) is drawn from its welded
    vertices instead of the file's, since copies at one position are interchangeable.

    ``smooth_normals`` average every face at a welded position, so an inverted hull pushed out
    along them has no cracks at creases or UV seams. ``adjacency`` is in GL_TRIANGLES_ADJACENCY
    order; neighbours are found over welded positions; a boundary or non-manifold edge repeats
    the triangle's own opposite vertex.
    """
    if math.isnan(crease_angle):
        raise ValueError("crease_angle must be a number of degrees, not NaN")
    positions = np.ascontiguousarray(source.positions, dtype=np.float32)
    faces = np.ascontiguousarray(source.faces, dtype=np.uint32)
    nv, nf = len(positions), len(faces)

    weld, nw, welded_vertex = _weld(positions)
    welded_is_vertex = nw == nv
    # face-major uint32 ids for the half-edges; corner-major rows for np.take and the sparse
    # corner sums, which would otherwise stride over (or convert) their indices; scipy wants int32
    fw = faces if welded_is_vertex else weld.astype(np.uint32).take(faces)
    index = np.int32 if max(nv, nf + 1) < 2**31 else np.intp
    corners = faces.T.astype(index)
    cross = _face_cross(positions, corners)
    planes = face_planes(cross, np.take(positions, corners[0], axis=0))
    welded_corners = corners if welded_is_vertex else weld.astype(index).take(corners)
    del corners
    smooth_welded = _unit(_corner_sums(welded_corners, cross, nw), _Z)
    del welded_corners

    # The "vertex space" render vertices are made from: the file's vertices, or the welded ones
    # when vertices carry nothing but a position.
    per_vertex_data = (source.uvs is not None or source.colors is not None
                       or source.normals is not None)
    if welded_is_vertex or per_vertex_data:
        corner_vertex, welded_of, chosen = faces.ravel(), weld, None
        smooth_per_vertex = (smooth_welded if welded_is_vertex
                             else np.take(smooth_welded, weld, axis=0))
    else:
        corner_vertex, welded_of, chosen = fw.ravel(), np.arange(nw), welded_vertex
        smooth_per_vertex = smooth_welded

    start = fw.ravel()
    end = np.empty_like(fw)
    end[:, :2] = fw[:, 1:]
    end[:, 2] = fw[:, 0]
    end = end.ravel()
    here, there, non_manifold = _pair_half_edges(start, end, nw)
    # the outline shaders test a neighbour as if it had this face's winding: one of the other
    # winding counts as none
    neighbours = np.full(3 * nf, -1, dtype=np.int32)
    neighbours[here] = there // 3
    neighbours[there] = here // 3
    flipped = np.flatnonzero(start.take(here) != end.take(there))
    if len(flipped):
        neighbours[here.take(flipped)] = -1
        neighbours[there.take(flipped)] = -1
    del flipped

    split = None
    if source.normals is not None:
        normals = _unit(source.normals, smooth_per_vertex)
    elif crease_angle <= 0:
        normals = smooth_per_vertex
    else:
        split = _split_at_creases(corner_vertex, welded_of, start, end, here, there,
                                  non_manifold, cross, smooth_welded, float(crease_angle))
        normals = smooth_per_vertex if split is None else split[2]
    del cross, start, end

    if split is None:
        from_vertex = chosen
        smooth_normals = smooth_per_vertex
    else:
        corner_vertex, from_vertex, _ = split
        smooth_normals = np.take(smooth_welded, welded_of.take(from_vertex), axis=0)
        if chosen is not None:
            from_vertex = chosen.take(from_vertex)

    if from_vertex is None:  # the file's vertices as they are: share the arrays
        render_positions, uvs, colors = positions, source.uvs, source.colors
        render_faces = np.ascontiguousarray(source.faces, dtype=np.uint32)
    else:
        render_faces = corner_vertex.reshape(nf, 3).astype(np.uint32)
        render_positions = np.take(positions, from_vertex, axis=0)
        uvs = None if source.uvs is None else np.take(source.uvs, from_vertex, axis=0)
        colors = None if source.colors is None else np.take(source.colors, from_vertex, axis=0)

    # every edge slot starts as the face's own opposite vertex ("no neighbour"); half-edge h's
    # slot is 2 h + 1, so paired half-edges swap what their slots hold
    corners = corner_vertex.reshape(nf, 3)
    adjacency = np.empty((nf, 6), dtype=np.uint32)
    adjacency[:, 0::2] = corners
    adjacency[:, 1] = corners[:, 2]
    adjacency[:, 3] = corners[:, 0]
    adjacency[:, 5] = corners[:, 1]
    slots = adjacency.reshape(-1)[1::2]
    opposite_here = slots.take(here)
    slots[here] = slots.take(there)
    slots[there] = opposite_here
    del here, there, opposite_here

    return RenderMesh(
        name=source.name,
        positions=render_positions,
        normals=np.ascontiguousarray(normals, dtype=np.float32),
        smooth_normals=np.ascontiguousarray(smooth_normals, dtype=np.float32),
        uvs=uvs,
        colors=colors,
        texture=source.texture,
        faces=render_faces,
        adjacency=adjacency,
        face_planes=planes,
        neighbours=neighbours.reshape(nf, 3),
        source=source,
    )


_PAIR_BLOCK = 1 << 16  # neighbouring pairs per block in _split_at_creases


def _split_at_creases(corner_vertex: np.ndarray, welded_of: np.ndarray, start: np.ndarray,
                      end: np.ndarray, here: np.ndarray, there: np.ndarray,
                      non_manifold: np.ndarray, cross: np.ndarray, smooth_welded: np.ndarray,
                      crease_angle: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Smoothing groups, or None when no edge is a crease.

    ``corner_vertex`` is the vertex of every corner and ``welded_of`` each vertex's welded id.
    Only the corners at welded positions that touch a hard edge (a crease, a non-manifold edge or
    an edge of a zero-area face) go into the connected-components graph; every other corner
    keeps the one smooth normal of its position, so the graph is as big as the creases, not the
    mesh. Returns the render vertex of every corner, the vertex each render vertex copies, and
    the render normals.
    """
    n = len(start)
    length = np.sqrt(np.einsum("ij,ij->i", cross, cross))
    flat = length <= math.sqrt(_TINY)
    any_flat = bool(flat.any())
    cosine = np.float32(math.cos(math.radians(min(crease_angle, 180.0))) - 1e-6)
    # in blocks: the gathered face rows of every pair would be the largest arrays of the build
    smooth = np.empty(len(here), dtype=bool)
    for begin in range(0, len(here), _PAIR_BLOCK):
        face_here = here[begin:begin + _PAIR_BLOCK] // 3
        face_there = there[begin:begin + _PAIR_BLOCK] // 3
        # cos(angle) >= cosine without normalising: dot(c1, c2) >= cosine |c1| |c2|
        dots = np.einsum("ij,ij->i", np.take(cross, face_here, axis=0),
                         np.take(cross, face_there, axis=0))
        limit = length.take(face_here)
        limit *= length.take(face_there)
        limit *= cosine
        block = np.greater_equal(dots, limit, out=smooth[begin:begin + _PAIR_BLOCK])
        if any_flat:
            block &= ~flat.take(face_here) & ~flat.take(face_there)
    hard = [here.compress(~smooth), there.compress(~smooth), non_manifold]
    if any_flat:
        hard.append(np.flatnonzero(np.repeat(flat, 3)))
    hard_edges = np.concatenate(hard)
    if hard_edges.size == 0:
        return None
    touched = np.zeros(len(smooth_welded), dtype=bool)
    touched[start.take(hard_edges)] = True
    touched[end.take(hard_edges)] = True

    # a smooth edge with an end at a touched position joins its faces' corners there
    here, there = here.compress(smooth), there.compress(smooth)
    near = touched.take(start.take(here)) | touched.take(end.take(here))
    here, there = here.compress(near), there.compress(near)
    here_end = here + 1 - 3 * (here % 3 == 2)
    there_end = there + 1 - 3 * (there % 3 == 2)
    same_way = start.take(here) == start.take(there)
    joins_a = np.concatenate([here, here_end])
    joins_b = np.concatenate([np.where(same_way, there, there_end),
                              np.where(same_way, there_end, there)])

    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    at_crease = touched.take(start)
    nodes = np.flatnonzero(at_crease)
    node_of = np.full(n, -1, dtype=np.intp)
    node_of[nodes] = np.arange(len(nodes))
    keep = at_crease.take(joins_a)
    joins_a = node_of.take(joins_a.compress(keep))
    joins_b = node_of.take(joins_b.compress(keep))
    graph = csr_matrix(
        (np.ones(len(joins_a), dtype=np.int8), (joins_a, joins_b)), shape=(len(nodes),) * 2)
    count, labels = connected_components(graph, directed=False)

    face_of = nodes // 3
    group_sum = np.empty((count, 3), dtype=np.float64)
    for c in range(3):
        group_sum[:, c] = np.bincount(labels, weights=cross[:, c].take(face_of),
                                      minlength=count)
    representative = np.empty(count, dtype=np.intp)
    representative[labels] = start.take(nodes)
    group_normal = _unit(group_sum, np.take(smooth_welded, representative, axis=0))

    # render vertices: untouched vertices as they are, then one per (vertex, group) pair
    vertex_count = len(welded_of)
    plain = np.flatnonzero(~touched.take(welded_of))
    remap = np.full(vertex_count, -1, dtype=np.intp)
    remap[plain] = np.arange(len(plain))
    render_of_corner = remap.take(corner_vertex)
    pair = labels.astype(np.int64) * vertex_count + corner_vertex.take(nodes)
    unique_pairs, inverse = np.unique(pair, return_inverse=True)
    render_of_corner[nodes] = len(plain) + inverse.ravel()
    from_vertex = np.concatenate([plain, unique_pairs % vertex_count]).astype(np.intp)
    normals = np.concatenate([np.take(smooth_welded, welded_of.take(plain), axis=0),
                              np.take(group_normal, unique_pairs // vertex_count, axis=0)])
    return render_of_corner, from_vertex, normals


def load_mesh(path: str | os.PathLike[str], texture: str | os.PathLike[str] | None = None,
              crease_angle: float = 60.0) -> RenderMesh:
    """``read_mesh`` then ``build_render_mesh``."""
    try:
        return build_render_mesh(read_mesh(path, texture), crease_angle)
    except MemoryError:
        name = Path(path).name or str(path)
        raise MeshLoadError(name, "is too large to load into the memory available") from None
