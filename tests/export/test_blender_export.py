"""``celviewer export --to blender``: the script rendered by Blender itself (the bpy wheel in
its own Python 3.13 venv, tools/bpy_env.sh) against celviewer's picture of the same camera.

One Blender process renders every scene, one sample each (EEVEE's first frame compiles its
shaders for about a minute here). On the sphere: the same tones within 3/255, band edges at
the same angles from the light within 2 degrees, outline pixels where celviewer's are.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from blender_scenes import (
    band_edges,
    label,
    line_agreement,
    match_tones,
    render_in_blender,
    sphere_normals,
    tones,
)
from materialfixtures import checker, png_bytes, write_sphere_halves
from PIL import Image

from celviewer.cli import main
from celviewer.core.render.camera import framing_distance
from celviewer.export.blender import to_blender

SIZE = (160, 160)
FOV = 38.0  # the camera's default
LIGHT = np.array([0.45, 0.55, 0.7])
#: Four tones with edges on texel edges of the 16-texel ramp: N.L = 0.25, 0.5, 0.75.
STOPS = "0:#2a3050,0.25:#5070a0,0.5:#a0c0e0,0.75:#ffffff"
SPHERE_LOOK = ["--view", "0,0", "--light", "dir:{},{},{}".format(*LIGHT),
               "--size", f"{SIZE[0]}x{SIZE[1]}", "--ramp-stops", STOPS,
               "--base-color", "#f0b080", "--shade-color", "#7060a0",
               "--highlight", "0.02", "--highlight-color", "#fff8e0",
               "--rim", "0.2", "--rim-color", "#ffd090",
               "--outline-method", "hull", "--outline", "3"]


#: The textured two-material asset: a UV sphere, its x < 0 half textured with a checker
#: (material "cells"), its x > 0 half a flat colour with a ramp of its own ("paint"), under two
#: lights combined by max, with the silhouette outline (Line Art in Blender). Every tone is
#: lighter than the lines' test (max channel < 100) but the outline's black.
HALVES_LIGHTS = ((-0.8, 0.5, 0.35), (0.7, -0.4, 0.6))
HALVES_LOOK = ["--view", "0,0", *(f"--light=dir:{x},{y},{z}" for x, y, z in HALVES_LIGHTS),
               "--size", f"{SIZE[0]}x{SIZE[1]}", "--mode", "textured", "--outline", "3",
               "--ramp-stops", "0:#8c8c8c,0.5:#ffffff",
               "--material", "paint", "--material-set", "ramp-stops=0:#b0b0b0,0.6:#ffffff"]


#: Lines in a style per material: the halves with the paint's outline red and 5 pixels wide,
#: the cells' black and 3 (Line Art's face marks tell them apart).
LINES_LOOK = [*HALVES_LOOK, "--material", "paint", "--material-set", "outline=5",
              "--material-set", "outline-color=#e02020"]

#: Lines in three styles (more than face marks tell apart): the sphere in thirds by x, the
#: left third's outline black and 3 pixels, the middle's red and 5, the right's green and 2.
THIRDS_LOOK = [*SPHERE_LOOK[:2], "--size", f"{SIZE[0]}x{SIZE[1]}", "--mode", "flat",
               "--outline", "3",
               "--material", "middle", "--material-set", "outline=5",
               "--material-set", "outline-color=#e02020", "--material", "right",
               "--material-set", "outline=2", "--material-set", "outline-color=#20b020"]

#: Boundary lines in a style per material: a sphere cut open above y = 0.55 (its rim the
#: open edges), seen from above, the left half's boundary red and 4 pixels wide, the right
#: half's green and 2 (Freestyle's border edges in Blender, its Material modifiers).
CUP_LOOK = ["--view", "0,35", "--size", f"{SIZE[0]}x{SIZE[1]}", "--outline", "2",
            "--boundary-line-color", "#ff0000", "--boundary-line-width", "4",
            "--material", "right", "--material-set", "boundary-line-color=#00c000",
            "--material-set", "boundary-line-width=2"]

#: The live lights' scene: the sphere under a sun and a point light whose radius cuts
#: through it, drawn after Blender has turned the sun, moved the point light and shrunk its
#: radius (``LIVE_MOVED``), against celviewer's picture of the moved lights.
LIVE_LIGHTS = (("dir", (0.45, 0.55, 0.7), None), ("point", (-2.0, 0.4, 1.2), 2.4))
LIVE_MOVED = (("dir", (-0.5, 0.3, 0.8), None), ("point", (1.9, -0.6, 1.1), 2.2))


def _live_look(lights: tuple) -> list[str]:
    flags = [f"--light={kind}:" + ",".join(str(v) for v in (*xyz, *(() if radius is None
                                                                    else (radius,))))
             for kind, xyz, radius in lights]
    return ["--view", "0,0", *flags, "--size", f"{SIZE[0]}x{SIZE[1]}", "--ramp-stops", STOPS,
            "--base-color", "#f0b080", "--outline", "0"]


def _blender_moves(lights: tuple, picture: Path) -> dict:
    """The DRIVER's move to ``lights`` (celviewer's Y up turned to Blender's Z up)."""
    changes = {}
    for number, (kind, xyz, radius) in enumerate(lights):
        vector = [float(v) for v in to_blender(np.asarray(xyz, dtype=float))]
        changes[f"celviewer light {number + 1}"] = (
            {"toward": vector} if kind == "dir" else {"location": vector, "radius": radius})
    return {"lights": changes, "picture": str(picture)}


