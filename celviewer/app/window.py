"""The viewer window: moderngl-window (pyglet) + Dear ImGui around the core renderer.

This module owns the window, the GL context's objects and the frame loop, and routes
events: to ImGui first, then to the viewport (``viewport.controller``) or the action table
(``actions``). The panels draw from the ``state.UiState`` it owns; everything a user changes
lands in the settings tree, which the core renderer reads every frame. The window's work is
in controllers with one job each, which it calls in the frame's order:

- ``loading.controller``: what happens when a mesh is opened and when it arrives;
- ``viewport.controller`` and ``viewport.scene``: the camera and the pointer, the scene drawn;
- ``editing.controller``: undo, redo, lights added and removed;
- ``output.controller``: screenshots and turntables;
- ``documents.autosave``: the last session kept current.

Environment variables:

- ``CELVIEWER_TEST_STATE=FILE``: the window tests' probe (``celviewer.app.probe``)
  writes a JSON of the window's state there after each frame.
- ``CELVIEWER_GUI_CACHE=0``: the GUI beside the viewport is drawn every frame instead of
  kept while it does not change (``gui.gui_cache``; tests compare the two).
- ``CELVIEWER_TRIANGLE_BUDGET=N``: meshes above N triangles get a simplified copy for
  moving frames (default ``core.geometry.simplify.TRIANGLE_BUDGET``; tests lower it).

Frames are drawn only when something changed (``app.redraw``); anything that changes the
picture without input calls :meth:`ViewerApp.request_redraw`.
"""

from __future__ import annotations

import os
import time
from typing import TYPE_CHECKING, Any

import moderngl_window
from imgui_bundle import imgui, implot

from celviewer import ASSETS_DIR
from celviewer.app.actions import Actions
from celviewer.app.documents import files
from celviewer.app.documents.autosave import AUTOSAVE_SECONDS, Autosave
from celviewer.app.documents.config import RecentFiles
from celviewer.app.editing.controller import EditingController
from celviewer.app.editing.undo import UndoHistory, take_snapshot
from celviewer.app.gui.dialogs import FileDialogs, dialog_spec
from celviewer.app.gui.imgui_platform import ImGuiPlatform, create_imgui, key_name
from celviewer.app.gui.imgui_renderer import ImGuiRenderer
from celviewer.app.loading.controller import LoadingController
from celviewer.app.loading.loader import MeshLoader, budget_from_environment
from celviewer.app.loading.uploads import MeshUploads
from celviewer.app.messages import Messages
from celviewer.app.output.controller import OutputController
from celviewer.app.panels.layout import draw_overlays, draw_panels
from celviewer.app.panels.materials import Thumbnails
from celviewer.app.panels.ramp_editor import RampEditor
from celviewer.app.probe import TestProbe
from celviewer.app.redraw import RedrawScheduler
from celviewer.app.state import UiState
from celviewer.app.viewport.compare import draw_compare_labels
from celviewer.app.viewport.controller import ViewportController, pixel_ratio
from celviewer.app.viewport.input import ViewportInput
from celviewer.app.viewport.scene import SceneView
from celviewer.core.io.opening import KEEP, Opening
from celviewer.core.render.renderer import Renderer
from celviewer.core.userfiles import resolved
from celviewer.options import Settings

if TYPE_CHECKING:
    from moderngl_window.context.pyglet.window import Window as PygletWindow

#: A native dialog runs on its own thread; its answer is looked for this often.
DIALOG_POLL_SECONDS = 0.1
#: A typed field's cursor blinks: frames at this interval while one has the keyboard.
TEXT_CURSOR_SECONDS = 0.5
#: The window's colour where neither the scene nor the GUI draws (under the side panel too).
WINDOW_BACKGROUND = (0.12, 0.12, 0.14, 1.0)
#: The menu bar's frame time is renewed this often (``UiState.frame_ms_shown``).
STATUS_SECONDS = 0.5
#: At most this many GUI-only frames before a full frame (a backlog is a few events long).
MAX_GUI_FRAMES = 64


