"""What the Blender export tests compare: pictures of a sphere, read as tones and band edges.

The camera looks at the unit sphere from +Z (``--view 0,0``), so each pixel's ray and the
sphere's normal under it follow from the field of view alone; a band edge is measured as the
angle between that normal and the light.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from ci import in_ci

from celviewer.core.render.camera import framing_distance

from paths import REPO

#: Where .ci/run's tools/bpy_env.sh puts the venv with Blender's bpy module (Python 3.13).
BPY_VENV_PYTHON = REPO / ".bpy-venv" / "bin" / "python"

#: Runs in the bpy venv: each exported script as Blender would run it (its still, if it has a
#: picture), then its moves: a light turned (``toward``: the new vector toward a sun), moved
#: (``location``) or given a new radius (a point light's Custom Distance), and a still again;
#: and, per script, whether each driver is a simple expression Blender runs without Python.
DRIVER = """
import json, runpy, sys
import bpy
from mathutils import Vector
bpy.context.preferences.filepaths.use_scripts_auto_execute = False
for job in json.loads(sys.argv[1]):
    bpy.ops.wm.read_factory_settings(use_empty=True)  # each script in a file of its own
    render = ["--render", job["picture"]] if job.get("picture") else []
    sys.argv = [job["script"], "--", "--samples", "1", *render]
    runpy.run_path(job["script"], run_name="__main__")
    scene = next(s for s in bpy.data.scenes if s.name.startswith("celviewer"))
    drivers = [[fcurve.data_path, fcurve.driver.is_simple_expression, fcurve.driver.is_valid]
               for material in bpy.data.materials
               if material.node_tree is not None and material.node_tree.animation_data
               for fcurve in material.node_tree.animation_data.drivers]
    for move in job.get("moves", []):
        for name, change in move["lights"].items():
            light = bpy.data.objects[name]
            if "toward" in change:
                light.rotation_quaternion = Vector(change["toward"]).to_track_quat("Z", "Y")
            if "location" in change:
                light.location = change["location"]
            if "radius" in change:
                light.data.cutoff_distance = change["radius"]
        scene.render.filepath = move["picture"]
        bpy.ops.render.render(write_still=True, scene=scene.name)
    with open(job["script"] + ".drivers.json", "w") as report:
        json.dump(drivers, report)
"""


def bpy_python() -> Path:
    """The Python that has ``bpy``: fails in CI, skips elsewhere, when there is none."""
    given = os.environ.get("CELVIEWER_BPY_PYTHON")
    python = Path(given) if given else BPY_VENV_PYTHON
    if not python.is_file():
        message = (f"no Python with Blender's bpy module at {python}; run tools/bpy_env.sh "
                   "(.ci/run does)")
        if in_ci():
            pytest.fail(message)
        pytest.skip(message)
    return python


def render_in_blender(jobs: list[dict], timeout: float = 900.0) -> str:
    """Run each job (``script``, its ``picture`` or None, its ``moves``) in one bpy process
    (``DRIVER``); its output."""
    argv = [str(bpy_python()), "-c", DRIVER, json.dumps(jobs)]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "PYTHONUNBUFFERED": "1"}, stdin=subprocess.DEVNULL)
    output = done.stdout + done.stderr
    pictures = [job["picture"] for job in jobs if job.get("picture")]
    pictures += [move["picture"] for job in jobs for move in job.get("moves", [])]
    missing = [p for p in pictures if not Path(p).is_file()]
    if done.returncode != 0 or missing:
        print(output, file=sys.stderr)
        pytest.fail(f"Blender failed (exit {done.returncode}; missing {missing}): "
                    f"{output[-2000:]}")
    return output


def sphere_normals(size: tuple[int, int], fov: float) -> np.ndarray:
    """(H, W, 3) the unit sphere's normal under each pixel centre (NaN off the sphere), for a
    perspective camera framing it from +Z."""
    width, height = size
    distance = framing_distance(fov, width / height)
    half = np.tan(np.radians(fov) / 2.0)
    x = ((np.arange(width) + 0.5) / width * 2.0 - 1.0) * half * width / height
    y = (1.0 - (np.arange(height) + 0.5) / height * 2.0) * half
    rays = np.stack(np.broadcast_arrays(x[None, :], y[:, None], -np.ones((height, width))), -1)
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    eye = np.array([0.0, 0.0, distance])
    b = rays @ eye
    disc = b * b - (eye @ eye - 1.0)
    t = -b - np.sqrt(np.where(disc >= 0, disc, np.nan))
    return eye + t[..., None] * rays


def tones(image: np.ndarray, mask: np.ndarray, share: float = 0.004) -> list[tuple[int, ...]]:
    """The colours that cover at least ``share`` of the masked pixels, most used first."""
    colours, counts = np.unique(image[mask].reshape(-1, 3), axis=0, return_counts=True)
    keep = counts >= share * mask.sum()
    order = np.argsort(-counts[keep])
    return [tuple(int(c) for c in colours[keep][i]) for i in order]


def match_tones(ours: list[tuple[int, ...]], theirs: list[tuple[int, ...]]) -> int:
    """The largest channel difference between each of our tones and its nearest of theirs."""
    worst = 0
    for tone in ours:
        worst = max(worst, min(int(np.max(np.abs(np.subtract(tone, t)))) for t in theirs))
    return worst


def label(image: np.ndarray, palette: list[tuple[int, ...]], within: int = 3) -> np.ndarray:
    """Each pixel's index in ``palette`` (-1: none within ``within`` per channel)."""
    labels = np.full(image.shape[:2], -1, dtype=int)
    for index, tone in enumerate(palette):
        near = np.max(np.abs(image[..., :3].astype(int) - np.array(tone)), axis=-1) <= within
        labels[near & (labels < 0)] = index
    return labels


def band_edges(labels: np.ndarray, angle: np.ndarray, valid: np.ndarray) -> dict[tuple[int, int],
                                                                               float]:
    """The angle of each edge between two tones: the median over the pairs of neighbouring
    pixels with those tones of their mean angle (keys: the tones' indices, sorted)."""
    found: dict[tuple[int, int], list[float]] = {}
    for a, b, va, vb, aa, ab in (
            (labels[:, :-1], labels[:, 1:], valid[:, :-1], valid[:, 1:], angle[:, :-1],
             angle[:, 1:]),
            (labels[:-1], labels[1:], valid[:-1], valid[1:], angle[:-1], angle[1:])):
        edge = (a != b) & (a >= 0) & (b >= 0) & va & vb
        for i, j, x, y in zip(a[edge], b[edge], aa[edge], ab[edge], strict=True):
            found.setdefault((min(i, j), max(i, j)), []).append((x + y) / 2.0)
    return {key: float(np.median(values)) for key, values in found.items() if len(values) >= 8}


def line_agreement(ours: np.ndarray, theirs: np.ndarray, within: float = 1.5) -> float:
    """The share of ``theirs``' line pixels within ``within`` pixels of one of ``ours``."""
    from scipy.ndimage import distance_transform_edt

    if not theirs.any():
        return 0.0
    distance = distance_transform_edt(~ours)
    return float(np.mean(distance[theirs] <= within))