def _halves(folder: Path) -> Path:
    (folder / "cells.png").write_bytes(png_bytes(checker(
        64, 4, on=(240, 200, 80, 255), off=(120, 200, 170, 255))))
    (folder / "halves.mtl").write_text("newmtl cells\nKd 1 1 1\nmap_Kd cells.png\n"
                                       "newmtl paint\nKd 0.3 0.6 0.9\n")
    return write_sphere_halves(folder / "halves.obj", ("cells", "paint"), 48, 96, uvs=True)


def _thirds(folder: Path) -> Path:
    """The sphere in three materials by x: "left" below -1/3, "middle", "right" above 1/3."""
    sphere = trimesh.creation.icosphere(subdivisions=5)
    x = sphere.triangles_center[:, 0]
    lines = ["mtllib thirds.mtl", *(f"v {a:.6f} {b:.6f} {c:.6f}" for a, b, c in sphere.vertices)]
    for name, side in (("left", x < -1 / 3), ("middle", abs(x) <= 1 / 3), ("right", x > 1 / 3)):
        lines += [f"usemtl {name}",
                  *(f"f {a + 1} {b + 1} {c + 1}" for a, b, c in sphere.faces[side])]
    (folder / "thirds.mtl").write_text("".join(f"newmtl {name}\nKd 0.9 0.9 0.9\n"
                                               for name in ("left", "middle", "right")))
    (folder / "thirds.obj").write_text("\n".join(lines) + "\n")
    return folder / "thirds.obj"


def _cup(folder: Path) -> Path:
    """The sphere cut open above y = 0.55, its faces at x < 0 "left", the others "right"."""
    sphere = trimesh.creation.icosphere(subdivisions=4)
    faces = sphere.faces[sphere.triangles_center[:, 1] < 0.55]
    used, faces = np.unique(faces, return_inverse=True)
    faces = faces.reshape(-1, 3)
    vertices = sphere.vertices[used]
    left = vertices[faces].mean(axis=1)[:, 0] < 0
    lines = ["mtllib cup.mtl", *(f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices)]
    for name, side in (("left", left), ("right", ~left)):
        lines += [f"usemtl {name}", *(f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces[side])]
    (folder / "cup.mtl").write_text("newmtl left\nKd 0.9 0.8 0.6\nnewmtl right\nKd 0.6 0.8 0.9\n")
    (folder / "cup.obj").write_text("\n".join(lines) + "\n")
    return folder / "cup.obj"


def _export(mesh: Path, out: Path, look: list[str]) -> None:
    assert main(["export", "--to", "blender", str(mesh), "-o", str(out), *look]) == 0


def _celviewer(mesh: Path, out: Path, look: list[str]) -> np.ndarray:
    assert main(["render", str(mesh), "-o", str(out), "--msaa", "0", *look]) == 0
    return np.asarray(Image.open(out).convert("RGB"))


