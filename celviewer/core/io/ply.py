"""PLY, text and binary, including faces stored as triangle strips."""

from __future__ import annotations

import io
import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError, describe_error
from celviewer.core.io.format import Format
from celviewer.core.io.ply_header import (
    HEADER_END,
    PlyElement,
    PlyHeader,
    header_head,
    parse_header,
)
from celviewer.core.io.preflight import (
    HEAD_BYTES,
    check_text_body,
    count_lines,
    count_text,
    count_tokens,
    size_text,
)
from celviewer.core.io.scene import (
    Loaded,
    Part,
    load_scene,
    resolver_for,
    resolver_warnings,
    scene_parts,
)

LABEL = "a PLY file"


def read_ply(path: Path) -> Loaded:
    """PLY, plus faces stored as a ``tristrips`` element (trimesh reads those as a point cloud).
    The common binary layout is read here directly (``read_plain_binary``). A text PLY that
    trimesh cannot make sense of is first checked for being cut short."""
    plain = read_plain_binary(path)
    if plain is not None:
        return plain
    resolver = resolver_for(path)
    try:
        scene = load_scene(path.name, _trimesh_source(path), "ply", resolver, path,
                           label=LABEL)
    except MeshLoadError:
        _refuse_if_short(path)
        raise
    loaded = scene_parts(path.name, scene)
    if not loaded.parts:
        for geometry in scene.geometry.values():
            part = _tristrip_part(path.name, geometry)
            if part is not None:
                loaded.parts.append(part)
                loaded.non_surfaces.clear()
    if not loaded.parts or any(len(part.faces) and int(part.faces.max()) >= len(part.vertices)
                               for part in loaded.parts):
        _refuse_if_short(path)  # what trimesh read of a short file is no surface
    resolver_warnings(path.name, resolver, loaded)
    return loaded


def _trimesh_source(path: Path) -> str | io.BytesIO:
    """What trimesh reads: the file, or, when its header is not in canonical form (blank
    lines, odd spacing, comments before ``format``: see ``ply_header``) or its text is not one
    row per line, the canonical header followed by the file's body (its rows put one per line).
    """
    with path.open("rb") as handle:
        header = parse_header(path.name, header_head(path.name, path, handle.read(HEAD_BYTES)))
        if header is None:
            return str(path)
        handle.seek(header.end)
        if header.format == "ascii":
            text = handle.read()
            rows = _rows_one_per_line(text, header.elements)
            if rows is None and not header.rewritten:
                return str(path)
            return io.BytesIO(header.canonical + (text if rows is None else rows))
        if not header.rewritten:
            return str(path)
        source = io.BytesIO()
        source.write(header.canonical)
        shutil.copyfileobj(handle, source)
    source.seek(0)
    return source


#: A blank line (or one of spaces) after the first line of a text body (a pattern that starts
#: with a newline: searched at the speed of a byte search, about 0.3 s for 70 MB).
_BLANK_LINE = re.compile(rb"\n[ \t\r\f\v]*\n")
_LEADING_BLANK = re.compile(rb"[ \t\r\f\v]*\n")


def _rows_one_per_line(text: bytes, elements: tuple[PlyElement, ...]) -> bytes | None:
    """A text body whose rows are not one per line (blank lines between them, a row broken
    over lines, rows joined on one: rply and MeshLab read such files, as the numbers say
    where each row ends; trimesh reads a line per row) with its rows put one per line; None
    for a body already written so (most files: checked at the speed of a byte search), or
    one whose numbers do not make the rows (the reader then says what is wrong)."""
    body = text.rstrip()
    rows = sum(e.count for e in elements)
    blank = _LEADING_BLANK.match(body) or _BLANK_LINE.search(body)
    if (body.count(b"\n") + 1 if body else 0) == rows and not blank:
        return None
    tokens = body.split()
    position, lines = 0, []
    for element in elements:
        lists = [p.count_type is not None for p in element.properties]
        for _ in range(element.count):
            start = position
            for is_list in lists:
                try:
                    position += 1 + (int(tokens[position]) if is_list else 0)
                except (IndexError, ValueError):
                    return None
            if position > len(tokens):
                return None
            lines.append(b" ".join(tokens[start:position]))
    return b"\n".join(lines) + b"\n"


#: A text PLY body up to this size is walked row by row to see whether it ends early; a
#: larger one is only checked against the least its header needs (a failure path only).
_WALKED_BYTES = 64 << 20


