"""Looks in the real window (Xvfb, real input): a look file opened through the typed-path
field (the path a dropped file takes) applies its terms and changes the picture; a broken
one shows one sentence naming the file and changes nothing."""

from __future__ import annotations

import numpy as np
from test_window import (
    display,  # noqa: F401 - a fixture
    near,
    start_viewer,  # noqa: F401 - a fixture
)

from celviewer.look import LOOK_PRESETS, look_to_json


def _open_typed(viewer, name: str) -> None:
    viewer.move(60, 300)
    viewer.key("ctrl+o")
    state = viewer.wait(lambda s: s["typing"])
    left = state["open_field"]
    while left:  # the last path is still there: delete it key by key
        left = left[:-1]
        viewer.xdotool("key", "BackSpace")
        viewer.wait(lambda s, expected=left: s["open_field"] == expected)
    viewer.type_into_open_field(name)
    viewer.key("Return")


def test_a_look_file_applies_and_a_broken_one_names_itself(start_viewer):  # noqa: F811
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}])
    viewer.move(60, 300)
    viewer.show_gizmos(False)
    before = viewer.viewport(viewer.grab())
    look = viewer.folder / "anime.json"
    anime = LOOK_PRESETS["anime"]  # with the flat shade colour, to find it in the picture
    look.write_text(look_to_json({**anime, "shading": {**anime["shading"],
                                                       "shade_mode": "replace"}}))
    _open_typed(viewer, look.name)
    state = viewer.wait(lambda s: s["settings"]["highlight"]["size"] > 0)
    assert state["settings"]["rim"]["width"] == LOOK_PRESETS["anime"]["rim"]["width"]
    assert state["settings"]["shading"]["shade_color"] is not None
    assert state["mesh"] == "spot.obj"
    viewer.wait(lambda s: not s["messages"])
    viewer.settle(3)
    after = viewer.viewport(viewer.grab())
    shade = near(after, (0.55, 0.45, 0.7), 40)  # the anime shade colour
    assert shade.sum() > 500
    assert np.abs(after.astype(int) - before.astype(int)).max(axis=2).mean() > 3

    broken = viewer.folder / "broken-look.json"
    broken.write_text('{"format": "celviewer-look", "version": 1, "rim": {"width": 7}}')
    _open_typed(viewer, broken.name)
    state = viewer.wait(lambda s: s["last_error"] is not None)
    assert state["last_error"].startswith("broken-look.json: rim.width must be between 0 and 1")
    assert state["last_error"].count(". ") == 0
    assert state["settings"]["rim"]["width"] == LOOK_PRESETS["anime"]["rim"]["width"]
