"""Checks made on a mesh file before it is parsed, so hostile files fail fast and cheaply.

- What the bytes really are: a PNG named ``.obj`` or an OBJ named ``.stl`` is named as such,
  instead of whatever the parser for the extension makes of it.
- Whether the counts a header announces fit the file: a binary PLY or STL header claiming
  10^12 faces is refused from the header, before anything is allocated for them; a text PLY or
  OFF file with fewer lines than its header announces is truncated (trimesh would quietly read
  what is there).
- Whether loading fits in memory: the file size times the peak memory per file byte measured
  for each format (trimesh's parse plus the render mesh) against the memory available now.

Everything here reads at most a few chunks of the file (except counting the lines of text PLY
and OFF files, a small fraction of their parse time) and raises ``MeshLoadError`` with one
sentence that names the file.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterator
from pathlib import Path

from celviewer.core.errors import MeshLoadError

HEAD_BYTES = 1 << 16

#: Peak memory while reading and building a mesh, per byte of file, by format: peak RSS above
#: the interpreter after imports, divided by the file size, for a torus of 2 million triangles
#: (OBJ 7.5, binary PLY 14.3, text PLY 17.2, binary STL 9.2, text STL 6.5, OFF 17.7, GLB 14.1)
#: and of 10 million (OBJ 7.6, binary PLY 18.3, binary STL 10.4, GLB 18.3); the larger, plus
#: about 15 %.
EXPANSION = {"obj": 9.0, "ply-binary": 21.0, "ply-ascii": 20.0, "stl-binary": 12.0,
             "stl-ascii": 8.0, "off": 20.0, "glb": 21.0, "gltf": 21.0}

#: Textures above this many pixels are refused before they are decoded (8192 x 8192 RGBA is
#: 256 MB; GPUs commonly allow 16384 x 16384, which would be 1 GB).
MAX_TEXTURE_PIXELS = 8192 * 8192

_LABELS = {".obj": "an OBJ file", ".stl": "an STL file", ".ply": "a PLY file",
           ".off": "an OFF file", ".glb": "a GLB file", ".gltf": "a glTF file"}

_SIGNATURES = [
    (b"\x89PNG\r\n\x1a\n", "a PNG image"), (b"\xff\xd8\xff", "a JPEG image"),
    (b"GIF87a", "a GIF image"), (b"GIF89a", "a GIF image"), (b"BM", None),
    (b"PK\x03\x04", "a ZIP archive"), (b"\x1f\x8b", "a gzip-compressed file"),
    (b"%PDF", "a PDF document"), (b"7z\xbc\xaf\x27\x1c", "a 7-Zip archive"),
    (b"Rar!", "a RAR archive"), (b"\x7fELF", "a program (ELF executable)"),
    (b"glTF", ".glb"),
]

_PLY_TYPES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2,
              "int16": 2, "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4,
              "float": 4, "float32": 4, "double": 8, "float64": 8}


def _size_text(count: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= scale:
            return f"{count / scale:.1f} {unit}"
    return f"{int(count)} bytes"


def _count_text(count: int) -> str:
    if count >= 10**7 and count == 10 ** (len(str(count)) - 1):
        return f"10^{len(str(count)) - 1}"
    return str(count)


# --- what the content is -----------------------------------------------------------------------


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


def check_content(name: str, suffix: str, head: bytes, size: int) -> None:
    """Refuse a file whose bytes are clearly something other than its extension says."""
    if head.startswith((b"\xff\xfe", b"\xfe\xff")) and suffix in (".obj", ".off", ".gltf"):
        raise MeshLoadError(name, "is UTF-16 text; celviewer reads mesh files written in UTF-8 "
                            "(or Latin-1), so save it in one of those")
    kind = sniff(head, size)
    if kind is None or kind == suffix or (suffix == ".gltf" and kind == "a JSON file"):
        return  # (JSON that is not glTF: the glTF reader says what is wrong with it)
    expected = _LABELS[suffix]
    if kind.startswith("."):
        stem = name[: -len(suffix)] if name.lower().endswith(suffix) else name
        raise MeshLoadError(name, f"is {_LABELS[kind]}, not {expected}; rename it to "
                            f"{stem}{kind} to open it")
    hint = ""
    if kind == "a celviewer session":
        hint = "; open it as a session"
    elif kind == "a celviewer ramp":
        hint = "; load it as a ramp"
    raise MeshLoadError(name, f"is {kind}, not {expected}{hint}")


# --- headers against the file size ------------------------------------------------------------


def _ply_header(head: bytes) -> tuple[str, list[tuple[str, int, int, int]], int] | None:
    """(format, [(element, count, fixed bytes per row, bytes per list count)], header length)
    of a PLY header, or None when the head holds no complete header (trimesh then reports)."""
    end = re.search(rb"end_header[ \t]*\r?\n", head)
    if end is None:
        return None
    try:
        lines = head[: end.start()].decode("ascii").splitlines()
    except UnicodeDecodeError:
        return None
    fmt = ""
    elements: list[list] = []
    for line in lines[1:]:
        words = line.split()
        if not words:
            continue
        if words[0] == "format" and len(words) >= 2:
            fmt = words[1]
        elif words[0] == "element" and len(words) == 3:
            try:
                count = int(words[2])
            except ValueError:
                return None
            elements.append([words[1], count, 0, 0])
        elif words[0] == "property" and elements:
            if len(words) == 5 and words[1] == "list":
                count_size = _PLY_TYPES.get(words[2], 1)
                item_size = _PLY_TYPES.get(words[3], 1)
                # a face has at least 3 corners; any other list may be empty
                least = 3 if elements[-1][0] == "face" else 0
                elements[-1][3] += count_size + least * item_size
            elif len(words) == 3:
                elements[-1][2] += _PLY_TYPES.get(words[1], 1)
    return fmt, [tuple(e) for e in elements], end.end()


def _lines(path: Path, start: int) -> Iterator[bytes]:
    with path.open("rb") as handle:
        handle.seek(start)
        rest = b""
        while chunk := handle.read(1 << 22):
            chunk = rest + chunk
            cut = chunk.rfind(b"\n") + 1
            if cut == 0:
                rest = chunk
                continue
            yield chunk[:cut]
            rest = chunk[cut:]
        if rest:
            yield rest + b"\n"


def _count_lines(path: Path, start: int, pattern: re.Pattern[bytes] | None = None) -> int:
    """Lines from byte ``start`` on (any line, or the lines ``pattern`` matches)."""
    total = 0
    for block in _lines(path, start):
        total += block.count(b"\n") if pattern is None else len(pattern.findall(block))
    return total


def _announced(elements: list[tuple[str, int, int, int]]) -> str:
    named = {"vertex": ("vertex", "vertices"), "face": ("face", "faces")}
    parts = []
    for element, count, _, _ in elements:
        if count:
            one, many = named.get(element, (f"{element} row", f"{element} rows"))
            parts.append(f"{_count_text(count)} {one if count == 1 else many}")
    return " and ".join(parts) if parts else "no data"


def _check_ply(name: str, path: Path, head: bytes, size: int) -> str:
    """The PLY's format key for EXPANSION; refuses a header the file cannot hold."""
    parsed = _ply_header(head)
    if parsed is None:
        return "ply-binary"
    fmt, elements, header_end = parsed
    if any(count < 0 for _, count, _, _ in elements):
        raise MeshLoadError(name, "its PLY header announces a negative number of elements")
    body = size - header_end
    if fmt.startswith("binary"):
        least = sum(count * (fixed + lists) for _, count, fixed, lists in elements)
        if least > body:
            raise MeshLoadError(name, f"is truncated or corrupt; its header announces "
                                f"{_announced(elements)} (at least {_size_text(least)}), but "
                                f"the file holds {_size_text(body)} after the header")
        return "ply-binary"
    rows = sum(count for _, count, _, _ in elements)
    # one element per line, at least two characters each ("0\n"): a cheap bound first
    if 2 * rows > body:
        raise MeshLoadError(name, f"is truncated or corrupt; its header announces "
                            f"{_announced(elements)}, more than its {_size_text(body)} of text "
                            "after the header can hold")
    if rows:
        lines = _count_lines(path, header_end)
        if lines < rows:
            raise MeshLoadError(name, f"is truncated; its header announces "
                                f"{_announced(elements)} ({rows} lines), but only {lines} "
                                "lines follow it")
    return "ply-ascii"