def _refuse_if_short(path: Path) -> None:
    """A text PLY whose body ends before the rows its header announces (counting each row's
    numbers, a list's own count among them) is truncated: refused saying so, rather than
    with what trimesh made of the numbers it found."""
    with path.open("rb") as handle:
        head = handle.read(HEAD_BYTES)
    header = parse_header(path.name, header_head(path.name, path, head))
    if header is None or header.format != "ascii":
        return
    elements = header.elements
    needed = sum(e.count * e.least_numbers for e in elements)
    found = count_tokens(path, header.end, enough=needed)
    short = found < needed
    if not short and path.stat().st_size - header.end <= _WALKED_BYTES:
        short = _rows_run_out(path.read_bytes()[header.end:].split(), elements)
    if short:
        raise MeshLoadError(path.name, f"is truncated; its header announces "
                            f"{_announced(elements)}, but its text ends before the last of "
                            "them")


def _rows_run_out(tokens: list[bytes], elements: tuple[PlyElement, ...]) -> bool:
    """Whether the announced rows read past the last of ``tokens``."""
    position = 0
    for element in elements:
        lists = [p.count_type is not None for p in element.properties]
        if not any(lists):
            position += element.count * len(lists)
            continue
        for _ in range(element.count):
            for is_list in lists:
                if position >= len(tokens):
                    return True
                try:
                    position += 1 + (int(float(tokens[position])) if is_list else 0)
                except (ValueError, OverflowError):  # not a count (a word, inf, nan): not
                    return False  # a truncation, so trimesh's sentence stands
        if position > len(tokens):
            return True
    return position > len(tokens)


def _tristrip_part(name: str, geometry: Any) -> Part | None:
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
                            f"({describe_error(error)})") from None
    faces = strips_to_triangles(indices)
    if not len(faces):  # strips too short to make a triangle: no surface
        return None
    return Part(vertices, faces, None, None, None, None, None, None)


def strips_to_triangles(indices: np.ndarray) -> np.ndarray:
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
    kept: np.ndarray = tri[valid]
    return kept


def _announced(elements: tuple[PlyElement, ...]) -> str:
    named = {"vertex": ("vertex", "vertices"), "face": ("face", "faces")}
    parts = []
    for element, count in ((e.name, e.count) for e in elements):
        if count:
            one, many = named.get(element, (f"{element} row", f"{element} rows"))
            parts.append(f"{count_text(count)} {one if count == 1 else many}")
    return " and ".join(parts) if parts else "no data"


def check_ply(name: str, path: Path, head: bytes, size: int) -> str:
    """The PLY's variant ("ascii" or "binary"); refuses a header that never ends, is not a
    valid PLY header, or announces more than the file can hold."""
    header: PlyHeader | None = parse_header(name, header_head(name, path, head))
    if header is None:
        return "binary"
    elements, header_end = header.elements, header.end
    body = size - header_end
    if header.format.startswith("binary"):
        least = sum(e.count * (e.fixed_bytes + e.least_list_bytes) for e in elements)
        if least > body:
            raise MeshLoadError(name, f"is truncated or corrupt; its header announces "
                                f"{_announced(elements)} (at least {size_text(least)}), but "
                                f"the file holds {size_text(body)} after the header")
        return "binary"
    rows = sum(e.count for e in elements)
    # one element per line, at least two characters each ("0\n"): a cheap bound first
    if 2 * rows > body:
        raise MeshLoadError(name, f"is truncated or corrupt; its header announces "
                            f"{_announced(elements)}, more than its {size_text(body)} of text "
                            "after the header can hold")
    check_text_body(name, path, size, "a text PLY file")
    if rows:
        lines = count_lines(path, header_end, enough=rows)
        # rows joined on a line are not missing: the numbers tell (``_rows_one_per_line``)
        needed = sum(e.count * e.least_numbers for e in elements)
        if lines < rows and count_tokens(path, header_end, enough=needed) < needed:
            raise MeshLoadError(name, f"is truncated; its header announces "
                                f"{_announced(elements)} ({rows} lines), but only {lines} "
                                "lines follow it")
    return "ascii"


# measured: binary 14.3 and 18.3, text 17.2
FORMAT = Format(".ply", LABEL, read_ply, check_ply, {"binary": 21.0, "ascii": 20.0})


#: PLY scalar types as little-endian numpy dtypes.
_LE_TYPES = {"char": "i1", "uchar": "u1", "int8": "i1", "uint8": "u1", "short": "<i2",
             "ushort": "<u2", "int16": "<i2", "uint16": "<u2", "int": "<i4", "uint": "<u4",
             "int32": "<i4", "uint32": "<u4", "float": "<f4", "float32": "<f4",
             "double": "<f8", "float64": "<f8"}
