"""``celviewer export --to threejs``: the page drawn by Debian's headless Chromium (one process,
two small frames side by side) is compared with celviewer's picture of the same camera: on a
sphere lit by a directional and a positional light with a radius, the same tones (within
3/255) with their band edges at the same angles (within 2 degrees) and the outline where
celviewer draws it; on a textured two-material asset with a shade colour, the same pixels.

three.js is the npm package ``three`` (``.ci/run`` installs it, see ``three_package``);
without it or without ``chromium`` the test fails in CI and skips elsewhere (tests/ci.py).
"""

from __future__ import annotations

import base64
import functools
import http.server
import itertools
import json
import os
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest
from ci import in_ci, require_tool
from materialfixtures import write_sphere_halves
from PIL import Image

from celviewer.cli import main

from paths import REPO

SIZE = (200, 200)
TONE_TOLERANCE = 3  # of 255
EDGE_DEGREES = 2.0
#: The sphere's look: a coloured four-tone ramp, two lights (the point light's radius cuts
#: through the sphere), shade-free; no anti-aliasing, so both pictures have hard edges.
SPHERE_LOOK = ["--ramp-stops", "0:#203040,0.3:#506070,0.6:#90a0b0,0.85:#f0e0d0",
               "--light", "dir:0.5,0.6,0.7", "--light", "point:-2.5,0.3,1.5,2.3",
               "--outline", "3", "--background", "#0000ff", "--msaa", "0"]
HALVES_LOOK = ["--mode", "textured", "--light", "dir:0.4,0.5,0.8",
               "--light", "point:-1.2,0.6,1.0,2.2", "--shade-color", "#304080",
               "--background", "#0000ff", "--msaa", "0"]


def three_package() -> Path:
    """The npm package three: $CELVIEWER_THREE, or where .ci/run installs it."""
    for place in (os.environ.get("CELVIEWER_THREE"), REPO / ".ci" / "npm" / "node_modules" /
                  "three", REPO / "node_modules" / "three"):
        if place and (Path(place) / "build" / "three.module.js").is_file():
            return Path(place)
    message = "the npm package three is not installed (.ci/run: npm install three)"
    if in_ci():
        pytest.fail(message)
    pytest.skip(message)


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:
        pass


def serve(folder: Path):
    """An HTTP server of ``folder`` on 127.0.0.1 (ES modules do not load from file://)."""
    handler = functools.partial(_Quiet, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


def chromium_shot(url: str, size: tuple[int, int], out: Path) -> np.ndarray:
    """One headless Chromium screenshot of ``url`` (NOTES.md's flags)."""
    result = subprocess.run(
        ["chromium", "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--hide-scrollbars", "--virtual-time-budget=20000",
         f"--window-size={size[0]},{size[1]}", f"--screenshot={out}", url],
        capture_output=True, text=True, timeout=240)
    assert out.is_file(), result.stderr[-2000:]
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def export_and_render(mesh: Path, folder: Path, look: list[str], package: Path,
                      monkeypatch) -> tuple[Path, np.ndarray]:
    """The mesh exported into ``folder`` and celviewer's own picture of it."""
    folder.mkdir()
    monkeypatch.setenv("CELVIEWER_THREE", str(package))
    size = ["--size", f"{SIZE[0]}x{SIZE[1]}"]
    page = folder / f"{mesh.stem}.html"
    assert main(["export", "--to", "threejs", str(mesh), "-o", str(page), *size, *look]) == 0
    picture = folder.parent / f"{mesh.stem}-celviewer.png"
    assert main(["render", str(mesh), "-o", str(picture), *size, *look]) == 0
    return page, np.asarray(Image.open(picture).convert("RGB")).astype(int)


def sphere_obj(path: Path) -> Path:
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=4)
    lines = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in sphere.vertices]
    lines += [f"f {a} {b} {c}" for a, b, c in sphere.faces + 1]
    path.write_text("\n".join(lines) + "\n")
    return path