_OFF_DATA_LINE = re.compile(rb"^[ \t]*[^\s#]", re.MULTILINE)


def _check_off(name: str, path: Path, head: bytes, size: int) -> None:
    text = head.decode("latin-1")
    match = re.search(r"OFF\b", text)
    if match is None:
        return
    # the first line of numbers after the keyword: vertices, faces (and edges)
    rest = text[match.end():]
    counts = None
    for line in rest.splitlines():
        words = line.split("#", 1)[0].split()
        if words:
            try:
                counts = [int(w) for w in words[:2]]
            except ValueError:
                return  # trimesh names the malformed count line
            break
    if counts is None or len(counts) < 2:
        return
    vertices, faces = counts
    if vertices < 0 or faces < 0:
        raise MeshLoadError(name, "its OFF header announces a negative number of vertices "
                            "or faces")
    announced = f"{_count_text(vertices)} vertices and {_count_text(faces)} faces"
    # a vertex line holds at least "0 0 0\n", a face line "3 0 0 0\n"
    if 6 * vertices + 8 * faces > size:
        raise MeshLoadError(name, f"is truncated or corrupt; its header announces {announced}, "
                            f"more than its {_size_text(size)} can hold")
    # trimesh reads one vertex or face per line and quietly stops where the file does
    lines = _count_lines(path, 0, _OFF_DATA_LINE)
    needed = vertices + faces + 2  # the keyword and count lines
    if lines < needed and vertices + faces:
        found = max(lines - 2, 0)
        raise MeshLoadError(name, f"is truncated; its header announces {announced}, but "
                            f"only {found} of those {vertices + faces} lines are there")