class ViewerApp(moderngl_window.WindowConfig):
    """The interactive viewer. ``settings`` is edited in place by every control."""

    wnd: PygletWindow  # app/launch.py opens the pyglet window
    title = "celviewer"
    gl_version = (3, 3)
    aspect_ratio = None  # type: ignore[assignment]  # moderngl-window takes None: any ratio
    vsync = True
    resizable = True
    clear_color = None  # type: ignore[assignment]  # and None: no clear before each frame

    def __init__(self, settings: Settings, session_path: str | None = None,
                 watch: bool = False, opening: Opening = KEEP, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.wnd.exit_key = None  # Esc deselects; Ctrl+Q quits
        self.dialogs = FileDialogs()
        self.redraw = RedrawScheduler()
        self.messages = Messages()
        loader = MeshLoader(self.request_redraw, budget_from_environment(), spare=True)
        ramp_editor = RampEditor(lambda path: files.load_ramp_file(self.state, path),
                                 lambda path: files.save_ramp_file(self.state, path),
                                 lambda which: self.browse(f"ramp_{which}"))
        #: What the panels read and write; the settings tree is ``state.settings``.
        self.state = UiState(settings, self.messages, loader, RecentFiles.load(),
                             UndoHistory(take_snapshot(settings)), ViewportInput(), ramp_editor,
                             self.dialogs.native, session_path=session_path)
        self.state.watch.enabled = watch
        self.actions = Actions(self.state, self)
        self.probe = TestProbe.from_environment()
        self.frames = 0

        # HiDPI: where the framebuffer is larger than the window (macOS) ImGui rasterises
        # at the framebuffer scale by itself; where the window is in device pixels with a
        # DPI scale (Windows, X11), scale the interface up. pyglet knows the DPI.
        create_imgui(max(getattr(self.wnd._window, "scale", 1.0) / pixel_ratio(self.wnd), 1.0))
        self.platform = ImGuiPlatform(self.wnd)
        self.viewport = ViewportController(self.state, self.wnd, self.platform)
        self.imgui_renderer = ImGuiRenderer(
            self.ctx, cache=os.environ.get("CELVIEWER_GUI_CACHE", "1") != "0")
        self.thumbnails = self.state.thumbnails = Thumbnails(self.ctx, self.imgui_renderer.images)
        self.renderer = Renderer(self.ctx)
        # the options the command line set win over a file's look (None: a session's scene)
        self.loading = LoadingController(self.state, self.renderer, MeshUploads(self.ctx),
                                         self.viewport.first_view, opening.given)
        self.scene = SceneView(self.ctx, self.renderer, self.state, self.viewport,
                               self.loading.derived)
        self.editing = EditingController(self.state, self.viewport.view)
        self.output = OutputController(self.ctx, self.wnd, self.renderer, self.state,
                                       self.viewport.pixels, self.request_redraw,
                                       lambda: self.scene.animation.elapsed)
        self.autosave = Autosave(self.state)
        # What the actions and panels ask of the window (``commands.Commands``), by controller.
        self.aspect = self.viewport.aspect
        self.open_mesh = self.loading.open_mesh
        self.attach_texture = self.loading.attach_texture
        self.set_crease_angle = self.loading.set_crease_angle
        self.add_light = self.editing.add_light
        self.remove_light = self.editing.remove_light
        self.undo = self.editing.undo
        self.redo = self.editing.redo
        self.request_screenshot = self.output.request_screenshot
        self.start_turntable = self.output.start_turntable
        self.cancel_turntable = self.output.cancel_turntable
        self.export_look = self.output.export_look
        self.save_model = self.output.save_model

        if settings.mesh.path:
            # A mesh named on the command line is worth remembering; the bundled scene is not.
            bundled = resolved(settings.mesh.path).is_relative_to(ASSETS_DIR)
            self.open_mesh(settings.mesh.path, settings.mesh.texture, remember=not bundled,
                           keep_view=True, opening=opening)
        self._update_title()

    # --- the loop ----------------------------------------------------------------------------

    def run_loop(self) -> None:
        """Draw a frame whenever one is due (``redraw``), and block on events between."""
        window, state = self.wnd, self.state
        previous = shown_at = time.monotonic()
        while not window.is_closing:
            started = time.monotonic()
            self.render_frame(started - previous)
            if not window.is_closing:
                window._window.flip()  # swap_buffers() would also pump events: the wait does that
            previous = started
            spent = (time.monotonic() - started) * 1000.0
            state.frame_ms = spent if self.frames < 2 else 0.9 * state.frame_ms + 0.1 * spent
            if self.frames < 2 or started - shown_at >= STATUS_SECONDS:
                state.frame_ms_shown, shown_at = state.frame_ms, started
            self.frames += 1
            self.redraw.frame_drawn(started)
            self._schedule_animations()
            if self.probe is not None:
                self.probe.waiting(idle=self.redraw.due is None)
            self.redraw.wait(started, window._window.dispatch_events, lambda: window.is_closing)

    def request_redraw(self, delay: float = 0.0) -> None:
        """Draw a frame soon: for anything that changes what the window shows without input
        (a file watcher, a loader thread). Safe from any thread."""
        self.redraw.request(delay)

    def _schedule_animations(self) -> None:
        """Frames that something on screen needs without input: the spinner, a message
        expiring, a native dialog's answer, a text cursor, a wheel zoom's full frame, a UV
        animation playing, a turntable (the autosave's frame is asked for with each input,
        in ``_touch``)."""
        self.loading.request_frames(self.redraw)
        if self.dialogs.busy:
            self.redraw.request(DIALOG_POLL_SECONDS)
        for delay in (self.messages.next_change(), self.viewport.motion.restore_in(),
                      self.viewport.highlight_in(), self.scene.animation.next_frame_in()):
            if delay is not None:
                self.redraw.request(delay)
        if self.platform.wants_text:
            self.redraw.request(TEXT_CURSOR_SECONDS)  # the text cursor blinks
        self.output.request_frames(self.redraw)

    def _settled(self) -> bool:
        """No widget and no viewport drag holds an edit (undo steps, autosaves, full frames)."""
        return not imgui.is_any_item_active() and not self.viewport.dragging

    def render_frame(self, delta_time: float = 0.0) -> None:
        """One frame; ``delta_time`` is unused: ImGui's clock follows its input's arrival
        (``gui.input_queue``)."""
        self.loading.update()
        self._update_title()
        self._drain_input()
        self._begin_gui()
        screen = self.wnd.fbo
        screen.use()
        screen.viewport = (0, 0, *self.wnd.buffer_size)
        screen.clear(*WINDOW_BACKGROUND)
        # A screenshot's frame is always a full one (it may include this frame's pixels).
        self.scene.draw(moving=not self._settled() and not self.output.screenshot_requested,
                        outlines=not self.loading.previewing, screen=screen)
        if self.probe is not None:
            self.probe.slow_down()
        self._end_gui()
        imgui.render()
        screen.use()
        screen.viewport = (0, 0, *self.wnd.buffer_size)
        self.scene.copy_to(screen)
        self.imgui_renderer.render(imgui.get_draw_data(), screen, self.viewport.pixels(),
                                   WINDOW_BACKGROUND)
        self.output.end_frame(previewing=self.loading.previewing)
        settled = self._settled()
        self.editing.record(settled)
        self.autosave.update(settled)
        if self.probe is not None:
            self.probe.frame_drawn(self)

    def _begin_gui(self) -> None:
        """The panels and the in-window browser, on the next batch of input."""
        self.platform.new_frame(self.state.frame_ms / 1000.0)
        imgui.new_frame()
        self.viewport.rect = draw_panels(self.state, self.actions)
        answer = self.dialogs.poll()  # inside the frame: the in-window browser draws here
        if answer is not None:
            files.answer_dialog(self.state, self, *answer,
                                confirmed=self.dialogs.asks_before_replacing)

    def _end_gui(self) -> None:
        """What ImGui draws over the scene."""
        draw_overlays(self.state, self.viewport.rect)
        draw_compare_labels(self.state, self.viewport.rect)

    def _drain_input(self) -> None:
        """GUI-only frames (no scene: a few ms) until one frame's worth of input is left,
        so input queued during a slow frame is all seen, in order, by the frame drawn."""
        for _ in range(MAX_GUI_FRAMES):
            if not self.platform.backlog:
                return
            self._begin_gui()
            self._end_gui()
            imgui.end_frame()
            settled = self._settled()
            self.editing.record(settled)
            self.autosave.update(settled)

    def _update_title(self) -> None:
        name = self.state.mesh.name if self.state.mesh is not None else "no mesh"
        title = f"celviewer - {name}"
        if self.wnd.title != title:
            self.wnd.title = title

    def browse(self, purpose: str) -> None:
        """Open the file dialog for ``purpose`` (its answer: ``files.answer_dialog``)."""
        self.dialogs.open(purpose, *dialog_spec(purpose))

    def quit(self) -> None:
        # End the loop; the window (and its GL context) closes after shutdown().
        self.wnd.is_closing = True

    # --- events (moderngl-window callbacks): ImGui first, then the viewport or the keys ------

    def _touch(self) -> None:
        self.redraw.input_arrived()
        # one frame after the autosave delay, so the last change is kept without more input
        self.redraw.request(AUTOSAVE_SECONDS + 0.05)

    def on_key_event(self, key: Any, action: Any, modifiers: Any) -> None:
        self._touch()
        pressed = action == self.wnd.keys.ACTION_PRESS
        self.platform.key(key, pressed)
        if not pressed or self.platform.wants_text:
            return
        self.actions.key(key_name(key), ctrl=bool(modifiers.ctrl), shift=bool(modifiers.shift))

    def on_unicode_char_entered(self, char: str) -> None:
        self._touch()
        self.platform.text(char)

    def on_mouse_position_event(self, x: int, y: int, dx: int, dy: int) -> None:
        self._touch()
        self.platform.mouse_position(x, y)
        self.viewport.pointer_moved(x, y)

    def on_mouse_press_event(self, x: int, y: int, button: int) -> None:
        self._touch()
        self.platform.mouse_position(x, y)
        self.platform.mouse_button(button, True)
        self.viewport.press(x, y, button)

    def on_mouse_drag_event(self, x: int, y: int, dx: int, dy: int) -> None:
        self._touch()
        self.platform.mouse_position(x, y)
        self.viewport.drag(x, y)

    def on_mouse_release_event(self, x: int, y: int, button: int) -> None:
        self._touch()
        self.platform.mouse_position(x, y)
        self.platform.mouse_button(button, False)
        self.viewport.release(x, y, button)

    def on_mouse_scroll_event(self, x_offset: float, y_offset: float) -> None:
        self._touch()
        self.viewport.scroll(x_offset, y_offset)

    def on_files_dropped_event(self, x: int, y: int, paths: list[str]) -> None:
        self._touch()
        for path in paths[:1]:
            files.open_any(self.state, self, str(path))

    def on_resize(self, width: int, height: int) -> None:
        self._touch()

    def on_close(self) -> None:
        self._touch()

    # --- shutdown ----------------------------------------------------------------------------

    def shutdown(self) -> None:
        """Keep the last state, then free GL and ImGui (before the context goes)."""
        self.autosave.save_now()
        self.state.loader.shutdown()
        self.scene.release()
        self.renderer.release()
        self.thumbnails.release()
        self.imgui_renderer.release()
        implot.destroy_context()
        imgui.destroy_context()
