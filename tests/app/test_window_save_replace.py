"""Save as VRM over a file that is there, in the real window: where the system's save dialog
itself asked "replace?" (portable_file_dialogs runs zenity with --confirm-overwrite) and the
user said yes, the file is replaced, whole; a name typed in the Export section is still
refused, the file kept. The system's dialog is a stand-in zenity on the viewer's PATH that
records how it was asked and answers with the name, as zenity does once the user confirmed."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from test_window import (
    Viewer,
    display,  # noqa: F401 - a fixture
)
from test_window_bugs import centre, click
from test_window_save_vrm import _scrolled_into_view, _type

from celviewer.export.gltf_write import read_glb

from paths import DATA

pytestmark = [pytest.mark.window, pytest.mark.gl]

VRM = DATA / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"
OLD_BYTES = b"an older file the user chose to replace"


def _dialog_tools(folder: Path, answer: Path, log: Path) -> Path:
    """A PATH holding a zenity that logs its arguments and answers ``answer`` (and ``which``,
    by which portable_file_dialogs looks for it)."""
    tools = folder / "dialog-tools"
    tools.mkdir()
    which = shutil.which("which")
    assert which is not None
    os.symlink(which, tools / "which")
    zenity = tools / "zenity"
    # shell builtins only: the viewer's PATH holds nothing else
    zenity.write_text(f"#!/bin/sh\nprintf '%s\\n' \"$@\" > '{log}'\nprintf '%s\\n' '{answer}'\n",
                      encoding="utf-8")
    zenity.chmod(0o755)
    return tools


def _export_section_rect(viewer: Viewer, name: str) -> list[float]:
    tab = _scrolled_into_view(viewer, lambda s: s["tabs"]["Output"])
    click(viewer, *centre(tab))
    return _scrolled_into_view(
        viewer, lambda s: s["path_fields"]["model"]["rects"].get(name)
        if s["shown_tab"] == "Output" else None)


def test_save_as_replaces_a_file_only_where_the_system_dialog_asked(display, tmp_path):  # noqa: F811
    shutil.copy(VRM, tmp_path / VRM.name)
    existing = tmp_path / "existing.vrm"
    existing.write_bytes(OLD_BYTES)
    log = tmp_path / "zenity-arguments.txt"
    tools = _dialog_tools(tmp_path, existing, log)
    viewer = Viewer(display, tmp_path, None, args=(VRM.name,), env={"PATH": str(tools)})
    try:
        state = viewer.state()
        assert state["native_dialogs"], "the stand-in zenity was not found"
        browse = _export_section_rect(viewer, "browse")
        before = {p.name for p in tmp_path.iterdir()}
        click(viewer, *centre(browse))  # "...": the system's dialog
        state = viewer.wait(lambda s: s["last_export"] == str(existing) or
                            s["last_error"] is not None)
        assert state["last_error"] is None, state["last_error"]
        asked = log.read_text(encoding="utf-8").splitlines()
        assert "--save" in asked and "--confirm-overwrite" in asked, asked
        replaced = existing.read_bytes()
        assert replaced != OLD_BYTES
        assert read_glb(existing).rest == read_glb(VRM).rest  # a whole VRM, read back
        left = {p.name for p in tmp_path.iterdir()} - before - {log.name}
        assert not left, f"the atomic write left {left}"

        # the same name typed in the Export section: nobody asked, so it is refused
        field = _export_section_rect(viewer, "field")
        click(viewer, *centre(field))
        viewer.wait(lambda s: s["typing"])
        viewer.key("ctrl+a")
        viewer.key("BackSpace")
        viewer.wait(lambda s: s["path_fields"]["model"]["text"] == "")
        _type(viewer, existing.name)
        state = viewer.state()
        inode = existing.stat().st_ino  # an atomic replace puts a new file in its place
        click(viewer, *centre(state["path_fields"]["model"]["rects"]["Save as VRM"]))
        state = viewer.wait(lambda s: s["last_error"] is not None or
                            existing.stat().st_ino != inode)
        assert existing.stat().st_ino == inode, "the typed name was written over"
        assert "already exists, so it was not overwritten" in state["last_error"]
        assert existing.read_bytes() == replaced
    finally:
        viewer.close()
