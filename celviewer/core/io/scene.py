"""Reading through trimesh: the folder sandbox, scene flattening and the failure messages.

Every reader uses trimesh with ``process=False`` (trimesh's processing merges vertices and
validates faces, which costs about as much as parsing again; the geometry build welds once),
flattens scenes applying their node transforms, and hands back plain numpy ``Part``s.
trimesh (about 0.7 s to import) is imported when a mesh is first read, so the window can list
the supported extensions at start-up without paying for it.
"""

from __future__ import annotations

import contextlib
import functools
import io
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError, describe_error
from celviewer.core.io.assets import MAX_MTL_BYTES
from celviewer.core.io.inputs import note_missing, note_read
from celviewer.core.io.materials import material_of
from celviewer.core.io.references import find_inside
from celviewer.core.io.textures import (
    IMAGE_SUFFIXES,
    MAX_IMAGE_FILE_BYTES,
    split_map_options,
    texture_size_problem,
)
from celviewer.core.meshdata import Material
from celviewer.core.userfiles import loop_problem, read_user_file


@dataclass
class Part:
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
    #: the part's material (its texture not decoded yet: that is ``image``)
    material: Material | None = None
    #: (n, 4) float32 glTF TANGENT, where the file gives them
    tangents: np.ndarray | None = None


@dataclass
class Loaded:
    """What a reader found in a file: its surfaces, what else it held, and warnings."""

    parts: list[Part] = field(default_factory=list)
    non_surfaces: list[str] = field(default_factory=list)  # "a point cloud", "a line set"
    warnings: list[str] = field(default_factory=list)
    #: "vrm0" or "vrm1" for a VRM avatar (``SourceMesh.kind``)
    kind: str = ""


def resolver_for(path: Path) -> Any:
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
            self.refused: list[tuple[str, str]] = []
            self.not_json = False
            #: the sentence of the first file named through a loop of symbolic links: it
            #: refuses the mesh (``refuse_loops``), even where trimesh swallows the error
            self.loop: tuple[str, str] | None = None
            #: texture file -> the materials that name it, for warnings that say which
            self.texture_materials: dict[str, list[str]] = {}
            #: materials whose MTL ``Tr`` is read as opacity (``_note_mtl``)
            self.tr_as_opacity: set[str] = set()

        def get(self, name: str) -> bytes:
            # MTL texture options (``map_Kd -s 2 2 skin.png``) reach here as part of the name
            name = split_map_options(name)[0] if name.lstrip().startswith("-") else name
            if name == "model.gltf":  # only ever asked for when the picked file is not JSON
                self.not_json = True
                raise FileNotFoundError(name)
            try:
                data = self._read(name)
            except MeshLoadError:  # a loop of symbolic links (``absolute``)
                raise
            except ValueError:  # trimesh: the name escapes the folder
                self.outside.append(name.strip())
                raise
            except _Refused:
                raise FileNotFoundError(name) from None
            except Exception:
                self.missing.append(name.strip())
                raise
            lower = name.strip().lower()
            if lower.endswith(".mtl"):
                data = data.removeprefix(b"\xef\xbb\xbf")  # a BOM would hide the first line
                try:
                    data.decode("utf-8")
                except UnicodeDecodeError:
                    data = data.decode("latin-1").encode("utf-8")
                self._note_mtl(data.decode("utf-8", "replace"))
            elif lower.endswith(IMAGE_SUFFIXES):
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

        def absolute(self, name: str) -> Any:
            """trimesh's path inside the folder; a loop of symbolic links on the way (which
            ``Path.resolve`` raises as RuntimeError) is a ``MeshLoadError`` naming it."""
            try:
                return super().absolute(name)
            except (RuntimeError, OSError):
                problem = loop_problem(Path(self.parent) / name.strip())
                if problem is None:
                    raise
                lower = name.strip().lower()
                kind = ("material file" if lower.endswith(".mtl") else "texture"
                        if lower.endswith(IMAGE_SUFFIXES) else "buffer"
                        if self.file_name.lower().endswith((".gltf", ".glb")) else "file")
                self.loop = self.loop or (self.file_name, f"its {kind} {name.strip()} {problem}")
                raise MeshLoadError(*self.loop) from None

        def _read(self, name: str) -> bytes:
            """The file ``name`` means inside the folder (``references.find_inside``: as
            written, with Windows separators, ever shorter tails of its path, each ignoring
            case too), reading only regular files and at most what a file of its kind can
            need (``refused`` records the rest)."""
            looked_at: list[Any] = []

            def checked(candidate: str) -> Any:
                looked_at.append(place := self.absolute(candidate))
                return place

            path = find_inside(Path(self.parent), name, checked)
            # a file later at a place looked at before the one found would be read instead
            missing = [place for place in looked_at if not os.path.lexists(place)]
            if path is None:
                self.absolute(name.strip())  # a name that escapes the folder: ValueError
                note_missing(missing)
                raise FileNotFoundError(name)
            lower = name.strip().lower()
            kind = ("material file" if lower.endswith(".mtl") else "texture image"
                    if lower.endswith(IMAGE_SUFFIXES) else "glTF buffer")
            try:
                data = read_user_file(path, MeshLoadError, kind,
                                      max_bytes=referenced_file_limit(name), empty="is empty")
            except MeshLoadError as error:
                self.refused.append((name.strip(), error.problem))
                note_missing([path])  # refused now: a later read may take it
                raise _Refused from None
            note_missing(missing)
            note_read(path, data)
            return data

        def _note_mtl(self, text: str) -> None:
            """What the MTL's text says beyond trimesh's reading: which materials name each
            texture, and how its ``Tr`` is meant. ``Tr`` is a transparency (1 - d) by the
            MTL specification, but MeshLab and others write ``Tr 1`` for opaque materials: an
            MTL with no ``d`` whose every material has ``Tr 1`` would draw nothing as a
            transparency, so there ``Tr`` is read as the opacity those exporters mean."""
            current = None
            transparency: dict[str, float | None] = {}
            dissolve = False
            for line in text.splitlines():
                words = line.split(maxsplit=1)
                if len(words) < 2:
                    continue
                key = words[0].lower()
                if key == "newmtl":
                    current = words[1].strip()
                    transparency[current] = None
                elif key in ("map_kd", "map_d") and current is not None:
                    file = split_map_options(words[1])[0]
                    self.texture_materials.setdefault(file, []).append(current)
                elif key == "d":
                    dissolve = True
                elif key == "tr" and current is not None:
                    with contextlib.suppress(ValueError, IndexError):
                        transparency[current] = float(words[1].split()[0])
            values = list(transparency.values())
            if values and not dissolve and all(v is not None and v >= 1.0 for v in values):
                self.tr_as_opacity.update(transparency)

    return RecordingResolver


