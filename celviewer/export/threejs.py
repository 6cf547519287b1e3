"""``celviewer export --to threejs MESH -o OUT.html``: the look as a three.js scene.

Writes, beside ``OUT.html`` (a small page that draws the scene once and on resize):
``OUT.json`` (the description: the camera, the lights, the mesh's arrays, one look per
material, every value at full precision, and the mesh programs: celviewer's own GLSL, the
variant the renderer compiles for each look, written for WebGL 2: ``threejs_shader``),
``OUT.js`` (an ES module, ``celscene.js``, that builds the scene from the description: one
``RawShaderMaterial`` per material running its program with the fill pass's uniforms, and
the outline as celviewer's silhouette geometry shader draws it), the materials' textures as
PNGs, and three.js itself (``three/``), copied from the npm package ``three`` so the page
needs no network: serve the folder (ES modules need http) and open the page.
``three_search`` says where the package is looked for.

Colours: celviewer computes in the values its files hold (sRGB-encoded, never linearised
except for the additive terms), so the page turns three.js's colour management off, reads
textures without decoding (``NoColorSpace``) and writes without encoding
(``LinearSRGBColorSpace`` output): a ramp texel of 32/255 is drawn as 32/255.

A material with an MToon look (a VRM's or a glTF's VRMC_materials_mtoon) is drawn by
three-vrm's own ``MToonMaterial`` (the npm package ``@pixiv/three-vrm-materials-mtoon``, MIT,
copied beside the page as three.js is, with its licence: ``MTOON_SEARCH``), given the
VRMC_materials_mtoon-1.0 values the ``gltf`` target writes for that look
(``mtoon_write.mtoon_properties``: colours in linear light) and lit by three.js lights; the
page encodes its output to sRGB, which only three.js's own materials do (the ShaderMaterials
write their values as they are). Without the package, MToon looks are drawn by celviewer's
shader and the page says so.

What the page does not reproduce is listed in the description's ``notCarried`` and in the
page's header: shadows, the look and MToon maps but the matcap and MToon's shade texture, the
line types beside the outline, other outline methods than the article's silhouette, per-vertex
lighting.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from celviewer.core.errors import CelviewerError
from celviewer.core.files import atomic_write_bytes, write_problem
from celviewer.core.image import encode_png
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.core.meshdata import RenderMesh
    from celviewer.export.request import ExportRequest

#: The npm package's files the page imports (three.module.js imports three.core.js).
THREE_FILES = ("build/three.module.js", "build/three.core.js", "LICENSE", "package.json")
#: The folder beside the page that holds them.
THREE_FOLDER = "three"
#: three-vrm's MToon material: the npm package, the files the page imports and their folder.
MTOON_PACKAGE = "@pixiv/three-vrm-materials-mtoon"
MTOON_FILES = ("lib/three-vrm-materials-mtoon.module.js", "LICENSE", "package.json")
MTOON_FOLDER = "three-vrm-materials-mtoon"
_HERE = Path(__file__).parent
#: The ES module and the page, written with the description's name.
MODULE = _HERE / "web" / "celscene.js"
PAGE = _HERE / "web" / "page.html"


def three_search(output: Path, package: str = "three",
                 variable: str = "CELVIEWER_THREE") -> list[Path]:
    """Where the npm package ``three`` (or ``package``) is looked for: ``$CELVIEWER_THREE``
    (or ``$variable``: the package's folder), then ``node_modules/three`` in the output's
    folder, the working folder and celviewer's own folder, and each of their parents (as Node
    resolves a package)."""
    places: list[Path] = []
    given = os.environ.get(variable)
    if given:
        places.append(Path(given).expanduser())
    for start in (output.resolve().parent, Path.cwd(), _HERE):
        for folder in (start, *start.parents):
            places.append(folder / "node_modules" / package)
    return list(dict.fromkeys(places))


def mtoon_search(output: Path, three: Path) -> list[Path]:
    """Where three-vrm's MToon package is looked for: ``$CELVIEWER_THREE_VRM_MTOON``, beside
    the three.js found (the same ``node_modules``), then as ``three_search``."""
    places = three_search(output, MTOON_PACKAGE, "CELVIEWER_THREE_VRM_MTOON")
    given = 1 if os.environ.get("CELVIEWER_THREE_VRM_MTOON") else 0
    places.insert(given, three.parent / MTOON_PACKAGE)
    return list(dict.fromkeys(places))


def find_mtoon(output: Path, three: Path) -> Path | None:
    for place in mtoon_search(output, three):
        if all((place / name).is_file() for name in MTOON_FILES):
            return place
    return None


def find_three(output: Path) -> Path:
    for place in three_search(output):
        if all((place / name).is_file() for name in THREE_FILES):
            return place
    raise CelviewerError(f"three.js is not installed: run `npm install three` in "
                         f"{output.resolve().parent} (or a folder above it), or set "
                         "CELVIEWER_THREE to the folder of the npm package three.")


def _array(values: np.ndarray, dtype: str) -> dict[str, Any]:
    data = np.ascontiguousarray(values, dtype=dtype)
    return {"dtype": dtype, "shape": list(data.shape),
            "base64": base64.b64encode(data.astype(data.dtype.newbyteorder("<"))
                                       .tobytes()).decode("ascii")}


def describe(settings: Settings, mesh: RenderMesh, size: tuple[int, int],
             texture_names: dict[int, str], mtoon: bool = False,
             maps: list[dict[str, np.ndarray]] | None = None) -> dict[str, Any]:
    """The JSON description of ``mesh`` drawn as ``settings`` say (``texture_names``: the
    file each material's texture and map is written to, by the image's id; ``mtoon``: MToon
    looks are drawn by three-vrm's material; ``maps``: each material's ``page_maps``)."""
    from celviewer.export.threejs_look import (
        camera_description,
        lights_description,
        looks,
        programs,
    )

    materials, uses_colors, not_carried = looks(settings, mesh, texture_names, mtoon, maps)
    geometry: dict[str, Any] = {
        "positions": _array(mesh.positions, "<f4"), "normals": _array(mesh.normals, "<f4"),
        "faces": _array(mesh.faces, "<u4"),
        # the article's silhouette rule needs each face's neighbours (triangles_adjacency)
        "adjacency": _array(mesh.adjacency, "<u4")}
    if mesh.uvs is not None:
        geometry["uvs"] = _array(mesh.uvs, "<f4")
    if uses_colors and mesh.colors is not None:
        colors = np.asarray(mesh.colors, dtype=np.float32)
        if colors.shape[1] == 3:  # the shader's in_color has an alpha
            colors = np.column_stack([colors, np.ones(len(colors), dtype=np.float32)])
        geometry["colors"] = _array(colors[:, :4], "<f4")
    view = settings.view
    return {
        "format": "celviewer-threejs", "version": 2, "name": mesh.name,
        "size": list(size),
        "background": [float(c) for c in view.background],
        "transparent": bool(view.transparent),
        "camera": camera_description(settings, size),
        "lights": lights_description(settings),
        "programs": programs(materials),
        "materials": materials,
        "geometry": geometry,
        "notCarried": not_carried,
    }


def _outputs(output: Path) -> tuple[Path, Path, Path]:
    return output, output.with_suffix(".json"), output.with_suffix(".js")


def _refuse_existing(paths: Iterable[Path], force: bool) -> None:
    if force:
        return
    for path in paths:
        if path.exists():
            raise CelviewerError(path.name, "already exists; use --force to overwrite it")


def _write(path: Path, data: bytes, force: bool) -> None:
    try:
        atomic_write_bytes(path, data, overwrite=force)
    except FileExistsError:
        raise CelviewerError(path.name, "already exists; use --force to overwrite it") \
            from None
    except OSError as error:
        raise CelviewerError(path.name or str(path), write_problem(error)) from None


def _vendor(package: Path, files: tuple[str, ...], target: Path, label: str, force: bool,
            written: list[Path]) -> None:
    """An npm package's ``files`` into ``target`` (three.js into ``folder/three``): the same
    bytes already there are kept, other bytes are only replaced with ``force``; each file
    written is added to ``written``."""
    if not target.is_dir():
        target.mkdir()
        written.append(target)
    for name in files:
        source, copy = package / name, target / Path(name).name
        if copy.exists() and copy.read_bytes() == source.read_bytes():
            continue
        if copy.exists() and not force:
            raise CelviewerError(str(copy), f"already exists and is another {label}; use "
                                 "--force to overwrite it")
        temporary = copy.with_name(copy.name + ".part")
        try:
            shutil.copyfile(source, temporary)
            os.replace(temporary, copy)
        except OSError as error:
            temporary.unlink(missing_ok=True)
            raise CelviewerError(str(copy), write_problem(error)) from None
        written.append(copy)


def _remove(paths: list[Path]) -> None:
    """Undo a write that failed part way: what it made, newest first."""
    for path in reversed(paths):
        with contextlib.suppress(OSError):  # a folder someone else filled meanwhile stays
            if path.is_dir():
                path.rmdir()
            else:
                path.unlink(missing_ok=True)


def page_text(description: dict[str, Any], module: str, data: str) -> str:
    """The page: an import map to the vendored three.js, the module drawing the scene."""
    template = PAGE.read_text(encoding="utf-8")
    missing = description["notCarried"] or ["nothing"]
    width, height = description["size"]
    return (template.replace("{{NAME}}", _html(description["name"]))
            .replace("{{NOT_CARRIED}}", _html("; ".join(missing)))
            .replace("{{MODULE}}", module).replace("{{DATA}}", data)
            .replace("{{WIDTH}}", str(int(width))).replace("{{HEIGHT}}", str(int(height))))


def _html(text: str) -> str:
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace("--", "- -"))


def write_threejs(request: ExportRequest) -> list[str]:
    """Write the page of the request's mesh in its look, its module, its description, the
    textures and three.js; returns the warnings (what could not be carried over)."""
    from celviewer.export.scene import export_scene

    output, force, source = request.output, request.force, request.input
    package = find_three(output)
    page, data, module = _outputs(output)
    settings, mesh = export_scene(request)
    mtoon = None
    if any(material.file_look is not None for material in mesh.source.materials):
        mtoon = find_mtoon(output, package)
    width, height = settings.export.size
    images: dict[int, tuple[str, np.ndarray]] = {}
    for material, _, _ in mesh.source.spans():
        image = material.texture if mesh.source.materials else mesh.texture
        if image is not None and mesh.uvs is not None and id(image) not in images:
            images[id(image)] = (f"{output.stem}-texture{len(images)}.png", image)
    if not mesh.source.materials and mesh.texture is not None and mesh.uvs is not None:
        images.setdefault(id(mesh.texture), (f"{output.stem}-texture0.png", mesh.texture))
    from celviewer.export.threejs_look import page_maps

    maps = [page_maps(settings, material) for material, _, _ in mesh.source.spans()]
    for image in (array for found in maps for array in found.values()):
        if id(image) not in images:
            images[id(image)] = (f"{output.stem}-texture{len(images)}.png", image)
    for material in mesh.source.materials if mtoon is not None else ():
        shade = material.maps.get("shade")  # MToon's shade multiply texture
        if material.file_look is not None and shade is not None and id(shade) not in images:
            images[id(shade)] = (f"{output.stem}-texture{len(images)}.png", shade)
    textures = {key: name for key, (name, _) in images.items()}
    description = describe(settings, mesh, (int(width), int(height)), textures,
                           mtoon is not None, maps)
    folder = output.parent
    _refuse_existing([page, data, module, *(folder / n for n, _ in images.values())],
                     force)
    if not folder.is_dir():
        raise CelviewerError(str(folder), "is not a folder that exists")
    written: list[Path] = []
    try:
        _vendor(package, THREE_FILES, folder / THREE_FOLDER, "three.js", force, written)
        if mtoon is not None:
            _vendor(mtoon, MTOON_FILES, folder / MTOON_FOLDER, "three-vrm MToon material",
                    force, written)
        files = [*((folder / name, encode_png(image)) for name, image in images.values()),
                 (module, MODULE.read_bytes()),
                 (data, json.dumps(description, separators=(",", ":")).encode("utf-8")),
                 (page, page_text(description, module.name, data.name).encode("utf-8"))]
        for path, content in files:
            existed = path.exists()
            _write(path, content, force)
            if not existed:
                written.append(path)
    except BaseException:  # an error, Ctrl-C: nothing half-written stays
        _remove(written)
        raise
    return [f"{source.name}: the three.js page does not carry over {item}"
            for item in description["notCarried"]]
