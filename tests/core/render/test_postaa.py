"""The FXAA pass (core/render/postaa.py) changes edge pixels only: a pixel whose 3x3
neighbourhood has no luma contrast comes out bit-identical, and edge pixels become blends
of their neighbours."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import OffscreenTarget, create_context
from celviewer.core.render.renderer import Renderer
from celviewer.options import Settings

from paths import DATA

SIZE = (200, 150)
LUMA = np.array([0.299, 0.587, 0.114])

pytestmark = pytest.mark.gl


def neighbourhood_contrast(image: np.ndarray) -> np.ndarray:
    luma = image[..., :3].astype(np.float64) @ LUMA / 255.0
    padded = np.pad(luma, 1, mode="edge")
    windows = np.stack([padded[1 + dy:1 + dy + luma.shape[0], 1 + dx:1 + dx + luma.shape[1]]
                        for dy in (-1, 0, 1) for dx in (-1, 0, 1)])
    return windows.max(axis=0) - windows.min(axis=0)


@pytest.mark.parametrize("mesh_name, method", [("golden/bunny.ply", "silhouette"),
                                               ("meshes/fandisk.obj", "backface")])
def test_fxaa_changes_only_edge_pixels(mesh_name, method):
    ctx = create_context()
    renderer = Renderer(ctx)
    target = OffscreenTarget(ctx, SIZE)
    settings = Settings()
    settings.view.msaa = 0
    settings.outline.method = method
    settings.camera.azimuth = 30.0
    try:
        renderer.set_mesh(load_mesh(DATA / mesh_name))
        renderer.render(target.framebuffer, settings, SIZE)
        plain = target.read()
        renderer.render(target.framebuffer, settings, SIZE, fxaa=True)
        smoothed = target.read()
    finally:
        target.release()
        renderer.release()
    changed = np.any(plain != smoothed, axis=-1)
    edge = neighbourhood_contrast(plain) >= 1.0 / 24.0 - 1e-6
    assert changed.sum() > 200, "FXAA smoothed nothing"
    assert not np.any(changed & ~edge), f"{np.sum(changed & ~edge)} flat pixels changed"
    # a blend of nearby pixels: each changed channel stays within its 5x5 neighbourhood's range
    padded = np.pad(plain[..., :3].astype(int), ((2, 2), (2, 2), (0, 0)), mode="edge")
    windows = np.stack([padded[2 + dy:2 + dy + SIZE[1], 2 + dx:2 + dx + SIZE[0]]
                        for dy in range(-2, 3) for dx in range(-2, 3)])
    value = smoothed[..., :3].astype(int)
    inside = (value >= windows.min(axis=0) - 1) & (value <= windows.max(axis=0) + 1)
    assert inside[changed].all()
