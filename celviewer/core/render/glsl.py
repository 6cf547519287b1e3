"""Shader files: reading them with their ``#include``s, and compiling them with messages that
name the file and line a driver complains about.

GLSL's ``#line LINE SOURCE`` takes a source-string number, not a file name, so every shader file
gets a number (``source_number``) and the expander marks where each file's text starts and
resumes; ``compile_program`` turns the driver's ``SOURCE:LINE`` back into ``file:LINE``.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import moderngl

from celviewer.core.errors import RenderError
from celviewer.core.render.shader_constants import constant_defines

SHADER_DIR = Path(__file__).resolve().parent / "shaders"

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')
#: Source-string number - 1 -> shader file name (0 is the text before any ``#line``: the
#: ``#version`` line and the variant's ``#define``s).
_SOURCE_FILES: list[str] = []
#: "0:12(3): error" (Mesa), "ERROR: 0:12: ..." (others): source number and line.
_LOCATION = re.compile(r"\b(\d+):(\d+)\b")


def source_number(name: str) -> int:
    """The GLSL source-string number of shader file ``name`` (1, 2, ... in order of first use)."""
    if name not in _SOURCE_FILES:
        _SOURCE_FILES.append(name)
    return _SOURCE_FILES.index(name) + 1


def source_name(number: int) -> str | None:
    """The shader file of a source-string number, or None for 0 and unknown numbers."""
    return _SOURCE_FILES[number - 1] if 0 < number <= len(_SOURCE_FILES) else None


def expand_includes(text: str, name: str) -> str:
    """Shader text of file ``name`` with its ``#include "file"`` lines replaced by those files,
    and ``#line`` directives so that every line keeps its own file's number and line. A file
    that starts a stage (its ``#version`` line) also gets the shared constants' ``#define``s
    (``shader_constants.py``)."""
    number = source_number(name)
    lines = text.split("\n")
    out: list[str] = []
    # the #version line must come first; what follows it is line 2 of this file
    first = 1 if lines and lines[0].lstrip().startswith("#version") else 0
    out.extend(lines[:first])
    if first:
        out.extend(constant_defines())
    out.append(f"#line {first + 1} {number}")
    for index in range(first, len(lines)):
        match = _INCLUDE.match(lines[index])
        if match is None:
            out.append(lines[index])
            continue
        out.append(shader_source(match.group(1)))
        out.append(f"#line {index + 2} {number}")
    return "\n".join(out)


@cache
def shader_source(name: str) -> str:
    """A shader file with its ``#include "file"`` lines expanded (see ``expand_includes``)."""
    try:
        text = (SHADER_DIR / name).read_text(encoding="utf-8")
    except OSError as error:
        raise RenderError(name, f"shader file missing from the installation ({error})") from None
    return expand_includes(text, name)


def with_defines(source: str, defines: list[str]) -> str:
    """``source`` with ``defines`` inserted after its ``#version`` line (GLSL wants it first)."""
    version, _, rest = source.partition("\n")
    return "\n".join([version, *defines, rest])


def compiler_message(error: BaseException) -> tuple[str | None, str]:
    """The stage ("fragment_shader") and the log line that says what is wrong, of a moderngl
    compile error: its text is "GLSL Compiler failed", the stage, then the driver's log."""
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    stage = next((line for line in lines if line.endswith("_shader")), None)
    detail = next((line for line in lines if "error" in line.lower()
                   and not line.startswith("GLSL")), None) or (lines[0] if lines else "")
    detail = (detail or "unknown error").rstrip(".")
    return stage, detail if len(detail) <= 160 else detail[:157] + "..."


def _located(detail: str, stage_file: str | None) -> tuple[str | None, str]:
    """The file a driver's log line points into, and the line with ``SOURCE:LINE`` made
    ``file:LINE``; source 0 (the ``#version`` and ``#define`` lines) is the stage's file."""
    match = _LOCATION.search(detail)
    if match is None:
        return None, detail
    file = source_name(int(match.group(1))) or (stage_file if match.group(1) == "0" else None)
    if file is None:
        return None, detail
    return file, f"{detail[:match.start()]}{file}:{match.group(2)}{detail[match.end():]}"


def compile_program(ctx: moderngl.Context, name: str,
                    stages: dict[str, tuple[str, str] | None]) -> moderngl.Program:
    """Stage -> (file, text) compiled and linked; a failure names the file (and line) that
    broke, an included file rather than the one that includes it."""
    def text(stage: str) -> str | None:
        entry = stages.get(stage)
        return entry[1] if entry else None

    unknown = set(stages) - {"vertex_shader", "geometry_shader", "fragment_shader"}
    if unknown:
        raise ValueError(f"the {name} program has no stage {sorted(unknown)[0]!r}")
    try:
        return ctx.program(vertex_shader=text("vertex_shader"),
                           geometry_shader=text("geometry_shader"),
                           fragment_shader=text("fragment_shader"))
    except moderngl.Error as error:
        stage, detail = compiler_message(error)
        entry = stages.get(stage or "")
        file, detail = _located(detail, entry[0] if entry else None)
        where = file or (entry[0] if entry else f"the {name} program")
        raise RenderError(where, f"the {name} shader failed to compile or link on this OpenGL "
                          f"driver ({detail})") from None
