"""The Lines section, its undo, its session fields, --lines, and the background work."""

from __future__ import annotations

import time

import numpy as np
import pytest
import trimesh
from test_app_actions import FakeCommands, make_state

from celviewer.app.actions import Actions
from celviewer.app.editing.undo import UndoHistory, describe_change, restore_snapshot, take_snapshot
from celviewer.app.loading.derived import DerivedWork
from celviewer.app.panels.layout import _SECTIONS
from celviewer.app.panels.lines import draw_lines_section
from celviewer.cli_render import build_render_parser
from celviewer.cli_settings import resolve_settings
from celviewer.core.geometry import build_render_mesh
from celviewer.core.geometry.lines import missing, ready_edges
from celviewer.core.geometry.smoothing import ready_normals
from celviewer.core.meshdata import SourceMesh
from celviewer.options import Settings, to_dict
from celviewer.session import load_session, save_session


def test_the_lines_section_is_listed_and_draws_without_changing_anything(frame, tmp_path):
    assert any(name == "Lines" for name, _, _ in _SECTIONS)
    state = make_state(tmp_path)
    state.settings.lines.crease_color = (1.0, 0.0, 0.0, 1.0)  # draws its "as outline" button
    before = to_dict(state.settings)
    draw_lines_section(state, Actions(state, FakeCommands()))
    assert to_dict(state.settings) == before


def test_line_and_smoothing_edits_are_undo_steps():
    settings = Settings()
    history = UndoHistory(take_snapshot(settings))
    before = take_snapshot(settings)
    settings.lines.crease = True
    settings.lines.crease_width = 5.0
    assert history.observe(take_snapshot(settings))
    assert describe_change(before, take_snapshot(settings)) is not None
    settings.smoothing.normals = 10
    assert history.observe(take_snapshot(settings))
    restore_snapshot(settings, history.undo(take_snapshot(settings)))
    assert settings.smoothing.normals == 0 and settings.lines.crease
    restore_snapshot(settings, history.undo(take_snapshot(settings)))
    assert not settings.lines.crease and settings.lines.crease_width is None


def test_sessions_keep_the_new_fields_and_old_sessions_load(tmp_path):
    settings = Settings()
    settings.lines.material = True
    settings.lines.material_color = (0.2, 0.3, 0.4, 1.0)
    settings.lines.reference_height = 720.0
    settings.smoothing.normals = 7
    save_session(settings, tmp_path / "s.json")
    loaded = load_session(tmp_path / "s.json")
    assert loaded.lines == settings.lines and loaded.smoothing.normals == 7
    old = tmp_path / "old.json"
    old.write_text('{"format": "celviewer-session", "version": 1, "outline": {"width": 2.0}}')
    assert load_session(old).lines == Settings().lines


@pytest.mark.parametrize(("text", "on"), [
    ("crease,material", {"crease", "material"}),
    ("none", set()),
    ("intersection, boundary", {"intersection", "boundary"}),
])
def test_the_lines_flag_writes_the_four_switches(text, on):
    args = build_render_parser().parse_args(["cube.obj", "-o", "o.png", "--lines", text])
    lines = resolve_settings(args).lines
    assert {k for k in ("crease", "boundary", "material", "intersection")
            if getattr(lines, k)} == on


def test_a_wrong_line_type_is_refused(capsys):
    with pytest.raises(SystemExit):
        build_render_parser().parse_args(["-o", "o.png", "--lines", "crease,neon"])
    assert "crease, boundary, material, intersection or none" in capsys.readouterr().err


def test_the_background_work_computes_what_the_settings_need():
    a = trimesh.creation.icosphere(2, radius=0.6)
    b = a.copy()
    b.apply_translation([0.5, 0.0, 0.0])
    positions = np.vstack([a.vertices, b.vertices]).astype(np.float32)
    faces = np.vstack([a.faces, b.faces + len(a.vertices)]).astype(np.uint32)
    mesh = build_render_mesh(SourceMesh("s", "s", positions, faces, None, None, None, None, None,
                                        np.zeros(3), 1.0))
    settings = Settings()
    settings.lines.intersection = True
    settings.smoothing.normals = 4
    assert missing(mesh, settings)
    work = DerivedWork()
    assert not work.update(mesh, settings) and work.busy
    deadline = time.monotonic() + 30
    while not work.update(mesh, settings):
        assert time.monotonic() < deadline
        time.sleep(0.01)
    assert work.generation == 1 and not work.busy and not missing(mesh, settings)
    assert ready_edges(mesh, "intersection") is not None
    assert ready_normals(mesh, 4) is not None
