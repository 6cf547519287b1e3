"""The viewer window: moderngl-window (pyglet) + Dear ImGui around the core renderer.

This module owns the window, the GL objects and the frame loop, and routes
events: to ImGui first, then to the viewport (``input.ViewportInput``) or the
shortcut table. Everything a user changes lands in the settings tree, which the
core renderer reads every frame.

Environment variables:

- ``CELVIEWER_WINDOW_SIZE=WxH``: the initial window size (default 1280x800).
- ``CELVIEWER_TEST_STATE=FILE``: test hook; each frame the window writes a small
  JSON of its state there (mesh, selection, last error, last screenshot, where
  the gizmo handles and ramp bars are on screen, how many frames ended with an
  OpenGL error), so window tests can drive it with real input and check real
  pixels without OCR.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import imgui_bundle
import moderngl
import moderngl_window
import numpy as np
from imgui_bundle import imgui, implot

from celviewer import ASSETS_DIR
from celviewer.app.config import RecentFiles, last_session_path
from celviewer.app.dialogs import DialogKind, FileDialogs
from celviewer.app.gizmos import GizmoRenderer, build_gizmos
from celviewer.app.imgui_platform import ImGuiPlatform, key_name
from celviewer.app.imgui_renderer import ImGuiRenderer
from celviewer.app.input import (
    IMAGE_SUFFIXES,
    DragMode,
    Viewport,
    ViewportInput,
    ViewportView,
    apply_settings_action,
    dropped_file_kind,
    find_action,
    light_handles,
)
from celviewer.app.loader import LoadResult, MeshLoader
from celviewer.app.messages import Messages
from celviewer.app.panels import Panels
from celviewer.app.screenshots import save_screenshot
from celviewer.app.undo import UndoHistory, restore_snapshot, take_snapshot
from celviewer.app.widgets import ui_scale
from celviewer.core.errors import CelviewerError, RenderError, first_line
from celviewer.core.files import atomic_write_text
from celviewer.core.io import SUPPORTED_EXTENSIONS, RenderMesh
from celviewer.core.render.offscreen import render_image
from celviewer.core.render.renderer import Renderer
from celviewer.core.shading.ramp import Ramp, load_ramp, save_ramp
from celviewer.options import MAX_LIGHTS, Light, MeshSettings, Settings, parse_size, to_dict
from celviewer.session import load_session, save_session

DEFAULT_WINDOW_SIZE = (1280, 800)
#: Frame pacing: full rate while something happens, a few frames a second when idle
#: (llvmpipe renders on the CPU; an idle viewer should not keep a core busy).
ACTIVE_FRAME_SECONDS = 1.0 / 60.0
IDLE_FRAME_SECONDS = 0.25
LOADING_FRAME_SECONDS = 1.0 / 12.0
IDLE_AFTER_SECONDS = 1.0
AUTOSAVE_SECONDS = 5.0
#: Frames slower than this at full quality make drags draw without MSAA.
SLOW_FRAME_MS = 50.0
FONT_PATH = Path(imgui_bundle.__file__).resolve().parent / "assets" / "fonts" / "DroidSans.ttf"
FONT_SIZE = 15.0


class ViewerApp(moderngl_window.WindowConfig):
    """The interactive viewer. ``settings`` is edited in place by every control."""

    title = "celviewer"
    gl_version = (3, 3)
    aspect_ratio = None
    vsync = True
    resizable = True
    clear_color = None

    def __init__(self, settings: Settings, session_path: str | None = None,
                 **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.wnd.exit_key = None  # Esc deselects; Ctrl+Q quits
        self.settings = settings
        self.session_path = session_path
        self.messages = Messages()
        self.recent = RecentFiles.load()
        self.dialogs = FileDialogs()
        self.loader = MeshLoader()
        self.viewport_input = ViewportInput()
        self.history = UndoHistory(take_snapshot(settings))
        self.mesh: RenderMesh | None = None
        self.show_help = False
        self.show_gizmos = True
        self.show_panel = True
        self.screenshot_at_window_size = True
        self.last_screenshot: str | None = None
        self.frame_ms = 0.0
        self._full_quality_ms = 0.0
        self._reduced_frame = False
        self._scene_key: tuple | None = None
        self._scene_rendered = False
        self.viewport = Viewport(0, 0, *self.wnd.size)
        self._screenshot_requested = False
        self._drag_button: int | None = None
        self._remembered_jobs: set[int] = set()
        self._last_input = time.monotonic()
        self._last_autosave = time.monotonic()
        self._autosaved: dict[str, Any] | None = None
        self._frames = 0
        self._test_state_path = os.environ.get("CELVIEWER_TEST_STATE") or None
        self._test_state_written = ""
        #: With the test hook on, OpenGL's error flag is read after every frame.
        self.gl_errors = 0
        self.last_gl_error: str | None = None

        imgui.create_context()
        implot.create_context()
        if FONT_PATH.is_file():
            imgui.get_io().fonts.add_font_from_file_ttf(str(FONT_PATH), FONT_SIZE)
        imgui.style_colors_dark()
        style = imgui.get_style()
        style.window_rounding = 4.0
        style.frame_rounding = 3.0
        # HiDPI: where the framebuffer is larger than the window (macOS) ImGui rasterises
        # at the framebuffer scale by itself; where the window is in device pixels with a
        # DPI scale (Windows, X11), scale the interface up. pyglet knows the DPI.
        content_scale = max(getattr(self.wnd._window, "scale", 1.0) / self.pixel_ratio, 1.0)
        style.scale_all_sizes(content_scale)
        style.font_scale_dpi = content_scale
        self.platform = ImGuiPlatform(self.wnd)
        self.imgui_renderer = ImGuiRenderer(self.ctx)
        self.renderer = Renderer(self.ctx)
        self.gizmos = GizmoRenderer(self.ctx)
        self._scene_colour: moderngl.Renderbuffer | None = None
        self._scene_depth: moderngl.Renderbuffer | None = None
        self._scene_framebuffer: moderngl.Framebuffer | None = None
        self.panels = Panels(self)

        if settings.mesh.path:
            # A mesh named on the command line is worth remembering; the bundled scene is not.
            bundled = Path(settings.mesh.path).resolve().is_relative_to(ASSETS_DIR)
            self.open_mesh(settings.mesh.path, settings.mesh.texture, remember=not bundled)
        self._update_title()

    # --- the loop ----------------------------------------------------------------------------

    def run(self) -> None:
        window = self.wnd
        previous = time.monotonic()
        while not window.is_closing:
            started = time.monotonic()
            self.render_frame(started - previous)
            if not window.is_closing:
                window.swap_buffers()
            previous = started
            spent = (time.monotonic() - started) * 1000.0
            self.frame_ms = spent if self._frames < 2 else 0.9 * self.frame_ms + 0.1 * spent
            if self._scene_rendered and not self._reduced_frame:
                self._full_quality_ms = spent if self._frames < 2 else \
                    0.8 * self._full_quality_ms + 0.2 * spent
            self._frames += 1
            self._wait_for_next_frame(started)

    def _frame_seconds(self) -> float:
        """Full rate while the user does something; a spinner's rate while only a load runs
        (frames would take CPU and the GIL from the loader thread: a 10-million-triangle
        mesh built 2.5 times slower at 60 frames a second); a few frames a second idle."""
        interacting = (time.monotonic() - self._last_input < IDLE_AFTER_SECONDS
                       or self.dialogs.busy or self.viewport_input.drag_mode is not None
                       or self._screenshot_requested)
        if interacting:
            return ACTIVE_FRAME_SECONDS
        return LOADING_FRAME_SECONDS if self.loader.busy else IDLE_FRAME_SECONDS

    def _wait_for_next_frame(self, started: float) -> None:
        """Sleep until the next frame is due, waking early for input when idle."""
        seconds = self._frame_seconds()
        idle = seconds > ACTIVE_FRAME_SECONDS
        deadline = started + seconds
        while not self.wnd.is_closing:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return
            time.sleep(min(remaining, 0.005))
            if idle:
                # moderngl-window only pumps events in swap_buffers(); pump them here so
                # that input ends the idle wait at once.
                self.wnd._window.dispatch_events()
                if time.monotonic() - self._last_input < 0.05:
                    return

    def render_frame(self, delta_time: float) -> None:
        self._poll_loader()
        self._poll_dialogs()
        self.platform.new_frame(delta_time)
        imgui.new_frame()
        self.viewport = self.panels.draw()
        self._draw_scene()
        self.panels.draw_overlays(self.viewport)
        imgui.render()
        screen = self.wnd.fbo
        screen.use()
        screen.viewport = (0, 0, *self.wnd.buffer_size)
        screen.clear(0.12, 0.12, 0.14, 1.0)
        # The viewport is the window's bottom-left corner (menu bar above, panel to the
        # right), where a blit puts it; far cheaper on llvmpipe than a textured quad.
        assert self._scene_framebuffer is not None
        self.ctx.copy_framebuffer(screen, self._scene_framebuffer)
        self.imgui_renderer.render(imgui.get_draw_data(), screen)
        if self._screenshot_requested:
            self._screenshot_requested = False
            self._take_screenshot()
        self._record_history()
        self._autosave()
        if self._test_state_path:
            self._write_test_state()

    # --- the scene -----------------------------------------------------------------------------

    @property
    def pixel_ratio(self) -> float:
        width = self.wnd.size[0]
        return self.wnd.buffer_size[0] / width if width else 1.0

    def view(self) -> ViewportView:
        return ViewportView.of(self.settings.camera, self.viewport.size)

    def _scene_target(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        if self._scene_framebuffer is None or self._scene_framebuffer.size != size:
            self._release_scene_target()
            self._scene_colour = self.ctx.renderbuffer(size, 4)
            self._scene_depth = self.ctx.depth_renderbuffer(size)
            self._scene_framebuffer = self.ctx.framebuffer([self._scene_colour],
                                                           self._scene_depth)
        return self._scene_framebuffer

    def _release_scene_target(self) -> None:
        for resource in (self._scene_framebuffer, self._scene_colour, self._scene_depth):
            if resource is not None:
                resource.release()
        self._scene_colour = self._scene_depth = self._scene_framebuffer = None

    def _draw_scene(self) -> None:
        """Render the scene and the gizmos into a framebuffer the size of the viewport
        (in device pixels); the frame blits it into the window under the GUI."""
        size = self._viewport_pixels()
        target = self._scene_target(size)
        settings = self.settings
        # Dragging on a slow GPU (llvmpipe: MSAA costs about as much as the rest of the
        # frame): draw without MSAA until the drag ends, then at full quality again.
        self._reduced_frame = bool(settings.view.msaa) and not self._settled() \
            and self._full_quality_ms > SLOW_FRAME_MS
        if self._reduced_frame:
            settings = replace(settings, view=replace(settings.view, msaa=0))
        # Nothing changed since the last frame: the framebuffer still holds the picture.
        # Idle frames and GUI-only redraws then cost no scene work at all.
        scene_key = (size, repr(settings), self.renderer.mesh_generation, self.show_gizmos,
                     self.viewport_input.selected, ui_scale())
        self._scene_rendered = scene_key != self._scene_key
        if not self._scene_rendered:
            return
        self._scene_key = scene_key
        try:
            self.renderer.render(target, settings, size)
        except CelviewerError as error:
            self.messages.error(str(error))
        if self.show_gizmos:
            view = self.view()
            batch = build_gizmos(self.settings.lights, view, self.viewport_input.selected,
                                 ui_scale())
            self.gizmos.draw(target, batch, view.size)

    # --- meshes ----------------------------------------------------------------------------------

    def open_mesh(self, path: str, texture: str | None = None, *, remember: bool = True) -> None:
        """Start loading ``path`` on the worker thread; the current mesh stays until
        the new one is ready, and stays for good if loading fails."""
        job = self.loader.open(str(Path(path).expanduser()), texture,
                               self.settings.mesh.crease_angle)
        if remember:
            self._remembered_jobs.add(job.number)

    def attach_texture(self, texture: str) -> None:
        if self.mesh is None or not self.settings.mesh.path:
            self.messages.error("Open a mesh with UVs first, then attach a texture to it.")
            return
        self.open_mesh(self.settings.mesh.path, str(Path(texture).expanduser()), remember=False)

    def set_crease_angle(self, angle: float) -> None:
        if self.mesh is None:
            self.settings.mesh.crease_angle = angle
            return
        self.loader.rebuild(self.mesh.source, angle)

    def _poll_loader(self) -> None:
        result = self.loader.poll()
        if result is not None:
            self._finish_load(result)

    def _finish_load(self, result: LoadResult) -> None:
        job = result.job
        if result.mesh is None:
            self.messages.error(result.error or f"{job.name}: could not be loaded.")
            if self.mesh is None:
                self.settings.mesh = MeshSettings(crease_angle=self.settings.mesh.crease_angle)
            self._update_title()
            return
        mesh = result.mesh
        try:
            self.renderer.set_mesh(mesh)  # the current mesh stays if the GPU cannot take it
        except CelviewerError as error:
            self.messages.error(str(error))
            self._update_title()
            return
        self.mesh = mesh
        self.settings.mesh.crease_angle = job.crease_angle
        self.messages.clear_errors()  # whatever failed before has been replaced
        if job.kind == "crease":
            self.messages.info(f"Normals rebuilt at a {job.crease_angle:g} degree crease angle",
                               topic="mesh")
            return
        self.settings.mesh.path = str(Path(job.path).resolve())
        self.settings.mesh.texture = str(Path(job.texture).resolve()) if job.texture else None
        if job.number in self._remembered_jobs:
            self._remembered_jobs.discard(job.number)
            self._remember(job.path)
        for warning in [*mesh.source.warnings, *self.renderer.warnings]:
            self.messages.info(warning)
        self.renderer.warnings.clear()
        summary = f"Opened {mesh.name}: {mesh.triangle_count:,} triangles"
        if mesh.texture is not None and mesh.source.texture_name:
            summary += f", texture {Path(mesh.source.texture_name).name}"
        elif self.settings.shading.mode == "textured":
            summary += ". It has no texture, so it is drawn cel-shaded; attach one in the File " \
                "section."
        self.messages.info(summary, topic="mesh")
        self._update_title()

    def _remember(self, path: str) -> None:
        self.recent.add(path)
        try:
            self.recent.save()
        except OSError as error:
            self.messages.info(f"The recent-files list could not be saved ({error.strerror}).")

    def _update_title(self) -> None:
        name = self.mesh.name if self.mesh is not None else "no mesh"
        self.wnd.title = f"celviewer - {name}"

    # --- files of every kind ---------------------------------------------------------------------

    def open_any(self, path: str) -> None:
        """A file dropped on the window or typed: mesh, texture, ramp or session."""
        kind = dropped_file_kind(path, SUPPORTED_EXTENSIONS)
        if kind == "mesh":
            self.open_mesh(path)
        elif kind == "texture":
            self.attach_texture(path)
        elif kind == "ramp":
            self.load_ramp_file(path)
        elif kind == "session":
            self.load_session_file(path)
        else:
            known = " ".join(SUPPORTED_EXTENSIONS)
            self.messages.error(f"{Path(path).name}: not a file celviewer opens (meshes: {known}; "
                                "ramps: .png .txt .json; sessions: .json).")

    def load_ramp_file(self, path: str) -> None:
        try:
            ramp = load_ramp(Path(path).expanduser())
        except CelviewerError as error:
            self.messages.error(str(error))
            return
        self.settings.ramp.texels = ramp.to_settings()
        self.settings.ramp.source = str(Path(path).expanduser().resolve())
        self.panels.ramp_editor.colour_mode = None
        self.messages.info(f"Loaded ramp {Path(path).name} ({ramp.count} texels)")

    def save_ramp_file(self, path: str) -> None:
        try:
            save_ramp(Ramp.from_settings(self.settings.ramp.texels), Path(path).expanduser())
        except CelviewerError as error:
            self.messages.error(str(error))
            return
        self.messages.info(f"Saved ramp {Path(path).expanduser()}")

    def load_session_file(self, path: str) -> None:
        try:
            loaded = load_session(Path(path).expanduser())
        except CelviewerError as error:
            self.messages.error(str(error))
            return
        wanted = loaded.mesh
        loaded.mesh = self.settings.mesh  # until the session's mesh has loaded
        self.settings = loaded
        self.viewport_input.selected = None
        self.session_path = str(Path(path).expanduser())
        self.panels.ramp_editor.colour_mode = None
        self.panels.screenshot_folder.text = loaded.export.folder
        current = self.settings.mesh
        if wanted.path and (wanted.path, wanted.texture) != (current.path, current.texture):
            self.settings.mesh.crease_angle = wanted.crease_angle
            self.open_mesh(wanted.path, wanted.texture)
        elif wanted.crease_angle != current.crease_angle:
            self.set_crease_angle(wanted.crease_angle)
        self.messages.info(f"Loaded session {Path(path).name}")

    def save_session_file(self, path: str) -> None:
        target = Path(path).expanduser()
        if target.suffix.lower() != ".json":
            target = target.with_suffix(".json")
        try:
            save_session(self.settings, target)
        except OSError as error:
            self.messages.error(f"{target.name}: cannot be written ({error.strerror}).")
            return
        self.session_path = str(target)
        self.messages.info(f"Saved session {target}")

    def restore_last_session(self) -> None:
        path = last_session_path()
        if not path.is_file():
            self.messages.info("There is no last session yet.")
            return
        self.load_session_file(str(path))

    def _poll_dialogs(self) -> None:
        answer = self.dialogs.poll()
        if answer is None:
            return
        purpose, path = answer
        handlers = {
            "mesh": self.open_mesh, "texture": self.attach_texture,
            "ramp_load": self.load_ramp_file, "ramp_save": self.save_ramp_file,
            "session_load": self.load_session_file, "session_save": self.save_session_file,
            "screenshot_folder": self._set_screenshot_folder,
        }
        handlers[purpose](path)

    def _set_screenshot_folder(self, folder: str) -> None:
        self.settings.export.folder = folder
        self.panels.screenshot_folder.text = folder

    def browse(self, purpose: str) -> None:
        """Open the native dialog for ``purpose`` (see ``_poll_dialogs``)."""
        meshes = " ".join(f"*{e}" for e in SUPPORTED_EXTENSIONS)
        images = " ".join(f"*{e}" for e in IMAGE_SUFFIXES)
        specs: dict[str, tuple[DialogKind, str, list[str] | None]] = {
            "mesh": ("open", "Open a mesh", ["Meshes", meshes, "All files", "*"]),
            "texture": ("open", "Attach a texture", ["Images", images, "All files", "*"]),
            "ramp_load": ("open", "Load a ramp", ["Ramps", "*.png *.txt *.json"]),
            "ramp_save": ("save", "Save the ramp", ["Ramps", "*.png *.txt *.json"]),
            "session_load": ("open", "Load a session", ["Sessions", "*.json"]),
            "session_save": ("save", "Save the session", ["Sessions", "*.json"]),
            "screenshot_folder": ("folder", "Screenshot folder", None),
        }
        kind, title, filters = specs[purpose]
        self.dialogs.open(purpose, kind, title, filters)

    # --- lights ----------------------------------------------------------------------------------

    def add_light(self, kind: str) -> None:
        if len(self.settings.lights) >= MAX_LIGHTS:
            self.messages.error(f"A scene holds at most {MAX_LIGHTS} lights.")
            return
        if kind == "point":
            view = self.view()
            position = view.camera.target + view.up * 0.6 - view.forward * 0.6 + view.right * 0.6
            light = Light(kind="point", vector=tuple(float(v) for v in position), radius=1.5)
        else:
            light = Light(kind="directional", vector=(0.45, 0.55, 0.7))
        self.settings.lights.append(light)
        self.viewport_input.selected = len(self.settings.lights) - 1

    def remove_light(self, index: int) -> None:
        if 0 <= index < len(self.settings.lights):
            del self.settings.lights[index]
            self.viewport_input.forget_light(index)

    # --- undo ------------------------------------------------------------------------------------

    def _settled(self) -> bool:
        return not imgui.is_any_item_active() and self.viewport_input.drag_mode is None

    def _record_history(self) -> None:
        if self._settled():
            self.history.observe(take_snapshot(self.settings))

    def undo(self) -> None:
        self._step_history(self.history.undo, "Undid")

    def redo(self) -> None:
        self._step_history(self.history.redo, "Redid")

    def _step_history(self, step: Any, verb: str) -> None:
        label = self.history.undo_label if verb == "Undid" else self.history.redo_label
        snapshot = step(take_snapshot(self.settings))
        if snapshot is None:
            self.messages.info("Nothing to undo" if verb == "Undid" else "Nothing to redo")
            return
        restore_snapshot(self.settings, snapshot)
        selected = self.viewport_input.selected
        if selected is not None and selected >= len(self.settings.lights):
            self.viewport_input.selected = None
        self.messages.info(f"{verb} {label}")

    # --- screenshots ---------------------------------------------------------------------------

    def request_screenshot(self) -> None:
        """Taken at the end of this frame, after the GUI is drawn."""
        self._screenshot_requested = True

    def _take_screenshot(self) -> None:
        settings = self.settings
        export = settings.export
        transparent = settings.view.transparent
        try:
            if self.screenshot_at_window_size and export.include_gui:
                rgba = self._read_window()
                transparent = False
            else:
                size = self._viewport_pixels() if self.screenshot_at_window_size else export.size
                rgba = render_image(settings, self.mesh, size, renderer=self.renderer)
            stem = Path(self.mesh.name).stem if self.mesh is not None else "celviewer"
            path = save_screenshot(rgba, export.folder, stem, keep_alpha=transparent)
        except (CelviewerError, moderngl.Error) as error:
            self.messages.error(f"The screenshot failed: {error}")
            return
        except OSError as error:
            self.messages.error(f"{export.folder}: cannot save screenshots there "
                                f"({error.strerror}).")
            return
        self.last_screenshot = str(path)
        height, width = rgba.shape[:2]
        self.messages.info(f"Saved screenshot {path} ({width}x{height})")

    def _viewport_pixels(self) -> tuple[int, int]:
        ratio = self.pixel_ratio
        return (max(round(self.viewport.width * ratio), 1),
                max(round(self.viewport.height * ratio), 1))

    def _read_window(self) -> np.ndarray:
        """The window's pixels, GUI included. Blitted into a framebuffer of our own first:
        moderngl reads through colour attachment 0, which the window's default
        framebuffer does not have (GL_INVALID_OPERATION)."""
        size = self.wnd.buffer_size
        colour = self.ctx.renderbuffer(size, 4)
        copy = self.ctx.framebuffer([colour])
        try:
            self.ctx.copy_framebuffer(copy, self.wnd.fbo)
            data = copy.read(components=4, alignment=1)
        finally:
            copy.release()
            colour.release()
        rgba = np.frombuffer(data, dtype=np.uint8).reshape(size[1], size[0], 4)
        rgba = np.ascontiguousarray(np.flipud(rgba))
        rgba[..., 3] = 255
        return rgba

    # --- sessions kept across runs ----------------------------------------------------------------

    def _autosave(self, force: bool = False) -> None:
        """Keep ``last-session.json`` current, so even a crash loses little."""
        now = time.monotonic()
        if not force and (now - self._last_autosave < AUTOSAVE_SECONDS or not self._settled()):
            return
        self._last_autosave = now
        data = to_dict(self.settings)
        if data == self._autosaved:
            return
        try:
            save_session(self.settings, last_session_path())
        except OSError as error:
            if force:
                print(f"celviewer: the last session could not be saved ({error.strerror}).")
            return
        self._autosaved = data

    # --- actions -----------------------------------------------------------------------------

    def perform(self, action: str) -> None:
        """Run a shortcut or menu action."""
        message = apply_settings_action(self.settings, action,
                                        self.viewport.width / max(self.viewport.height, 1.0))
        if message is not None:
            topic = action.removesuffix("_thinner").removesuffix("_wider")
            self.messages.info(message, topic=topic)
            return
        selected = self.viewport_input.selected
        if action == "help":
            self.show_help = not self.show_help
        elif action == "toggle_gizmos":
            self.show_gizmos = not self.show_gizmos
        elif action == "toggle_panel":
            self.show_panel = not self.show_panel
        elif action == "delete_light" and selected is not None:
            self.remove_light(selected)
        elif action == "deselect":
            self.viewport_input.selected = None
            self.show_help = False
        elif action == "undo":
            self.undo()
        elif action == "redo":
            self.redo()
        elif action == "open_mesh":
            if self.dialogs.available:
                self.browse("mesh")
            else:
                self.panels.focus_open_field()
        elif action == "save_session":
            if self.session_path:
                self.save_session_file(self.session_path)
            else:
                self.panels.focus_session_field()
        elif action == "screenshot":
            self.request_screenshot()
        elif action == "quit":
            # End the loop; the window (and its GL context) closes after shutdown().
            self.wnd.is_closing = True

    # --- events (moderngl-window callbacks) --------------------------------------------------

    def _touch(self) -> None:
        self._last_input = time.monotonic()

    def on_key_event(self, key: Any, action: Any, modifiers: Any) -> None:
        self._touch()
        pressed = action == self.wnd.keys.ACTION_PRESS
        self.platform.key(key, pressed)
        if not pressed or self.platform.wants_text:
            return
        name = key_name(key)
        found = find_action(name, ctrl=bool(modifiers.ctrl), shift=bool(modifiers.shift))
        if found is not None:
            self.perform(found)

    def on_unicode_char_entered(self, char: str) -> None:
        self._touch()
        self.platform.text(char)

    def on_mouse_position_event(self, x: int, y: int, dx: int, dy: int) -> None:
        self._touch()
        self.platform.mouse_position(x, y)

    def on_mouse_press_event(self, x: int, y: int, button: int) -> None:
        self._touch()
        self.platform.mouse_position(x, y)
        self.platform.mouse_button(button, True)
        if self.platform.wants_mouse or not self.viewport.contains(x, y):
            return
        names = {self.wnd.mouse.left: "left", self.wnd.mouse.middle: "middle",
                 self.wnd.mouse.right: "right"}
        if button not in names or self.viewport_input.drag_mode is not None:
            return
        modifiers = self.wnd.modifiers
        self._drag_button = button
        self.viewport_input.press(self.settings, self.view(), self.viewport.local(x, y),
                                  names[button], shift=bool(modifiers.shift),
                                  ctrl=bool(modifiers.ctrl), gizmos=self.show_gizmos)

    def on_mouse_drag_event(self, x: int, y: int, dx: int, dy: int) -> None:
        self._touch()
        self.platform.mouse_position(x, y)
        if self.viewport_input.drag_mode is not None:
            self.viewport_input.move(self.settings, self.view(), self.viewport.local(x, y),
                                     ctrl=bool(self.wnd.modifiers.ctrl))

    def on_mouse_release_event(self, x: int, y: int, button: int) -> None:
        self._touch()
        self.platform.mouse_position(x, y)
        self.platform.mouse_button(button, False)
        if self.viewport_input.drag_mode is not None and button == self._drag_button:
            self.viewport_input.release()
            self._drag_button = None

    def on_mouse_scroll_event(self, x_offset: float, y_offset: float) -> None:
        self._touch()
        held = self.viewport_input.holding_light
        if self.platform.wants_mouse and not held:
            self.platform.mouse_wheel(x_offset, y_offset)
            return
        self.viewport_input.wheel(self.settings, y_offset)

    def on_files_dropped_event(self, x: int, y: int, paths: list[str]) -> None:
        self._touch()
        for path in paths[:1]:
            self.open_any(str(path))

    def on_resize(self, width: int, height: int) -> None:
        self._touch()

    def on_close(self) -> None:
        self._touch()

    # --- test hook -------------------------------------------------------------------------------

    def _write_test_state(self) -> None:
        error = self.ctx.error  # one glGetError per frame, only with the hook on
        if error != "GL_NO_ERROR":
            self.gl_errors += 1
            self.last_gl_error = error
        view = self.view()
        viewport = self.viewport
        handles = [[h.light, h.part, h.pixel[0] + viewport.x, h.pixel[1] + viewport.y]
                   for h in light_handles(self.settings.lights, view,
                                          self.viewport_input.selected)]
        drag = self.viewport_input.drag_mode
        state = {
            "frame": self._frames,
            "window": list(self.wnd.size),
            "viewport": [viewport.x, viewport.y, viewport.width, viewport.height],
            "mesh": self.mesh.name if self.mesh is not None else None,
            "mesh_path": self.settings.mesh.path,
            "loading": self.loader.busy,
            "loading_stage": self.loader.stage if self.loader.busy else None,
            "last_error": self.messages.last_error,
            "messages": [message.text for message in self.messages.visible()],
            "native_dialogs": self.dialogs.available,
            "typing": self.platform.wants_text,
            "open_field": self.panels.open_field.text,
            "last_screenshot": self.last_screenshot,
            "selected_light": self.viewport_input.selected,
            "dragging": drag.value if isinstance(drag, DragMode) else None,
            "light_handles": handles,
            "ramp_bars": list(self.panels.ramp_editor.bars_rect),
            "frame_ms": round(self.frame_ms, 2),
            "gl_errors": self.gl_errors,
            "last_gl_error": self.last_gl_error,
            "settings": to_dict(self.settings),
        }
        text = json.dumps(state)
        assert self._test_state_path is not None
        if text != self._test_state_written:
            atomic_write_text(self._test_state_path, text)
            self._test_state_written = text

    # --- shutdown ----------------------------------------------------------------------------

    def shutdown(self) -> None:
        """Keep the last state, then free GL and ImGui (before the context goes)."""
        self._autosave(force=True)
        self._release_scene_target()
        self.gizmos.release()
        self.renderer.release()
        self.imgui_renderer.release()
        implot.destroy_context()
        imgui.destroy_context()


def _window_size() -> tuple[int, int]:
    text = os.environ.get("CELVIEWER_WINDOW_SIZE")
    if not text:
        return DEFAULT_WINDOW_SIZE
    try:
        return parse_size(text)
    except ValueError as error:
        raise CelviewerError(f"CELVIEWER_WINDOW_SIZE: {error}.") from None


def run_viewer(settings: Settings, *, session_path: str | None = None) -> int:
    """Open the viewer on ``settings`` (``settings.mesh.path`` is loaded, None opens an
    empty scene) and run until the window closes. Returns the exit code."""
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
    app = ViewerApp(settings, session_path, ctx=window.ctx, wnd=window)
    try:
        app.run()
    finally:
        app.shutdown()
        window.close()
        window.destroy()
    return 0

