"""Shader ``#include``s keep file names and lines: a driver error in an included file is
reported against that file and its own line, not the file that includes it."""

from __future__ import annotations

import pytest

from celviewer.core.errors import RenderError
from celviewer.core.render import glsl


def test_a_syntax_error_in_an_included_file_names_that_file_and_line(ctx, monkeypatch) -> None:
    # an included file whose line 5 is not GLSL, read through the expander like any other
    planted = 5
    text = glsl.expand_includes("\n".join(f"// line {n}" for n in range(1, 10)), "planted.glsl")
    text = text.replace("// line 5", "this is not glsl;", 1)
    assert text.startswith("#line 1 ")
    real = glsl.shader_source

    def source(name: str) -> str:
        return text if name == "planted.glsl" else real(name)

    monkeypatch.setattr(glsl, "shader_source", source)
    fragment = glsl.expand_includes(
        '#version 330 core\n#include "planted.glsl"\nout vec4 colour;\n'
        "void main() { colour = vec4(1.0); }\n", "main.frag")
    vertex = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n"
    with pytest.raises(RenderError) as caught:
        glsl.compile_program(ctx, "test", {"vertex_shader": ("main.vert", vertex),
                                          "geometry_shader": None,
                                          "fragment_shader": ("main.frag", fragment)})
    error = caught.value
    assert error.file == "planted.glsl"
    assert f"planted.glsl:{planted}" in error.problem
    assert "main.frag" not in str(error)


def test_lines_after_an_include_keep_their_own_numbers(ctx) -> None:
    fragment = glsl.expand_includes(
        '#version 330 core\n#include "lighting.glsl"\nout vec4 colour;\n'
        "void main() { colour = vec4(1.0) }\n", "after.frag")  # line 4: missing ';'
    vertex = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n"
    with pytest.raises(RenderError) as caught:
        glsl.compile_program(ctx, "test", {"vertex_shader": ("after.vert", vertex),
                                          "geometry_shader": None,
                                          "fragment_shader": ("after.frag", fragment)})
    assert caught.value.file == "after.frag"
    assert "after.frag:4(" in caught.value.problem
