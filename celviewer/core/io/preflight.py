"""Checks made on every mesh file before it is parsed, so hostile files fail fast and cheaply.

- What the bytes really are: a PNG named ``.obj`` or an OBJ named ``.stl`` is named as such,
  instead of whatever the parser for the extension makes of it.
- Whether loading fits in memory: the file size times the format's memory factor (declared in
  the loader table) against the memory available now.

Each format's own header checks live with its reader (``io/stl.py``, ``io/ply.py`` ...); the
helpers they share (sizes and counts for messages, counting lines) are here.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator, Mapping
from pathlib import Path

from celviewer.core.errors import MeshLoadError

HEAD_BYTES = 1 << 16

_SIGNATURES = [
    (b"\x89PNG\r\n\x1a\n", "a PNG image"), (b"\xff\xd8\xff", "a JPEG image"),
    (b"GIF87a", "a GIF image"), (b"GIF89a", "a GIF image"), (b"BM", None),
    (b"PK\x03\x04", "a ZIP archive"), (b"\x1f\x8b", "a gzip-compressed file"),
    (b"%PDF", "a PDF document"), (b"7z\xbc\xaf\x27\x1c", "a 7-Zip archive"),
    (b"Rar!", "a RAR archive"), (b"\x7fELF", "a program (ELF executable)"),
    (b"glTF", ".glb"),
]


def size_text(count: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= scale:
            return f"{count / scale:.1f} {unit}"
    return f"{int(count)} bytes"


def count_text(count: int) -> str:
    if count >= 10**7 and count == 10 ** (len(str(count)) - 1):
        return f"10^{len(str(count)) - 1}"
    return str(count)


def sniff(head: bytes, size: int) -> str | None:
    """What ``head`` (the first bytes of a file of ``size`` bytes) looks like: a mesh suffix
    (".obj", ".ply", ...) for mesh formats, a phrase ("a PNG image") for anything else, or
    None when it cannot tell."""
    for signature, kind in _SIGNATURES:
        if head.startswith(signature):
            if signature == b"BM":  # bitmap: only if its header's size field matches
                if len(head) >= 6 and int.from_bytes(head[2:6], "little") == size:
                    return "a BMP image"
                continue
            return kind
    if head[:4] == b"RIFF" and head[8:12] == b"WEBP":
        return "a WebP image"
    if head.startswith(b"ply") and head[3:4] in (b"\n", b"\r"):
        return ".ply"
    if len(head) >= 84:
        count = int.from_bytes(head[80:84], "little")
        if count and 84 + 50 * count == size:
            return ".stl"
    if b"\0" in head:
        return None
    text = head.decode("latin-1").lstrip("\ufeff\xef\xbb\xbf \t\r\n")
    lower = text[:200].lower()
    if lower.startswith(("<!doctype html", "<html")):
        return "an HTML page"
    if lower.startswith("<?xml") or lower.startswith("<"):
        return "an XML file"
    if text.startswith("{") or text.startswith("["):
        if '"asset"' in text or '"buffers"' in text or '"meshes"' in text:
            return ".gltf"
        if '"celviewer-session"' in text:
            return "a celviewer session"
        if '"celviewer-ramp"' in text:
            return "a celviewer ramp"
        return "a JSON file"
    if re.match(r"(ST)?C?N?4?n?OFF\b", text):
        return ".off"
    if lower.startswith("solid") and "facet" in lower[:HEAD_BYTES]:
        return ".stl"
    if re.search(r"^[ \t]*(v|vt|vn|f)[ \t]+[-+.0-9]", text, re.MULTILINE):
        return ".obj"
    return None


def check_content(name: str, suffix: str, head: bytes, size: int,
                  labels: Mapping[str, str]) -> None:
    """Refuse a file whose bytes are clearly something other than its extension says;
    ``labels`` names each mesh suffix ("an OBJ file")."""
    if head.startswith((b"\xff\xfe", b"\xfe\xff")) and suffix in (".obj", ".off", ".gltf"):
        raise MeshLoadError(name, "is UTF-16 text; celviewer reads mesh files written in UTF-8 "
                            "(or Latin-1), so save it in one of those")
    kind = sniff(head, size)
    if kind is None or kind == suffix or (suffix == ".gltf" and kind == "a JSON file") or \
            (suffix == ".vrm" and kind == ".glb"):  # a VRM is a GLB
        return  # (JSON that is not glTF: the glTF reader says what is wrong with it)
    expected = labels[suffix]
    if kind.startswith("."):
        stem = name[: -len(suffix)] if name.lower().endswith(suffix) else name
        raise MeshLoadError(name, f"is {labels[kind]}, not {expected}; rename it to "
                            f"{stem}{kind} to open it")
    hint = ""
    if kind == "a celviewer session":
        hint = "; open it as a session"
    elif kind == "a celviewer ramp":
        hint = "; load it as a ramp"
    raise MeshLoadError(name, f"is {kind}, not {expected}{hint}")


#: A text line longer than this is not a mesh's line; it is skipped rather than gathered, so a
#: file of one endless line (or of NUL bytes) costs no memory.
MAX_LINE_BYTES = 1 << 20


def _lines(path: Path, start: int) -> Iterator[bytes]:
    """Blocks of whole lines from byte ``start`` on; lines over ``MAX_LINE_BYTES`` are cut to
    their first ``MAX_LINE_BYTES`` (so memory stays bounded whatever the file holds)."""
    with path.open("rb") as handle:
        handle.seek(start)
        rest = b""
        skipping = False
        while chunk := handle.read(1 << 22):
            if skipping:
                cut = chunk.find(b"\n")
                if cut < 0:
                    continue
                chunk, skipping = chunk[cut + 1:], False
            chunk = rest + chunk
            cut = chunk.rfind(b"\n") + 1
            if cut == 0:
                rest = chunk
                if len(rest) > MAX_LINE_BYTES:
                    yield rest[:MAX_LINE_BYTES] + b"\n"
                    rest, skipping = b"", True
                continue
            yield chunk[:cut]
            rest = chunk[cut:]
        if rest:
            yield rest + b"\n"


def count_lines(path: Path, start: int, pattern: re.Pattern[bytes] | None = None,
                enough: int | None = None) -> int:
    """Lines from byte ``start`` on (any line, or the lines ``pattern`` matches); stops reading
    once ``enough`` are found, so checking a header's counts reads no further than they reach."""
    total = 0
    for block in _lines(path, start):
        total += block.count(b"\n") if pattern is None else len(pattern.findall(block))
        if enough is not None and total >= enough:
            break
    return total


