"""Wavefront OBJ (with its MTL materials and textures)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.format import Format, no_check
from celviewer.core.io.scene import Loaded, load_scene, resolver_for, resolver_warnings, scene_parts

LABEL = "an OBJ file"


def read_obj(path: Path) -> Loaded:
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
    resolver = resolver_for(path)
    scene = load_scene(path.name, _TextFile(text), "obj", resolver, path,
                       label=LABEL)
    loaded = scene_parts(path.name, scene, resolver)
    if not loaded.parts and loaded.non_surfaces and _has_obj_lines(text):
        loaded.non_surfaces[0] = "a line set"
    del text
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
