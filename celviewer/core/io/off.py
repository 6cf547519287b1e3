"""OFF (Object File Format), text."""

from __future__ import annotations

import re
from pathlib import Path

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.format import Format
from celviewer.core.io.preflight import check_text_body, count_lines, count_text, size_text
from celviewer.core.io.scene import Loaded, read_with_trimesh

LABEL = "an OFF file"

_OFF_DATA_LINE = re.compile(rb"^[ \t]*[^\s#]", re.MULTILINE)


#: The keyword (after any comments) with the counts on its own line: ``OFF 8 6 0``.
_COUNTS_ON_KEYWORD_LINE = re.compile(
    rb"\A(\s*(?:#[^\n]*\n\s*)*)((?:ST)?C?N?4?n?OFF)[ \t]+([-+0-9][^\n#]*)(?:#[^\n]*)?")


def _read_off(path: Path) -> Loaded:
    """OFF through trimesh. The counts may stand on the keyword's line (``OFF 8 6 0``), which
    the format allows and trimesh does not read: that file is handed over with them on a line
    of their own."""
    with path.open("rb") as handle:
        start = handle.read(4096)
    if _COUNTS_ON_KEYWORD_LINE.match(start) is None:
        return read_with_trimesh(path, "off", label=LABEL)
    data = _COUNTS_ON_KEYWORD_LINE.sub(rb"\1\2\n\3", path.read_bytes(), count=1)
    return read_with_trimesh(path, "off", label=LABEL, data=data)


def check_off(name: str, path: Path, head: bytes, size: int) -> str:
    text = head.decode("latin-1")
    match = re.search(r"OFF\b", text)
    if match is None:
        return ""
    # the first line of numbers after the keyword: vertices, faces (and edges)
    rest = text[match.end():]
    counts = None
    on_keyword_line = bool(rest.split("\n", 1)[0].split("#", 1)[0].strip())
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
    check_text_body(name, path, size, LABEL)
    # trimesh reads one vertex or face per line and quietly stops where the file does
    needed = vertices + faces + (1 if on_keyword_line else 2)  # the keyword and count lines
    lines = count_lines(path, 0, _OFF_DATA_LINE, enough=needed)
    if lines < needed and vertices + faces:
        found = max(lines - (needed - vertices - faces), 0)
        raise MeshLoadError(name, f"is truncated; its header announces {announced}, but "
                            f"only {found} of those {vertices + faces} lines are there")
    return ""


FORMAT = Format(".off", LABEL, _read_off, check_off, {"": 20.0})  # measured 17.7
