"""A huge mesh's faces in several index buffers (core/render/chunked.py): a range of faces
drawn across them is the range one buffer draws, and the pictures do not change."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_reduced_materials import write_two_grids

from celviewer.core.io import load_mesh
from celviewer.core.render import chunked
from celviewer.core.render.chunked import ChunkedVertexArray, face_chunks
from celviewer.core.render.offscreen import render_image
from celviewer.core.render.staging import StagedBuffers
from celviewer.options import Settings

from paths import DATA

SIZE = (160, 120)


class Recorder:
    def __init__(self, calls: list, name: int) -> None:
        self.calls, self.name = calls, name

    def render(self, mode: int, vertices: int, first: int) -> None:
        self.calls.append((self.name, first, vertices))


@given(sizes=st.lists(st.integers(1, 9), min_size=1, max_size=6), data=st.data())
def test_a_range_maps_onto_the_parts_it_crosses(sizes, data) -> None:
    calls: list = []
    parts, start = [], 0
    for name, size in enumerate(sizes):
        parts.append((Recorder(calls, name), start, size))
        start += size
    first = data.draw(st.integers(0, start))
    count = data.draw(st.integers(0, start - first))
    ChunkedVertexArray(parts).render(4, vertices=count, first=first)
    drawn = [parts[name][1] + offset + k for name, offset, n in calls for k in range(n)]
    assert drawn == list(range(first, first + count))  # each index once, in order
    calls.clear()
    ChunkedVertexArray(parts).render(4)  # the whole
    assert sum(n for _name, _offset, n in calls) == start


def test_face_chunks_are_views_in_order() -> None:
    faces = np.arange(30, dtype=np.uint32).reshape(10, 3)
    parts = face_chunks(faces, 4)
    assert [len(p) for p in parts] == [4, 4, 2]
    assert all(np.shares_memory(p, faces) for p in parts)
    assert np.array_equal(np.concatenate(parts), faces)


@pytest.fixture
def small_chunks(monkeypatch):
    monkeypatch.setattr(chunked, "FACES_PER_CHUNK", 997)  # the bunny in 70 buffers


def scenes(tmp_path: Path) -> list[tuple[object, Settings]]:
    bunny = load_mesh(DATA / "golden" / "bunny.ply")
    two = load_mesh(write_two_grids(tmp_path, textured=False))
    result = []
    for method in ("silhouette", "backface", "hull"):
        settings = Settings()
        settings.view.msaa = 0
        settings.outline.method = method
        result.append((bunny, settings))
    settings = Settings()
    settings.view.msaa = 0
    settings.camera.elevation = 30.0
    result.append((two, settings))  # two material passes, each across several buffers
    return result


def test_pictures_drawn_from_many_buffers_equal_one(renderer, tmp_path, monkeypatch) -> None:
    scenes_list = scenes(tmp_path)
    whole = []
    for mesh, settings in scenes_list:
        renderer.set_mesh(mesh)
        assert len(renderer.drawn().faces) == 1
        whole.append(render_image(settings, mesh, SIZE, renderer=renderer))
    monkeypatch.setattr(chunked, "FACES_PER_CHUNK", 97)
    for index, ((mesh, settings), expected) in enumerate(zip(scenes_list, whole, strict=True)):
        renderer.set_mesh(mesh)
        assert len(renderer.drawn().faces) > 3
        image = render_image(settings, mesh, SIZE, renderer=renderer)
        assert np.array_equal(image, expected), (index, int(np.any(image != expected, -1).sum()))


def test_staged_faces_come_in_their_buffers(ctx, renderer, small_chunks) -> None:
    mesh = load_mesh(DATA / "golden" / "bunny.ply")
    staged = StagedBuffers(ctx, mesh)
    while not staged.step(0.0):
        pass
    renderer.set_mesh(mesh, staged)
    assert staged._buffers == {}  # every chunk's buffer was taken
    assert len(renderer.drawn().faces) == -(-len(mesh.faces) // 997)
    staged.release()
