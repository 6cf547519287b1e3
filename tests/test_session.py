"""Session files: the release's own sessions load; the current version needs no migration."""

from __future__ import annotations

import json
from pathlib import Path

from celviewer.core.shading.ramp import PRESETS
from celviewer.options import to_dict
from celviewer.session import SESSION_VERSION, load_session, migrate, save_session

DEFAULT_SCENE = Path(__file__).parent.parent / "assets" / "default-scene.json"


def test_the_default_scene_loads_with_its_paths_next_to_it() -> None:
    settings = load_session(DEFAULT_SCENE)
    assert settings.ramp.texels == PRESETS["article"].to_settings()
    assert settings.mesh.path == str(DEFAULT_SCENE.parent.resolve() / "spot.obj")


def test_version_4_is_current_and_migrates_to_itself(tmp_path: Path) -> None:
    assert SESSION_VERSION == 4
    save_session(load_session(DEFAULT_SCENE), tmp_path / "s.json")
    data = json.loads((tmp_path / "s.json").read_text())
    assert data["version"] == 4
    assert migrate(dict(data), 4) == data


def test_a_saved_session_loads_back_the_same(tmp_path: Path) -> None:
    settings = load_session(DEFAULT_SCENE)
    save_session(settings, tmp_path / "again.json")
    assert to_dict(load_session(tmp_path / "again.json")) == to_dict(settings)


def test_absolute_paths_of_any_shape_are_only_a_hint(tmp_path: Path) -> None:
    """A session whose ``absolute_paths`` holds null, a list or a number where a section's
    paths go loads as if it had none (found by test_fuzz: ``{"mesh": null}`` was an
    AttributeError)."""
    settings = load_session(DEFAULT_SCENE)
    save_session(settings, tmp_path / "session.json")
    data = json.loads((tmp_path / "session.json").read_text())
    for odd in (None, [1], 3, "x", {"path": 4}):
        data["absolute_paths"] = {"mesh": odd}
        (tmp_path / "odd.json").write_text(json.dumps(data))
        assert to_dict(load_session(tmp_path / "odd.json")) == to_dict(settings)
