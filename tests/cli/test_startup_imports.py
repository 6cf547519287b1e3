"""What the CLI imports: nothing a still does not use. ``celviewer render`` of a plain PLY or
OBJ (``core/io`` reads those with numpy) imports neither trimesh nor scipy, nor any window,
GUI or video library; importing the CLI imports no mesh reader or renderer at all."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

WINDOW_AND_GUI = ("pyglet", "moderngl_window", "imgui_bundle", "celviewer.app")
HEAVY = ("trimesh", "scipy", "imageio", "imageio_ffmpeg", "meshoptimizer", "tqdm",
         *WINDOW_AND_GUI)


def imported_after(code: str, tmp_path: Path) -> list[str]:
    script = (f"import json, sys\n{code}\n"
              f"print(json.dumps([m for m in {[*HEAVY, 'moderngl', 'celviewer.core.io']!r}"
              " if m in sys.modules]))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300, check=True, cwd=tmp_path)
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_importing_the_cli_imports_no_reader_renderer_or_window(tmp_path: Path) -> None:
    assert imported_after("import celviewer.cli", tmp_path) == []


@pytest.mark.gl
@pytest.mark.parametrize("mesh", ["fandisk.obj", "plain.ply"])
def test_a_still_of_a_plain_mesh_imports_no_trimesh_scipy_or_window(
        tmp_path: Path, meshes_dir: Path, mesh: str) -> None:
    if mesh == "plain.ply":
        import trimesh

        source = trimesh.load(meshes_dir / "fandisk.obj", process=False, force="mesh")
        (tmp_path / mesh).write_bytes(source.export(file_type="ply", encoding="binary"))
        path = tmp_path / mesh
    else:
        path = meshes_dir / mesh
    out = tmp_path / "still.png"
    code = ("from celviewer.cli import main\n"
            f"assert main(['render', {str(path)!r}, '-o', {str(out)!r}, '--size', '64x48']) == 0")
    assert imported_after(code, tmp_path) == ["moderngl", "celviewer.core.io"]
    assert out.stat().st_size > 0