@pytest.fixture(scope="module")
def pictures(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[np.ndarray,
                                                                          np.ndarray]]:
    """Each scene's (celviewer, Blender) pictures, Blender's all from one process; "live"
    is the live lights' scene after the move, "live-before" celviewer's picture before it
    (Blender's there is the drivers' report: (path, simple expression, valid) each)."""
    folder = tmp_path_factory.mktemp("blender")
    sphere = folder / "sphere.obj"
    trimesh.creation.icosphere(subdivisions=5).export(sphere)
    scenes = {"sphere": (sphere, SPHERE_LOOK), "halves": (_halves(folder), HALVES_LOOK),
              "live": (sphere, _live_look(LIVE_LIGHTS)), "lines": (folder / "halves.obj",
                                                                 LINES_LOOK),
              "cup": (_cup(folder), CUP_LOOK), "thirds": (_thirds(folder), THIRDS_LOOK)}
    jobs, ours = [], {}
    for name, (mesh, look) in scenes.items():
        _export(mesh, folder / f"{name}.py", look)
        job = {"script": str(folder / f"{name}.py"),
               "picture": str(folder / f"{name}-blender.png")}
        if name == "live":  # only the picture after the move
            job = {"script": job["script"], "picture": None,
                   "moves": [_blender_moves(LIVE_MOVED, folder / "live-blender.png")]}
            ours["live-before"] = _celviewer(mesh, folder / "live-before.png", look)
            look = _live_look(LIVE_MOVED)
        ours[name] = _celviewer(mesh, folder / f"{name}-celviewer.png", look)
        jobs.append(job)
    render_in_blender(jobs)
    found = {name: (ours[name], np.asarray(Image.open(folder / f"{name}-blender.png")
                                           .convert("RGB"))) for name in scenes}
    found["live-before"] = (ours["live-before"],
                            json.loads((folder / "live.py.drivers.json").read_text()))
    return found


def _facing() -> np.ndarray:
    """Per pixel the sphere's N.V (toward the eye; 0 off the sphere)."""
    normals = np.nan_to_num(sphere_normals(SIZE, FOV))
    eye = np.array([0.0, 0.0, framing_distance(FOV, SIZE[0] / SIZE[1])])
    view = eye - normals
    view /= np.linalg.norm(view, axis=-1, keepdims=True)
    return np.sum(normals * view, axis=-1) * np.isfinite(sphere_normals(SIZE, FOV)[..., 0])


def _sphere_geometry() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per pixel: on the sphere, the angle from the light (degrees), and whether the pixel
    is clear of the rim, the highlight and the silhouette (where only the ramp decides)."""
    normals = sphere_normals(SIZE, FOV)
    hit = np.isfinite(normals[..., 0])
    light = LIGHT / np.linalg.norm(LIGHT)
    angle = np.degrees(np.arccos(np.clip(np.nan_to_num(normals @ light), -1.0, 1.0)))
    eye = np.array([0.0, 0.0, framing_distance(FOV, SIZE[0] / SIZE[1])])
    view = eye - np.nan_to_num(normals)
    view /= np.linalg.norm(view, axis=-1, keepdims=True)
    half = light + view
    half /= np.linalg.norm(half, axis=-1, keepdims=True)
    n_dot_v = np.sum(np.nan_to_num(normals) * view, axis=-1)
    n_dot_h = np.sum(np.nan_to_num(normals) * half, axis=-1)
    clear = hit & (n_dot_v > 0.3) & (n_dot_h < 0.97)
    return hit, angle, clear


def _same_tones(ours: np.ndarray, theirs: np.ndarray, where: np.ndarray, at_least: int) -> None:
    """As many tones in both pictures (at least ``at_least``), each within 3/255 of one of
    the other's."""
    our_tones, their_tones = tones(ours, where), tones(theirs, where)
    assert len(our_tones) >= at_least, our_tones
    assert len(their_tones) == len(our_tones), (our_tones, their_tones)
    assert match_tones(our_tones, their_tones) <= 3, (our_tones, their_tones)
    assert match_tones(their_tones, our_tones) <= 3, (our_tones, their_tones)


