"""Undo and redo over settings snapshots."""

from __future__ import annotations

from celviewer.app.editing.undo import (
    UNDOABLE_SECTIONS,
    UndoHistory,
    describe_change,
    restore_snapshot,
    take_snapshot,
)
from celviewer.options import Light, Settings


def test_a_snapshot_covers_the_look_but_not_the_camera_or_the_mesh_file():
    settings = Settings()
    snapshot = take_snapshot(settings)
    assert set(snapshot) == set(UNDOABLE_SECTIONS)
    settings.camera.azimuth = 90.0
    settings.mesh.path = "cow.obj"
    assert take_snapshot(settings) == snapshot


def test_undo_and_redo_walk_the_history():
    settings = Settings()
    history = UndoHistory(take_snapshot(settings))
    settings.outline.width = 5.0
    assert history.observe(take_snapshot(settings))
    settings.ramp.texels = [(0.1, 0.1, 0.1), (0.9, 0.9, 0.9)]
    history.observe(take_snapshot(settings))
    assert history.undo_label == "ramp edit"

    restore_snapshot(settings, history.undo(take_snapshot(settings)))
    assert len(settings.ramp.texels) == 16 and settings.outline.width == 5.0
    restore_snapshot(settings, history.undo(take_snapshot(settings)))
    assert settings.outline.width == 3.0
    assert history.undo(take_snapshot(settings)) is None
    assert history.redo_label == "outline"

    restore_snapshot(settings, history.redo(take_snapshot(settings)))
    assert settings.outline.width == 5.0
    restore_snapshot(settings, history.redo(take_snapshot(settings)))
    assert settings.ramp.texels == [(0.1, 0.1, 0.1), (0.9, 0.9, 0.9)]
    assert history.redo(take_snapshot(settings)) is None


def test_an_unchanged_snapshot_is_not_a_step():
    settings = Settings()
    history = UndoHistory(take_snapshot(settings))
    assert not history.observe(take_snapshot(settings))
    assert history.undo_label is None


def test_a_new_edit_clears_redo():
    settings = Settings()
    history = UndoHistory(take_snapshot(settings))
    settings.outline.width = 5.0
    history.observe(take_snapshot(settings))
    restore_snapshot(settings, history.undo(take_snapshot(settings)))
    settings.outline.enabled = False
    history.observe(take_snapshot(settings))
    assert history.redo(take_snapshot(settings)) is None


def test_undo_keeps_an_edit_that_had_not_settled_yet():
    """Ctrl+Z in the middle of a drag first records the drag, then steps back over it."""
    settings = Settings()
    history = UndoHistory(take_snapshot(settings))
    settings.lights.append(Light(kind="point"))
    restore_snapshot(settings, history.undo(take_snapshot(settings)))
    assert len(settings.lights) == 1
    restore_snapshot(settings, history.redo(take_snapshot(settings)))
    assert len(settings.lights) == 2


def test_restoring_leaves_the_other_sections_alone():
    settings = Settings()
    snapshot = take_snapshot(settings)
    settings.shading.mode = "flat"
    settings.camera.distance = 9.0
    restore_snapshot(settings, snapshot)
    assert settings.shading.mode == "cel" and settings.camera.distance == 9.0


def test_history_is_bounded():
    settings = Settings()
    history = UndoHistory(take_snapshot(settings), limit=3)
    for width in range(1, 10):
        settings.outline.width = float(width)
        history.observe(take_snapshot(settings))
    steps = 0
    while (snapshot := history.undo(take_snapshot(settings))) is not None:
        restore_snapshot(settings, snapshot)
        steps += 1
    assert steps == 3 and settings.outline.width == 6.0


def test_labels_name_every_changed_section():
    before = take_snapshot(Settings())
    changed = Settings()
    changed.shading.mode = "flat"
    changed.lights = []
    assert describe_change(before, take_snapshot(changed)) == "shading and light edit"