class _Refused(Exception):
    """A referenced file exists but was not read (recorded in the resolver's ``refused``)."""




def referenced_file_limit(name: str) -> int:
    """The most bytes read from a file a mesh refers to: an MTL, an image (see
    ``MAX_IMAGE_FILE_BYTES``), or a buffer (the memory available, or 4 GB, the most a glTF
    buffer can address)."""
    lower = name.strip().lower()
    if lower.endswith(".mtl"):
        return MAX_MTL_BYTES
    if lower.endswith(IMAGE_SUFFIXES):
        return MAX_IMAGE_FILE_BYTES
    from celviewer.core.io.preflight import available_memory

    room = available_memory()
    return min(room // 2 if room else 1 << 32, 1 << 32)


def load_scene(name: str, file_obj: Any, file_type: str, resolver: Any, path: Path | None = None,
               *, label: str, binary_problem: Callable[[Path], str | None] | None = None,
               json_problem: Callable[[Path], str] | None = None) -> Any:
    """A trimesh scene read from ``file_obj``, or ``MeshLoadError`` with one sentence.

    ``label`` names the format in messages ("an OBJ file"). When trimesh gives up decoding
    binary data as text, ``binary_problem`` may say why the file is not valid binary data of its
    format; when a .gltf file is not JSON, ``json_problem`` says what is wrong with its text.
    """
    import trimesh

    try:
        # corrupt numbers make trimesh's own arithmetic warn; the checks here report them
        with np.errstate(all="ignore"):
            return trimesh.load_scene(file_obj, file_type=file_type, resolver=resolver,
                                      process=False)
    except MemoryError:
        raise MeshLoadError(name, "is too large to load into memory") from None
    except Exception as error:
        refuse_loops(resolver)
        # a missing MTL or texture never stops trimesh; a missing buffer (glTF .bin) does
        outside = [m for m in getattr(resolver, "outside", [])
                   if m and not m.lower().endswith((".mtl", *IMAGE_SUFFIXES))]
        if outside:
            raise MeshLoadError(name, f"refers to {outside[0]}, which is outside its folder; "
                                f"celviewer reads only files in the folder of the file you "
                                f"opened (or below it)") from None
        if getattr(resolver, "not_json", False) and path is not None and json_problem:
            raise MeshLoadError(name, f"is not a valid glTF file; its text is not JSON "
                                f"({json_problem(path)})") from None
        refused = [(m, problem) for m, problem in getattr(resolver, "refused", [])
                   if m and not m.lower().endswith((".mtl", *IMAGE_SUFFIXES))]
        if refused:
            raise MeshLoadError(name, f"refers to {refused[0][0]}, which {refused[0][1]}") \
                from None
        missing = [m for m in getattr(resolver, "missing", [])
                   if m and not m.lower().endswith((".mtl", *IMAGE_SUFFIXES))]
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
            problem = binary_problem(path) if binary_problem and path is not None else None
            if problem:
                raise MeshLoadError(name, problem) from None
            raise MeshLoadError(name, f"could not be read as {label}; "
                                f"it is neither valid text nor a valid binary file") from None
        raise MeshLoadError(name, f"could not be read as {label}; it "
                            f"looks truncated or corrupt ({describe_error(error)})") from None


def read_with_trimesh(path: Path, file_type: str, *, label: str,
                      binary_problem: Callable[[Path], str | None] | None = None,
                      json_problem: Callable[[Path], str] | None = None,
                      data: bytes | None = None) -> Loaded:
    """The parts of a file trimesh reads as it is, or of ``data`` read from it and mended (the
    keywords: see ``load_scene``)."""
    resolver = resolver_for(path)
    source: Any = str(path) if data is None else io.BytesIO(data)
    scene = load_scene(path.name, source, file_type, resolver, path, label=label,
                       binary_problem=binary_problem, json_problem=json_problem)
    loaded = scene_parts(path.name, scene, resolver)
    if file_type in ("gltf", "glb"):
        from celviewer.core.io.materials import gltf_texture_materials

        resolver.texture_materials.update(gltf_texture_materials(path))
    resolver_warnings(path.name, resolver, loaded)
    return loaded


def refuse_loops(resolver: Any) -> None:
    """A file the mesh names through a loop of symbolic links refuses the mesh, with the
    sentence ``absolute`` made (trimesh swallows errors reading MTLs and images)."""
    loop = getattr(resolver, "loop", None)
    if loop:
        raise MeshLoadError(*loop)


def resolver_warnings(name: str, resolver: Any, loaded: Loaded) -> None:
    """The warnings of what the resolver could not read; a loop of links refuses instead."""
    refuse_loops(resolver)
    shown = {p.image_name for p in loaded.parts if p.image is not None}
    owners = getattr(resolver, "texture_materials", {})

    def without(file: str, what: str = "the mesh is shown without it") -> str:
        """What the reader sees instead: which materials lose the texture, where known."""
        names = list(dict.fromkeys(owners.get(file, [])))
        if not names:
            return what
        if len(names) == 1:
            return f"{what}; material {names[0]} is drawn with its colour"
        return f"{what}; materials {', '.join(names)} are drawn with their colour"

    for outside in dict.fromkeys(resolver.outside):
        if outside.lower().endswith(".mtl"):
            loaded.warnings.append(f"{name}: its material file {outside} is outside the mesh's "
                                   f"folder, so it was not read and the mesh is shown without "
                                   f"its materials.")
        else:
            loaded.warnings.append(f"{name}: its texture {outside} is outside the mesh's folder, "
                                   f"so it was not read and "
                                   f"{without(outside, 'the mesh is shown without it')} (attach "
                                   f"it yourself to use it).")
    for image, problem in dict.fromkeys(resolver.too_large):
        loaded.warnings.append(f"{name}: its texture {image} {problem}, so "
                               f"{without(image)}.")
    for refused, problem in dict.fromkeys(resolver.refused):
        if refused.lower().endswith(".mtl"):
            loaded.warnings.append(f"{name}: its material file {refused} {problem}, so the "
                                   f"mesh is shown without its materials.")
        else:
            loaded.warnings.append(f"{name}: its texture {refused} {problem}, so "
                                   f"{without(refused)}.")
    for missing in dict.fromkeys(resolver.missing):
        what = "material file" if missing.lower().endswith(".mtl") else "file"
        if missing.lower().endswith(IMAGE_SUFFIXES):
            what = "texture"
        loaded.warnings.append(f"{name}: its {what} {missing} was not found, so "
                               f"{without(missing, 'it is shown without it')}.")
    for bad in dict.fromkeys(resolver.undecodable):
        if bad not in shown:
            loaded.warnings.append(f"{name}: its texture {bad} is not a readable image, so "
                                   f"{without(bad, 'it is shown without it')}.")


def scene_parts(name: str, scene: Any, resolver: Any = None) -> Loaded:
    """Every mesh instance of a trimesh scene, moved by its node transform. ``resolver``
    reads the files a material names that trimesh does not (MTL ``map_d``)."""
    import trimesh

    loaded = Loaded()
    graph = scene.graph
    for node in graph.nodes_geometry:
        transform, geometry_name = graph[node]
        geometry = scene.geometry.get(geometry_name)
        if isinstance(geometry, trimesh.Trimesh):
            if len(geometry.faces) == 0:
                if len(geometry.vertices):
                    loaded.non_surfaces.append("a point cloud")
                continue
            loaded.parts.append(_part_from_trimesh(name, geometry, transform, loaded.warnings,
                                                   resolver))
        elif isinstance(geometry, trimesh.PointCloud):
            loaded.non_surfaces.append("a point cloud")
        elif geometry is not None:
            loaded.non_surfaces.append("a line set")
    return loaded


def _part_from_trimesh(name: str, mesh: Any, transform: np.ndarray,
                       warnings: list[str], resolver: Any = None) -> Part:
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
    vertices, faces, normals = moved(name, transform, vertices, faces, normals)

    uvs = colors = image = image_name = material_color = material = None
    visual = mesh.visual
    kind = getattr(visual, "kind", None)
    if kind == "texture":
        uv = getattr(visual, "uv", None)
        if uv is not None and len(uv) == len(vertices) and np.ndim(uv) == 2:
            with np.errstate(over="ignore", invalid="ignore"):  # checked in _combine
                uvs = np.asarray(uv, dtype=np.float32)[:, :2]
            if uvs.shape[1] != 2:
                uvs = None
        image, image_name, material_color = material_info(name, visual.material)
        raw = getattr(visual.material, "baseColorTexture", None) or getattr(
            visual.material, "image", None)
        # trimesh's stand-in material for bare UVs (grey, 2x2 image) is no colour either
        placeholder = raw is not None and image is None
        material, image = material_of(name, visual.material, image, image_name,
                                      None if placeholder else material_color, resolver,
                                      warnings)
        vertex_color = mesh.vertex_attributes.get("color")
        if vertex_color is None:  # where trimesh keeps glTF COLOR_0 beside a material
            vertex_color = getattr(visual, "vertex_attributes", {}).get("color")
        if vertex_color is not None and len(vertex_color) == len(vertices):
            colors = colors_to_float(vertex_color)
    elif kind == "vertex":
        colors = colors_to_float(visual.vertex_colors)
    elif kind == "face":
        warnings.append(f"{name}: has per-face colours, which celviewer does not show.")
    if image is not None and uvs is None:
        image = image_name = None  # a texture without coordinates cannot be placed
    image_key = None
    if image is not None:
        file_path = (getattr(image, "info", {}) or {}).get("file_path")
        image_key = str(file_path) if file_path else f"embedded {id(image)}"
    if material is not None and image is None:
        material.texture_name = None
    tangents = None
    found = getattr(mesh, "vertex_attributes", {}).get("_TANGENT")  # see gltf.with_tangents
    if found is not None and np.shape(found) == (len(vertices), 4):
        tangents = np.asarray(found, dtype=np.float32)
        if not np.allclose(transform, np.eye(4)):
            tangents = tangents.copy()
            tangents[:, :3] = tangents[:, :3] @ transform[:3, :3].T
    return Part(vertices, faces, normals, uvs, colors, image, image_name, material_color,
                image_key, material, tangents)


def moved(name: str, transform: np.ndarray, vertices: np.ndarray, faces: np.ndarray,
          normals: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """A part's vertices, faces and normals moved by its node's (4, 4) world transform."""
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
    return vertices, faces, normals


def colors_to_float(colors: Any) -> np.ndarray | None:
    array = np.asarray(colors)
    if array.ndim != 2 or array.shape[1] not in (3, 4):
        return None
    scale = 255.0 if array.dtype.kind in "ui" else 1.0
    out = np.ones((len(array), 4), dtype=np.float32)
    with np.errstate(over="ignore", invalid="ignore"):
        out[:, : array.shape[1]] = array / np.float32(scale)
    return np.clip(np.nan_to_num(out, nan=1.0), 0.0, 1.0)


def material_info(name: str, material: Any) -> tuple[Any | None, str | None,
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
            r, g, b, a = (float(c) for c in np.clip(np.append(rgba, 1.0)[:4], 0.0, 1.0))
            flat = (r, g, b, a)
    image_name = None
    if image is not None:
        info = getattr(image, "info", {}) or {}
        image_name = info.get("file_path") or getattr(image, "filename", None) or None
        if image_name:
            # an exporter's Windows path names the file after its last backslash
            image_name = os.path.basename(split_map_options(str(image_name))[0].replace("\\", "/"))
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
