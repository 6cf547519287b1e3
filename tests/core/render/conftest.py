"""The shadow scenes the cast-shadow tests share (test_shadows.py, test_shadow_drafts.py)."""

from __future__ import annotations

import pytest
from shadowscenes import Scene, cube_part, floor_part, load_scene, sphere_part, write_scene


@pytest.fixture(scope="module")
def sphere_floor(tmp_path_factory) -> Scene:
    folder = tmp_path_factory.mktemp("sphere-floor")
    return load_scene(write_scene(folder / "scene.obj", [("ball", sphere_part()),
                                                           ("floor", floor_part())]))


@pytest.fixture(scope="module")
def cube_floor(tmp_path_factory) -> Scene:
    folder = tmp_path_factory.mktemp("cube-floor")
    return load_scene(write_scene(folder / "scene.obj", [("cube", cube_part()),
                                                           ("floor", floor_part())]))
