"""``celviewer export --to vrm|gltf``: a look written onto the file's own materials. The
binary chunk comes out byte for byte (or only appended to, for a new texture), the JSON
equal to the input's but for the edited values, and the written file reads back with them."""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from celviewer.cli import main
from celviewer.core.io import read_mesh

VRM = Path(__file__).resolve().parents[1] / "data" / "vrm"
GODETTE = VRM / "godot_vrm_godette" / "Godette_vrm_v4.vrm"
DEFAULT = VRM / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"


def _parts(path: Path) -> tuple[dict[str, Any], bytes]:
    data = path.read_bytes()
    length = struct.unpack("<I", data[12:16])[0]
    return json.loads(data[20:20 + length]), data[20 + length:]


def _differences(before: Any, after: Any, path: str = "") -> list[str]:
    """Where two JSON values differ, as paths."""
    if isinstance(before, dict) and isinstance(after, dict):
        return [p for key in sorted(set(before) | set(after))
                for p in (_differences(before.get(key), after.get(key), f"{path}/{key}")
                          if key in before and key in after else [f"{path}/{key}"])]
    if isinstance(before, list) and isinstance(after, list) and len(before) == len(after):
        return [p for k, (x, y) in enumerate(zip(before, after, strict=True))
                for p in _differences(x, y, f"{path}[{k}]")]
    return [] if before == after else [path]


def _export(capsys, *args: str) -> tuple[int, str]:
    code = main(["export", *args])
    return code, capsys.readouterr().err


def test_a_vrm0_edit_changes_that_value_alone(tmp_path, capsys) -> None:
    out = tmp_path / "edited.vrm"
    code, err = _export(capsys, "--to", "vrm", str(GODETTE), "-o", str(out),
                        "--material", "Body:shade-color=#ff0000")
    assert code == 0, err
    (before, rest), (after, written_rest) = _parts(GODETTE), _parts(out)
    assert written_rest == rest  # the binary chunk byte for byte
    assert _differences(before, after) == [
        f"/extensions/VRM/materialProperties[1]/vectorProperties/_ShadeColor[{k}]"
        for k in (0, 1, 2)]
    assert after["extensions"]["VRM"]["materialProperties"][1]["vectorProperties"][
        "_ShadeColor"][:3] == [1.0, 0.0, 0.0]
    body = next(m for m in read_mesh(out).materials if m.name == "Body")
    assert body.file_look["shading.shade_color"][:3] == pytest.approx((1.0, 0.0, 0.0))


def test_a_vrm1_edit_reads_back_and_leaves_the_rest(tmp_path, capsys) -> None:
    out = tmp_path / "edited.vrm"
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(out), "--material",
                        "mtoon_default:rim-style=fresnel,rim-color=#00ff00,rim-fresnel-power=3")
    assert code == 0, err
    (before, rest), (after, written_rest) = _parts(DEFAULT), _parts(out)
    assert written_rest == rest
    prefix = "/materials[0]/extensions/VRMC_materials_mtoon"
    assert _differences(before, after) == [f"{prefix}/parametricRimColorFactor[1]",
                                           f"{prefix}/parametricRimFresnelPowerFactor"]
    look = read_mesh(out).materials[0].file_look
    assert look["rim.color"][:3] == pytest.approx((0.0, 1.0, 0.0))
    assert look["rim.fresnel_power"] == 3.0


def test_nothing_edited_writes_the_same_json(tmp_path, capsys) -> None:
    for source in (GODETTE, DEFAULT):
        out = tmp_path / source.name
        assert _export(capsys, "--to", "vrm", str(source), "-o", str(out))[0] == 0
        assert _parts(out) == _parts(source)