def test_the_sphere_has_celviewers_tones(pictures: dict) -> None:
    hit, _, _ = _sphere_geometry()
    # four ramp tones, the highlight, the rim (the outline's are off the 0.4 % share)
    _same_tones(*pictures["sphere"], hit, at_least=6)


def test_the_sphere_has_celviewers_band_edges(pictures: dict) -> None:
    ours, theirs = pictures["sphere"]
    hit, angle, clear = _sphere_geometry()
    palette = tones(ours, hit)
    our_edges = band_edges(label(ours, palette), angle, clear)
    their_edges = band_edges(label(theirs, palette), angle, clear)
    expected = sorted(np.degrees(np.arccos([0.25, 0.5, 0.75])))
    assert sorted(our_edges.values()) == pytest.approx(expected, abs=1.5), our_edges
    assert set(their_edges) == set(our_edges), (our_edges, their_edges)
    for key, value in our_edges.items():
        assert abs(their_edges[key] - value) <= 2.0, (key, our_edges, their_edges)


def _same_lines(ours: np.ndarray, theirs: np.ndarray, darker: int, within: float,
                ratio: float) -> None:
    """The pixels darker than ``darker`` (the lines) of each picture within ``within`` pixels
    of the other's, their counts within ``ratio`` of each other."""
    our_lines = ours.max(axis=-1) < darker
    their_lines = theirs.max(axis=-1) < darker
    assert our_lines.sum() > 300
    assert 1 / ratio < their_lines.sum() / our_lines.sum() < ratio, (our_lines.sum(),
                                                                    their_lines.sum())
    assert line_agreement(our_lines, their_lines, within) >= 0.95
    assert line_agreement(their_lines, our_lines, within) >= 0.95


def test_the_outline_is_where_celviewer_draws_it(pictures: dict) -> None:
    _same_lines(*pictures["sphere"], darker=40, within=1.5, ratio=1.4)


def test_the_header_lists_what_is_not_carried_over(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    sphere = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=2).export(sphere)
    out = tmp_path / "ball.py"
    _export(sphere, out, ["--band-softness", "2", "--shadows", "--normal-smoothing", "2"])
    header = out.read_text().split('"""')[1]
    for what in ("band softness", "cast shadows", "normal smoothing"):
        assert what in header
    err = capsys.readouterr().err
    assert "not carried over to Blender: cast shadows" in err
    compile(out.read_text(), str(out), "exec")  # a script Python reads


def test_an_existing_script_is_not_overwritten(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    sphere = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=1).export(sphere)
    out = tmp_path / "ball.py"
    out.write_text("mine")
    assert main(["export", "--to", "blender", str(sphere), "-o", str(out)]) != 0
    assert out.read_text() == "mine"
    assert "already exists" in capsys.readouterr().err
    assert main(["export", "--to", "blender", str(sphere), "-o", str(out), "--force"]) == 0
    assert out.read_text().startswith('"""celviewer look for Blender')


def test_the_textured_two_material_asset_has_celviewers_tones(pictures: dict) -> None:
    # off the lines: the checker's two colours in two bands, the paint's two tones
    _same_tones(*pictures["halves"], _facing() > 0.3, at_least=6)


def test_the_textured_two_material_asset_has_celviewers_band_edges(pictures: dict) -> None:
    ours, theirs = pictures["halves"]
    normals = np.nan_to_num(sphere_normals(SIZE, FOV))
    inside = _facing() > 0.3
    # the lights combine by max: a band edge is where the largest N.L crosses a stop, at
    # one angle from the light that reaches the point most squarely
    lights = [np.array(v) / np.linalg.norm(v) for v in HALVES_LIGHTS]
    brightest = np.max([normals @ light for light in lights], axis=0)
    angle = np.degrees(np.arccos(np.clip(brightest, -1.0, 1.0)))
    palette = tones(ours, inside)
    our_edges = band_edges(label(ours, palette), angle, inside)
    their_edges = band_edges(label(theirs, palette), angle, inside)
    shared = set(our_edges) & set(their_edges)
    assert len(our_edges) >= 3, our_edges
    assert len(shared) >= 0.8 * len(our_edges), (our_edges, their_edges)
    for key in shared:
        assert abs(their_edges[key] - our_edges[key]) <= 2.0, (key, our_edges, their_edges)


