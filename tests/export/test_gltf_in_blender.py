"""``celviewer export --to gltf|vrm``: the written files opened by another program, Blender's
own glTF importer (``bpy.ops.import_scene.gltf``, the bpy wheel of tools/bpy_env.sh), not by
celviewer reading them back.

One bpy process imports each source file and each export of it. What Blender builds from the
export is what it builds from the source (the same meshes with their triangles and material
slots, the same materials, the same images pixel for pixel) but for the edited base colour,
which Blender reads as the edit's colour in linear light (glTF's factors are linear). The
images are also checked against their own bytes in the file, decoded by Pillow.

A VRM 1.0 file lists VRMC_vrm in ``extensionsRequired``, which Blender's importer refuses
("Extension VRMC_vrm is not available"): such a file is imported as a plain GLB, a copy with
only that list removed from its JSON (the binary chunk as written).
"""

from __future__ import annotations

import io
import json
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from blender_scenes import bpy_python
from PIL import Image

from celviewer.cli import main
from celviewer.core.shading.colour import srgb_to_linear
from celviewer.export.gltf_write import GlbParts, glb_bytes, read_glb

from paths import DATA

FOX = DATA / "gltf" / "fox" / "Fox.glb"
GODETTE = DATA / "vrm" / "godette" / "Godette_vrm_v4.vrm"
DEFAULT = DATA / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"

#: Runs in the bpy venv: imports each file into an empty scene and writes what Blender made of
#: it: per mesh object (not the importer's bone shape) its triangles and material slots; per
#: material the colour its surface takes (a Principled BSDF's Base Color, an unlit material's
#: Emission Color) as the image feeding it and the factor it is multiplied by; per image its
#: size and pixels (a digest, and the mean per channel, top row first).
IMPORTER = r"""
import hashlib, json, sys
import bpy
import numpy as np

def colour_of(material):
    tree = material.node_tree
    surface = next((n for n in tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
    socket = surface.inputs["Base Color"] if surface else next(
        n for n in tree.nodes if n.type == "EMISSION").inputs["Color"]
    images, factor = [], list(socket.default_value)[:3]
    if socket.is_linked:
        factor = [1.0, 1.0, 1.0]
        pending = [socket.links[0].from_node]
        while pending:
            node = pending.pop()
            if node.type == "TEX_IMAGE":
                images.append(node.image.name)
            for entry in node.inputs:
                if entry.is_linked:
                    pending.append(entry.links[0].from_node)
                elif node.type == "MIX" and entry.type == "RGBA":
                    factor = list(entry.default_value)[:3]
    return {"images": sorted(images), "factor": factor}

report = {}
for path in json.loads(sys.argv[1]):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    shapes = {bone.custom_shape.name for o in bpy.data.objects if o.pose
              for bone in o.pose.bones if bone.custom_shape}
    meshes = sorted([sum(len(p.vertices) - 2 for p in o.data.polygons),
                     sorted(m.name for m in o.data.materials if m)]
                    for o in bpy.context.scene.objects if o.type == "MESH"
                    and o.name not in shapes)
    images = {}
    for image in bpy.data.images:
        width, height = image.size
        pixels = np.empty(width * height * image.channels, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        pixels = pixels.reshape(height, width, image.channels)[::-1, :, :3]
        levels = np.round(pixels * 255).astype(np.uint8)
        images[image.name] = {"size": [width, height],
                              "digest": hashlib.sha1(levels.tobytes()).hexdigest(),
                              "mean": levels.reshape(-1, 3).mean(axis=0).tolist()}
    report[path] = {"meshes": meshes, "images": images,
                    "materials": {m.name: colour_of(m) for m in bpy.data.materials
                                  if m.node_tree is not None}}
print("REPORT" + json.dumps(report))
"""


def import_in_blender(paths: list[Path]) -> dict[str, Any]:
    done = subprocess.run([str(bpy_python()), "-c", IMPORTER, json.dumps([str(p) for p in paths])],
                          capture_output=True, text=True, timeout=600, stdin=subprocess.DEVNULL)
    lines = [line for line in done.stdout.splitlines() if line.startswith("REPORT")]
    if done.returncode != 0 or not lines:
        pytest.fail(f"Blender's glTF import failed (exit {done.returncode}): "
                    f"{(done.stdout + done.stderr)[-2000:]}")
    report: dict[str, Any] = json.loads(lines[-1][len("REPORT"):])
    return report


def as_plain_glb(source: Path, folder: Path) -> Path:
    """A copy of ``source`` without ``extensionsRequired`` (Blender refuses VRMC_vrm)."""
    parts = read_glb(source)
    document = dict(parts.document)
    document.pop("extensionsRequired", None)
    copy = folder / f"{source.stem}-plain.glb"
    copy.write_bytes(glb_bytes(GlbParts(document, parts.rest)))
    return copy


