"""OpenGL that is missing, too old, out of memory, or a shader that does not compile: one
sentence, exit code 2, no traceback; the renderer keeps its mesh when a new one does not fit."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import moderngl
import pytest

from celviewer.cli import main
from celviewer.core.errors import RenderError
from celviewer.core.io import load_mesh
from celviewer.core.render import offscreen
from celviewer.core.render import programs as programs_module
from celviewer.core.render.glsl import compiler_message
from celviewer.core.render.renderer import Renderer

from paths import REPO


def render(capsys: pytest.CaptureFixture[str], data_dir: Path, tmp_path: Path) -> tuple[int, str]:
    out = tmp_path / "out.png"
    code = main(["render", str(data_dir / "meshes" / "suzanne.obj"), "-o", str(out),
                 "--size", "32x24", "--msaa", "0"])
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists() or code == 0
    return code, err.strip()


def test_no_egl(monkeypatch, capsys, data_dir, tmp_path) -> None:
    def no_egl(*args: object, **kwargs: object) -> None:
        raise Exception("eglGetDisplay failed: libEGL.so.1: cannot open shared object file")

    monkeypatch.setattr(moderngl, "create_standalone_context", no_egl)
    code, err = render(capsys, data_dir, tmp_path)
    assert code == 2
    assert err.startswith("celviewer: no offscreen OpenGL 3.3 context could be created through "
                          "EGL (eglGetDisplay failed: libEGL.so.1")
    assert "install Mesa's EGL driver" in err


class _OldContext:
    def __init__(self) -> None:
        self.version_code = 210
        self.info = {"GL_RENDERER": "Ancient GPU"}

    def release(self) -> None:
        pass


def test_opengl_too_old(monkeypatch, capsys, data_dir, tmp_path) -> None:
    def old_driver(*args: object, require: int | None = None, **kwargs: object) -> _OldContext:
        if require is not None and require > 210:
            raise Exception("eglCreateContext failed (0x3009)")
        return _OldContext()

    monkeypatch.setattr(moderngl, "create_standalone_context", old_driver)
    code, err = render(capsys, data_dir, tmp_path)
    assert code == 2
    assert err == ("celviewer: celviewer needs OpenGL 3.3 (geometry shaders, texelFetch), but "
                   "Ancient GPU offers only OpenGL 2.1; update the graphics driver, or use Mesa's "
                   "llvmpipe (Debian: libgl1-mesa-dri).")


@pytest.mark.parametrize("broken", ["mesh.frag", "outline_silhouette.geom", "hull.vert"])
def test_a_shader_that_fails_to_compile(monkeypatch, capsys, data_dir, tmp_path,
                                        broken: str) -> None:
    real = programs_module.shader_source

    def source(name: str) -> str:
        text = real(name)
        return text.replace("void main()", "void main() oops", 1) if name == broken else text

    monkeypatch.setattr(programs_module, "shader_source", source)
    code, err = render(capsys, data_dir, tmp_path)
    assert code == 2
    assert err.startswith(f"celviewer: {broken}: the ")
    assert "shader failed to compile or link on this OpenGL driver (" in err
    assert "error" in err.split("(", 1)[1]  # the driver's own line, not just "failed"


def test_the_gpu_running_out_of_memory_keeps_the_previous_mesh(renderer, data_dir,
                                                               monkeypatch) -> None:
    first = load_mesh(data_dir / "meshes" / "suzanne.obj")
    renderer.set_mesh(first)
    generation = renderer.mesh_generation
    real_upload = Renderer._upload
    hog: list[moderngl.Buffer] = []

    def upload_that_does_not_fit(self, mesh, created, **options):  # type: ignore[no-untyped-def]
        result = real_upload(self, mesh, created, **options)
        hog.append(self.ctx.buffer(reserve=1 << 40))  # OpenGL: GL_OUT_OF_MEMORY, no exception
        return result

    monkeypatch.setattr(Renderer, "_upload", upload_that_does_not_fit)
    second = load_mesh(data_dir / "meshes" / "fandisk.obj")
    with pytest.raises(RenderError, match=r"^fandisk\.obj: is too large for the GPU's memory"):
        renderer.set_mesh(second)
    for buffer in hog:
        buffer.release()
    assert renderer.mesh is first and renderer.mesh_generation == generation
    image = offscreen.render_image(_settings(), None, (48, 48), renderer=renderer)
    assert (image[..., :3] != image[0, 0, :3]).any(axis=2).sum() > 100  # suzanne is drawn


def _settings():  # type: ignore[no-untyped-def]
    from celviewer.options import Settings

    settings = Settings()
    settings.view.msaa = 0
    return settings


def test_an_image_too_large_for_the_gpu(capsys, data_dir, tmp_path, monkeypatch) -> None:
    real = moderngl.Context.framebuffer

    def incomplete(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        raise moderngl.Error("the framebuffer is not complete (INCOMPLETE_ATTACHMENT)")

    monkeypatch.setattr(moderngl.Context, "framebuffer", incomplete)
    try:
        code, err = render(capsys, data_dir, tmp_path)
    finally:
        monkeypatch.setattr(moderngl.Context, "framebuffer", real)
    assert code == 2
    assert err.startswith("celviewer: ")
    assert "the framebuffer is not complete" in err


def test_a_window_without_opengl_3_3(tmp_path: Path) -> None:
    """pyglet cannot make a 3.3 context on this display: one sentence pointing to render."""
    from xvfb import virtual_display

    script = textwrap.dedent("""
        import sys
        import moderngl_window
        def no_gl(name):
            class Window:
                def __init__(self, **kwargs):
                    raise Exception("GLXBadFBConfig: no OpenGL 3.3 core context\\nmore text")
            return Window
        moderngl_window.get_local_window_cls = no_gl
        from celviewer.cli import main
        sys.exit(main([sys.argv[1]]))
    """)
    with virtual_display((320, 240)) as display:
        result = subprocess.run(
            [sys.executable, "-c", script, str(REPO / "tests" / "data" / "meshes" / "suzanne.obj")],
            capture_output=True, text=True, timeout=120, cwd=tmp_path,
            env={"DISPLAY": display, "PATH": "/usr/bin:/bin", "PYTHONPATH": str(REPO),
                 "XDG_CONFIG_HOME": str(tmp_path), "HOME": str(tmp_path)})
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert lines == ["celviewer: cannot open a window (GLXBadFBConfig: no OpenGL 3.3 core "
                     "context); 'celviewer render' exports images without a display."]


def test_shader_errors_name_the_stage() -> None:
    error = moderngl.Error("GLSL Compiler failed\n\ngeometry_shader\n===============\n"
                           "0:12(3): error: syntax error, unexpected '}'\n\n")
    assert compiler_message(error) == (
        "geometry_shader", "0:12(3): error: syntax error, unexpected '}'")
    assert compiler_message(moderngl.Error("")) == (None, "unknown error")
