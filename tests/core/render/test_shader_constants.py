"""Constants shared by Python and GLSL come from core/render/shader_constants.py alone: the
shaders get them as generated #defines, and a shader that writes one of their values as a
bare number (``u_kind == 2``) or defines one of their names itself fails here."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from celviewer.core.render.glsl import SHADER_DIR, shader_source
from celviewer.core.render.shader_constants import (
    SHADER_CONSTANTS,
    LineKind,
    constant_defines,
    line_kind,
)
from celviewer.options import LINE_TYPES

_NUMBER = r"[-+]?\d+(?:\.\d*)?"
_COMPARE = r"(?:==|!=|<=|>=|<|>)"


def _code(path: Path) -> list[tuple[int, str]]:
    """(line number, text without its // comment) of each line of a shader file."""
    return [(number, line.split("//", 1)[0])
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)]


def hand_copies(files: list[Path]) -> list[str]:
    """``file:line: text`` of every place a shader writes a shared constant by hand."""
    found = []
    names = {constant.name for constant in SHADER_CONSTANTS}
    for path in files:
        for number, code in _code(path):
            where = f"{path.name}:{number}: {code.strip()}"
            define = re.match(r"\s*#\s*define\s+(\w+)", code)
            if define and define.group(1) in names:
                found.append(where)
                continue
            for constant in SHADER_CONSTANTS:
                if constant.carriers:
                    carriers = "|".join(map(re.escape, constant.carriers))
                    pattern = (rf"\b(?:{carriers})\b\s*{_COMPARE}\s*{_NUMBER}\b"
                               rf"|{_NUMBER}\s*{_COMPARE}\s*\b(?:{carriers})\b")
                else:
                    pattern = rf"(?<![\w.]){constant.value}(?![\w.])"
                if re.search(pattern, code):
                    found.append(where)
                    break
    return found


def shader_files() -> list[Path]:
    return sorted(path for path in SHADER_DIR.iterdir() if path.is_file())


def test_no_shader_writes_a_shared_constant_by_hand() -> None:
    assert hand_copies(shader_files()) == []


@pytest.mark.parametrize("line", ["if (u_kind == 2) {", "bool a = 3 != u_kind;",
                                  "float f = u_aa_pass > 0 ? 0.5 : 0.0;",
                                  "#define LINE_CREASE 0", "uniform vec3 u_lights[64];"])
def test_a_hand_copy_is_found(tmp_path: Path, line: str) -> None:
    shader = tmp_path / "planted.geom"
    shader.write_text(f"#version 330 core\n// {line} in a comment is fine\n{line}\n")
    assert hand_copies([shader]) == [f"planted.geom:3: {line}"]


def test_every_constant_is_used_by_name_in_a_shader() -> None:
    text = "\n".join(code for path in shader_files() for _, code in _code(path))
    unused = [c.name for c in SHADER_CONSTANTS if not re.search(rf"\b{c.name}\b", text)]
    assert unused == []


@pytest.mark.parametrize("name", ["mesh.frag", "mesh.vert", "lines.geom", "outline.frag",
                                  "hull.vert", "fxaa.frag", "fullscreen.vert"])
def test_every_stage_gets_the_generated_defines(name: str) -> None:
    lines = shader_source(name).split("\n")
    assert lines[0].startswith("#version")
    assert lines[1:1 + len(SHADER_CONSTANTS)] == constant_defines()


def test_included_files_do_not_define_them_twice() -> None:
    assert shader_source("mesh.frag").count("#define MAX_LIGHTS ") == 1


def test_line_kinds_are_the_line_types() -> None:
    assert {kind.name.lower() for kind in LineKind} == set(LINE_TYPES)
    assert [line_kind(kind) for kind in ("crease", "boundary")] == [LineKind.CREASE,
                                                                     LineKind.BOUNDARY]