def test_a_ramp_with_more_bands_than_mtoon_holds_is_fitted_and_said_once(tmp_path,
                                                                          capsys) -> None:
    out = tmp_path / "banded.vrm"
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(out), "--material",
                        "mtoon_default", "--material-set",
                        "ramp-stops=0:#000000,0.3:#808080,0.7:#ffffff")
    assert code == 0
    assert err.count("more than MToon holds") == 1
    extension = _parts(out)[0]["materials"][0]["extensions"]["VRMC_materials_mtoon"]
    assert 0.2 < extension["shadingToonyFactor"] < 0.5  # one wide gradient across the bands
    # a two-stop ramp MToon holds exactly: no warning, and its shift and toony come back
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(out), "--force",
                        "--material", "mtoon_default", "--material-set",
                        "ramp-stops=0.6:#000000,0.6:#ffffff")
    assert code == 0 and "MToon holds" not in err
    extension = _parts(out)[0]["materials"][0]["extensions"]["VRMC_materials_mtoon"]
    assert extension["shadingToonyFactor"] == pytest.approx(1.0, abs=0.01)
    assert extension["shadingShiftFactor"] == pytest.approx(-0.2, abs=0.01)


def test_a_new_texture_is_only_appended_to_the_binary_chunk(tmp_path, capsys) -> None:
    image = tmp_path / "shade.png"
    Image.new("RGB", (4, 4), (255, 0, 0)).save(image)
    out = tmp_path / "textured.vrm"
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(out), "--material",
                        "mtoon_default", "--material-set", f"shade-texture={image}")
    assert code == 0, err
    (_before, rest), (after, written_rest) = _parts(DEFAULT), _parts(out)
    length = struct.unpack("<I", rest[:4])[0]
    assert written_rest[8:8 + length] == rest[8:8 + length]  # the old bytes, then the image
    assert image.read_bytes() in written_rest[8 + length:]
    extension = after["materials"][0]["extensions"]["VRMC_materials_mtoon"]
    assert "shadeMultiplyTexture" in extension
    assert "shade" in read_mesh(out).materials[0].maps


def test_gltf_target_writes_a_look_onto_a_glb_without_mtoon(tmp_path, capsys) -> None:
    source = tmp_path / "plain.glb"
    shutil.copy(Path(__file__).resolve().parents[2] / "assets" / "robot.glb", source)
    out = tmp_path / "toon.glb"
    code, err = _export(capsys, "--to", "gltf", str(source), "-o", str(out), "--shade-color",
                        "#6040a0", "--ramp-domain", "half-lambert")
    assert code == 0, err
    after, written_rest = _parts(out)
    assert written_rest == _parts(source)[1]
    assert "VRMC_materials_mtoon" in after["extensionsUsed"]
    looks = [m.file_look for m in read_mesh(out).materials]
    assert looks and all(look is not None for look in looks)


def test_refusals_are_one_sentence(tmp_path, capsys) -> None:
    robot = Path(__file__).resolve().parents[2] / "assets" / "robot.glb"
    code, err = _export(capsys, "--to", "vrm", str(robot), "-o", str(tmp_path / "x.vrm"))
    assert code == 2 and "is not a VRM avatar" in err and err.count("\n") == 1
    out = tmp_path / "here.vrm"
    out.write_bytes(b"mine")
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(out))
    assert code == 2 and "already exists" in err and out.read_bytes() == b"mine"
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(tmp_path / "a.png"))
    assert code == 2 and "writes .vrm files" in err


