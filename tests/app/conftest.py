"""What the app's headless panel tests share: ImGui frames without a window."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest
from imgui_bundle import imgui, implot

from celviewer.app.gui.theme import apply_theme

#: celviewer.app.launch.DEFAULT_WINDOW_SIZE, the window's size when nothing says otherwise
#: (that module opens pyglet, which needs a display even to import).
DEFAULT_WINDOW_SIZE = (1280, 800)


def _context(size: tuple[int, int]) -> object:
    context = imgui.create_context()
    io = imgui.get_io()
    io.set_ini_filename("")  # leave the folder's imgui.ini alone
    io.display_size = imgui.ImVec2(*size)
    io.delta_time = 1 / 60
    io.backend_flags |= imgui.BackendFlags_.renderer_has_textures  # no font atlas upload
    return context


@pytest.fixture
def frame() -> Iterator[None]:
    """One ImGui frame inside one window, with no renderer and no imgui.ini written."""
    context = _context((800, 600))
    imgui.new_frame()
    imgui.begin("panel")
    yield
    imgui.end()
    imgui.end_frame()
    imgui.render()
    imgui.destroy_context(context)


@pytest.fixture
def window_frames() -> Iterator[Callable[[Callable[[], None]], None]]:
    """ImGui (and ImPlot) set up as the window sets them up, its font and style on a display
    of the window's default size, with no window: ``run(draw)`` calls ``draw`` inside one
    whole frame. ImGui lays a tab bar out from the frame before, so draw a few."""
    context = _context(DEFAULT_WINDOW_SIZE)
    plot_context = implot.create_context()
    apply_theme(1.0)

    def run(draw: Callable[[], None]) -> None:
        imgui.new_frame()
        draw()
        imgui.end_frame()
        imgui.render()

    yield run
    implot.destroy_context(plot_context)
    imgui.destroy_context(context)
