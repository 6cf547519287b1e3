"""``celviewer export --to threejs`` carries the look maps it can (``threejs_look.PAGE_MAPS``):
each, drawn by headless Chromium, is celviewer's picture of the same camera within a stated
tolerance, on a look that shows the map and little else (a dark sphere lit flat, so the map's
light is most of the picture).

The matcap: a look's ``--matcap`` on a plain sphere, drawn by celviewer's own shader in the
page (bound as ``u_matcap_map``), and on the outward MToon sphere, drawn by three-vrm's
MToonMaterial given it as its ``matcapTexture``. It is four colours in quadrants with a brighter
middle, so a matcap turned, mirrored or missing moves many pixels far.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from chromium_page import page_report
from ci import require_tool
from PIL import Image
from test_threejs import sphere_obj, three_package
from test_threejs_mtoon import PAGE, _frame

from celviewer.cli import main

from paths import DATA

SIZE = (160, 160)
LOOK = ["--size", f"{SIZE[0]}x{SIZE[1]}", "--light", "dir:0.6,0.5,0.7", "--msaa", "0",
        "--background", "#0000ff", "--outline", "0"]
OUTWARD = DATA / "vrm" / "mtoon_outward" / "mtoon_outward_rim.vrm"
#: Per channel, of 255: at least 97 % of the sphere's pixels within NEAR and 99.5 % within
#: FAR. Measured: 99.8 % and 99.9 % (texture filtering at the quadrants' borders); with the
#: matcap not bound, 0 % within FAR.
NEAR, FAR = 3, 24


def _matcap(path) -> str:
    rows, columns = np.indices((64, 64))
    image = np.zeros((64, 64, 3), dtype=np.uint8)
    image[(rows < 32) & (columns < 32)] = (200, 40, 40)
    image[(rows < 32) & (columns >= 32)] = (40, 200, 40)
    image[(rows >= 32) & (columns < 32)] = (40, 40, 200)
    image[(rows >= 32) & (columns >= 32)] = (200, 200, 40)
    middle = (rows - 31.5) ** 2 + (columns - 31.5) ** 2 < 12 ** 2
    image[middle] = np.minimum(image[middle].astype(int) + 50, 255)
    Image.fromarray(image).save(path)
    return str(path)


def test_the_matcap_is_carried_by_celviewers_shader_in_the_page(tmp_path, monkeypatch) -> None:
    require_tool("chromium", "chromium")
    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    folder = tmp_path / "pages"
    folder.mkdir()
    matcap = _matcap(tmp_path / "matcap.png")
    sphere = sphere_obj(tmp_path / "sphere.obj")
    look = [*LOOK, "--base-color", "#202020", "--ramp-stops", "0:#ffffff", "--matcap", matcap]
    assert main(["export", "--to", "threejs", str(sphere), "-o", str(folder / "plain.html"),
                 *look]) == 0
    assert main(["render", str(sphere), "-o", str(tmp_path / "plain.png"), *look]) == 0
    ours = np.asarray(Image.open(tmp_path / "plain.png").convert("RGB")).astype(int)
    description = json.loads((folder / "plain.json").read_text())
    assert not any("matcap" in item for item in description["notCarried"])
    (folder / "maps-test.html").write_text(
        PAGE.replace("__MODULE__", "plain.js").replace("__NAMES__", json.dumps(["plain"])))
    theirs = _frame(page_report(folder, "maps-test.html", SIZE)["plain"])
    mesh = np.abs(ours - (0, 0, 255)).max(axis=2) > 8
    error = np.abs(ours - theirs).max(axis=2)[mesh]
    near, far = (error <= NEAR).mean(), (error <= FAR).mean()
    assert near > 0.97 and far > 0.995, (near, far)


def test_an_mtoon_materials_matcap_is_three_vrms_matcap_texture(tmp_path, monkeypatch) -> None:
    """Level (``--view 0,0``), three-vrm's matcap is celviewer's; looking down, the page says
    their frames part (three-vrm's is level with the view, the specification's and UniVRM's
    with the world: ``worldViewX``)."""
    require_tool("chromium", "chromium")
    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    folder = tmp_path / "pages"
    folder.mkdir()
    matcap = _matcap(tmp_path / "matcap.png")
    look = [*LOOK, "--material", f"mtoon_outward_rim:matcap={matcap}"]
    assert main(["export", "--to", "threejs", str(OUTWARD), "-o", str(folder / "tilted.html"),
                 *look]) == 0
    tilted = json.loads((folder / "tilted.json").read_text())
    if tilted["materials"][0]["mtoon"] is None:
        pytest.skip("three-vrm's MToon material is not installed beside three")
    assert any("the matcap's frame" in item for item in tilted["notCarried"])
    assert main(["export", "--to", "threejs", str(OUTWARD), "-o", str(folder / "level.html"),
                 *look, "--view", "0,0"]) == 0
    assert main(["render", str(OUTWARD), "-o", str(tmp_path / "level.png"), *look,
                 "--view", "0,0"]) == 0
    assert not any("matcap" in item
                   for item in json.loads((folder / "level.json").read_text())["notCarried"])
    ours = np.asarray(Image.open(tmp_path / "level.png").convert("RGB")).astype(int)
    (folder / "maps-test.html").write_text(
        PAGE.replace("__MODULE__", "level.js").replace("__NAMES__", json.dumps(["level"])))
    report = page_report(folder, "maps-test.html", SIZE)["level"]
    assert report["materials"][0]["mtoon"]
    theirs = _frame(report)
    mesh = np.abs(ours - (0, 0, 255)).max(axis=2) > 8
    error = np.abs(ours - theirs).max(axis=2)[mesh]
    near, far = (error <= NEAR).mean(), (error <= FAR).mean()
    # measured 94.9 % and 99.7 % (three-vrm scales the matcap's uvs by 0.5, the specification
    # by 0.495; the parametric rim at the limb); the matcap upside down (flipY): none
    assert near > 0.9 and far > 0.99, (near, far)
