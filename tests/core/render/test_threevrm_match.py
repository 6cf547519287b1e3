"""celviewer's MToon against three-vrm's: each shared VRM and MToon file drawn with the camera
and light three-vrm's reference picture was drawn with (``tools/threevrm_reference.py``
remakes them, with headless Chromium; ``tests/data/vrm/reference/cases.json`` says how each
was drawn), compared where MToon draws.

Tolerance, measured: over the pixels of the MToon materials (their fills and outlines, found
by drawing them white over black), each pixel compared with the nearest match among the
reference's pixels within one pixel of it (texture filtering and rasterisation move edges
by a pixel), at most 6 % may differ by more than 24/255 in a channel (the most, 5.0 %, at
the edges of the UV animation test's black shapes on white, which three.js filters
otherwise), and the mean difference is at most 6/255; and the model covers the same
pixels away from the other materials (the pixels one picture covers and the other does
not are at most 3 % of those either covers). The spheres (one untextured material: the
conformance sweep and the outward cases) are held closer: at most 0.1 % of their pixels
more than 6/255 apart (measured: none more than 3/255).
What differs within that: rasterisation and texture filtering at edges, and the outline's
lighting mix, taken from the lit colour alone. The shade and lit colours mix in linear
light, as three-vrm and the specification do (``shading.shade_mix``, which MToon materials
open in); mixed in the picture's values, the outward shading case's gradient is up to
30/255 darker in its middle.
The conformance sweep's sphere is wound inside out (its triangles clockwise seen from
outside, its normals out, single-sided): both renderers draw the inside of its far half,
where every normal faces away from the camera, so its rim is whole whatever its power and
lift, and its lit side is a crescent away from the light. The outward cases
(``tools/mtoon_outward.py``: the same sphere turned to face out) show the front's shading
and the rim's shape.
Materials without MToon (glTF's PBR and unlit ones) keep celviewer's default look and are
not compared. Planted bugs each fail a case: a shading shift of the wrong sign (the sweep's
shift cases), the toony range halved, the shade colour left linear (the conformance cases
and Godette), the outline width off by two (Godette), the UV rotation the other way (the UV
animation at 0.7 s), the 0.x avatar not turned round (Godette); the rim's view vector
reversed (the rim cases), its power ignored or read as the default 5, its lift subtracted or
not read (the outward rim), the colours mixed in the picture's values (the outward shading and
the three.js page's sphere, test_threejs_mtoon.py).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from celviewer.core.io import load_mesh
from celviewer.core.io.opening import opening_look
from celviewer.core.render.offscreen import render_image
from celviewer.options import Light, MaterialLook, Settings

DATA = Path(__file__).resolve().parents[2] / "data" / "vrm"
REFERENCE = DATA / "reference"
CASES = json.loads((REFERENCE / "cases.json").read_text())
#: At most this share of the MToon pixels may differ by more than ``LOUD`` in a channel.
LOUD, LOUD_SHARE, MEAN = 24, 0.06, 6.0
COVERAGE = 0.03
#: The spheres: at most this share of their pixels more than ``SPHERE_LOUD`` apart.
SPHERE_LOUD, SPHERE_SHARE = 6, 0.001
SPHERES = ("conformance-", "outward-")
#: Cases three-vrm draws otherwise, and why.
KNOWN = {
    "emission-migration": "UniVRM's migration reads a VRM 0.x MToon's _EmissionColor as linear "
                          "(so its 0.5 sphere is drawn 188/255), three-vrm's as sRGB (128/255)",
    "cube": "three-vrm draws this glTF's base colour texture lighter than the texture is "
            "(its dark channels lifted by up to 40/255, with no light or term to add it); "
            "celviewer draws the texture as it is",
}


def _settings(spec: dict) -> Settings:
    settings = Settings()
    camera = settings.camera
    camera.azimuth, camera.elevation = 0.0, 0.0
    camera.distance, camera.fov = float(spec["distance"]), float(spec["fov"])
    settings.lights = [Light(vector=tuple(spec["light"]))]
    settings.view.background = (*spec["background"], 1.0)
    settings.view.msaa = 0
    settings.export.time = float(spec["time"])
    return settings


def _masks(mesh, settings: Settings, size) -> tuple[np.ndarray, np.ndarray]:
    """Where MToon draws (its materials flat white, outlines too) and where the other
    materials do, with a margin of six pixels for their outlines (flat black, over blue)."""
    flat = settings.copy()
    flat.view.background = (0.0, 0.0, 1.0, 1.0)
    for material in mesh.source.materials:
        look = flat.materials.get(material.name)
        values = {"shading.mode": "flat", "lines.boundary": False,
                  "shading.emissive_color": (0.0, 0.0, 0.0, 1.0)}
        if material.file_look:
            values.update({"shading.base_color": (1.0, 1.0, 1.0, 1.0),
                           "outline.color": (1.0, 1.0, 1.0, 1.0),
                           "outline.lighting_mix": 0.0})
        else:
            values.update({"shading.base_color": (0.0, 0.0, 0.0, 1.0),
                           "outline.enabled": False})
        merged = MaterialLook(look.values if look is not None else {})
        for name, value in values.items():
            merged.set(name, value)
        flat.materials[material.name] = merged
    image = render_image(flat, mesh, size)[..., :3].astype(int)
    others = image.max(axis=2) < 64
    for _ in range(6):
        others = _spread(others)
    # a blended decal of another material over an MToon one is neither (min above 250)
    return (image.min(axis=2) > 250) & ~others, others


def _spread(mask: np.ndarray) -> np.ndarray:
    grown = mask.copy()
    grown[1:] |= mask[:-1]
    grown[:-1] |= mask[1:]
    grown[:, 1:] |= mask[:, :-1]
    grown[:, :-1] |= mask[:, 1:]
    return grown


def nearest_difference(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """Each pixel's largest channel difference from the closest of the reference's pixels
    within one pixel of it."""
    padded = np.pad(theirs, ((1, 1), (1, 1), (0, 0)), mode="edge")
    height, width = ours.shape[:2]
    best = np.full((height, width), 255, dtype=int)
    for dy in range(3):
        for dx in range(3):
            shifted = padded[dy:dy + height, dx:dx + width]
            best = np.minimum(best, np.abs(ours - shifted).max(axis=2))
    return best


@pytest.mark.parametrize("name", sorted(CASES))
def test_celviewer_draws_the_shared_vrms_as_three_vrm_does(name: str) -> None:
    if name in KNOWN:
        pytest.xfail(KNOWN[name])
    spec = CASES[name]
    mesh = load_mesh(DATA / spec["file"])
    size = tuple(spec["size"])
    settings = opening_look(_settings(spec), mesh.source)
    ours = render_image(settings, mesh, size)[..., :3].astype(int)
    theirs = np.asarray(Image.open(REFERENCE / f"{name}.png").convert("RGB")).astype(int)
    background = np.round(np.array(spec["background"]) * 255).astype(int)
    covered = np.abs(ours - background).max(axis=2) > 2
    reference_covered = np.abs(theirs - background).max(axis=2) > 2
    mtoon, others = _masks(mesh, settings, size)
    either = (covered | reference_covered) & ~others
    mismatch = float(((covered ^ reference_covered) & ~others).sum()) / max(int(either.sum()), 1)
    assert mtoon.sum() > 200, "no MToon pixels to compare"
    difference = nearest_difference(ours, theirs)[mtoon]
    loud = float((difference > LOUD).mean())
    mean = float(difference.mean())
    assert mismatch <= COVERAGE, f"{name}: {mismatch:.1%} of the model's pixels differ in coverage"
    assert loud <= LOUD_SHARE and mean <= MEAN, \
        f"{name}: {loud:.1%} of MToon's pixels differ by more than {LOUD}/255, mean {mean:.1f}"
    if name.startswith(SPHERES):
        off = float((difference > SPHERE_LOUD).mean())
        assert off <= SPHERE_SHARE, \
            f"{name}: {off:.2%} of the sphere's pixels differ by more than {SPHERE_LOUD}/255"
