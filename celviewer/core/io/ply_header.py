"""The PLY header: found in the file, checked line by line, and written out canonically.

Exporters and hand edits leave blank lines, lines of spaces, tabs, trailing blanks, CRLF line
ends or comments before the ``format`` line in a header. plyfile (and rply) read those, as the
header's meaning does not depend on them; trimesh does not (a blank line raises an IndexError
that read as faces out of range, a comment before ``format`` made a text file read as binary).
So a header is parsed here, tolerating whitespace but nothing else, and a header that is not
already in canonical form is handed to trimesh rewritten as such; a header that is really
invalid (an unknown keyword, a count that is not a whole number, a type PLY does not have, no
format) is refused naming its line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.preflight import size_text

#: PLY scalar types and their sizes in bytes (the spec's names and the sized ones).
PLY_TYPES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2,
             "int16": 2, "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4,
             "float": 4, "float32": 4, "double": 8, "float64": 8}
_INTEGER_TYPES = frozenset(t for t in PLY_TYPES if not t.startswith(("float", "double")))
_FORMATS = ("ascii", "binary_little_endian", "binary_big_endian")

#: How far into a PLY file the end of its header is looked for. Exporters write a few hundred
#: bytes of header (a scanner's comments a few kB more); a header not ended by then is taken
#: for one that never ends, rather than read on through a file of any size.
HEADER_LIMIT = 16 << 20
HEADER_END = re.compile(rb"end_header[ \t]*\r?\n")
#: Bytes kept from the previous block when the next is searched: an end_header line cut in two.
_END_OVERLAP = 64


@dataclass(frozen=True)
class PlyProperty:
    name: str
    type: str
    #: a list's count type; None for a scalar
    count_type: str | None = None


@dataclass(frozen=True)
class PlyElement:
    name: str
    count: int
    properties: tuple[PlyProperty, ...]

    @property
    def fixed_bytes(self) -> int:
        """Bytes per binary row of the scalar properties."""
        return sum(PLY_TYPES[p.type] for p in self.properties if p.count_type is None)

    @property
    def least_list_bytes(self) -> int:
        """The fewest bytes per binary row of the lists (a face has at least 3 corners; any
        other list may be empty)."""
        least = 3 if self.name == "face" else 0
        return sum(PLY_TYPES[p.count_type] + least * PLY_TYPES[p.type]
                   for p in self.properties if p.count_type is not None)

    @property
    def least_numbers(self) -> int:
        """The fewest numbers in a text row."""
        least = 3 if self.name == "face" else 0
        return sum(1 + (least if p.count_type is not None else 0) for p in self.properties)


@dataclass(frozen=True)
class PlyHeader:
    format: str
    elements: tuple[PlyElement, ...]
    #: the header's length in the file: where its body starts
    end: int
    #: the header as trimesh reads it: one space between words, no blank lines, ``ply`` and
    #: ``format`` first, ``\n`` line ends
    canonical: bytes
    #: whether the file's own header differs from ``canonical``
    rewritten: bool


def header_head(name: str, path: Path, head: bytes) -> bytes:
    """The file's first bytes, up to past the end of its PLY header: ``head`` when it holds
    the header's end, else read on in blocks up to ``HEADER_LIMIT``. A file that starts as a
    PLY header and never ends it (no ``end_header`` line: cut short, or an endless header) is
    refused saying so; trimesh would read it to its end and report faces out of range."""
    if not head.lstrip().startswith(b"ply") or HEADER_END.search(head):
        return head
    data = bytearray(head)
    with path.open("rb") as handle:
        handle.seek(len(head))
        while len(data) < HEADER_LIMIT:
            block = handle.read(min(1 << 20, HEADER_LIMIT - len(data)))
            if not block:
                if data.rstrip().endswith(b"end_header"):  # the last line, without its newline
                    return bytes(data) + b"\n"
                raise MeshLoadError(name, "is truncated or corrupt; its PLY header never ends "
                                    f"(there is no end_header line in its {size_text(len(data))})")
            start = max(len(data) - _END_OVERLAP, 0)
            data += block
            if HEADER_END.search(data, start):
                return bytes(data)
    raise MeshLoadError(name, "is corrupt; its PLY header never ends (there is no end_header "
                        f"line in its first {size_text(HEADER_LIMIT)}, where a header takes a "
                        "few kB)")


def parse_header(name: str, head: bytes) -> PlyHeader | None:
    """The PLY header at the start of ``head`` (which ``header_head`` made hold all of it), or
    None when ``head`` holds no ``end_header`` line or does not start with ``ply`` (the content
    checks and trimesh then report). Blank lines and any spacing are read as plyfile reads them;
    anything else the PLY specification does not allow is refused with one sentence."""
    end = HEADER_END.search(head)
    if end is None:
        return None
    lines = head[: end.start()].split(b"\n")
    first = 0
    while first < len(lines) and not lines[first].strip():  # blank lines before "ply"
        first += 1
    if first == len(lines) or lines[first].strip() != b"ply":
        return None
    fmt: tuple[bytes, bytes] | None = None
    body: list[bytes] = []  # the canonical lines after the format line
    elements: list[tuple[str, int, list[PlyProperty]]] = []
    for number, raw in enumerate(lines[first + 1:], start=first + 2):
        words = raw.split()
        if not words:
            continue
        keyword = words[0]
        if keyword in (b"comment", b"obj_info"):
            body.append(raw.strip())
        elif keyword == b"format":
            fmt = _format(name, number, words, fmt)
        elif keyword == b"element":
            elements.append(_element(name, number, words))
            body.append(b" ".join(words))
        elif keyword == b"property":
            if not elements:
                raise _invalid(name, number, "declares a property before any element")
            elements[-1][2].append(_property(name, number, words))
            body.append(b" ".join(words))
        else:
            raise _invalid(name, number, f"starts with {_shown(keyword)}, which is not a PLY "
                           "header keyword (format, element, property, comment, obj_info)")
    if fmt is None:
        raise MeshLoadError(name, "is not a valid PLY file; its header has no format line "
                            "(such as format ascii 1.0)")
    canonical = b"\n".join([b"ply", b"format " + b" ".join(fmt), *body, b"end_header"]) + b"\n"
    return PlyHeader(fmt[0].decode(), tuple(PlyElement(e, c, tuple(p)) for e, c, p in elements),
                     end.end(), canonical, canonical != head[: end.end()])


def _format(name: str, number: int, words: list[bytes],
            before: tuple[bytes, bytes] | None) -> tuple[bytes, bytes]:
    if before is not None:
        raise _invalid(name, number, "is a second format line")
    if len(words) != 3 or words[1].decode("ascii", "replace") not in _FORMATS:
        raise _invalid(name, number, f"gives the format {_shown(b' '.join(words[1:]))}, which "
                       "is not ascii, binary_little_endian or binary_big_endian with a version")
    return words[1], words[2]


def _element(name: str, number: int, words: list[bytes]) -> tuple[str, int, list[PlyProperty]]:
    if len(words) != 3:
        raise _invalid(name, number, f"({_shown(b' '.join(words))}) does not give an element's "
                       "name and count")
    try:
        count = int(words[2])
    except ValueError:
        raise _invalid(name, number, f"gives the element {_shown(words[1])} the count "
                       f"{_shown(words[2])}, which is not a whole number") from None
    if count < 0:
        raise MeshLoadError(name, "its PLY header announces a negative number of elements")
    return words[1].decode("ascii", "replace"), count, []


def _property(name: str, number: int, words: list[bytes]) -> PlyProperty:
    text = [w.decode("ascii", "replace") for w in words]
    if len(text) == 3 and text[1] != "list":
        types = [text[1]]
        made = PlyProperty(text[2], text[1])
    elif len(text) == 5 and text[1] == "list":
        types = text[2:4]
        made = PlyProperty(text[4], text[3], text[2])
        if text[2] in PLY_TYPES and text[2] not in _INTEGER_TYPES:
            raise _invalid(name, number, f"counts the list {_shown(words[4])} with the type "
                           f"{_shown(words[2])}, which is not an integer type")
    else:
        raise _invalid(name, number, f"({_shown(b' '.join(words))}) is not a property "
                       "(property TYPE NAME, or property list COUNT-TYPE TYPE NAME)")
    for kind in types:
        if kind not in PLY_TYPES:
            raise _invalid(name, number, f"gives the property {_shown(words[-1])} the type "
                           f"{_shown(kind.encode())}, which PLY does not have (char, uchar, "
                           "short, ushort, int, uint, float, double, or int8 ... float64)")
    return made


def _shown(word: bytes) -> str:
    """A word of the file, quoted, with anything not printable ASCII escaped."""
    return repr(word.decode("ascii", "backslashreplace")[:40])


def _invalid(name: str, number: int, problem: str) -> MeshLoadError:
    return MeshLoadError(name, f"is not a valid PLY file; line {number} of its header {problem}")
