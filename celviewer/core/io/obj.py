"""Wavefront OBJ (with its MTL materials and textures)."""

from __future__ import annotations

import re
import warnings as warnings_module
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.format import Format, no_check
from celviewer.core.io.scene import (
    Loaded,
    Part,
    load_scene,
    resolver_for,
    resolver_warnings,
    scene_parts,
)

LABEL = "an OBJ file"


def read_obj(path: Path) -> Loaded:
    """OBJ: decoded here so a file that is not UTF-8 (Latin-1 comments or names are common)
    still loads; trimesh would otherwise need ``charset_normalizer``, which is not installed."""
    try:
        data = path.read_bytes()
    except OSError as error:
        raise MeshLoadError(path.name, f"cannot be read ({error.strerror})") from None
    plain = read_plain_obj(data)
    if plain is not None:
        return plain
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    del data
    warnings: list[str] = []
    if _SUSPECT_INDEX.search(text):
        text = _resolve_indices(path.name, text, warnings)
    resolver = resolver_for(path)
    scene = load_scene(path.name, _TextFile(text), "obj", resolver, path,
                       label=LABEL)
    loaded = scene_parts(path.name, scene, resolver)
    if not loaded.parts and loaded.non_surfaces and _has_obj_lines(text):
        loaded.non_surfaces[0] = "a line set"
    del text
    loaded.warnings[:0] = warnings
    resolver_warnings(path.name, resolver, loaded)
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


FORMAT = Format(".obj", LABEL, read_obj, no_check, {"": 9.0})  # measured 7.5 and 7.6


#: A face or line element with a negative (relative) index or an index 0, found without
#: splitting the file into lines: most files have neither and skip ``_resolve_indices``.
_SUSPECT_INDEX = re.compile(r"^[ \t]*[fl](?=[ \t])[^\n]*?[ \t/](?:-|0+(?![^/ \t\r\n]))", re.M)
_ELEMENT = re.compile(r"^[ \t]*([fl])[ \t]", re.M)
_COUNTED = {"v": 0, "vt": 1, "vn": 2}


def _resolve_indices(name: str, text: str, warnings: list[str]) -> str:
    """The OBJ text with relative (negative) indices made absolute, as the OBJ specification
    reads them: ``-1`` is the last vertex defined *before* the face. trimesh counts them from
    the end of the file instead, which differs as soon as vertices follow the face. A relative
    index reaching back past the first vertex can only point forward: it keeps trimesh's reading
    (from the end of the file) with a warning. An index 0 is refused: OBJ counts from 1."""
    lines = text.split("\n")
    seen = [0, 0, 0]
    totals = [0, 0, 0]
    for line in lines:
        key = line.lstrip()[:3].split(" ")[0].split("\t")[0]
        if key in _COUNTED:
            totals[_COUNTED[key]] += 1
    forward: list[int] = []
    for number, line in enumerate(lines, start=1):
        stripped = line.lstrip()
        key = stripped[:3].split(" ")[0].split("\t")[0]
        if key in _COUNTED:
            seen[_COUNTED[key]] += 1
            continue
        if key not in ("f", "l") or not _SUSPECT_INDEX.match(line):
            continue
        words = stripped.split("#", 1)[0].split()
        corners = [word.split("/") for word in words[1:]]
        indices: list[list[int | None]] = []
        for parts in corners:
            row: list[int | None] = []
            for part in parts[:3]:
                try:
                    row.append(int(part) if part else None)
                except ValueError:
                    row.append(None)  # trimesh names what is wrong with it
            indices.append(row)
        # one reading per face: a face with an index that cannot count back from where it
        # stands is read wholly from the end of the file, as trimesh reads it
        ahead = any(index is not None and index < 0 and -index > seen[slot]
                    for row in indices for slot, index in enumerate(row))
        if ahead:
            forward.append(number)
        base = totals if ahead else seen
        for parts, row in zip(corners, indices, strict=True):
            for slot, index in enumerate(row):
                if index == 0:
                    what = ("vertex", "texture coordinate", "normal")[slot]
                    raise MeshLoadError(name, f"line {number} uses {what} index 0, an invalid "
                                        "OBJ index (indices count from 1, or back from -1)")
                if index is not None and index < 0:
                    parts[slot] = str(base[slot] + 1 + index)
        lines[number - 1] = " ".join([words[0], *("/".join(parts) for parts in corners)])
    if forward:
        many = len(set(forward))
        where = f"line {forward[0]}" if many == 1 else f"{many} lines (the first is line " \
            f"{forward[0]})"
        warnings.append(f"{name}: {where} uses a relative (negative) index that reaches back "
                        "past the first vertex, so it points forward in the file; it was read "
                        "counting from the end of the file.")
    return "\n".join(lines)


