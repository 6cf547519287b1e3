"""The shared VRM and MToon files read and drawn: every one renders from the command line, the
conformance sweep moves the band as the specification says, the rim's lighting mix scales
it by the light received, the UV animation moves only inside its mask, a VRM 0.x avatar
faces the front view as a 1.0 one does and takes its _ReceiveShadowRate share of cast
shadows, and world outline widths follow the model's normalisation."""

from __future__ import annotations

import json
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from test_threevrm_match import CASES, DATA, _settings

from celviewer.core.io import load_mesh, read_mesh
from celviewer.core.io.mtoon import RECEIVE_SHADOW_V0, file_look, migrate_v0, mtoon_values
from celviewer.core.io.opening import opening_look
from celviewer.core.render.offscreen import render_image
from celviewer.core.shading.colour import srgb_to_linear
from celviewer.options import Light, MaterialLook

FILES = sorted(p for p in DATA.rglob("*") if p.suffix in (".vrm", ".glb"))


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_every_shared_file_renders_from_the_command_line(tmp_path, path: Path) -> None:
    out = tmp_path / "out.png"
    result = subprocess.run([sys.executable, "-m", "celviewer", "render", str(path), "-o",
                             str(out), "--size", "96x96"], capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, result.stderr
    assert out.exists()
    for line in result.stderr.splitlines():  # each warning one line naming the file
        assert line.startswith("celviewer: "), line


def _draw(name: str) -> np.ndarray:
    spec = CASES[name]
    mesh = load_mesh(DATA / spec["file"])
    settings = opening_look(_settings(spec), mesh.source)
    return render_image(settings, mesh, tuple(spec["size"]))[..., :3].astype(float)


def _sphere(image: np.ndarray) -> np.ndarray:
    return np.abs(image - np.array(CASES["conformance-default"]["background"]) * 255).max(2) > 3


def test_the_conformance_sweep_moves_the_band_as_the_specification_says() -> None:
    default = _draw("conformance-default")
    inside = _sphere(default)
    brightness = {name: float(_draw(f"conformance-{name}")[inside].mean())
                  for name in ("shadingShift_neg1", "shadingShift_1")}
    assert brightness["shadingShift_neg1"] < default[inside].mean() - 10
    assert brightness["shadingShift_1"] > default[inside].mean() + 10
    hard = _draw("conformance-shadingToony_1")[..., 0][inside]
    smooth = _draw("conformance-shadingToony_0")[..., 0][inside]
    # toony 1: the lit and shade colours only (a hard edge); toony 0: a gradient of them
    assert len(np.unique(hard)) <= 3
    assert len(np.unique(smooth)) >= 40


def test_the_rim_lighting_mix_scales_the_rim_by_the_light_received() -> None:
    """rim x lerp(1, lighting, rimLightingMixFactor): under a light of half intensity the
    rim the sweep's files add is the whole, three quarters and half of it."""
    half = [Light(vector=tuple(CASES["conformance-default"]["light"]), intensity=0.5)]
    base = srgb_to_linear(_draw_lit("conformance-default", half) / 255)
    added = {}
    for mix in ("0", "0p5", "1"):
        lit = srgb_to_linear(_draw_lit(f"conformance-rimLightingMix_{mix}", half) / 255)
        # green: the rim colour (1, 0.5, 0) saturates red on this sphere, whose visible
        # faces point away (fresnel 1 everywhere), so red cannot show the mix
        added[mix] = float((lit - base)[..., 1].sum())
    assert added["0"] > 1.0
    assert added["0p5"] / added["0"] == pytest.approx(0.75, abs=0.04)
    assert added["1"] / added["0"] == pytest.approx(0.5, abs=0.04)


def _draw_lit(name: str, lights: list[Light]) -> np.ndarray:
    spec = CASES[name]
    mesh = load_mesh(DATA / spec["file"])
    settings = _settings(spec)
    settings.lights = lights
    settings = opening_look(settings, mesh.source)
    return render_image(settings, mesh, tuple(spec["size"]))[..., :3].astype(float)


def _with_mask(source: Path, target: Path) -> None:
    """The UV animation test with a mask texture on its ScrollX quad: blue 0 on the left
    half of the texture (no animation there), 255 on the right."""
    import io

    data = source.read_bytes()
    length = struct.unpack("<I", data[12:16])[0]
    document = json.loads(data[20:20 + length])
    rest = data[20 + length:]
    binary_length = struct.unpack("<I", rest[:4])[0]
    binary = bytearray(rest[8:8 + binary_length])
    mask = np.zeros((64, 64, 3), np.uint8)  # (a repeating mask blends its far edge in at u = 0)
    mask[:, 32:, 2] = 255
    png = io.BytesIO()
    Image.fromarray(mask).save(png, format="PNG")
    binary += b"\0" * (-len(binary) % 4)
    document["bufferViews"].append({"buffer": 0, "byteOffset": len(binary),
                                    "byteLength": len(png.getvalue())})
    binary += png.getvalue() + b"\0" * (-len(png.getvalue()) % 4)
    document["buffers"][0]["byteLength"] = len(binary)
    document["images"].append({"bufferView": len(document["bufferViews"]) - 1,
                               "mimeType": "image/png"})
    document["samplers"] = [*document.get("samplers", []), {"magFilter": 9728,
                                                            "minFilter": 9728}]
    document["textures"].append({"source": len(document["images"]) - 1,
                                 "sampler": len(document["samplers"]) - 1})
    scroll_x = next(m for m in document["materials"] if m["name"] == "ScrollX")
    scroll_x["extensions"]["VRMC_materials_mtoon"]["uvAnimationMaskTexture"] = {
        "index": len(document["textures"]) - 1}
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    body = (struct.pack("<II", len(text), 0x4E4F534A) + text
            + struct.pack("<II", len(binary), 0x004E4942) + bytes(binary))
    target.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)


