"""Remakes the legacy fixtures of tests/test_legacy_files.py: session and look files written by
the releases that wrote those versions, with the settings those releases loaded them to and
the pictures they rendered.

The files must come from the releases themselves, not from today's code, so this script runs
its steps in child processes on checkouts of those releases:

- ``session-v1.json``: written by the last release that wrote session version 1
  (commit 1ed1b32, the parent of f5739b8 "Look terms ... sessions version 2");
- ``session-v2-*.json``, ``look-v1.json``, ``look-base.json`` and everything in ``expected/``:
  written, loaded and rendered by the release before the one look model (commit c42d8ad,
  sessions version 2, looks version 1, per-material ``MaterialOverride`` lists).

Run from the repository root, with the two releases' trees extracted anywhere::

    git archive 1ed1b32 celviewer | tar -x -C /tmp/v1
    git archive c42d8ad celviewer | tar -x -C /tmp/release
    .venv/bin/python tests/data/legacy/make_fixtures.py /tmp/v1 /tmp/release

The steps only use those releases' public API (``Settings``, ``save_session``,
``load_session``, ``save_look``, ``apply_look``, ``render_image``), as a user's script would.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))  # tests/, for materialfixtures
EXPECTED = HERE / "expected"
#: The pictures' size: small, so the test renders them quickly.
SIZE = (120, 90)
#: Fixture name -> how it is loaded: ("session", file) or ("look", look file, base session).
CASES: dict[str, tuple[str, ...]] = {
    "session-v1": ("session", "session-v1.json"),
    "session-v2-materials": ("session", "session-v2-materials.json"),
    "session-v2-outline-off": ("session", "session-v2-outline-off.json"),
    "look-v1": ("look", "look-v1.json", "look-base.json"),
}


def write_mesh() -> None:
    """A UV sphere split into two materials at x = 0: "left" coloured by its Kd, "right"
    textured with stripes, so cel bands, rims, highlights and outlines show on both."""
    import io

    import numpy as np
    from materialfixtures import write_sphere_halves
    from PIL import Image

    write_sphere_halves(HERE / "sphere.obj", ("left", "right"), 16, 24, uvs=True)
    (HERE / "sphere.mtl").write_text("newmtl left\nKd 0.9 0.55 0.3\n"
                                     "newmtl right\nKd 1 1 1\nmap_Kd stripes.png\n")
    stripes = np.zeros((8, 8, 4), np.uint8)
    stripes[:] = (240, 220, 120, 255)
    stripes[:, ::2] = (60, 130, 220, 255)
    out = io.BytesIO()
    Image.fromarray(stripes).save(out, "PNG")
    (HERE / "stripes.png").write_bytes(out.getvalue())


def step_v1() -> None:
    """On the version-1 release: a session with what version 1 had."""
    from celviewer.options import Light, Settings
    from celviewer.session import save_session

    settings = Settings()
    settings.mesh.path = str(HERE / "sphere.obj")
    settings.shading.mode = "textured"
    settings.shading.base_color = (0.8, 0.7, 0.6, 1.0)
    settings.ramp.texels = [(0.15, 0.15, 0.2)] * 5 + [(0.6, 0.55, 0.5)] * 6 + \
        [(1.0, 1.0, 1.0)] * 5
    settings.ramp.source = "custom"
    settings.lights = [Light(vector=(0.5, 0.6, 0.7)),
                       Light(kind="point", vector=(-1.5, 0.5, 1.5), radius=4.0)]
    settings.outline.width = 4.0
    settings.outline.color = (0.2, 0.05, 0.1, 1.0)
    settings.view.background = (0.85, 0.9, 0.95, 1.0)
    settings.view.msaa = 0
    settings.camera.azimuth, settings.camera.elevation = 30.0, 15.0
    save_session(settings, HERE / "session-v1.json")


def step_release() -> None:
    """On the release before the one look model: version-2 sessions with per-material
    overrides, a version-1 look; then every fixture loaded and rendered."""
    from celviewer.core.shading.ramp import PRESETS
    from celviewer.core.shading.stops import set_stops
    from celviewer.options import Light, MaterialOverride, Settings
    from celviewer.session import save_session

    settings = Settings()
    settings.mesh.path = str(HERE / "sphere.obj")
    settings.shading.mode = "textured"
    settings.shading.shade_color = (0.45, 0.4, 0.7, 1.0)
    set_stops(settings.ramp, [(0.0, (0.2, 0.2, 0.25)), (0.4, (0.6, 0.6, 0.6)),
                              (0.8, (1.0, 1.0, 1.0))], "linear")
    settings.ramp.source = "stops"
    settings.lights = [Light(vector=(0.4, 0.7, 0.8), color=(1.0, 0.9, 0.8)),
                       Light(kind="point", vector=(-1.5, 0.2, 1.2), radius=3.5,
                             color=(0.6, 0.7, 1.0), intensity=0.8)]
    settings.highlight.size = 0.04
    settings.highlight.softness = 1.5
    settings.rim.width = 0.25
    settings.rim.color = (1.0, 0.95, 0.85, 1.0)
    settings.rim.light_mix = 0.5
    settings.lines.crease = True
    settings.lines.crease_angle = 40.0
    settings.lines.crease_color = (0.1, 0.2, 0.6, 1.0)
    settings.lines.material = True  # the border between the two: "right" casts no lines
    settings.lines.material_width = 2.0
    settings.view.msaa = 4
    settings.camera.azimuth, settings.camera.elevation = -25.0, 20.0
    settings.materials = [
        MaterialOverride("left", ramp="warm-cool",
                         ramp_texels=PRESETS["warm-cool"].to_settings(),
                         shade_color=(0.5, 0.15, 0.2, 1.0), outline_color=(0.9, 0.1, 0.6, 1.0),
                         outline_width=5.0),
        MaterialOverride("right", casts_lines=False)]
    save_session(settings, HERE / "session-v2-materials.json")

    plain = Settings()
    plain.mesh.path = str(HERE / "sphere.obj")
    plain.outline.method = "hull"
    plain.view.msaa = 0
    plain.camera.azimuth, plain.camera.elevation = 60.0, -10.0
    plain.materials = [MaterialOverride("right", outline_width=0.0),
                       MaterialOverride("left", outline_color=(0.0, 0.6, 0.2, 1.0),
                                        ramp_texels=[(0.0, 0.0, 0.0), (0.5, 0.5, 0.5),
                                                     (1.0, 1.0, 1.0)])]
    save_session(plain, HERE / "session-v2-outline-off.json")

    from celviewer.look import save_look

    looked = Settings()
    looked.shading.base_color = (0.7, 0.8, 0.95, 1.0)
    looked.shading.band_softness = 1.0
    looked.shading.shade_color = (0.3, 0.35, 0.55, 1.0)
    set_stops(looked.ramp, [(0.0, (0.1, 0.1, 0.1)), (0.5, (1.0, 1.0, 1.0))], "constant")
    looked.ramp.source = "stops"
    looked.lights = [Light(color=(1.0, 0.8, 0.6), intensity=1.2)]
    looked.outline.width = 2.0
    looked.outline.color = (0.3, 0.1, 0.1, 1.0)
    looked.highlight.size = 0.02
    looked.rim.width = 0.3
    looked.rim.light_mix = 1.0
    save_look(looked, HERE / "look-v1.json")
    base = Settings()
    base.mesh.path = str(HERE / "sphere.obj")
    base.view.msaa = 0
    base.lines.boundary = False
    base.camera.azimuth, base.camera.elevation = 10.0, 25.0
    base.lights = [Light(vector=(0.6, 0.5, 0.6)), Light(kind="point", vector=(1, 1, 1))]
    save_session(base, HERE / "look-base.json")
    write_expected()


def load_case(name: str):
    """A fixture as the release loads it (the same code runs in the tests on today's)."""
    from celviewer.look import apply_look, load_look
    from celviewer.session import load_session

    kind, *files = CASES[name]
    if kind == "session":
        return load_session(HERE / files[0])
    return apply_look(load_session(HERE / files[1]), load_look(HERE / files[0]), files[0])


def relative_paths(data: dict) -> dict:
    """``to_dict`` of loaded settings with the mesh's paths relative to this folder."""
    mesh = data["mesh"]
    for key in ("path", "texture"):
        if mesh[key]:
            mesh[key] = os.path.relpath(mesh[key], HERE)
    return data


def write_expected() -> None:
    from PIL import Image

    from celviewer.core.io import load_mesh
    from celviewer.core.render.offscreen import render_image
    from celviewer.options import to_dict

    EXPECTED.mkdir(exist_ok=True)
    mesh = load_mesh(HERE / "sphere.obj")
    for name in CASES:
        settings = load_case(name)
        (EXPECTED / f"{name}.settings.json").write_text(
            json.dumps(relative_paths(to_dict(settings)), indent=1) + "\n")
        Image.fromarray(render_image(settings, mesh, SIZE)).save(EXPECTED / f"{name}.png")


def _run(step: str, tree: str) -> None:
    env = {**os.environ, "PYTHONPATH": tree}
    subprocess.run([sys.executable, __file__, "--step", step], env=env, check=True,
                   cwd=tree)


def main(argv: list[str]) -> None:
    if argv[:1] == ["--step"]:
        {"v1": step_v1, "release": step_release}[argv[1]]()
        return
    v1_tree, release_tree = argv
    write_mesh()
    _run("v1", v1_tree)
    _run("release", release_tree)


if __name__ == "__main__":
    main(sys.argv[1:])