#: Comment lines (trimesh reads a comment after a face as a broken index, so those stay) and
#: blank lines: found from the newline before them, so that re scans for a literal.
_COMMENT = re.compile(rb"\n#[^\n]*")
_BLANK = re.compile(rb"\n[ \r]*(?=\n)")
# no tabs: trimesh takes "v\t" for no vertex at all
_VERTEX_BYTES = b"0123456789 \n.eE+-v"
_FACE_BYTES = b"0123456789 \nf"
#: Put before each vertex line's numbers, so that one parse of the whole block shows whether
#: every line held three (a coordinate this large would be refused anyway).
_ROW_MARK = 1.5e308


def read_plain_obj(data: bytes) -> Loaded | None:
    """An OBJ of nothing but comments, then its vertices (``v x y z``), then its triangles
    (``f a b c``, positive indices), read with numpy as trimesh reads it (twice as fast, and
    without importing trimesh: about a second of a still's start-up); None for any other
    OBJ (texture coordinates, normals, materials, groups, other polygons...), which trimesh
    reads."""
    text = b"\n" + data.replace(b"\r", b"") if b"\r" in data else b"\n" + data
    if b"\n#" in text:
        text = _COMMENT.sub(b"", text)
    text = _BLANK.sub(b"", text).rstrip(b" \n") + b"\n"
    split = text.find(b"\nf ")
    if not text.startswith(b"\nv ") or split < 0:
        return None
    vertices_text, faces_text = text[:split], text[split:-1]
    # only the characters of numbers and of the one keyword in each block, so every other
    # element (vt, vn, usemtl, o, slashes, negative indices, tabs) falls through to trimesh;
    # and every line of a block starts with its keyword
    vertex_lines, face_lines = vertices_text.count(b"\n"), faces_text.count(b"\n")
    if vertices_text.translate(None, _VERTEX_BYTES) or faces_text.translate(None, _FACE_BYTES) \
            or vertices_text.count(b"\nv ") != vertex_lines \
            or faces_text.count(b"\nf ") != face_lines or b"v" in faces_text:
        return None
    try:
        with warnings_module.catch_warnings():
            warnings_module.simplefilter("error")  # a token that is not a number
            rows = np.fromstring(vertices_text.replace(b"\nv ", b" 1.5e308 ").decode("ascii"),
                                 sep=" ")
            indices = np.fromstring(faces_text.replace(b"\nf ", b" 0 ").decode("ascii"), sep=" ",
                                    dtype=np.int64)
    except (ValueError, DeprecationWarning, RuntimeWarning):
        return None
    if len(rows) != 4 * vertex_lines or len(indices) != 4 * face_lines:
        return None
    rows, indices = rows.reshape(-1, 4), indices.reshape(-1, 4)
    faces = indices[:, 1:]
    # each line held three numbers exactly: the marks where they belong, and nowhere else
    if not ((rows[:, 0] == _ROW_MARK).all() and (indices[:, 0] == 0).all()) \
            or (rows[:, 1:] == _ROW_MARK).any() or faces.min() < 1 \
            or faces.max() > vertex_lines:
        return None  # let trimesh's reading (and its messages) decide
    return Loaded(parts=[Part(np.ascontiguousarray(rows[:, 1:]), faces - 1, None, None, None,
                              None, None, None)])
