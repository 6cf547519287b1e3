"""What a mesh format declares for the loader table (``celviewer.core.io.table``)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from celviewer.core.io.scene import Loaded

#: A preflight check: (file name, path, first bytes, size) -> the memory variant to budget
#: for ("" when the format has one); raises MeshLoadError for a file it refuses.
Check = Callable[[str, Path, bytes, int], str]


def no_check(name: str, path: Path, head: bytes, size: int) -> str:
    """For formats whose headers announce nothing to check against the file size."""
    return ""


@dataclass(frozen=True)
class Format:
    """One row of the loader table.

    ``memory`` is the peak memory while reading and building a mesh, per byte of file, for each
    variant ``check`` can return: peak RSS above the interpreter after imports, divided by the
    file size, for tori of 2 and 10 million triangles; the larger, plus about 15 %.
    """

    suffix: str  # ".obj", lower case
    label: str  # "an OBJ file", for messages
    read: Callable[[Path], Loaded]
    check: Check
    memory: Mapping[str, float]