def file_images(path: Path) -> dict[str, Any]:
    """The images of a GLB named as Blender names them, decoded by Pillow: their size and mean
    levels per channel."""
    parts = read_glb(path)
    length = int.from_bytes(parts.rest[:4], "little")
    binary = parts.rest[8:8 + length]
    found = {}
    for index, image in enumerate(parts.document.get("images", [])):
        view = parts.document["bufferViews"][image["bufferView"]]
        start = view.get("byteOffset", 0)
        picture = Image.open(io.BytesIO(binary[start:start + view["byteLength"]]))
        # by RGBA: PIL warns on a palette with transparency turned straight to RGB
        levels = np.asarray(picture.convert("RGBA"))[..., :3]
        found[image.get("name") or f"Image_{index}"] = {
            "size": list(picture.size), "mean": levels.reshape(-1, 3).mean(axis=0).tolist()}
    return found


def file_triangles(path: Path) -> list[int]:
    document = read_glb(path).document
    accessors = document["accessors"]
    return sorted(sum(accessors[p.get("indices", p["attributes"]["POSITION"])]["count"] // 3
                      for p in mesh["primitives"]) for mesh in document["meshes"])


def export(*args: str) -> None:
    assert main(["export", *args]) == 0


def test_blender_imports_the_gltf_and_vrm_exports_as_written(tmp_path) -> None:
    shade = tmp_path / "shade.png"
    Image.new("RGB", (8, 8), (40, 60, 200)).save(shade)
    fox, godette, default = (tmp_path / "fox.glb", tmp_path / "godette.vrm",
                             tmp_path / "default.vrm")
    # a glTF given MToon: a new texture appended to its binary chunk, its base colour edited
    export("--to", "gltf", str(FOX), "-o", str(fox), "--material", "fox_material",
           "--material-set", f"shade-texture={shade}", "--material-set", "base-color=#c08040")
    # a textured VRM 0.x avatar: one material's base colour and another's shade colour
    export("--to", "vrm", str(GODETTE), "-o", str(godette), "--material",
           "Face:base-color=#80a0ff", "--material", "Body:shade-color=#ff0000")
    # a VRM 1.0 avatar: its unlit MToon material's base colour
    export("--to", "vrm", str(DEFAULT), "-o", str(default), "--material",
           "mtoon_default:base-color=#808080,rim-color=#00ff00")
    pairs = {"fox": (FOX, fox), "godette": (GODETTE, godette),
             "default": (as_plain_glb(DEFAULT, tmp_path), as_plain_glb(default, tmp_path))}
    edited = {"fox": ("fox_material", "#c08040"), "godette": ("Face", "#80a0ff"),
              "default": ("mtoon_default", "#808080")}
    report = import_in_blender([path for pair in pairs.values() for path in pair])

    for name, (source, written) in pairs.items():
        before, after = report[str(source)], report[str(written)]
        # the meshes come through whole: their triangles as the file has them, and the slots
        assert after["meshes"] == before["meshes"], name
        assert sorted(t for t, _slots in after["meshes"]) == file_triangles(written), name
        assert after["meshes"], name
        # every material, and each surface's images, as Blender makes them from the source
        assert after["materials"].keys() == before["materials"].keys(), name
        for material, colour in after["materials"].items():
            assert colour["images"] == before["materials"][material]["images"], (name, material)
        # the images pixel for pixel, and as the file's own bytes decode
        assert after["images"] == before["images"], name
        decoded = file_images(written)
        for image, seen in after["images"].items():
            assert seen["size"] == decoded[image]["size"], (name, image)
            assert np.abs(np.subtract(seen["mean"], decoded[image]["mean"])).max() < 0.5, \
                (name, image)
        # the edited base colour, in linear light; the others as they were
        material, hex_colour = edited[name]
        rgb = [int(hex_colour[k:k + 2], 16) / 255 for k in (1, 3, 5)]
        assert after["materials"][material]["factor"] == pytest.approx(
            list(srgb_to_linear(rgb)), abs=2e-4), (name, material)
        for other, colour in after["materials"].items():
            if other != material and name != "godette":
                assert colour["factor"] == pytest.approx(
                    before["materials"][other]["factor"], abs=1e-6), (name, other)
    # Godette's textured materials: Blender multiplies each texture by the factor
    assert report[str(godette)]["materials"]["Face"]["images"]
    # (the fifth image, the avatar's thumbnail, is no material's and not imported)
    used = {image for colour in report[str(godette)]["materials"].values()
            for image in colour["images"]}
    assert len(report[str(godette)]["images"]) == 4 and used <= set(file_images(godette))
