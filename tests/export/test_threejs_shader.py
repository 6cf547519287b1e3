"""The three.js page's cel shader is celviewer's own GLSL (export/threejs_shader.py): each
material's program is the variant the renderer compiles, made from ``core/render/shaders`` at
export time, so a change to the GLSL changes the page (test_threejs.py draws it in Chromium
against celviewer's picture)."""

from __future__ import annotations

import json
import shutil

from test_threejs import sphere_obj, three_package

from celviewer.cli import main
from celviewer.core.render import glsl
from celviewer.core.render.shader_constants import constant_defines

#: A change planted in lighting.glsl: the article's ramp domain, halved.
ORIGINAL = "    return max(n_dot_l + g_shading_shift, 0.0);"
PLANTED = "    return max(n_dot_l + g_shading_shift, 0.0) * 0.5;  // planted"


def _export(mesh, page, *look: str) -> dict:
    assert main(["export", "--to", "threejs", str(mesh), "-o", str(page), "--force",
                 *look]) == 0
    return json.loads(page.with_suffix(".json").read_text())


def test_the_page_runs_the_renderers_glsl_and_follows_a_change_to_it(tmp_path, monkeypatch):
    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    mesh = sphere_obj(tmp_path / "sphere.obj")
    look = ["--light", "dir:0.5,0.6,0.7", "--light", "point:-2.5,0.3,1.5,2.3", "--rim", "0.2"]
    description = _export(mesh, tmp_path / "page.html", *look)
    (program,) = description["programs"]
    fragment, vertex = program["fragment"], program["vertex"]
    # the renderer's files, expanded, with their variant's defines and the shared constants
    for name in ("lighting.glsl", "look.glsl", "material.glsl", "mtoon.glsl"):
        body = (glsl.SHADER_DIR / name).read_text(encoding="utf-8").splitlines()
        assert all(line in fragment.splitlines() for line in body if "#include" not in line), \
            name
    assert "#define DIRECTIONAL_LIGHTS 1" in fragment and "#define RIM" in fragment
    assert all(line in fragment for line in constant_defines())
    assert "gl_Position = u_view_projection" in vertex
    assert not fragment.startswith("#version") and "precision highp float;" in fragment
    assert ORIGINAL in fragment

    # a change to the GLSL, and the page's shader has it (the renderer reads the same files)
    planted = tmp_path / "shaders"
    shutil.copytree(glsl.SHADER_DIR, planted)
    lighting = planted / "lighting.glsl"
    text = lighting.read_text(encoding="utf-8")
    assert text.count(ORIGINAL) == 1
    lighting.write_text(text.replace(ORIGINAL, PLANTED), encoding="utf-8")
    monkeypatch.setattr(glsl, "SHADER_DIR", planted)
    glsl.shader_source.cache_clear()
    try:
        changed = _export(mesh, tmp_path / "page.html", *look)["programs"][0]["fragment"]
    finally:
        monkeypatch.undo()
        glsl.shader_source.cache_clear()
    assert PLANTED in changed and ORIGINAL not in changed
    assert changed.replace(PLANTED, ORIGINAL) == fragment
