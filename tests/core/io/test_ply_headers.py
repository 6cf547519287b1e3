"""PLY headers as people and exporters leave them: blank lines, lines of spaces, tabs, trailing
blanks, CRLF line ends and comments before ``format`` read as the canonical header reads (as
plyfile reads them: the header's meaning does not depend on its spacing), in text and both
binary byte orders, through the fast binary reader and through trimesh; a header that is really
invalid gets one sentence naming the file and its line, in the CLI as in ``read_mesh``. A text
body whose rows are not one per line (blank lines, a row broken, rows joined) reads as rply and
MeshLab read it, its numbers saying where each row ends.

The variants are generated per line of the header, so the tests cover the class, not a file.
"""

from __future__ import annotations

import re
import struct
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from celviewer.cli import main
from celviewer.core.errors import MeshLoadError
from celviewer.core.io import read_mesh

VERTICES = [(0.0, 0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 1.0, 0.0), (0.0, 1.0, 0.0, 0.0, 1.0),
            (1.0, 1.0, 0.5, 1.0, 1.0)]
FACES = [(0, 1, 2), (1, 3, 2)]


def header_lines(fmt: str, uvs: bool) -> list[str]:
    """The header's lines; with ``uvs`` the file goes through trimesh, without through the
    fast binary reader (for a binary little-endian file)."""
    lines = ["ply", f"format {fmt} 1.0", "comment made by hand", f"element vertex {len(VERTICES)}",
             "property float x", "property float y", "property float z"]
    if uvs:
        lines += ["property float s", "property float t"]
    return [*lines, f"element face {len(FACES)}", "property list uchar int vertex_indices",
            "end_header"]


def body(fmt: str, uvs: bool, newline: str = "\n") -> bytes:
    width = 5 if uvs else 3
    if fmt == "ascii":
        rows = [" ".join(f"{v:g}" for v in vertex[:width]) for vertex in VERTICES]
        rows += [" ".join(map(str, (3, *face))) for face in FACES]
        return (newline.join(rows) + newline).encode()
    order = "<" if fmt == "binary_little_endian" else ">"
    data = b"".join(struct.pack(f"{order}{width}f", *vertex[:width]) for vertex in VERTICES)
    return data + b"".join(struct.pack(f"{order}B3i", 3, *face) for face in FACES)


def ply(lines: list[str], fmt: str, uvs: bool, newline: str = "\n") -> bytes:
    return (newline.join(lines) + newline).encode() + body(fmt, uvs, newline)


FORMATS = ["ascii", "binary_little_endian", "binary_big_endian"]
READERS = {"trimesh": True, "fast": False}


def _blank_after(index: int, blank: str) -> Callable[[list[str]], list[str]]:
    return lambda lines: [*lines[:index + 1], blank, *lines[index + 1:]]


#: (id, header edit); each edit keeps the header's meaning
EDITS: list[tuple[str, Callable[[list[str]], list[str]]]] = [
    *[(f"empty line after line {i + 1}", _blank_after(i, "")) for i in range(9)],
    *[(f"spaces line after line {i + 1}", _blank_after(i, " \t  ")) for i in (0, 1, 5, 8)],
    ("blank lines everywhere", lambda lines: [x for line in lines[:-1] for x in (line, "")]
     + lines[-1:]),
    ("leading and trailing blanks", lambda lines: [lines[0]] + [f" \t{line}  " for line in
                                                                lines[1:]]),
    ("tabs and runs of spaces between words",
     lambda lines: [re.sub(" ", " \t  ", line) for line in lines]),
    ("comment before format", lambda lines: [lines[0], lines[2], lines[1], *lines[3:]]),
    ("blank line before ply", lambda lines: ["", *lines]),
]


def _expected() -> tuple[np.ndarray, np.ndarray]:
    positions = np.array([v[:3] for v in VERTICES])
    return positions, np.array(FACES)


def _check_read(path: Path) -> None:
    source = read_mesh(path)
    assert len(source.faces) == len(FACES), source.warnings
    # positions are normalised by the reader: compare their shape, as the canonical file's
    canonical = path.with_name("canonical.ply")
    reference = read_mesh(canonical)
    np.testing.assert_allclose(source.positions, reference.positions, atol=1e-6)
    np.testing.assert_array_equal(source.faces, reference.faces)
    assert source.warnings == reference.warnings


@pytest.mark.parametrize("reader", list(READERS))
@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("edit", [e for _, e in EDITS], ids=[i for i, _ in EDITS])
def test_a_header_with_odd_whitespace_reads_as_the_canonical_one(
        tmp_path: Path, fmt: str, reader: str, edit: Callable[[list[str]], list[str]]) -> None:
    uvs = READERS[reader]
    lines = header_lines(fmt, uvs)
    (tmp_path / "canonical.ply").write_bytes(ply(lines, fmt, uvs))
    reference = read_mesh(tmp_path / "canonical.ply")
    assert len(reference.faces) == 2 and (reference.uvs is not None) == uvs
    path = tmp_path / "odd.ply"
    path.write_bytes(ply(edit(lines), fmt, uvs))
    _check_read(path)


@pytest.mark.parametrize("reader", list(READERS))
@pytest.mark.parametrize("fmt", FORMATS)
def test_crlf_line_ends_read_as_the_canonical_file(tmp_path: Path, fmt: str, reader: str) -> None:
    uvs = READERS[reader]
    lines = header_lines(fmt, uvs)
    (tmp_path / "canonical.ply").write_bytes(ply(lines, fmt, uvs))
    path = tmp_path / "windows.ply"
    path.write_bytes(ply(lines, fmt, uvs, newline="\r\n") if fmt == "ascii" else
                     ("\r\n".join(lines) + "\r\n").encode() + body(fmt, uvs))
    _check_read(path)