def test_the_silhouette_is_where_celviewer_draws_it(pictures: dict) -> None:
    # Line Art's strokes have soft edges: darker than any tone is a line; celviewer draws the
    # silhouette's strokes just outside it, Line Art centres them on it, half the 3-pixel
    # width apart
    _same_lines(*pictures["halves"], darker=100, within=2.0, ratio=1.6)


def _live_angle(lights: tuple) -> np.ndarray:
    """Per pixel the angle whose cosine is the lights' combined N.L on the sphere (the
    brightest; nothing beyond a point light's radius)."""
    normals = np.nan_to_num(sphere_normals(SIZE, FOV))
    shade = np.zeros(normals.shape[:2])
    for kind, xyz, radius in lights:
        vector = np.asarray(xyz, dtype=float)
        if kind == "dir":
            value = normals @ (vector / np.linalg.norm(vector))
        else:
            offset = vector - normals
            distance = np.linalg.norm(offset, axis=-1)
            value = np.where(distance <= radius, np.sum(normals * offset, axis=-1)
                             / np.maximum(distance, 1e-9), 0.0)
        shade = np.maximum(shade, value)
    return np.degrees(np.arccos(np.clip(shade, 0.0, 1.0)))


def test_lights_moved_in_blender_move_the_bands_as_in_celviewer(pictures: dict) -> None:
    ours, theirs = pictures["live"]
    before, drivers = pictures["live-before"]
    # the materials read the lights through drivers Blender runs without Python
    assert len(drivers) >= 4 and all(simple and valid for _, simple, valid in drivers), drivers
    inside = _facing() > 0.3
    palette = tones(ours, inside)
    # the move changes celviewer's picture: the bands moved
    assert np.mean(label(before, palette)[inside] != label(ours, palette)[inside]) > 0.2
    _same_tones(ours, theirs, inside, at_least=4)
    angle = _live_angle(LIVE_MOVED)
    our_edges = band_edges(label(ours, palette), angle, inside)
    their_edges = band_edges(label(theirs, palette), angle, inside)
    assert len(our_edges) >= 3, our_edges
    assert set(their_edges) == set(our_edges), (our_edges, their_edges)
    for key, value in our_edges.items():
        assert abs(their_edges[key] - value) <= 2.0, (key, our_edges, their_edges)


