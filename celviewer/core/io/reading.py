"""``read_mesh``: a file through its reader in the loader table, into a normalised ``SourceMesh``.

Everything a user can get wrong with a file becomes a ``MeshLoadError`` with one sentence
that names the file.
"""

from __future__ import annotations

import dataclasses
import math
import os
import warnings as warnings_module
from collections.abc import Hashable
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError, shown_name
from celviewer.core.geometry import build_render_mesh, face_cross
from celviewer.core.geometry.orient import orient
from celviewer.core.io.scene import Loaded, Part
from celviewer.core.io.table import FORMATS, SUPPORTED_EXTENSIONS, check_mesh_file
from celviewer.core.io.textures import image_to_array, read_texture, texture_size_problem
from celviewer.core.meshdata import Material, RenderMesh, SourceMesh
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
    parts, materials, spans = _group_by_material(parts)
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
    normal_parts = [p.normals for p in parts if p.normals is not None]
    if len(normal_parts) == len(parts):
        normals = np.concatenate(normal_parts)
    tangents = None
    tangent_parts = [p.tangents for p in parts if p.tangents is not None]
    if tangent_parts and len(tangent_parts) == len(parts):
        tangents = np.concatenate(tangent_parts)

    # the most used texture: the one ``SourceMesh.texture`` names (the window's summary)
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
    vertex_colors = any(p.colors is not None for p in parts)
    if vertex_colors or (len(parts) > 1 and len(material_colors) > 1):
        # parts without vertex colours take their material's colour, so a multi-material
        # model without textures keeps its look
        def fill(part: Part) -> np.ndarray:
            if part.colors is not None:
                return part.colors
            # beside real vertex colours, white: the pass multiplies in the material colour
            rgba = (part.material_color if not vertex_colors else None) or (1.0, 1.0, 1.0, 1.0)
            return np.tile(np.asarray(rgba, dtype=np.float32), (len(part.vertices), 1))

        colors = np.concatenate([fill(p) for p in parts])
    return ({"vertices": vertices, "faces": faces, "normals": normals, "uvs": uvs,
             "colors": colors, "image": image, "image_name": image_name,
             "materials": materials, "spans": spans, "vertex_colors": vertex_colors,
             "tangents": tangents}, warnings)


def _material_key(part: Part) -> tuple[Hashable, ...]:
    m = part.material
    if m is None:
        return ("", part.image_key, part.material_color)
    return (m.name, part.image_key, m.color, m.alpha_mode, m.alpha_cutoff, m.double_sided,
            m.uv_scale, m.uv_offset, m.wrap, m.filter)


def _group_by_material(parts: list[Part]) -> tuple[list[Part], list[tuple[Material, Any]],
                                                    list[tuple[int, int, int]]]:
    """The parts reordered so each material's faces are one run (materials in order of first
    use), each material with its undecoded image, and the ``(material, first, count)`` runs."""
    groups: dict[tuple[Hashable, ...], int] = {}
    for part in parts:
        groups.setdefault(_material_key(part), len(groups))
    ordered = sorted(parts, key=lambda p: groups[_material_key(p)])  # stable
    materials: list[tuple[Material, Any]] = [None] * len(groups)  # type: ignore[list-item]
    spans: list[tuple[int, int, int]] = []
    first = 0
    for part in ordered:
        index = groups[_material_key(part)]
        if materials[index] is None:
            material = (dataclasses.replace(part.material) if part.material is not None else
                        Material("default", part.material_color or (1.0, 1.0, 1.0, 1.0)))
            materials[index] = (material, part.image)
        if spans and spans[-1][0] == index:
            spans[-1] = (index, spans[-1][1], spans[-1][2] + len(part.faces))
        else:
            spans.append((index, first, len(part.faces)))
        first += len(part.faces)
    return ordered, materials, spans


def _decode_textures(name: str, pairs: list[tuple[Material, Any]],
                     warnings: list[str]) -> list[Material]:
    """Each material with its texture decoded; one it cannot use keeps its colour, and a
    warning names the material and the file."""
    decoded: dict[int, np.ndarray | None] = {}
    materials = []
    for material, image in pairs:
        if image is not None and id(image) not in decoded:
            label = material.texture_name or "texture"
            which = ("embedded texture" if "(embedded in" in label else f"texture {label}")
            problem = texture_size_problem(*image.size)
            if problem:
                warnings.append(f"{name}: its {which} {problem}, so the mesh is shown without "
                                f"it; material {material.name} is drawn with its colour.")
                decoded[id(image)] = None
            else:
                try:
                    decoded[id(image)] = image_to_array(image)
                except MemoryError:
                    raise MeshLoadError(name, f"its texture {label} is too large to "
                                        f"load") from None
                except Exception:
                    warnings.append(f"{name}: its texture {label} is not a readable image, so "
                                    f"material {material.name} is drawn with its colour.")
                    decoded[id(image)] = None
        material.texture = decoded.get(id(image)) if image is not None else None
        if material.texture is None:
            material.texture_name = None
        materials.append(material)
    return materials


