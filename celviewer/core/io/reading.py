"""``read_mesh``: a file through its reader in the loader table, into a normalised ``SourceMesh``.

Everything a user can get wrong with a file becomes a ``MeshLoadError`` with one sentence
that names the file.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError
from celviewer.core.geometry import build_render_mesh, face_cross
from celviewer.core.io.materials import part_material_ids
from celviewer.core.io.scene import Loaded, Part
from celviewer.core.io.table import FORMATS, SUPPORTED_EXTENSIONS, check_mesh_file
from celviewer.core.io.textures import image_to_array, read_texture, texture_size_problem
from celviewer.core.meshdata import RenderMesh, SourceMesh
from celviewer.core.userfiles import check_user_file, read_user_head


def _check_file(path: Path) -> None:
    name = path.name or str(path)
    check_user_file(path, MeshLoadError, "mesh file", missing="no such file")
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        kind = f"'{path.suffix}' files" if path.suffix else "files without an extension"
        raise MeshLoadError(name, f"celviewer cannot read {kind}; it reads "
                            f"{', '.join(SUPPORTED_EXTENSIONS)}")
    head, size = read_user_head(path, MeshLoadError)
    try:
        check_mesh_file(path, suffix, head, size)
    except OSError as error:
        raise MeshLoadError(name, f"cannot be read ({error.strerror or error})") from None


def _combine(name: str, loaded: Loaded) -> tuple[dict[str, Any], list[str]]:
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
        def fill(part: Part) -> np.ndarray:
            if part.colors is not None:
                return part.colors
            rgba = part.material_color or (1.0, 1.0, 1.0, 1.0)
            return np.tile(np.asarray(rgba, dtype=np.float32), (len(part.vertices), 1))

        colors = np.concatenate([fill(p) for p in parts])
    return ({"vertices": vertices, "faces": faces, "normals": normals, "uvs": uvs,
             "colors": colors, "image": image, "image_name": image_name,
             "material_ids": part_material_ids([len(p.faces) for p in parts])}, warnings)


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
        cross = face_cross(positions, faces[begin:begin + _CHUNK].T)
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
    loaded = FORMATS[source_path.suffix.lower()].read(source_path)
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
        texture_array, texture_name = read_texture(texture)
    elif arrays["image"] is not None and texture_size_problem(*arrays["image"].size):
        # embedded in a GLB: refused before it is decoded
        which = ("embedded texture" if "(embedded in" in str(texture_name)
                 else f"texture {texture_name}")
        warnings.append(f"{name}: its {which} {texture_size_problem(*arrays['image'].size)}, "
                        f"so the mesh is shown without it.")
        texture_name = None
    elif arrays["image"] is not None:
        try:
            texture_array = image_to_array(arrays["image"])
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
        material_ids=arrays["material_ids"],
    )


def load_mesh(path: str | os.PathLike[str], texture: str | os.PathLike[str] | None = None,
              crease_angle: float = 60.0) -> RenderMesh:
    """``read_mesh`` then ``build_render_mesh``."""
    try:
        return build_render_mesh(read_mesh(path, texture), crease_angle)
    except MemoryError:
        name = Path(path).name or str(path)
        raise MeshLoadError(name, "is too large to load into the memory available") from None
