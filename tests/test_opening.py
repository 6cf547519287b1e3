"""The look a file opens in (``core.io.opening.open_look``, the one rule; its MToon case is
test_vrm_files' and test_app_file_look's): a textured material opens in textured cel mode,
every other in the default look; a session or --mode wins. Flight Helmet and Fox opened in
cel mode, every material the default orange."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from celviewer.cli import main
from celviewer.core.io import load_mesh
from celviewer.core.io.opening import KEEP, Opening, apply_opening, open_look, opening_look
from celviewer.core.meshdata import Material
from celviewer.options import MaterialLook, Settings
from celviewer.session import save_session

from paths import DATA

HELMET = DATA / "gltf" / "flighthelmet" / "FlightHelmet.gltf"
FOX = DATA / "gltf" / "fox" / "Fox.glb"
SPOT = DATA / "meshes" / "spot.obj"
SPOT_TEXTURE = DATA / "meshes" / "spot_texture.png"


def render(tmp_path, name: str, *argv: str) -> np.ndarray:
    out = tmp_path / f"{name}.png"
    assert main(["render", *argv, "-o", str(out), "--size", "160x120", "--msaa", "0"]) == 0
    return np.asarray(Image.open(out).convert("RGB"))


@pytest.mark.parametrize("mesh", [HELMET, FOX], ids=["helmet", "fox"])
def test_a_textured_asset_opens_textured(tmp_path, mesh):
    opened = render(tmp_path, "opened", str(mesh))
    assert np.array_equal(opened, render(tmp_path, "textured", str(mesh), "--mode", "textured"))
    assert not np.array_equal(opened, render(tmp_path, "cel", str(mesh), "--mode", "cel"))


def test_an_attached_texture_opens_textured_and_a_mesh_without_one_in_cel(tmp_path):
    textured = render(tmp_path, "spot", str(SPOT), "--texture", str(SPOT_TEXTURE))
    assert np.array_equal(textured, render(tmp_path, "spot-t", str(SPOT), "--texture",
                                           str(SPOT_TEXTURE), "--mode", "textured"))
    plain = render(tmp_path, "plain", str(SPOT))
    assert np.array_equal(plain, render(tmp_path, "plain-cel", str(SPOT), "--mode", "cel"))


def test_a_session_keeps_its_mode(tmp_path):
    settings = Settings()
    settings.mesh.path = str(HELMET)
    settings.shading.mode = "cel"
    save_session(settings, tmp_path / "cel.json")
    from_session = render(tmp_path, "session", "--session", str(tmp_path / "cel.json"))
    settings.shading.mode = "textured"
    save_session(settings, tmp_path / "textured.json")
    assert not np.array_equal(from_session, render(tmp_path, "session-t", "--session",
                                                   str(tmp_path / "textured.json")))


def _two_materials(textured: tuple[bool, bool]):
    mesh = load_mesh(SPOT, texture=SPOT_TEXTURE)
    source = mesh.source
    image = source.materials[0].texture if source.materials else source.texture
    half = len(source.faces) // 2
    source.materials = [Material("painted", texture=image if textured[0] else None),
                        Material("plain", texture=image if textured[1] else None)]
    source.material_spans = [(0, 0, half), (1, half, len(source.faces) - half)]
    return mesh


def test_beside_a_textured_material_an_untextured_one_keeps_the_default_mode():
    settings = Settings()
    opened = opening_look(settings, _two_materials((True, False)).source)
    assert opened.shading.mode == "textured"
    assert opened.materials == {"plain": MaterialLook({"shading.mode": "cel"})}
    assert settings == Settings()  # a copy: what it was given stays


def test_mode_given_and_a_material_look_given_win():
    settings = Settings()
    settings.shading.mode = "flat"
    open_look(settings, _two_materials((True, True)).source, ("shading.mode",))
    assert settings.shading.mode == "flat" and settings.materials == {}
    settings = Settings()
    settings.materials = {"plain": MaterialLook({"shading.mode": "flat"})}
    open_look(settings, _two_materials((True, False)).source)
    assert settings.materials["plain"].get("shading.mode") == "flat"


def test_a_mesh_without_textures_opens_in_the_default_mode_after_a_textured_one():
    settings = Settings()
    open_look(settings, _two_materials((True, True)).source)
    assert settings.shading.mode == "textured"
    open_look(settings, load_mesh(DATA / "meshes" / "suzanne.obj").source)
    assert settings.shading.mode == "cel"


def test_apply_opening_leaves_what_the_opening_keeps():
    mesh = load_mesh(FOX)
    settings = Settings()
    before = settings.copy()
    apply_opening(settings, mesh, 4 / 3, KEEP)
    assert settings == before
    apply_opening(settings, mesh, 4 / 3, Opening())
    assert settings.shading.mode == "textured"
    assert settings.camera != before.camera and settings.lights != before.lights


def test_an_attached_texture_switches_the_mode_and_keeps_the_files_own_looks():
    mesh = _two_materials((True, True))
    mesh.source.materials[0].file_look = {"rim.width": 0.4}
    settings = Settings()
    settings.materials = {"painted": MaterialLook({"rim.width": 0.1})}  # an edit
    before = settings.copy()
    named = apply_opening(settings, mesh, 4 / 3, Opening(file_looks=False, zoom=None,
                                                         key_light=False))
    assert named == [] and settings.shading.mode == "textured"
    assert settings.materials == before.materials and settings.camera == before.camera
    assert apply_opening(settings, mesh, 4 / 3, Opening()) == ["painted"]
    assert settings.materials["painted"] == MaterialLook({"rim.width": 0.1})  # --material's
    apply_opening(settings, mesh, 4 / 3, Opening(), own={})  # a file opened in the window
    assert settings.materials["painted"] == MaterialLook({"rim.width": 0.4})
