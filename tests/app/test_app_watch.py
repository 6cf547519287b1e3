"""The reload-on-change poller, without a window."""

from __future__ import annotations

import os

from celviewer.app.loading.watch import POLL_SECONDS, FileWatch, mesh_files


def _touch(path, text: str, stamp: int) -> None:
    path.write_text(text)
    os.utime(path, ns=(stamp, stamp))


def test_a_change_counts_once_it_held_still_for_a_poll(tmp_path):
    mesh = tmp_path / "a.obj"
    _touch(mesh, "v 0 0 0\n", 1_000_000_000)
    watch = FileWatch()
    watch.enabled = True
    watch.track([str(mesh)])
    now = 100.0
    assert not watch.poll(now)
    _touch(mesh, "v 0 0 0\nv 1 0 0\n", 2_000_000_000)
    now += POLL_SECONDS
    assert not watch.poll(now)  # just changed: the writer may not be done
    _touch(mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\n", 3_000_000_000)
    now += POLL_SECONDS
    assert not watch.poll(now)  # changed again
    now += POLL_SECONDS
    assert watch.poll(now)  # held still: reload, once
    now += POLL_SECONDS
    assert not watch.poll(now)


def test_off_missing_or_too_soon_is_no_change(tmp_path):
    mesh = tmp_path / "a.obj"
    _touch(mesh, "v 0 0 0\n", 1_000_000_000)
    watch = FileWatch()
    watch.track([str(mesh)])
    _touch(mesh, "v 1 1 1\n", 2_000_000_000)
    assert not watch.poll(10.0) and not watch.poll(20.0)  # not enabled
    watch.enabled = True
    mesh.unlink()  # an editor replacing the file: wait until it is back
    assert not watch.poll(30.0) and not watch.poll(40.0)
    _touch(mesh, "v 2 2 2\n", 3_000_000_000)
    assert not watch.poll(50.0)
    assert not watch.poll(50.1)  # polls come at most every POLL_SECONDS
    assert watch.poll(51.0)


def test_the_mesh_and_its_texture_files_are_watched(tmp_path):
    (tmp_path / "a.obj").write_text("")
    (tmp_path / "skin.png").write_bytes(b"")
    files = mesh_files(str(tmp_path / "a.obj"), None, "skin.png")
    assert files == [str(tmp_path / "a.obj"), str(tmp_path / "skin.png")]
    assert mesh_files(str(tmp_path / "a.obj"), None, "(embedded in a.glb)") == \
        [str(tmp_path / "a.obj")]