def test_the_uv_animation_moves_only_inside_its_mask(tmp_path) -> None:
    masked = tmp_path / "masked.vrm"
    _with_mask(DATA / CASES["uv-animation-0"]["file"], masked)
    shots = []
    for seconds in ("0", "0.3"):
        out = tmp_path / f"t{seconds}.png"
        result = subprocess.run([sys.executable, "-m", "celviewer", "render", str(masked),
                                 "-o", str(out), "--size", "256x256", "--view", "0,0",
                                 "--msaa", "0", "--time", seconds], capture_output=True,
                                text=True, timeout=300)
        assert result.returncode == 0, result.stderr
        shots.append(np.asarray(Image.open(out).convert("RGB")).astype(int))
    changed = np.abs(shots[0] - shots[1]).max(axis=2) > 8
    assert changed.sum() > 100
    source = load_mesh(masked)
    assert {m.name for m in source.source.materials if "uv_mask" in m.maps} == {"ScrollX"}
    # where the ScrollX quad is: it drawn white, the others black
    spec = CASES["uv-animation-0"]
    settings = _settings(spec)
    for material in source.source.materials:
        white = material.name == "ScrollX"
        settings.materials[material.name] = MaterialLook({
            "shading.mode": "flat", "lines.boundary": False, "outline.enabled": False,
            "shading.base_color": (1.0, 1.0, 1.0, 1.0) if white else (0.0, 0.0, 0.0, 1.0)})
    quad = render_image(settings, source, (256, 256))[..., :3].min(axis=2) > 250
    _ys, xs = np.nonzero(quad)
    middle = (xs.min() + xs.max()) / 2
    assert changed[quad & (np.arange(256)[None, :] > middle + 2)].sum() > 50  # right: moves
    columns = np.arange(256)[None, :]
    left = quad & (columns < middle - 2) & (columns > xs.min() + 2)
    assert not changed[left].any()  # left: masked
    assert changed[~quad].sum() > 50  # the other quads move without a mask


def test_a_vrm0_avatar_faces_the_front_view_as_a_vrm1_one_does() -> None:
    """VRM 0.x models face -Z: turned half round +Y, Godette's face is in front of her
    (+Z) and her left hand (the avatar's left) on the picture's right."""
    source = read_mesh(DATA / "godot_vrm_godette" / "Godette_vrm_v4.vrm")
    assert source.kind == "vrm0"
    spans = {source.materials[i].name: (first, count)
             for i, first, count in source.material_spans}
    first, count = spans["Face"]
    face = source.positions[source.faces[first:first + count].ravel()]
    assert face[:, 2].mean() > source.positions[:, 2].mean()
    assert read_mesh(DATA / CASES["conformance-default"]["file"]).kind == "vrm1"