def halves_obj(folder: Path) -> Path:
    tile = np.zeros((64, 64, 3), dtype=np.uint8)
    rows, columns = np.indices((64, 64))
    tile[((rows // 8 + columns // 8) % 2) == 1] = (200, 60, 40)
    tile[((rows // 8 + columns // 8) % 2) == 0] = (240, 220, 120)
    Image.fromarray(tile).save(folder / "checker.png")
    (folder / "halves.mtl").write_text("newmtl left\nKd 1 1 1\nmap_Kd checker.png\n"
                                       "newmtl right\nKd 0.3 0.6 0.9\n")
    return write_sphere_halves(folder / "halves.obj", ("left", "right"), 32, 48, uvs=True)


def _array(entry: dict) -> np.ndarray:
    data = np.frombuffer(base64.b64decode(entry["base64"]), dtype=entry["dtype"])
    return data.reshape(entry["shape"])


def sphere_shade(description: dict, size: tuple[int, int]) -> np.ndarray:
    """The lights' combined N.L (the brightest; 0 beyond a point light's radius) on the unit
    sphere under each pixel centre, through the camera the page was given (NaN off it)."""
    camera = description["camera"]
    view = np.asarray(camera["view"]).reshape(4, 4).T
    projection = np.asarray(camera["projectionMatrix"]).reshape(4, 4).T
    inverse = np.linalg.inv(projection @ view)
    xs = (np.arange(size[0]) + 0.5) / size[0] * 2 - 1
    ys = 1 - (np.arange(size[1]) + 0.5) / size[1] * 2
    x, y = np.meshgrid(xs, ys)

    def unproject(z: float) -> np.ndarray:
        points = np.stack([x, y, np.full_like(x, z), np.ones_like(x)], axis=-1) @ inverse.T
        return points[..., :3] / points[..., 3:]

    start, end = unproject(-1.0), unproject(1.0)
    direction = end - start
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    b = (start * direction).sum(-1)
    c = (start * start).sum(-1) - 1.0
    root = b * b - c
    hit = start + direction * (-b - np.sqrt(np.where(root > 0, root, np.nan)))[..., None]
    shade = np.zeros(x.shape)
    for light in description["lights"]:
        if light["kind"] == "directional":
            value = hit @ np.asarray(light["direction"])
        else:
            offset = np.asarray(light["position"]) - hit
            distance = np.linalg.norm(offset, axis=-1)
            value = np.where(distance <= light["radius"],
                             (hit * offset).sum(-1) / np.maximum(distance, 1e-9), 0.0)
        shade = np.maximum(shade, np.maximum(value, 0.0))
    return np.where(root > 0, shade, np.nan)


def tones(image: np.ndarray, where: np.ndarray, least: int = 40) -> list[tuple[int, ...]]:
    colours, counts = np.unique(image[where], axis=0, return_counts=True)
    return [tuple(int(v) for v in c) for c, n in zip(colours, counts, strict=True)
            if n >= least]


def line_mask(image: np.ndarray) -> np.ndarray:
    return image.max(axis=2) < 24  # the black outline


def near(mask: np.ndarray, other: np.ndarray) -> float:
    """Share of ``mask``'s pixels with an ``other`` pixel within one pixel."""
    grown = other.copy()
    for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)):
        grown |= np.roll(np.roll(other, dy, axis=0), dx, axis=1)
    return float((mask & grown).sum() / max(mask.sum(), 1))


def test_the_threejs_page_draws_celviewer_picture_in_chromium(tmp_path, monkeypatch):
    require_tool("chromium", "chromium")
    package = three_package()
    sphere_page, sphere_cel = export_and_render(sphere_obj(tmp_path / "sphere.obj"),
                                                tmp_path / "sphere", SPHERE_LOOK, package,
                                                monkeypatch)
    halves_folder = tmp_path / "halves-asset"
    halves_folder.mkdir()
    halves_page, halves_cel = export_and_render(halves_obj(halves_folder), tmp_path / "halves",
                                                HALVES_LOOK, package, monkeypatch)
    # one Chromium process draws both exported pages, side by side
    width, height = SIZE
    frames = "".join(f'<iframe src="{page.parent.name}/{page.name}" width="{width}" '
                     f'height="{height}" style="border:0;display:block;float:left"></iframe>'
                     for page in (sphere_page, halves_page))
    (tmp_path / "both.html").write_text(f"<!doctype html><body style='margin:0'>{frames}"
                                        "</body>")
    server = serve(tmp_path)
    try:
        shot = chromium_shot(f"http://127.0.0.1:{server.server_port}/both.html",
                             (2 * width, height), tmp_path / "shot.png")
    finally:
        server.shutdown()
        server.server_close()
    sphere_three, halves_three = shot[:height, :width], shot[:height, width:2 * width]

    # the sphere: the same tones, their band edges at the same angles, the outline in place
    description = json.loads(sphere_page.with_suffix(".json").read_text())
    assert np.abs(np.linalg.norm(_array(description["geometry"]["positions"]), axis=1) - 1
                  ).max() < 1e-4  # the unit sphere the angles are computed on
    shade = sphere_shade(description, SIZE)
    lines = line_mask(sphere_cel) | line_mask(sphere_three)
    surface = ~np.isnan(shade) & ~lines
    ours, theirs = tones(sphere_cel, surface), tones(sphere_three, surface)
    assert len(ours) == len(theirs) == 4, (ours, theirs)
    for tone in ours:
        assert min(np.abs(np.subtract(tone, other)).max() for other in theirs) <= \
            TONE_TOLERANCE, (tone, theirs)
    ours.sort(key=sum)
    for darker, brighter in itertools.pairwise(ours):
        edges = []
        for picture in (sphere_cel, sphere_three):
            def angles(tone, picture=picture):
                match = surface & (np.abs(picture - np.asarray(tone)).max(axis=2)
                                   <= TONE_TOLERANCE)
                return np.degrees(np.arccos(np.clip(shade[match], 0.0, 1.0)))
            # the edge between two bands: where the darker band's angles end
            edges.append((np.percentile(angles(darker), 2), np.percentile(angles(brighter), 98)))
        (dark_a, bright_a), (dark_b, bright_b) = edges
        assert abs(dark_a - dark_b) <= EDGE_DEGREES and abs(bright_a - bright_b) <= EDGE_DEGREES, \
            (darker, brighter, edges)
    ours_lines, theirs_lines = line_mask(sphere_cel), line_mask(sphere_three)
    assert ours_lines.sum() > 500
    assert near(ours_lines, theirs_lines) > 0.99 and near(theirs_lines, ours_lines) > 0.99

    # the textured two-material asset: the same picture, pixel by pixel
    mesh = np.abs(halves_cel - (0, 0, 255)).max(axis=2) > 8
    error = np.abs(halves_cel - halves_three).max(axis=2)
    assert (error[mesh] <= TONE_TOLERANCE).mean() > 0.98, np.percentile(error[mesh], 99)
    assert len(tones(halves_three, mesh & ~line_mask(halves_three), 20)) > 6  # textured
    ours_lines, theirs_lines = line_mask(halves_cel), line_mask(halves_three)
    assert near(ours_lines, theirs_lines) > 0.99 and near(theirs_lines, ours_lines) > 0.99
