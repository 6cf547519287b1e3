"""``celviewer export --to vrm``: the written avatars loaded by another program, three-vrm
(``@pixiv/three-vrm``, the npm package ``.ci/run`` installs beside three.js) in Debian's
headless Chromium, not by celviewer reading them back.

One Chromium process (chromium_page.py) loads each export with three.js's GLTFLoader and three-vrm's
``VRMLoaderPlugin``, lists every mesh material (its class and its MToon values, as three-vrm
holds them: colours in linear light) and draws each avatar in a small frame of its own, read
back as a PNG. Each MToon material of the file is a three-vrm ``MToonMaterial`` with the
file's values (within 1e-4; a VRM 0.x file's sRGB colours as three-vrm decodes them, with
a 2.2 power), the
edited values are the edits, and the frames have the avatar's pixels, redder than the
source's where the edits (a red shade colour) change them.
"""

from __future__ import annotations

import base64
import io
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from chromium_page import page_report
from ci import in_ci, require_tool
from PIL import Image
from test_threejs import three_package

from celviewer.cli import main
from celviewer.core.io.mtoon import MTOON
from celviewer.core.shading.colour import srgb_to_linear
from celviewer.export.gltf_write import read_glb

from paths import DATA

GODETTE = DATA / "vrm" / "godette" / "Godette_vrm_v4.vrm"
DEFAULT = DATA / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"
FRAME = 128
#: three-vrm's MToonMaterial properties compared with the file's MToon values.
COLOURS = ("shadeColorFactor", "parametricRimColorFactor", "outlineColorFactor")
NUMBERS = ("shadingShiftFactor", "shadingToonyFactor", "parametricRimFresnelPowerFactor",
           "parametricRimLiftFactor", "rimLightingMixFactor")
#: VRM 0.x's names for them (three-vrm's VRMMaterialsV0CompatPlugin maps them so).
V0_COLOURS = {"shadeColorFactor": "_ShadeColor", "parametricRimColorFactor": "_RimColor",
              "outlineColorFactor": "_OutlineColor"}

PAGE = """<!doctype html><html><body style="margin:0"><script type="importmap">{"imports": {
  "three": "./three/build/three.module.js",
  "three/addons/": "./three/examples/jsm/",
  "@pixiv/three-vrm": "./three-vrm/lib/three-vrm.module.js"}}</script>
<script type="module">
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { VRMLoaderPlugin, MToonMaterial } from "@pixiv/three-vrm";
const FILES = __FILES__, SIZE = __SIZE__;
try {
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  renderer.setSize(SIZE, SIZE);
  renderer.setClearColor(0x0000ff);
  const report = {};
  for (const file of FILES) {
    const loader = new GLTFLoader();
    loader.register((parser) => new VRMLoaderPlugin(parser));
    const gltf = await loader.loadAsync(file);
    const vrm = gltf.userData.vrm;
    const materials = [];
    vrm.scene.traverse((object) => {
      if (!object.isMesh) return;
      for (const material of [object.material].flat()) {
        const entry = { name: material.name, type: material.type,
                        mtoon: material instanceof MToonMaterial,
                        outline: !!material.isOutline };
        if (entry.mtoon) {
          entry.color = material.color.toArray();
          for (const key of __COLOURS__) entry[key] = material[key].toArray();
          for (const key of __NUMBERS__) entry[key] = material[key];
        }
        materials.push(entry);
      }
    });
    const scene = new THREE.Scene();
    scene.add(vrm.scene);
    const light = new THREE.DirectionalLight(0xffffff, Math.PI);
    light.position.set(1, 0.3, 1);
    scene.add(light);
    const box = new THREE.Box3().setFromObject(vrm.scene);
    const centre = box.getCenter(new THREE.Vector3());
    const extent = box.getSize(new THREE.Vector3()).length();
    const camera = new THREE.PerspectiveCamera(30, 1, extent / 100, extent * 10);
    const side = vrm.meta.metaVersion === "0" ? -1 : 1;  // VRM 0.x faces -Z
    camera.position.set(centre.x, centre.y, centre.z + side * extent * 1.9);
    camera.lookAt(centre);
    vrm.update(0);
    renderer.render(scene, camera);
    report[file] = { materials, version: vrm.meta.metaVersion,
                     frame: renderer.domElement.toDataURL("image/png") };
  }
  await fetch("report", { method: "POST", body: JSON.stringify(report) });
} catch (error) {
  await fetch("report", { method: "POST", body: "ERROR " + error + " " + (error.stack || "") });
}
</script></body></html>
"""


def three_vrm_package() -> Path:
    """The npm package @pixiv/three-vrm: $CELVIEWER_THREE_VRM, or beside three.js."""
    for place in (os.environ.get("CELVIEWER_THREE_VRM"),
                  three_package().parent / "@pixiv" / "three-vrm"):
        if place and (Path(place) / "lib" / "three-vrm.module.js").is_file():
            return Path(place)
    message = "the npm package @pixiv/three-vrm is not installed (.ci/run installs it)"
    if in_ci():
        pytest.fail(message)
    pytest.skip(message)


def load_in_three_vrm(folder: Path, files: list[str]) -> dict[str, Any]:
    """Each of ``files`` (in ``folder``) loaded and drawn by three-vrm in one Chromium."""
    (folder / "three").symlink_to(three_package())
    (folder / "three-vrm").symlink_to(three_vrm_package())
    page = (PAGE.replace("__FILES__", json.dumps(files)).replace("__SIZE__", str(FRAME))
            .replace("__COLOURS__", json.dumps(COLOURS))
            .replace("__NUMBERS__", json.dumps(NUMBERS)))
    (folder / "three-vrm.html").write_text(page)
    return page_report(folder, "three-vrm.html", (FRAME, FRAME))