@pytest.mark.parametrize(("quantize", "edge"), [((), 0.53), (("--ramp-quantize",), 0.5)])
def test_a_stop_off_the_texel_grid_is_written_where_it_is_drawn(tmp_path, capsys, quantize,
                                                                 edge) -> None:
    """A two-tone ramp's stop at 0.53 (half-Lambert) is MToon's edge at 0.53, to 1/256 read
    back; quantised, the ramp is drawn with its edge on the 16 texels' grid, and so written."""
    source = tmp_path / "plain.glb"
    shutil.copy(Path(__file__).resolve().parents[2] / "assets" / "robot.glb", source)
    out = tmp_path / "toon.glb"
    code, err = _export(capsys, "--to", "gltf", str(source), "-o", str(out), "--ramp-domain",
                        "half-lambert", "--ramp-stops", "0:#303030,0.53:#ffffff", *quantize)
    assert code == 0, err
    for material in _parts(out)[0]["materials"]:
        extension = material["extensions"]["VRMC_materials_mtoon"]
        assert extension["shadingToonyFactor"] == pytest.approx(1.0, abs=1 / 256)
        assert extension["shadingShiftFactor"] == pytest.approx(1.0 - 2.0 * edge, abs=1 / 256)
    for material in read_mesh(out).materials:
        assert material.file_look is not None
        stops = material.file_look["ramp.stops"]
        lit = [position for position, colour in stops if min(colour) > 0.5]
        assert min(lit) == pytest.approx(edge, abs=1 / 256)


#: The textured two-material asset as a GLB without MToon: a UV sphere, its x < 0 half
#: textured with a checker ("cells"), its x > 0 half a flat colour ("paint"), each with a ramp
#: of its own, the paint's with a shade colour, under two lights combined by max.
HALVES_LOOK = ["--mode", "textured", "--outline", "3", "--ramp-stops", "0:#8c8c8c,0.5:#ffffff",
               "--material", "paint", "--material-set", "ramp-stops=0:#b0b0b0,0.6:#ffffff",
               "--material-set", "shade-color=#304080"]
HALVES_VIEW = ["--view", "0,0", "--light=dir:-0.8,0.5,0.35", "--light=dir:0.7,-0.4,0.6",
               "--size", "160x160", "--msaa", "0"]


def _halves_glb(folder: Path) -> Path:
    import trimesh
    from materialfixtures import checker, png_bytes, write_sphere_halves

    (folder / "cells.png").write_bytes(png_bytes(checker(
        64, 4, on=(240, 200, 80, 255), off=(120, 200, 170, 255))))
    (folder / "halves.mtl").write_text("newmtl cells\nKd 1 1 1\nmap_Kd cells.png\n"
                                       "newmtl paint\nKd 0.3 0.6 0.9\n")
    obj = write_sphere_halves(folder / "halves.obj", ("cells", "paint"), 48, 96, uvs=True)
    glb = folder / "halves.glb"
    trimesh.load(obj, process=False).export(glb)
    document, rest = _parts(glb)
    for material in document["materials"]:  # trimesh names them all "material"
        textured = "baseColorTexture" in material.get("pbrMetallicRoughness", {})
        material["name"] = "cells" if textured else "paint"
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    glb.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
    return glb


def test_a_textured_two_material_glb_written_opens_as_its_look_was_drawn(tmp_path,
                                                                          capsys) -> None:
    """The gltf writer's proof: the written file, opened in its MToon look with no flag, is
    celviewer's picture of the look (each material's colour, texture, bands and shade)."""
    source = _halves_glb(tmp_path)
    out = tmp_path / "toon.glb"
    code, err = _export(capsys, "--to", "gltf", str(source), "-o", str(out), *HALVES_LOOK,
                        *HALVES_VIEW)
    assert code == 0, err
    pictures = []
    for mesh, look in ((source, HALVES_LOOK), (out, [])):
        picture = tmp_path / f"{mesh.stem}.png"
        assert main(["render", str(mesh), "-o", str(picture), *look, *HALVES_VIEW]) == 0
        pictures.append(np.asarray(Image.open(picture).convert("RGB")).astype(int))
    ours, theirs = pictures
    error = np.abs(ours - theirs).max(axis=-1)
    lines = (ours.max(axis=-1) < 40) | (theirs.max(axis=-1) < 40)
    # the outline is MToon's (a hull as wide on screen) where celviewer's is the silhouette's
    assert np.mean(error[~lines] <= 3) > 0.995, np.percentile(error[~lines], 99.5)
    _, counts = np.unique(ours[~lines], axis=0, return_counts=True)
    assert np.sum(counts > 40) >= 7  # background, the checker's two colours in two bands, ...
    assert np.mean(error <= 3) > 0.98


