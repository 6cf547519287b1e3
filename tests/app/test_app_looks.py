"""Looks in the app's pure parts: undo covers every look term, a look file is recognised by
its content, and the gizmo handle takes a coloured light's colour."""

from __future__ import annotations

from celviewer.app.documents.files import dropped_file_kind
from celviewer.app.editing.undo import UndoHistory, describe_change, restore_snapshot, take_snapshot
from celviewer.app.viewport.gizmos import POINT_COLOUR, SUN_COLOUR, handle_colour
from celviewer.look import LOOK_PRESETS, apply_look, save_look
from celviewer.options import Light, Settings, to_dict


def test_undo_takes_a_whole_look_back():
    settings = Settings()
    history = UndoHistory(take_snapshot(settings))
    looked = apply_look(settings, LOOK_PRESETS["anime"])
    looked.lights[0].color = (1.0, 0.0, 0.0)
    after = take_snapshot(looked)
    assert history.observe(after)
    words = describe_change(take_snapshot(settings), after)
    for section in ("shading", "ramp", "light edit", "highlight", "rim"):
        assert section in words
    restore_snapshot(looked, history.undo(after))
    assert to_dict(looked) == to_dict(settings)


def test_a_look_file_is_told_from_a_session_and_a_ramp(tmp_path):
    path = tmp_path / "look.json"
    save_look(Settings(), path)
    assert dropped_file_kind(str(path), (".obj",)) == "look"


def test_the_handle_shows_the_light_colour():
    assert handle_colour(Light(color=(0.2, 0.4, 1.0))) == (0.2, 0.4, 1.0)
    assert handle_colour(Light()) == SUN_COLOUR
    assert handle_colour(Light(kind="point")) == POINT_COLOUR
