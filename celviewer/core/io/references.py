"""Where a file a mesh names (an MTL, a texture, a glTF URI) is, inside the mesh's folder.

Exporters write names as their own machine knows them: ``.\\tex.jpg`` and ``sub\\tex.png``
from Windows, ``C:\\Users\\me\\model\\tex.png`` as an absolute path, ``Skin.PNG`` for a file
saved as ``skin.png`` on a file system that ignores case. ``find_inside`` looks for the name
as written, then with ``/`` for ``\\``, then for ever shorter tails of its path, each exactly
and then ignoring case; only files in the folder (or below it) are ever found.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterator
from pathlib import Path

_DRIVE = re.compile(r"^[A-Za-z]:")


def name_candidates(name: str) -> Iterator[str]:
    """The relative names to try for ``name``, most faithful first, each once."""
    text = name.strip()
    portable = _DRIVE.sub("", text.replace("\\", "/"))
    parts = [part for part in portable.split("/") if part not in ("", ".")]
    seen: set[str] = set()
    for candidate in (text, text.lstrip("/"), *("/".join(parts[k:]) for k in range(len(parts)))):
        if candidate and candidate not in seen:
            seen.add(candidate)
            yield candidate


def match_case(folder: Path, relative: str) -> Path | None:
    """``folder/relative`` with each component that is not there exactly taken from the
    folder's entries ignoring case (the first in sorted order when several match)."""
    current = folder
    for part in relative.split("/"):
        if part in ("", "."):
            continue
        if part == "..":
            return None
        exact = current / part
        if os.path.lexists(exact):
            current = exact
            continue
        try:
            names = sorted(entry for entry in os.listdir(current) if entry.lower() == part.lower())
        except OSError:
            return None
        if not names:
            return None
        current = current / names[0]
    return current


def inside(folder: Path, name: str) -> Path:
    """``folder/name`` resolved, or ``ValueError`` when it is outside ``folder``."""
    root = folder.resolve()
    path = (root / name).resolve()
    if not path.is_relative_to(root):
        raise ValueError(f"{name!r} is outside {root}")
    return path


def find_inside(folder: Path, name: str,
                absolute: Callable[[str], Path] | None = None) -> Path | None:
    """The existing file (or link) in ``folder`` that ``name`` means, or None. ``absolute``
    turns a relative name into a checked path inside the folder (``inside`` by default;
    raising ``ValueError`` for a name outside it); what it raises otherwise propagates."""
    check = absolute or (lambda relative: inside(folder, relative))
    for candidate in name_candidates(name):
        try:
            path = check(candidate)
        except ValueError:
            continue
        if os.path.lexists(path):
            return Path(path)
        found = match_case(folder, candidate)
        if found is None:
            continue
        try:
            path = check(os.path.relpath(found, folder))
        except ValueError:
            continue
        if os.path.lexists(path):
            return Path(path)
    return None