def _line_colours(picture: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pixels of the black, red and green lines the line tests draw."""
    rgb = picture.astype(int)
    black = rgb.max(axis=-1) < 60
    red = (rgb[..., 0] > 150) & (rgb[..., 1] < 90) & (rgb[..., 2] < 90)
    green = (rgb[..., 1] > 110) & (rgb[..., 0] < 90) & (rgb[..., 2] < 90)
    return black, red, green


def test_each_material_keeps_its_line_colour_and_width(pictures: dict) -> None:
    ours, theirs = pictures["lines"]
    left = np.arange(SIZE[0])[None, :] < SIZE[0] / 2
    masks = []
    for picture in (ours, theirs):
        black, red, _ = _line_colours(picture)
        left_all = np.broadcast_to(left, red.shape)
        # the paint's (x > 0) silhouette red, the cells' black
        assert red.sum() > 150 and black.sum() > 150, (red.sum(), black.sum())
        assert np.mean(left_all[red]) < 0.1 and np.mean(left_all[black]) > 0.9
        masks.append((red, black))
    # Line Art centres its strokes on the silhouette, celviewer draws them outside it: half
    # the 5-pixel width apart. 5 pixels against 3: the red line is the wider in both (Line
    # Art's soft-edged strokes lose more of the thinner line to the masks: 1.7 and 2.3 times
    # the black's pixels here)
    _agree_and_wider(masks, 3.0, (0.9, 0.9))


def _agree_and_wider(masks: list[tuple[np.ndarray, np.ndarray]], within: float,
                     shares: tuple[float, float]) -> None:
    """Ours and Blender's (wide, thin) line pixels: each of Blender's within ``within``
    pixels of ours and back (at least ``shares``), the wide one more than 1.3 times the thin
    one's pixels in both pictures."""
    (our_wide, our_thin), (their_wide, their_thin) = masks
    for a, b in ((our_wide, their_wide), (our_thin, their_thin)):
        assert line_agreement(a, b, within) >= shares[0]
        assert line_agreement(b, a, within) >= shares[1]
    ratios = (our_wide.sum() / our_thin.sum(), their_wide.sum() / their_thin.sum())
    assert min(ratios) > 1.3, ratios


def test_three_line_styles_each_keep_their_colour_and_width(pictures: dict) -> None:
    """More styles than Line Art's face marks tell apart: each third's silhouette in its own
    colour, in both pictures, where the other picture has it, the red the widest."""
    ours, theirs = pictures["thirds"]
    column = np.broadcast_to(np.arange(SIZE[0])[None, :], ours.shape[:2])
    # where each third's silhouette is: the left arc, the top and bottom, the right arc
    thirds = (column < SIZE[0] * 0.4, abs(column - SIZE[0] / 2) < SIZE[0] * 0.25,
              column > SIZE[0] * 0.6)
    masks = []
    for picture in (ours, theirs):
        black, red, green = _line_colours(picture)
        for mask, third in zip((black, red, green), thirds, strict=True):
            assert mask.sum() > 60, [m.sum() for m in (black, red, green)]
            assert np.mean(third[mask]) > 0.9, [np.mean(t[m]) for t, m in
                                                zip(thirds, (black, red, green), strict=True)]
        masks.append((black, red, green))
    for a, b in zip(*masks, strict=True):
        assert line_agreement(a, b, 3.0) >= 0.8 and line_agreement(b, a, 3.0) >= 0.8
    middle = SIZE[0] // 2
    for black, red, green in masks:  # across each line where it is straight: 5 > 3 > 2 wide
        widths = (black[middle - 3:middle + 4, :middle].sum(axis=1).mean(),
                  red[:middle, middle - 3:middle + 4].sum(axis=0).mean(),
                  green[middle - 3:middle + 4, middle:].sum(axis=1).mean())
        assert widths[1] > widths[0] > widths[2], widths


def test_each_material_keeps_its_boundary_line_colour_and_width(pictures: dict) -> None:
    """Blender draws the open edges' boundary lines as celviewer does: each half's rim in
    its material's colour, the red (4 pixels) wider than the green (2)."""
    ours, theirs = pictures["cup"]
    left = np.broadcast_to(np.arange(SIZE[0])[None, :] < SIZE[0] / 2, ours.shape[:2])
    masks = []
    for picture in (ours, theirs):
        _, red, green = _line_colours(picture)
        assert red.sum() > 150 and green.sum() > 80, (red.sum(), green.sum())
        assert np.mean(left[red]) > 0.9 and np.mean(left[green]) < 0.1
        masks.append((red, green))
    _agree_and_wider(masks, 2.0, (0.9, 0.8))


def _scene_of(script: Path) -> dict:
    """The SCENE an exported script holds."""
    line = next(line for line in script.read_text().splitlines() if line.startswith("SCENE"))
    return json.loads(json.loads(line.split("json.loads(", 1)[1][:-1]))


def test_the_colorramp_has_the_stops_the_renderer_draws(tmp_path: Path) -> None:
    # a stop off the 16 texels' grid is drawn at full precision (drawn_ramp): the ColorRamp's
    # band edge is at 0.3, not at the texel edge 0.3125
    sphere = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=1).export(sphere)
    out = tmp_path / "ball.py"
    _export(sphere, out, ["--ramp-stops", "0:#303030,0.3:#ffffff"])
    (look,) = _scene_of(out)["materials"]
    positions = [position for position, _ in look["ramp"]["stops"]]
    assert len(positions) == 2 and positions[1] == pytest.approx(0.3, abs=1e-3), positions


def test_the_texture_flag_reaches_the_script(tmp_path: Path) -> None:
    from paths import REPO

    out = tmp_path / "spot.py"
    _export(REPO / "assets" / "spot.obj", out,
            ["--texture", str(REPO / "assets" / "spot_texture.png"), "--mode", "textured"])
    scene = _scene_of(out)
    assert len(scene["images"]) == 1 and scene["materials"][0]["mode"] == "textured"