def _cut_away(name: str, materials: list[Material],
              spans: list[tuple[int, int, int]]) -> list[str]:
    """A warning when the alpha of materials removes all of their faces: a MASK material
    whose alpha (its colour's times its texture's most opaque texel) is below its cut-off,
    or a BLEND one of alpha 0 (MTL ``d 0``, say, or a ``Tr`` meant the other way)."""
    used = {index for index, _, count in spans if count} or set(range(len(materials)))
    gone = []
    for index in sorted(used):
        material = materials[index] if index < len(materials) else None
        if material is None or material.alpha_mode == "OPAQUE":
            continue
        alpha = material.color[3]
        if material.texture is not None:
            alpha *= float(material.texture[..., 3].max()) / 255.0
        if material.alpha_mode == "MASK" and alpha < material.alpha_cutoff:
            gone.append(f"{material.name} (alpha {alpha:.3g}, below its cut-off "
                        f"{material.alpha_cutoff:g})")
        elif material.alpha_mode == "BLEND" and alpha <= 0.0:
            gone.append(f"{material.name} (alpha 0)")
    if not gone:
        return []
    which = f"material {gone[0]}" if len(gone) == 1 else f"materials {', '.join(gone)}"
    if len(gone) == len(used):
        return [f"{name}: the alpha of its {which} cuts away every face, so nothing of it "
                "is drawn."]
    return [f"{name}: the alpha of {which} cuts away all of {'its' if len(gone) == 1 else 'their'}"
            " faces, so they are not drawn."]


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
    extent = float((high - low).max())
    if radius < 1e-140 and extent > 0.0:
        # squares of coordinates this small underflow to 0: measure the radius on the
        # coordinates scaled up by the extent instead
        pre = 1.0 / extent
        largest = 0.0
        for begin in range(0, n, _CHUNK):
            block = (vertices[begin:begin + _CHUNK] - center) * pre
            largest = max(largest, float(np.einsum("ij,ij->i", block, block).max()))
        radius = math.sqrt(largest) / pre
    if not radius < 1e37:  # float32 tops out near 3e38; also catches inf and NaN
        raise MeshLoadError(name, "has coordinates too large to handle")
    if radius == 0.0 or not math.isfinite(1.0 / radius):
        raise MeshLoadError(name, "all vertices are at one point (the mesh has zero size, or "
                            "its coordinates are too small to tell apart)")
    scale = 1.0 / radius
    if scale > 1e30 or radius < 1e-30:
        # tiny coordinates (1e-40) are subnormal in float32 and the scale overflows it:
        # scale in float64 before storing instead
        for begin in range(0, n, _CHUNK):
            positions[begin:begin + _CHUNK] = (vertices[begin:begin + _CHUNK] - center) * scale
    else:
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


def _used_only(vertices: np.ndarray, faces: np.ndarray, keep: np.ndarray | None) \
        -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """The vertices some face uses (stray ones would shift the centre and shrink the model
    without being drawn), the faces renumbered, and which of the file's vertices are kept
    (None: all; ``keep``: the ones an earlier call kept)."""
    used = np.zeros(len(vertices), dtype=bool)
    used[faces] = True
    if used.all():
        return vertices, faces, keep
    kept = np.flatnonzero(used)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[kept] = np.arange(len(kept))
    return (np.take(vertices, kept, axis=0), remap.take(faces),
            kept if keep is None else keep[kept])