def count_tokens(path: Path, start: int, enough: int | None = None) -> int:
    """Whitespace-separated words from byte ``start`` on (a text mesh's numbers); stops
    reading once ``enough`` are found."""
    total = 0
    for block in _lines(path, start):  # whole lines: no word is cut between two blocks
        total += len(block.split())
        if enough is not None and total >= enough:
            break
    return total


def first_hole(path: Path, size: int) -> int | None:
    """Where the first hole of a sparse file starts (bytes that read as zeros but were never
    written), if it has one before its end. A text mesh never holds NUL bytes, so a hole in one
    means it is not what it claims, and reading it would take as long as its stated size."""
    try:
        with path.open("rb") as handle:
            hole = os.lseek(handle.fileno(), 0, os.SEEK_HOLE)
    except (OSError, AttributeError):  # no SEEK_HOLE here: nothing known
        return None
    return hole if hole < size else None


def check_text_body(name: str, path: Path, size: int, label: str) -> None:
    """Refuse a text mesh file that is sparse (see ``first_hole``)."""
    hole = first_hole(path, size)
    if hole is not None:
        raise MeshLoadError(name, f"is not {label}; from byte {hole} on it is an unwritten gap "
                            f"of a sparse file (NUL bytes), and it claims {size_text(size)}")


def tail(path: Path, count: int = 4096, *, skip_space: int = 0) -> bytes:
    """The last ``count`` bytes of the file, after first skipping up to ``skip_space`` bytes of
    trailing whitespace (an exporter's padding after the last line)."""
    size = path.stat().st_size
    end = size
    with path.open("rb") as handle:
        while skip_space > 0 and end > 0:
            step = min(1 << 16, end, skip_space)
            handle.seek(end - step)
            block = handle.read(step)
            kept = len(block.rstrip())
            end -= step - kept
            skip_space -= step - kept
            if kept:
                break
        handle.seek(max(end - count, 0))
        return handle.read(min(count, end))


def _read_int(path: str) -> int | None:
    try:
        text = Path(path).read_text().strip()
    except (OSError, ValueError):
        return None
    try:
        return int(text)
    except ValueError:
        return None  # "max": no limit


def _cgroup_room() -> int | None:
    """Room left under this process's cgroup memory limit, if it has one."""
    try:
        lines = Path("/proc/self/cgroup").read_text().splitlines()
    except OSError:
        return None
    for line in lines:
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _, controllers, group = parts
        if controllers == "":  # cgroup v2
            base = f"/sys/fs/cgroup{group.rstrip('/')}"
            limit, used = _read_int(f"{base}/memory.max"), _read_int(f"{base}/memory.current")
        elif "memory" in controllers.split(","):  # cgroup v1
            base = "/sys/fs/cgroup/memory"
            limit = _read_int(f"{base}/memory.limit_in_bytes")
            used = _read_int(f"{base}/memory.usage_in_bytes")
        else:
            continue
        if limit is not None and used is not None and limit < 1 << 60:
            return max(limit - used, 0)
    return None


def available_memory() -> int | None:
    """Bytes this process can still allocate without swapping, or None if unknown:
    MemAvailable (or free pages), capped by a cgroup memory limit."""
    room = None
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    room = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError):
        pass
    if room is None:
        try:
            room = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            room = None
    limit = _cgroup_room()
    if limit is not None:
        room = limit if room is None else min(room, limit)
    return room


def check_memory(name: str, size: int, factor: float, companions: int = 0) -> None:
    """Refuse a file whose reading needs ``factor`` bytes per file byte, plus ``companions``
    bytes for the buffers and textures it brings (``assets.companion_bytes``), when that is
    more than is free."""
    room = available_memory()
    if room is None:
        return
    needed = size * factor + companions
    if needed > room:
        what = f"this {size_text(size)} file"
        if companions:
            what += f" with its textures and buffers ({size_text(companions)})"
        raise MeshLoadError(name, f"is too large for the memory available; reading {what} "
                            f"needs about {size_text(needed)}, and {size_text(room)} is free")
