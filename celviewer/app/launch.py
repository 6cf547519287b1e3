"""Opening the viewer: the pyglet window, its GL context, and the loop until it closes.

Environment variable: ``CELVIEWER_WINDOW_SIZE=WxH``, the initial window size (default
1280x800).
"""

from __future__ import annotations

import os

import moderngl_window

from celviewer.app.window import ViewerApp
from celviewer.core.errors import CelviewerError, RenderError, first_line
from celviewer.core.io.opening import KEEP, Opening
from celviewer.options import Settings, parse_size

DEFAULT_WINDOW_SIZE = (1280, 800)


def _window_size() -> tuple[int, int]:
    text = os.environ.get("CELVIEWER_WINDOW_SIZE")
    if not text:
        return DEFAULT_WINDOW_SIZE
    try:
        return parse_size(text)
    except ValueError as error:
        raise CelviewerError(f"CELVIEWER_WINDOW_SIZE: {error}.") from None


def run_viewer(settings: Settings, *, session_path: str | None = None,
               watch: bool = False, opening: Opening = KEEP) -> int:
    """Open the viewer on ``settings`` (``settings.mesh.path`` is loaded, None opens an
    empty scene) and run until the window closes; ``watch`` reloads the mesh when its files
    change; ``opening`` is what the mesh gets when it is read (``core.io.opening``: its
    ``given`` options win over the look a file opens in, here and in every file opened
    later; KEEP: the settings are a session's, which wins whole). Returns the exit code."""
    size = _window_size()
    window_class = moderngl_window.get_local_window_cls("pyglet")
    try:
        window = window_class(title=ViewerApp.title, size=size, resizable=True, vsync=True,
                              aspect_ratio=None, gl_version=ViewerApp.gl_version, samples=0,
                              cursor=True)
    except Exception as error:  # pyglet raises its own types for "no display", "no GL"
        reason = first_line(error)
        raise RenderError(f"cannot open a window ({reason}); 'celviewer render' exports "
                          "images without a display.") from None
    moderngl_window.activate_context(window=window)
    app = ViewerApp(settings, session_path, watch, opening, ctx=window.ctx, wnd=window)
    try:
        app.run_loop()
    finally:
        app.shutdown()
        window.close()
        window.destroy()
    return 0

