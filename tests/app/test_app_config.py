"""The viewer's own files: recent files and the last session, under XDG_CONFIG_HOME."""

from __future__ import annotations

import json

import pytest

from celviewer.app.documents.config import (
    MAX_RECENT_FILES,
    RecentFiles,
    config_dir,
    last_session_path,
    recent_files_path,
)


def test_files_live_under_xdg_config_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    assert config_dir() == tmp_path / "celviewer"
    assert last_session_path() == tmp_path / "celviewer" / "last-session.json"
    assert recent_files_path().parent == tmp_path / "celviewer"


def test_without_xdg_config_home_it_is_dot_config(tmp_path, monkeypatch):
    monkeypatch.delenv("XDG_CONFIG_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert config_dir() == tmp_path / ".config" / "celviewer"


def test_recent_files_are_newest_first_without_duplicates_and_persist(tmp_path):
    store = tmp_path / "recent.json"
    recent = RecentFiles.load(store)
    assert recent.paths == []
    for name in ("a.obj", "b.obj", "a.obj"):
        recent.add(tmp_path / name)
    recent.save()
    expected = [str(tmp_path / "a.obj"), str(tmp_path / "b.obj")]
    assert recent.paths == expected
    assert RecentFiles.load(store).paths == expected


def test_recent_files_keep_the_last_few(tmp_path):
    recent = RecentFiles.load(tmp_path / "recent.json")
    for number in range(MAX_RECENT_FILES + 5):
        recent.add(tmp_path / f"{number}.obj")
    assert len(recent.paths) == MAX_RECENT_FILES
    assert recent.paths[0].endswith(f"{MAX_RECENT_FILES + 4}.obj")


def test_relative_paths_are_stored_absolute(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    recent = RecentFiles.load(tmp_path / "recent.json")
    recent.add("cow.obj")
    assert recent.paths == [str(tmp_path / "cow.obj")]


@pytest.mark.parametrize("content", ["", "not json", "[1, 2]", '{"recent": "x"}',
                                     '{"recent": [3, "", "ok.obj"]}'])
def test_a_damaged_list_is_ignored(tmp_path, content):
    store = tmp_path / "recent.json"
    store.write_text(content)
    paths = RecentFiles.load(store).paths
    assert paths in ([], ["ok.obj"])


def test_remove(tmp_path):
    recent = RecentFiles.load(tmp_path / "recent.json")
    recent.add(tmp_path / "a.obj")
    recent.remove(str(tmp_path / "a.obj"))
    assert recent.paths == []


def test_saving_into_an_unusable_folder_raises(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    recent = RecentFiles(blocker / "recent.json", ["a.obj"])
    with pytest.raises(OSError):
        recent.save()


def test_the_saved_list_is_plain_json(tmp_path):
    store = tmp_path / "recent.json"
    recent = RecentFiles.load(store)
    recent.add(tmp_path / "a.obj")
    recent.save()
    assert json.loads(store.read_text()) == {"recent": [str(tmp_path / "a.obj")]}