def _tail(path: Path, count: int = 4096) -> bytes:
    with path.open("rb") as handle:
        handle.seek(max(path.stat().st_size - count, 0))
        return handle.read(count)


def _check_stl(name: str, path: Path, head: bytes, size: int) -> str:
    text_like = b"\0" not in head[:HEAD_BYTES] and head.lstrip()[:5].lower() == b"solid"
    if text_like and (size < 84 or 84 + 50 * int.from_bytes(head[80:84], "little") != size):
        if b"endsolid" not in _tail(path).lower():
            raise MeshLoadError(name, "is truncated; the text STL file does not end with "
                                "an 'endsolid' line")
        return "stl-ascii"
    if size < 84:
        raise MeshLoadError(name, f"is not a complete STL file; it is {size} bytes, shorter "
                            "than the 84-byte header of a binary STL")
    count = int.from_bytes(head[80:84], "little")
    expected = 84 + 50 * count
    if size < expected:
        raise MeshLoadError(name, f"is not a complete STL file; its header announces "
                            f"{_count_text(count)} triangles ({_size_text(expected)}) but the "
                            f"file is {_size_text(size)}")
    return "stl-binary"


def _check_glb(name: str, head: bytes, size: int) -> None:
    if len(head) < 20:
        raise MeshLoadError(name, f"is not a complete GLB file; it is {size} bytes, shorter "
                            "than the 20-byte GLB header")
    version, length, json_length = (int.from_bytes(head[i:i + 4], "little") for i in (4, 8, 12))
    if version != 2:
        raise MeshLoadError(name, f"is a GLB file of version {version}; celviewer reads "
                            "glTF 2.0")
    if head[16:20] != b"JSON":
        raise MeshLoadError(name, "is a corrupt GLB file; its first chunk is not the JSON "
                            "chunk")
    if length > size or 20 + json_length > size:
        claimed = max(length, 20 + json_length)
        raise MeshLoadError(name, f"is truncated or corrupt; its GLB header announces "
                            f"{_size_text(claimed)}, but the file is {_size_text(size)}")


# --- memory ------------------------------------------------------------------------------------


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


def check_memory(name: str, size: int, kind: str) -> None:
    room = available_memory()
    if room is None:
        return
    needed = size * EXPANSION[kind]
    if needed > room:
        raise MeshLoadError(name, f"is too large for the memory available; reading this "
                            f"{_size_text(size)} file needs about {_size_text(needed)}, and "
                            f"{_size_text(room)} is free")


# --- all of it ---------------------------------------------------------------------------------


def check_mesh_file(path: Path, suffix: str, head: bytes, size: int) -> None:
    """Content, header and memory checks for a mesh file with extension ``suffix`` (lower case)
    whose first bytes are ``head``; raises ``MeshLoadError``."""
    name = path.name or str(path)
    check_content(name, suffix, head, size)
    kind = suffix[1:]
    if suffix == ".ply":
        kind = _check_ply(name, path, head, size)
    elif suffix == ".stl":
        kind = _check_stl(name, path, head, size)
    elif suffix == ".glb":
        _check_glb(name, head, size)
    elif suffix == ".off":
        _check_off(name, path, head, size)
    check_memory(name, size, kind)


def gltf_json_problem(path: Path) -> str:
    """Why a .gltf file's text is not JSON (for the message when trimesh gives up on it)."""
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError:
        return "it is not text"
    except OSError as error:
        return f"it cannot be read ({error.strerror})"
    try:
        json.loads(text)
    except json.JSONDecodeError as error:
        return f"line {error.lineno}: {error.msg}"
    except (RecursionError, ValueError):
        return "it is nested too deeply or holds a number too long"
    return "it is not a glTF 2.0 document"


def texture_size_problem(width: int, height: int) -> str | None:
    """Why an image of this size is refused as a texture, if it is."""
    if width * height > MAX_TEXTURE_PIXELS:
        side = int(MAX_TEXTURE_PIXELS ** 0.5)
        return (f"is {width}x{height} pixels, larger than the {side}x{side} celviewer "
                "accepts for a texture")
    return None
