"""The targets of ``celviewer export --to TARGET``: one registry, each target a row.

A target takes an ``ExportRequest`` (the input mesh file, the output path, the settings the
look is in and the look the file opens in) and writes the output, returning its warnings.
``vrm`` and ``gltf`` write the look onto the file's own materials (``gltf_write``);
``threejs`` a page, its ES module and its description (``threejs``); later targets add their
rows here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from celviewer.export.request import ExportRequest


@dataclass(frozen=True)
class ExportTarget:
    name: str
    help: str
    #: The output file names it writes (lower case, with the dot).
    suffixes: tuple[str, ...]
    #: Why an input cannot be written by it (None: it can).
    refuses: Callable[[ExportRequest], str | None]
    write: Callable[[ExportRequest], list[str]]


def _vrm_refuses(request: ExportRequest) -> str | None:
    if request.mesh.kind not in ("vrm0", "vrm1"):
        return "is not a VRM avatar; write its MToon look with --to gltf"
    return None


def _glb_refuses(request: ExportRequest) -> str | None:
    if request.input.suffix.lower() not in (".glb", ".vrm"):
        return "is not a GLB file (.glb or .vrm); --to gltf writes onto a binary glTF"
    return None


def _write(target: str) -> Callable[[ExportRequest], list[str]]:
    def write(request: ExportRequest) -> list[str]:
        from celviewer.export.gltf_write import write_look

        return write_look(request.input, request.output, request.settings, request.opened,
                          request.mesh, target, request.force)

    return write


def _write_blender(request: ExportRequest) -> list[str]:
    from celviewer.export.blender import write_blender

    return write_blender(request)


def _write_threejs(request: ExportRequest) -> list[str]:
    from celviewer.export.threejs import write_threejs

    return write_threejs(request)


TARGETS: dict[str, ExportTarget] = {
    "vrm": ExportTarget("vrm", "the VRM avatar with its materials' edited MToon values (the "
                        "same VRM version; the binary chunk as it is)", (".vrm",),
                        _vrm_refuses, _write("vrm")),
    "gltf": ExportTarget("gltf", "the GLB with each edited material's look as "
                         "VRMC_materials_mtoon", (".glb", ".vrm"), _glb_refuses,
                         _write("gltf")),
    "blender": ExportTarget("blender", "a Python script that builds the look in Blender "
                            "(blender --background --python OUT.py)", (".py",),
                            lambda request: None, _write_blender),
    "threejs": ExportTarget("threejs", "a three.js page (OUT.html) with its ES module, its JSON "
                            "description and three.js beside it", (".html",),
                            lambda request: None, _write_threejs),
}