def gamma_eotf(values: list[float]) -> list[float]:
    """A VRM 0.x colour in linear light as three-vrm decodes it (its gammaEOTF: a 2.2 power,
    not sRGB's curve, which is up to 0.009 away)."""
    return [float(c) ** 2.2 for c in values[:3]]


def file_mtoon(path: Path) -> dict[str, dict[str, Any]]:
    """Each MToon material's values as the file holds them, in MToon 1.0's terms: colours in
    linear light (a VRM 0.x file's vectors decoded from sRGB, as three-vrm does)."""
    document = read_glb(path).document
    found: dict[str, dict[str, Any]] = {}
    v0 = document.get("extensions", {}).get("VRM", {}).get("materialProperties")
    for index, material in enumerate(document["materials"]):
        if v0 is not None:
            properties = v0[index]
            if properties.get("shader") != "VRM/MToon":
                continue
            vectors = properties.get("vectorProperties", {})
            values = {key: gamma_eotf(vectors[name]) for key, name in V0_COLOURS.items()
                      if name in vectors}
            values["color"] = gamma_eotf(vectors.get("_Color", [1, 1, 1, 1]))
        else:
            extension = material.get("extensions", {}).get(MTOON)
            if extension is None:
                continue
            values = {key: extension[key] for key in (*COLOURS, *NUMBERS) if key in extension}
            values["color"] = material["pbrMetallicRoughness"]["baseColorFactor"][:3]
        found[material["name"]] = values
    return found


def frame(entry: dict[str, Any]) -> np.ndarray:
    data = base64.b64decode(entry["frame"].split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB")).astype(int)


def test_three_vrm_loads_and_draws_the_vrm_exports(tmp_path) -> None:
    require_tool("chromium", "chromium")
    three_vrm_package()
    godette, default = tmp_path / "godette.vrm", tmp_path / "default.vrm"
    assert main(["export", "--to", "vrm", str(GODETTE), "-o", str(godette), "--material",
                 "Body:shade-color=#ff0000", "--material", "Face:base-color=#80a0ff"]) == 0
    assert main(["export", "--to", "vrm", str(DEFAULT), "-o", str(default), "--material",
                 "mtoon_default:shade-color=#ff0000,rim-style=fresnel,rim-color=#00ff00,"
                 "rim-fresnel-power=3,"
                 "base-color=#c0c0c0"]) == 0
    for source in (GODETTE, DEFAULT):  # the sources, for what the edits change
        (tmp_path / f"source-{source.name}").symlink_to(source)
    report = load_in_three_vrm(tmp_path, [godette.name, default.name, f"source-{GODETTE.name}",
                                          f"source-{DEFAULT.name}"])
    assert report[godette.name]["version"] == "0" and report[default.name]["version"] == "1"

    for path, source in ((godette, GODETTE), (default, DEFAULT)):
        loaded = report[path.name]
        expected = file_mtoon(path)
        assert expected
        surfaces = [m for m in loaded["materials"] if not m["outline"]]
        # every MToon material of the file is three-vrm's MToonMaterial, with the file's values
        for name, values in expected.items():
            drawn = [m for m in surfaces if m["name"] == name]
            assert drawn, (path.name, name, [m["name"] for m in surfaces])
            for material in drawn:
                assert material["mtoon"], (path.name, material)
                for key, value in values.items():
                    assert material[key] == pytest.approx(value, abs=1e-4), \
                        (path.name, name, key)
        # and it draws: the avatar covers its frame, and where the edits change the picture of
        # the source, the export's red is brighter (the edited shade colour is red)
        picture, before = frame(loaded), frame(report[f"source-{source.name}"])
        avatar = np.abs(picture - (0, 0, 255)).max(axis=2) > 8
        assert avatar.mean() > 0.03, (path.name, avatar.mean())
        changed = np.abs(picture - before).max(axis=2) > 24
        assert changed.sum() > 0.05 * avatar.sum(), (path.name, changed.sum(), avatar.sum())

        red, red_before = picture[..., 0][changed].mean(), before[..., 0][changed].mean()
        assert red > red_before + 30, (path.name, red, red_before)

    # the edits, as three-vrm reads them (linear light)
    body = next(m for m in report[godette.name]["materials"] if m["name"] == "Body")
    assert body["shadeColorFactor"] == pytest.approx([1.0, 0.0, 0.0], abs=1e-4)
    face = next(m for m in report[godette.name]["materials"] if m["name"] == "Face")
    assert face["color"] == pytest.approx(gamma_eotf([0x80 / 255, 0xa0 / 255, 1.0]), abs=2e-4)
    sphere = next(m for m in report[default.name]["materials"] if not m["outline"])
    assert sphere["shadeColorFactor"] == pytest.approx([1.0, 0.0, 0.0], abs=1e-4)
    assert sphere["parametricRimColorFactor"] == pytest.approx([0.0, 1.0, 0.0], abs=1e-4)
    assert sphere["parametricRimFresnelPowerFactor"] == pytest.approx(3.0)
    assert sphere["color"] == pytest.approx(srgb_to_linear([0xc0 / 255] * 3), abs=1e-4)