def test_a_vrm0_receive_shadow_rate_is_the_materials_shadow_receive() -> None:
    """Godette's MToon materials give _ReceiveShadowRate 0.5 (MToon 1.0 has none); her plain
    glTF materials have no MToon look. A rate is read only where the file gives a number,
    and one beyond 0..1 is brought within it and named."""
    source = read_mesh(DATA / "godot_vrm_godette" / "Godette_vrm_v4.vrm")
    looks = {m.name: m.file_look or {} for m in source.materials}
    assert looks["Face"]["shadows.receive"] == looks["Body"]["shadows.receive"] == 0.5
    assert "shadows.receive" not in looks["GodotLogo"]

    def receive(floats: dict, clipped: list[str]) -> object:
        migrated = migrate_v0({"shader": "VRM/MToon", "floatProperties": floats}, {})
        return file_look(migrated, False, clipped).get("shadows.receive")

    clipped: list[str] = []
    assert receive({}, clipped) is None
    assert receive({RECEIVE_SHADOW_V0: "half"}, clipped) is None
    assert receive({RECEIVE_SHADOW_V0: 0}, clipped) == 0.0
    assert receive({RECEIVE_SHADOW_V0: 1.5}, clipped) == 1.0
    assert clipped == ["receive 1.5"]


def test_a_vrm0_avatar_takes_its_receive_rate_of_the_cast_shadows() -> None:
    """Godette under a casting light from above: her hair and head shadow her face and body.
    As the file opens (rate 0.5) every pixel lies between the same picture at receive 1
    and at 0, and differs from both (planted: the rate not read, the file's picture is the
    receive-1 one)."""
    spec = CASES["godette"]
    mesh = load_mesh(DATA / spec["file"])
    pictures = {}
    for name, rate in (("file", None), ("whole", 1.0), ("none", 0.0)):
        settings = _settings(spec)
        settings.shadows.enabled = True
        settings.lights = [Light(vector=(0.3, 1.0, 0.25))]
        settings = opening_look(settings, mesh.source)
        if rate is not None:
            for material in ("Face", "Body"):
                settings.materials[material].set("shadows.receive", rate)
        pictures[name] = render_image(settings, mesh, tuple(spec["size"]))[..., :3] \
            .astype(float)

    def differ(a: str, b: str) -> np.ndarray:
        return np.abs(pictures[a] - pictures[b]).max(axis=2) > 3

    shadowed = differ("whole", "none")
    assert shadowed.sum() > 1000
    assert differ("file", "whole").sum() > 300
    assert differ("file", "none").sum() > 1000
    between = (pictures["file"] >= pictures["whole"] - 2) & \
        (pictures["file"] <= pictures["none"] + 2)
    assert between.all(axis=2)[shadowed].mean() > 0.99


def test_the_pre_1_0_name_gi_intensity_factor_is_read() -> None:
    assert mtoon_values({"giIntensityFactor": 0.3})["giEqualizationFactor"] == 0.3
    assert mtoon_values({"giEqualizationFactor": 0.2,
                         "giIntensityFactor": 0.3})["giEqualizationFactor"] == 0.2


def test_world_outline_widths_are_metres_scaled_by_the_normalisation(tmp_path) -> None:
    """A sphere of radius 10 m with a 0.5 m outline draws the outline the unit sphere draws
    with 0.05: the normalisation into the unit sphere scales the metres too."""
    import trimesh

    from celviewer.options import Settings

    widths = []
    for radius, factor in ((1.0, 0.05), (10.0, 0.5)):
        ball = trimesh.creation.icosphere(subdivisions=4, radius=radius)
        path = tmp_path / f"r{radius}.obj"
        ball.export(path)
        mesh = load_mesh(path)
        settings = Settings()
        settings.camera.azimuth = settings.camera.elevation = 0.0
        settings.view.msaa = 0
        settings.outline.width_mode = "world"
        settings.outline.width_factor = factor
        settings.outline.color = (1.0, 0.0, 0.0, 1.0)
        image = render_image(settings, mesh, (200, 200))[100, :, :3].astype(int)
        widths.append(int(((image[:, 0] > 200) & (image[:, 1] < 60)).sum()))
    assert widths[0] > 4
    assert abs(widths[0] - widths[1]) <= 1