#: Vertex properties trimesh reads as texture coordinates: such files go through it.
_UV_NAMES = frozenset({"texture_u", "texture_v", "u", "v", "s", "t"})
_PLAIN_HEAD_BYTES = 1 << 16


def _plain_layout(header: list[str]) -> tuple[np.dtype, int, np.dtype, int] | None:
    """(vertex row dtype, vertex count, face row dtype, face count) of a header that only
    declares binary little-endian vertices (scalars) then triangles-or-more faces (one index
    list), with no texture; None for anything else."""
    if not header or header[0] != "ply" or "format binary_little_endian 1.0" not in header:
        return None
    elements: list[tuple[str, int, list[tuple[str, str]], list[tuple[str, str, str]]]] = []
    for line in header[1:]:
        words = line.split()
        if not words or words[0] in ("format", "obj_info") or (
                words[0] == "comment" and "texture" not in line.lower()):
            continue
        if words[0] == "element" and len(words) == 3 and words[2].isdigit():
            elements.append((words[1], int(words[2]), [], []))
        elif words[0] == "property" and elements and len(words) == 3 \
                and words[1] in _LE_TYPES:
            elements[-1][2].append((words[2], _LE_TYPES[words[1]]))
        elif words[0] == "property" and elements and len(words) == 5 and words[1] == "list" \
                and words[2] in _LE_TYPES and words[3] in _LE_TYPES:
            elements[-1][3].append((words[4], _LE_TYPES[words[2]], _LE_TYPES[words[3]]))
        else:
            return None
    if [e[0] for e in elements] != ["vertex", "face"]:
        return None
    (_, vertex_count, vertex_props, vertex_lists), (_, face_count, face_props, face_lists) = \
        elements
    names = {name for name, _ in vertex_props}
    if vertex_lists or face_props or len(face_lists) != 1 or not {"x", "y", "z"} <= names \
            or names & _UV_NAMES or len(names) != len(vertex_props) or not face_count:
        return None
    colours = [name for name in ("red", "green", "blue", "alpha") if name in names]
    if colours and (len(colours) < 3 or any(dict(vertex_props)[c] != "u1" for c in colours)):
        return None  # float colours: trimesh rounds them to bytes
    name, count_type, index_type = face_lists[0]
    if name not in ("vertex_indices", "vertex_index") or count_type[-2] not in "iu" \
            or index_type[-2] not in "iu":
        return None
    face_dtype = np.dtype([("count", count_type), ("index", index_type, (3,))])
    return np.dtype(vertex_props), vertex_count, face_dtype, face_count


def read_plain_binary(path: Path) -> Loaded | None:
    """A binary PLY of vertices (positions, optional normals and byte colours) and triangles,
    read with numpy as trimesh would read it, without importing trimesh (about a second of a
    still's start-up); None for any other PLY, which trimesh reads."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(_PLAIN_HEAD_BYTES)
            end = HEADER_END.search(head)
            if end is None:
                return None
            layout = _plain_layout(head[: end.start()].decode("ascii").splitlines())
            if layout is None:
                return None
            vertex_dtype, vertex_count, face_dtype, face_count = layout
            handle.seek(end.end())
            vertex_bytes = vertex_dtype.itemsize * vertex_count
            data = handle.read(vertex_bytes + face_dtype.itemsize * face_count)
    except (OSError, UnicodeDecodeError):
        return None
    if len(data) != vertex_bytes + face_dtype.itemsize * face_count:
        return None  # short, or not all triangles: trimesh says what it is
    rows = np.frombuffer(data, dtype=vertex_dtype, count=vertex_count)
    face_rows = np.frombuffer(data, dtype=face_dtype, count=face_count, offset=vertex_bytes)
    if not (face_rows["count"] == 3).all():
        return None
    vertices = np.column_stack([rows[c] for c in "xyz"]).astype(np.float64)
    names = vertex_dtype.names or ()
    normals = None
    if {"nx", "ny", "nz"} <= set(names):
        normals = np.column_stack([rows[c] for c in ("nx", "ny", "nz")]).astype(np.float64)
    colours = None
    if "red" in names:
        channels = [rows[c] for c in ("red", "green", "blue", "alpha") if c in names]
        colours = np.ones((vertex_count, 4), dtype=np.float32)
        colours[:, : len(channels)] = np.column_stack(channels) / np.float32(255.0)
    faces = face_rows["index"].astype(np.int64)
    return Loaded(parts=[Part(vertices, faces, normals, None, colours, None, None, None)])