#: (id, header edit, what the sentence says); each makes the header really invalid
INVALID: list[tuple[str, Callable[[list[str]], list[str]], str]] = [
    ("unknown keyword", lambda lines: [*lines[:4], "propety float w", *lines[4:]],
     "line 5 of its header starts with 'propety', which is not a PLY header keyword"),
    ("count not a number", lambda lines: [line.replace("vertex 4", "vertex four")
                                          for line in lines],
     "line 4 of its header gives the element 'vertex' the count 'four', which is not a whole"),
    ("element without count", lambda lines: [line.replace("element face 2", "element face")
                                             for line in lines],
     "line 8 of its header ('element face') does not give an element's name and count"),
    ("unknown type", lambda lines: [line.replace("float y", "float3 y") for line in lines],
     "line 6 of its header gives the property 'y' the type 'float3', which PLY does not have"),
    ("property cut short", lambda lines: [line.replace("property float z", "property float")
                                          for line in lines],
     "line 7 of its header ('property float') is not a property"),
    ("float list count", lambda lines: [line.replace("list uchar", "list float")
                                        for line in lines],
     "line 9 of its header counts the list 'vertex_indices' with the type 'float', which is "
     "not an integer type"),
    ("property before element", lambda lines: [*lines[:3], "property float w", *lines[3:]],
     "line 4 of its header declares a property before any element"),
    ("no format", lambda lines: [lines[0], *lines[2:]], "its header has no format line"),
    ("unknown format", lambda lines: [line.replace("format ascii", "format text")
                                      .replace("format binary_little_endian", "format text")
                                      .replace("format binary_big_endian", "format text")
                                      for line in lines],
     "line 2 of its header gives the format 'text 1.0', which is not ascii"),
    ("two formats", lambda lines: lines[:2] + lines[1:],
     "line 3 of its header is a second format line"),
]


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize(("edit", "fragment"), [(e, f) for _, e, f in INVALID],
                         ids=[i for i, _, _ in INVALID])
def test_an_invalid_header_gets_one_sentence_naming_its_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fmt: str,
        edit: Callable[[list[str]], list[str]], fragment: str) -> None:
    path = tmp_path / "bad.ply"
    # a blank line first: the line numbers are the file's, blank lines counted
    lines = edit(header_lines(fmt, uvs=False))
    path.write_bytes(ply([*lines[:1], "", *lines[1:]], fmt, uvs=False))
    fragment = re.sub(r"line (\d+)", lambda m: f"line {int(m[1]) + 1}", fragment)
    with pytest.raises(MeshLoadError) as caught:
        read_mesh(path)
    message = str(caught.value)
    assert message.startswith("bad.ply: is not a valid PLY file; ") and fragment in message, \
        message
    assert message.endswith(".") and "\n" not in message
    out = tmp_path / "out.png"
    code = main(["render", str(path), "-o", str(out), "--size", "32x24", "--msaa", "0"])
    err = capsys.readouterr().err
    assert code == 2 and not out.exists()
    assert err.strip().splitlines() == [f"celviewer: {message}"], err


def _rows(uvs: bool) -> list[str]:
    return body("ascii", uvs).decode().splitlines()


#: (id, edit of the text body's lines); each keeps every number in its place
BODY_EDITS: list[tuple[str, Callable[[list[str]], list[str]]]] = [
    *[(f"empty line before row {i + 1}", lambda rows, i=i: [*rows[:i], "", *rows[i:]])
      for i in range(6)],
    ("lines of spaces between rows", lambda rows: [x for row in rows for x in (row, " \t ")]),
    ("a vertex broken over two lines", lambda rows: [*rows[:1], *rows[1].split(" ", 1),
                                                     *rows[2:]]),
    ("a face broken over two lines", lambda rows: [*rows[:4], *rows[4].split(" ", 1),
                                                   *rows[5:]]),
    ("two vertices on a line", lambda rows: [rows[0] + " " + rows[1], *rows[2:]]),
    ("every row on one line", lambda rows: [" ".join(rows)]),
    ("crlf and blank lines", lambda rows: [f"{row}\r\n\r" for row in rows]),
]


@pytest.mark.parametrize("reader", list(READERS))
@pytest.mark.parametrize("edit", [e for _, e in BODY_EDITS], ids=[i for i, _ in BODY_EDITS])
def test_a_text_body_not_one_row_per_line_reads_as_the_canonical_file(
        tmp_path: Path, reader: str, edit: Callable[[list[str]], list[str]]) -> None:
    uvs = READERS[reader]
    lines = header_lines("ascii", uvs)
    (tmp_path / "canonical.ply").write_bytes(ply(lines, "ascii", uvs))
    path = tmp_path / "flowed.ply"
    path.write_bytes(("\n".join(lines) + "\n" + "\n".join(edit(_rows(uvs))) + "\n").encode())
    _check_read(path)


def test_a_text_body_short_of_numbers_is_still_truncated(tmp_path: Path) -> None:
    """Joined rows are read; a body whose numbers run out before its rows do is cut short."""
    path = tmp_path / "cut.ply"
    rows = " ".join(_rows(uvs=False)).rsplit(" ", 1)[0]  # the last face's last corner gone
    path.write_bytes(("\n".join(header_lines("ascii", False)) + "\n\n" + rows + "\n").encode())
    with pytest.raises(MeshLoadError, match=r"^cut\.ply: is truncated"):
        read_mesh(path)
