"""What the app's headless panel tests share: an ImGui frame without a window."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from imgui_bundle import imgui


@pytest.fixture
def frame() -> Iterator[None]:
    """One ImGui frame inside one window, with no renderer and no imgui.ini written."""
    context = imgui.create_context()
    io = imgui.get_io()
    io.set_ini_filename("")  # leave the folder's imgui.ini alone
    io.display_size = imgui.ImVec2(800, 600)
    io.delta_time = 1 / 60
    io.backend_flags |= imgui.BackendFlags_.renderer_has_textures  # no font atlas upload
    imgui.new_frame()
    imgui.begin("panel")
    yield
    imgui.end()
    imgui.end_frame()
    imgui.render()
    imgui.destroy_context(context)
