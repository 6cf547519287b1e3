"""``celviewer export --to threejs`` of MToon looks: each MToon material is three-vrm's own
``MToonMaterial`` (``@pixiv/three-vrm-materials-mtoon``, copied beside the page) given the
look's VRMC_materials_mtoon-1.0 values, and the page, drawn by headless Chromium, is
celviewer's picture of the same camera within a stated tolerance (``TOLERANCE``).

One Chromium process loads both exported scenes with the exported module (``OUT.js``) in a
page of the test's own, draws each in a canvas of celviewer's size and posts the pictures and
each material's class back (chromium_page.py).
"""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from chromium_page import page_report
from ci import require_tool
from PIL import Image
from test_threejs import three_package

from celviewer.cli import main

from paths import DATA

SIZE = (160, 160)
GODETTE = DATA / "vrm" / "godette" / "Godette_vrm_v4.vrm"
DEFAULT = DATA / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"
LOOK = ["--size", f"{SIZE[0]}x{SIZE[1]}", "--light", "dir:0.6,0.5,0.7", "--msaa", "0",
        "--background", "#0000ff"]
#: Per channel, of 255: at least a share of the mesh's pixels within TOLERANCE and a share
#: within GRADIENT (``SHARES``). Both mix MToon's shade and lit colours in linear light; what
#: is left on Godette is its textures (the shade texture times the shade colour, multiplied
#: as the picture's values in celviewer) and the outline's edge. Measured: the sphere 99.97 %
#: and 99.99 % (90 % within 3/255 when celviewer mixed the picture's values), Godette 88.8 %
#: and 96.7 %.
TOLERANCE, GRADIENT = 3, 40
SHARES = {"default": (0.995, 0.999), "godette": (0.85, 0.95)}

PAGE = """<!doctype html><html><body style="margin:0">
<script type="importmap">{"imports": {"three": "./three/three.module.js",
  "@pixiv/three-vrm-materials-mtoon":
    "./three-vrm-materials-mtoon/three-vrm-materials-mtoon.module.js"}}</script>
<script type="module">
const report = {};
try {
  const { celRenderer, drawCelScene, loadCelScene } = await import("./__MODULE__");
  for (const name of __NAMES__) {
    const celScene = await loadCelScene(`./${name}.json`);
    const canvas = document.createElement("canvas");
    document.body.append(canvas);
    const renderer = celRenderer(celScene.description, canvas);
    renderer.setSize(...celScene.description.size, true);
    drawCelScene(renderer, celScene);
    report[name] = {
      frame: canvas.toDataURL("image/png"),
      materials: [celScene.mesh.material].flat().map((m) => ({
        name: m.name, type: m.constructor.name, mtoon: !!m.isMToonMaterial,
        outline: !!m.isOutline,
        shadeColorFactor: m.isMToonMaterial ? m.shadeColorFactor.toArray() : null })),
    };
  }
  await fetch("report", { method: "POST", body: JSON.stringify(report) });
} catch (error) {
  await fetch("report", { method: "POST", body: "ERROR " + error + " " + error.stack });
}
</script></body></html>
"""


def _frame(entry: dict) -> np.ndarray:
    data = base64.b64decode(entry["frame"].split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB")).astype(int)


def test_mtoon_looks_are_three_vrms_mtoon_material_drawing_celviewers_picture(
        tmp_path, monkeypatch) -> None:
    require_tool("chromium", "chromium")
    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    folder = tmp_path / "pages"
    folder.mkdir()
    pictures = {}
    for name, source, extra in (("default", DEFAULT, ["--material",
                                                      "mtoon_default:shade-color=#a04060"]),
                                ("godette", GODETTE, [])):
        out = folder / f"{name}.html"
        assert main(["export", "--to", "threejs", str(source), "-o", str(out), *LOOK,
                     *extra]) == 0
        picture = tmp_path / f"{name}.png"
        assert main(["render", str(source), "-o", str(picture), *LOOK, *extra]) == 0
        pictures[name] = np.asarray(Image.open(picture).convert("RGB")).astype(int)
    assert (folder / "three-vrm-materials-mtoon" / "LICENSE").is_file()
    page = PAGE.replace("__MODULE__", "default.js").replace(
        "__NAMES__", json.dumps(list(pictures)))
    (folder / "mtoon-test.html").write_text(page)
    report = page_report(folder, "mtoon-test.html", SIZE)

    for name, ours in pictures.items():
        description = json.loads((folder / f"{name}.json").read_text())
        assert not any("three-vrm" in item for item in description["notCarried"])
        looks = {look["name"]: look for look in description["materials"]}
        for material in report[name]["materials"]:
            if material["outline"]:  # MToon's outline: a clone of an MToon material
                assert material["mtoon"] and material["name"].endswith(" (outline)")
                continue
            look = looks[material["name"]]
            assert material["mtoon"] == (look["mtoon"] is not None), (name, material)
            if look["mtoon"] is None:  # celviewer's own shader
                assert material["type"] != "MToonMaterial"
                continue
            assert material["type"] == "MToonMaterial"
            assert material["shadeColorFactor"] == pytest.approx(
                look["mtoon"]["shadeColorFactor"], abs=1e-6)
        assert any(m["mtoon"] for m in report[name]["materials"])
        theirs = _frame(report[name])
        mesh = np.abs(ours - (0, 0, 255)).max(axis=2) > 8
        error = np.abs(ours - theirs).max(axis=2)
        near, close = (error[mesh] <= TOLERANCE).mean(), (error[mesh] <= GRADIENT).mean()
        assert near > SHARES[name][0] and close > SHARES[name][1], (name, near, close,
                                              np.percentile(error[mesh], [50, 90, 99]))
