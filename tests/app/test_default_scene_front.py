"""Home and Numpad 1 on the bundled default scene show the cow's front (its pink muzzle), and
the scene's own camera still does; from behind the muzzle does not show."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.app.actions import apply_settings_action
from celviewer.cli_settings import DEFAULT_SCENE
from celviewer.core.io import load_mesh
from celviewer.core.render.camera import reset
from celviewer.core.render.framing import frame_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.session import load_session

SIZE = (320, 240)


def _muzzle_pixels(image: np.ndarray) -> int:
    rgb = image[..., :3].astype(int)
    red, green, blue = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(((red - blue > 50) & (red > 150) & (green > 100)).sum())


@pytest.mark.gl
def test_home_and_numpad_1_show_the_cows_front():
    settings = load_session(DEFAULT_SCENE)
    settings.view.msaa = 0
    mesh = load_mesh(settings.mesh.path, texture=settings.mesh.texture)
    counts = {"session": _muzzle_pixels(render_image(settings, mesh, SIZE))}
    for action in ("reset_view", "view_front", "view_back"):
        if action == "reset_view":  # Home: the first view, framed
            reset(settings.camera, SIZE[0] / SIZE[1])
            frame_mesh(settings.camera, mesh, SIZE[0] / SIZE[1])
        else:
            apply_settings_action(settings, action, SIZE[0] / SIZE[1])
        counts[action] = _muzzle_pixels(render_image(settings, mesh, SIZE))
    assert counts["session"] > 300 and counts["reset_view"] > 300, counts
    assert counts["view_front"] > 300, counts
    assert counts["view_back"] == 0, counts
