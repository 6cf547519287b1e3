"""The window reads files as the CLI does: for the classes of files that real exporters and
hostile corpora make (links that loop, glTF extensions it cannot read, a material that does
not exist, textures that fail, a text PLY cut short, MTL ``Tr``, Windows texture paths,
specks of no area), the window's loader gives the sentence the CLI gives, or loads with the
warnings the CLI prints, in its loading thread and in its child process for large files."""

from __future__ import annotations

from pathlib import Path

import pytest
from hostilefixtures import (
    OBJ_WITH_UVS,
    TRIANGLE,
    edited_glb,
    ply_ascii,
    small_png,
    textured_glb,
)
from test_app_loader import wait_for

from celviewer.app.loading.loader import MeshLoader
from celviewer.core.errors import CelviewerError
from celviewer.core.io import load_mesh


def _loop(folder: Path) -> Path:
    (folder / "skin.obj").write_text("mtllib loop.mtl\nusemtl m\n" + OBJ_WITH_UVS)
    (folder / "loop.mtl").symlink_to("round.mtl")
    (folder / "round.mtl").symlink_to("loop.mtl")
    return folder / "skin.obj"


def _draco(folder: Path) -> Path:
    path = folder / "draco.glb"
    path.write_bytes(edited_glb(lambda d: d.update(
        extensionsUsed=["KHR_draco_mesh_compression"],
        extensionsRequired=["KHR_draco_mesh_compression"])))
    return path


def _material(folder: Path) -> Path:
    path = folder / "mat.glb"
    path.write_bytes(edited_glb(lambda d: d["meshes"][0]["primitives"][0].update(material=1)))
    return path


def _short_ply(folder: Path) -> Path:
    path = folder / "short.ply"
    path.write_text(ply_ascii(TRIANGLE * 2, [[0, 1, 2], [3, 4, 5]]).replace(
        "element vertex 6", "element vertex 9") + "\n\n\n\n")
    return path


def _bad_texture(folder: Path) -> Path:
    path = folder / "skin.glb"
    path.write_bytes(textured_glb(b"not a picture"))
    return path


def _meshlab_tr(folder: Path) -> Path:
    (folder / "scan.obj").write_text("mtllib scan.mtl\nusemtl m\n" + OBJ_WITH_UVS)
    (folder / "scan.mtl").write_text("newmtl m\nKd 0.8 0.8 0.8\nTr 1.000000\n"
                                     "map_Kd Maps\\Skin.PNG\n")
    (folder / "maps").mkdir()
    (folder / "maps" / "skin.png").write_bytes(small_png())
    return folder / "scan.obj"


def _specks(folder: Path) -> Path:
    path = folder / "specks.obj"
    path.write_text("v 0 0 0\nv 1e-3 0 0\nv 0 1e-3 0\nv 50 50 50\nv 50 50 50\nv 50 50 50\n"
                    "f 1 2 3\nf 4 5 6\n")
    return path


MAKERS = {"mtl loop": _loop, "draco": _draco, "missing material": _material,
          "short text ply": _short_ply, "texture not an image": _bad_texture,
          "meshlab Tr and a windows path": _meshlab_tr, "specks": _specks}


def _what_the_cli_reads(path: Path) -> tuple[str | None, list[str]]:
    try:
        return None, load_mesh(path).source.warnings
    except CelviewerError as error:
        return str(error), []


#: Every kind in the loading thread; the child process (large files) reads through the same
#: ``read_mesh``, so one kind there shows it (a child costs a Python start, niced).
RUNS = [(kind, False) for kind in MAKERS] + [("meshlab Tr and a windows path", True)]


@pytest.mark.parametrize(("kind", "child"), RUNS,
                         ids=[f"{kind}, {'child' if child else 'thread'}" for kind, child in RUNS])
def test_the_window_reads_each_file_as_the_cli_does(tmp_path: Path, kind: str,
                                                    child: bool) -> None:
    path = MAKERS[kind](tmp_path)
    error, warnings = _what_the_cli_reads(path)
    assert error or warnings or kind == "meshlab Tr and a windows path", kind
    loader = MeshLoader(process_bytes=0 if child else 1 << 40)
    loader.open(str(path), None, 60.0)
    result = wait_for(loader, 600.0)  # (a deadline for a hang: a niced child is slow to start)
    if error is not None:
        assert result.mesh is None and result.error == error
    else:
        assert result.error is None and result.mesh.source.warnings == warnings
    if kind == "meshlab Tr and a windows path":
        material = result.mesh.source.materials[0]
        assert material.alpha_mode == "OPAQUE" and material.texture is not None
