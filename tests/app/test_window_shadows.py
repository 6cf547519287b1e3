"""Cast shadows in the real window (issue 24; Xvfb, real input): D turns them on and a
sphere's shadow falls on the floor under it; dragging the light moves the shadow the other
way at once (the map is redrawn for the moved light); the light's "casts a shadow" box in
the Lights tab takes its shadow away."""

from __future__ import annotations

import numpy as np
from shadowscenes import floor_part, sphere_part, write_scene
from test_window import (
    TWO_BANDS,
    display,  # noqa: F401 - a fixture
    grey_mask,
    start_viewer,  # noqa: F401 - a fixture
)
from test_window_bugs import centre, click


def _dark(viewer) -> np.ndarray:
    """The darkest band's pixels (TWO_BANDS: a grey of 0.1), gizmos hidden."""
    viewer.move(60, 300)
    viewer.show_gizmos(False)
    image = viewer.viewport(viewer.grab())
    viewer.show_gizmos(True)
    return grey_mask(image, 15, 40)


def _shadow(viewer, casting: np.ndarray) -> np.ndarray:
    """Pixels dark with shadows on and not with them off: the cast shadow alone."""
    viewer.key("d")
    viewer.wait(lambda s: not s["settings"]["shadows"]["enabled"])
    plain = _dark(viewer)
    viewer.key("d")
    viewer.wait(lambda s: s["settings"]["shadows"]["enabled"])
    return casting & ~plain


def test_d_casts_a_shadow_that_follows_a_dragged_light(start_viewer, tmp_path):  # noqa: F811
    scene = write_scene(tmp_path / "ball-floor.obj", [("ball", sphere_part()),
                                                       ("floor", floor_part())])
    viewer = start_viewer(mesh={"path": str(scene)},
                          lights=[{"kind": "point", "vector": [0.0, 0.8, 0.1], "radius": 4.0}],
                          ramp={"texels": TWO_BANDS}, camera={"azimuth": 0.0, "elevation": 50.0},
                          outline={"enabled": False})
    viewer.move(60, 300)
    without = _dark(viewer)
    viewer.key("d")
    state = viewer.wait(lambda s: s["settings"]["shadows"]["enabled"])
    first = _dark(viewer) & ~without
    assert first.sum() > 1500, f"{first.sum()} pixels of cast shadow"

    (_, part, x, y), = state["light_handles"]
    assert part == "move"
    viewer.drag((x, y), (x + 120, y), steps=8)
    state = viewer.wait(lambda s: s["selected_light"] == 0 and s["dragging"] is None)
    assert state["settings"]["lights"][0]["vector"][0] > 0.1
    moved = _shadow(viewer, _dark(viewer))
    assert moved.sum() > 1500
    shift = np.argwhere(moved)[:, 1].mean() - np.argwhere(first)[:, 1].mean()
    assert shift < -20, f"the shadow moved {shift:.0f} px; the light moved 120 px right"

    click(viewer, *centre(viewer.state()["tabs"]["Lights"]))
    state = viewer.wait(lambda s: "casts/0" in s["light_rects"])
    box_x, box_y, _, box_height = state["light_rects"]["casts/0"]
    click(viewer, box_x + box_height / 2, box_y + box_height / 2)
    viewer.wait(lambda s: s["settings"]["lights"][0]["shadow"] is False)
    viewer.settle(3)
    assert (_dark(viewer) & moved).sum() < moved.sum() / 20  # its shadow is gone