def test_a_textured_vrm_written_opens_as_its_edited_look_was_drawn(tmp_path, capsys) -> None:
    """The vrm writer's proof on a textured many-material avatar (a VRM 0.x file: its
    material properties): the written file opened with no flag is celviewer's picture of
    the edit, pixel for pixel, and the edit shows."""
    edit = ["--material", "Face", "--material-set", "shade-color=#c08080",
            "--material", "Body", "--material-set", "shade-color=#405080"]
    view = ["--size", "200x200", "--msaa", "0"]
    out = tmp_path / "edited.vrm"
    code, err = _export(capsys, "--to", "vrm", str(GODETTE), "-o", str(out), *edit)
    assert code == 0, err
    pictures = []
    for mesh, look in ((GODETTE, edit), (out, []), (GODETTE, [])):
        picture = tmp_path / f"{len(pictures)}.png"
        assert main(["render", str(mesh), "-o", str(picture), *look, *view]) == 0
        pictures.append(np.asarray(Image.open(picture).convert("RGB")).astype(int))
    ours, theirs, before = pictures
    assert np.mean(np.abs(ours - theirs).max(axis=-1) <= 3) > 0.999
    assert np.mean(np.abs(ours - before).max(axis=-1) > 3) > 0.005


def test_a_vrm0_shadow_receive_edit_is_written_as_its_receive_shadow_rate(tmp_path,
                                                                          capsys) -> None:
    out = tmp_path / "edited.vrm"
    code, err = _export(capsys, "--to", "vrm", str(GODETTE), "-o", str(out),
                        "--material", "Face:shadow-receive=0.25")
    assert code == 0, err
    (before, rest), (after, written_rest) = _parts(GODETTE), _parts(out)
    assert written_rest == rest
    assert _differences(before, after) == [
        "/extensions/VRM/materialProperties[0]/floatProperties/_ReceiveShadowRate"]
    face = next(m for m in read_mesh(out).materials if m.name == "Face")
    assert face.file_look["shadows.receive"] == 0.25
    # MToon 1.0 has no such property: said, and the file left as it was
    out1 = tmp_path / "edited1.vrm"
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(out1),
                        "--material", "mtoon_default:shadow-receive=0.25")
    assert code == 0, err
    assert _differences(_parts(DEFAULT)[0], _parts(out1)[0]) == []
    assert err.count("no shadow receive rate") == 1


def test_vrm0_textures_not_drawn_are_named_in_one_warning_line(tmp_path) -> None:
    document, rest = _parts(GODETTE)
    properties = document["extensions"]["VRM"]["materialProperties"]
    properties[0]["textureProperties"]["_ReceiveShadowTexture"] = 0
    properties[1]["textureProperties"]["_ReceiveShadowTexture"] = 0
    properties[1]["textureProperties"]["_ShadingGradeTexture"] = 0
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    changed = tmp_path / "godette.vrm"
    changed.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
    named = [w for w in read_mesh(changed).warnings if "not drawn" in w]
    assert named == ["godette.vrm: MToon 0.x's _ReceiveShadowTexture (materials Face, Body) "
                     "and _ShadingGradeTexture (material Body) are not drawn."]
    assert not [w for w in read_mesh(GODETTE).warnings if "not drawn" in w]


def test_a_shade_mix_in_display_values_is_named_as_not_written(tmp_path, capsys) -> None:
    out = tmp_path / "srgb.vrm"
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(out), "--material",
                        "mtoon_default:shade-mix=srgb")
    assert code == 0, err
    assert "MToon has no shade mix in display values (sRGB)" in err
    assert "mtoon_default" in err
    # the file's own linear mix is MToon's: nothing to say
    code, err = _export(capsys, "--to", "vrm", str(DEFAULT), "-o", str(out), "--force",
                        "--material", "mtoon_default:shade-mix=linear")
    assert code == 0 and "MToon has no" not in err
