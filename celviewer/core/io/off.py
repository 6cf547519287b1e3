"""OFF (Object File Format), text."""

from __future__ import annotations

import re
from pathlib import Path

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.format import Format
from celviewer.core.io.preflight import count_lines, count_text, size_text
from celviewer.core.io.scene import Loaded, read_with_trimesh

LABEL = "an OFF file"

_OFF_DATA_LINE = re.compile(rb"^[ \t]*[^\s#]", re.MULTILINE)


def _read_off(path: Path) -> Loaded:
    return read_with_trimesh(path, "off", label=LABEL)


def check_off(name: str, path: Path, head: bytes, size: int) -> str:
    text = head.decode("latin-1")
    match = re.search(r"OFF\b", text)
    if match is None:
        return ""
    # the first line of numbers after the keyword: vertices, faces (and edges)
    rest = text[match.end():]
    counts = None
    for line in rest.splitlines():
        words = line.split("#", 1)[0].split()
        if words:
            try:
                counts = [int(w) for w in words[:2]]
            except ValueError:
                return ""  # trimesh names the malformed count line
            break
    if counts is None or len(counts) < 2:
        return ""
    vertices, faces = counts
    if vertices < 0 or faces < 0:
        raise MeshLoadError(name, "its OFF header announces a negative number of vertices "
                            "or faces")
    announced = f"{count_text(vertices)} vertices and {count_text(faces)} faces"
    # a vertex line holds at least "0 0 0\n", a face line "3 0 0 0\n"
    if 6 * vertices + 8 * faces > size:
        raise MeshLoadError(name, f"is truncated or corrupt; its header announces {announced}, "
                            f"more than its {size_text(size)} can hold")
    # trimesh reads one vertex or face per line and quietly stops where the file does
    lines = count_lines(path, 0, _OFF_DATA_LINE)
    needed = vertices + faces + 2  # the keyword and count lines
    if lines < needed and vertices + faces:
        found = max(lines - 2, 0)
        raise MeshLoadError(name, f"is truncated; its header announces {announced}, but "
                            f"only {found} of those {vertices + faces} lines are there")
    return ""


FORMAT = Format(".off", LABEL, _read_off, check_off, {"": 20.0})  # measured 17.7