def _has_own_area(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Per face, whether it has an area against its own size (in float64, as read): twice its
    area above 1e-9 times its longest edge squared. Only a face whose corners lie on one
    line or at one point fails, however small or far off the face is."""
    solid = np.empty(len(faces), dtype=bool)
    for begin in range(0, len(faces), _CHUNK):
        corners = faces[begin:begin + _CHUNK].T
        cross = face_cross(vertices, corners)
        area = np.einsum("ij,ij->i", cross, cross)
        longest = np.zeros(len(area))
        for a, b in ((0, 1), (1, 2), (2, 0)):
            edge = np.take(vertices, corners[a], axis=0) - np.take(vertices, corners[b], axis=0)
            longest = np.maximum(longest, np.einsum("ij,ij->i", edge, edge))
        solid[begin:begin + _CHUNK] = area > (1e-9 * longest) ** 2
    return solid


def _kept_spans(spans: list[tuple[int, int, int]], kept: np.ndarray) \
        -> list[tuple[int, int, int]]:
    """Material runs ``(material, first face, count)`` over the faces ``kept`` leaves."""
    result, first = [], 0
    for material, start, count in spans:
        left = int(kept[start:start + count].sum())
        if left:
            result.append((material, first, left))
            first += left
    return result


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
    # numpy's RuntimeWarnings (overflow, underflow, invalid values) are not for the user: every
    # number that matters is checked below and named in one sentence
    with np.errstate(all="ignore"), warnings_module.catch_warnings():
        warnings_module.simplefilter("ignore", RuntimeWarning)
        return _read_checked(source_path, name, texture)


def _read_checked(source_path: Path, name: str,
                  texture: str | os.PathLike[str] | None) -> SourceMesh:
    loaded = FORMATS[source_path.suffix.lower()].read(source_path)
    arrays, warnings = _combine(name, loaded)
    vertices: np.ndarray = arrays["vertices"]
    faces: np.ndarray = arrays["faces"]

    vertices, faces, keep = _used_only(vertices, faces, None)
    positions, center, scale = _normalise(name, vertices)
    spans = arrays["spans"]
    if not _has_area(positions, faces):
        # No face covers a pixel at the scale the bounding box sets. Judged against each
        # face's own size instead: faces of no area at all (corners on a line or at one
        # point) may set that scale far from the real surface, or the surface is of many
        # small faces. Only faces of no area go, with a warning.
        solid = _has_own_area(vertices, faces)
        if not solid.any():
            raise MeshLoadError(name, f"all {len(faces)} of its faces have zero area (they "
                                f"are lines or points), so there is nothing to draw")
        if not solid.all():
            dropped = int(len(faces) - solid.sum())
            warnings.append(f"{name}: {dropped} of its {len(faces)} faces have no area (their "
                            f"corners are on one line or at one point), so they were left "
                            f"out.")
            spans = _kept_spans(spans, solid)
            vertices, faces, keep = _used_only(vertices, faces[solid], keep)
            positions, center, scale = _normalise(name, vertices)

    def pick(array: np.ndarray | None) -> np.ndarray | None:
        if array is None:
            return None
        return np.ascontiguousarray(array if keep is None else array[keep], dtype=np.float32)

    normals = pick(arrays["normals"])
    tangents = pick(arrays["tangents"])
    uvs = pick(arrays["uvs"])
    colors = pick(arrays["colors"])

    materials = _decode_textures(name, arrays["materials"], warnings)
    warnings.extend(_cut_away(name, materials, spans))
    texture_array = None
    texture_name = arrays["image_name"]
    if texture is not None:
        if uvs is None:
            texture_label = shown_name(Path(texture).name or str(texture))
            raise MeshLoadError(name, f"has no texture coordinates (UVs), so the texture "
                                f"{texture_label} cannot be applied")
        texture_array, texture_name = read_texture(texture)
        for material in materials:  # the user's texture replaces every material's
            material.texture, material.texture_name = texture_array, texture_name
    else:
        # the most used texture, for what summarises the mesh in one name
        key = arrays["image"]
        for (material, image) in arrays["materials"]:
            if image is key and material.texture is not None:
                texture_array = material.texture
                break
        if texture_array is None:
            texture_name = None
    if uvs is None:
        for material in materials:  # a texture without coordinates cannot be placed
            material.texture = material.texture_name = None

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
        materials=materials,
        material_spans=spans,
        vertex_colors=arrays["vertex_colors"],
        tangents=tangents,
        kind=loaded.kind,
    )


def load_mesh(path: str | os.PathLike[str], texture: str | os.PathLike[str] | None = None,
              crease_angle: float = 60.0, up: str = "+y") -> RenderMesh:
    """``read_mesh``, turned so its ``up`` axis is +Y (``geometry.orient``), then
    ``build_render_mesh``."""
    try:
        return build_render_mesh(orient(read_mesh(path, texture), up), crease_angle)
    except MemoryError:
        name = Path(path).name or str(path)
        raise MeshLoadError(name, "is too large to load into the memory available") from None
