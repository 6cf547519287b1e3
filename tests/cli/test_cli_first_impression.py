"""What a new user meets first in ``celviewer render``: the first view, ``--up``, ``--zoom``,
the textured fallback, and help that points where it should."""

from __future__ import annotations

import re

import numpy as np
import pytest
from PIL import Image

from celviewer.cli import main
from celviewer.cli_render import build_render_parser
from celviewer.cli_settings import resolve_settings
from celviewer.core.render.camera import FIRST_AZIMUTH, FIRST_ELEVATION, orbit_direction
from celviewer.core.shading.ramp import preset_names

from paths import DATA


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _box_along_z(path) -> None:
    """A 0.2 x 0.2 x 1 box, long along Z (as a Z-up modeller makes a standing box)."""
    half = np.array([0.1, 0.1, 0.5])
    corners = [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    lines = [f"v {x * half[0]} {y * half[1]} {z * half[2]}" for x, y, z in corners]
    # Corner index = 4*(x>0) + 2*(y>0) + (z>0), 1-based in OBJ; outward windings.
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    for a, b, c, d in quads:
        lines += [f"f {a} {b} {c}", f"f {a} {c} {d}"]
    path.write_text("\n".join(lines) + "\n")


def _mask(path) -> np.ndarray:
    return np.asarray(Image.open(path))[..., 3] > 0


def _extent(mask: np.ndarray) -> tuple[int, int]:
    rows, columns = np.nonzero(mask)
    return int(rows.max() - rows.min() + 1), int(columns.max() - columns.min() + 1)


def test_up_z_stands_a_long_z_box_upright(capsys, tmp_path):
    box = tmp_path / "box.obj"
    _box_along_z(box)
    common = ["--view", "0,0", "--transparent", "--size", "200x200", "--msaa", "0",
              "--outline", "0"]
    assert run(capsys, "render", str(box), "-o", str(tmp_path / "y.png"), *common)[0] == 0
    assert run(capsys, "render", str(box), "--up", "+z", "-o", str(tmp_path / "z.png"),
               *common)[0] == 0
    assert run(capsys, "render", str(box), "--up", "-z", "-o", str(tmp_path / "mz.png"),
               *common)[0] == 0
    end_on = _extent(_mask(tmp_path / "y.png"))
    assert abs(end_on[0] - end_on[1]) <= 2  # seen along its length: a square
    for name in ("z.png", "mz.png"):
        height, width = _extent(_mask(tmp_path / name))
        assert height > 3.5 * width, (name, height, width)  # standing: tall and narrow


def test_zoom_half_quarters_the_area(capsys, tmp_path, data_dir):
    mesh = str(data_dir / "meshes" / "suzanne.obj")
    common = ["--transparent", "--size", "400x300", "--msaa", "0", "--outline", "0"]
    areas = {}
    for zoom in ("1", "0.5"):
        out = tmp_path / f"zoom{zoom}.png"
        assert run(capsys, "render", mesh, "--zoom", zoom, "-o", str(out), *common)[0] == 0
        areas[zoom] = _mask(out).sum()
    assert areas["0.5"] / areas["1"] == pytest.approx(0.25, abs=0.02)
    # 1 = framed: the object fills a good part of the picture without leaving it.
    full = _mask(tmp_path / "zoom1.png")
    assert 0.15 < full.mean() < 0.7
    assert not (full[0].any() or full[-1].any() or full[:, 0].any() or full[:, -1].any())


def test_a_mesh_without_a_session_opens_in_the_first_view(data_dir):
    args = build_render_parser().parse_args([str(data_dir / "meshes" / "suzanne.obj"),
                                             "-o", "x.png"])
    settings = resolve_settings(args)
    camera = settings.camera
    assert (camera.azimuth, camera.elevation) == (FIRST_AZIMUTH, FIRST_ELEVATION)
    assert FIRST_ELEVATION > 0 and 20 <= abs(FIRST_AZIMUTH) <= 60  # three-quarter, above
    # The one key light comes from the camera's side of the object, and from above.
    (light,) = settings.lights
    eye = orbit_direction(camera.azimuth, camera.elevation)
    assert np.dot(light.vector, eye) > 0.7 and light.vector[1] > eye[1] + 0.2


def test_textured_without_a_texture_warns_once_and_draws_cel(capsys, tmp_path, data_dir):
    out = tmp_path / "out.png"
    code, stdout, err = run(capsys, "render", str(data_dir / "meshes" / "suzanne.obj"),
                            "--mode", "textured", "-o", str(out), "--size", "160x120",
                            "--msaa", "0")
    assert code == 0 and "wrote" in stdout
    assert len(err.strip().splitlines()) == 1 and "no texture" in err and "cel" in err
    image = np.asarray(Image.open(out).convert("RGB")).astype(int)
    lit = image[np.any(np.abs(image - 178) > 2, axis=2)]
    assert len(lit) > 1000  # the mesh is there


def test_help_points_where_it_should(capsys):
    code, stdout, _ = run(capsys, "--help")
    assert code == 0 and "{render,export}" in stdout.splitlines()[0]
    assert "celviewer render --help" in " ".join(stdout.split())
    code, _, err = run(capsys, "render", "--no-such-flag")
    assert code == 2 and "(see celviewer render --help)" in err


def test_render_help_shows_every_default_and_the_presets(capsys):
    code, stdout, _ = run(capsys, "render", "--help")
    assert code == 0
    text = " ".join(stdout.split())
    for flag in ("--size WxH", "--background COLOR", "--base-color COLOR"):
        assert flag in text
    assert "(default: 800x600)" in text and "(default: 0.7,0.7,0.7)" in text
    # one entry per option, as argparse lays them out: a line that starts with "  -"
    options = stdout.split("options:")[1].split("ramp presets")[0]
    entries = [" ".join(entry.split()) for entry in re.split(r"\n(?=  -)", options)[1:]]
    entries = [entry.lstrip("-") for entry in entries
               if not entry.lstrip("-").startswith(("h,", "help", "force", "o ", "output", "no-"))]
    for entry in entries:
        assert "default" in entry, entry
    for name in preset_names():
        assert name in text.split("ramp presets")[1]
    assert "(2.1)" not in text and "(6)" not in text


def test_a_back_view_is_lit_about_as_brightly_as_the_default_view(capsys, tmp_path):
    """--view moves the default key light with the camera: the back of Flight Helmet was lit
    from the front (the key light placed from the default camera), mostly the darkest band."""
    helmet = str(DATA / "gltf" / "flighthelmet" / "FlightHelmet.gltf")
    brightness = {}
    for name, view in (("front", []), ("back", ["--view", "150,10"])):
        out = tmp_path / f"{name}.png"
        assert run(capsys, "render", helmet, "-o", str(out), "--size", "200x150", "--msaa",
                   "0", "--transparent", "--mode", "cel", *view)[0] == 0
        image = np.asarray(Image.open(out)).astype(float)
        brightness[name] = image[..., :3][image[..., 3] > 0].mean()
    assert brightness["back"] > 0.8 * brightness["front"], brightness


def test_view_moves_the_key_light_in_the_settings_too():
    args = build_render_parser().parse_args(["mesh.obj", "-o", "x.png", "--view", "150,10"])
    settings = resolve_settings(args)
    (light,) = settings.lights
    eye = orbit_direction(150.0, 10.0)
    assert np.dot(light.vector, eye) > 0.7  # from the camera's side, as in the default view


def test_the_written_line_counts_one_triangle_in_the_singular(capsys, tmp_path):
    mesh = tmp_path / "one.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    shot = tmp_path / "one.png"
    assert main(["render", str(mesh), "-o", str(shot), "--size", "64x48"]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {shot} (64x48, 1 triangle)"
