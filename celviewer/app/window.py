"""The viewer window: moderngl-window (pyglet) + Dear ImGui around the core renderer.

This module owns the window, the GL objects and the frame loop, and routes
events: to ImGui first, then to the viewport (``input.ViewportInput``) or the
action table (``actions``). The panels draw from the ``state.UiState`` it owns.
Everything a user changes lands in the settings tree, which the core renderer
reads every frame.

Environment variables:

- ``CELVIEWER_TEST_STATE=FILE``: the window tests' probe (``celviewer.app.probe``)
  writes a JSON of the window's state there after each frame.
- ``CELVIEWER_TRIANGLE_BUDGET=N``: meshes above N triangles get a simplified copy for
  moving frames (default ``core.geometry.simplify.TRIANGLE_BUDGET``; tests lower it).

Frames are drawn only when something changed (``app.redraw``); anything that changes the
picture without input calls :meth:`ViewerApp.request_redraw`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import moderngl
import moderngl_window
from imgui_bundle import imgui, implot

from celviewer import ASSETS_DIR
from celviewer.app import files, watch
from celviewer.app.actions import Actions
from celviewer.app.compare import CompareView, comparing, draw_compare_labels, saved_look_seen_now
from celviewer.app.config import RecentFiles, last_session_path
from celviewer.app.derived import DerivedWork
from celviewer.app.dialogs import FileDialogs, dialog_spec
from celviewer.app.gizmos import GizmoRenderer, build_gizmos
from celviewer.app.imgui_platform import ImGuiPlatform, create_imgui, key_name
from celviewer.app.imgui_renderer import ImGuiRenderer
from celviewer.app.input import BUTTON_NAMES, Viewport, ViewportInput, ViewportView
from celviewer.app.loader import LoadResult, MeshLoader, budget_from_environment, opened_summary
from celviewer.app.materials_panel import Thumbnails
from celviewer.app.messages import Messages
from celviewer.app.motion import MotionQuality
from celviewer.app.panels import draw_overlays, draw_panels
from celviewer.app.probe import TestProbe
from celviewer.app.ramp_editor import RampEditor
from celviewer.app.redraw import SPINNER_SECONDS, RedrawScheduler
from celviewer.app.screenshots import save_screenshot, screenshot_pixels
from celviewer.app.state import UiState
from celviewer.app.turntable import start_turntable, step_turntable
from celviewer.app.undo import UndoHistory, restore_snapshot, take_snapshot
from celviewer.app.uploads import MeshUploads
from celviewer.app.widgets import ui_scale
from celviewer.core.errors import CelviewerError
from celviewer.core.geometry.simplify import has_outline_data
from celviewer.core.render import camera as camera_math
from celviewer.core.render.renderer import Renderer
from celviewer.core.userfiles import resolved
from celviewer.options import MAX_LIGHTS, Light, MeshSettings, Settings, to_dict
from celviewer.session import save_session

if TYPE_CHECKING:
    from moderngl_window.context.pyglet.window import Window as PygletWindow
AUTOSAVE_SECONDS = 5.0
#: A native dialog runs on its own thread; its answer is looked for this often.
DIALOG_POLL_SECONDS = 0.1
#: A turntable's encoding thread is looked at this often, to report its file.
TURNTABLE_POLL_SECONDS = 0.1
#: A typed field's cursor blinks: frames at this interval while one has the keyboard.
TEXT_CURSOR_SECONDS = 0.5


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
                 watch: bool = False, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.wnd.exit_key = None  # Esc deselects; Ctrl+Q quits
        self.dialogs = FileDialogs()
        self.viewport_input = ViewportInput()
        self.redraw = RedrawScheduler()
        self.motion = MotionQuality()
        self.loader = MeshLoader(self.request_redraw, budget_from_environment(), spare=True)
        #: Smoothed normals and intersection lines, computed off this thread.
        self.derived = DerivedWork()
        self.messages = Messages()
        self.history = UndoHistory(take_snapshot(settings))
        ramp_browse = self._browse_ramp
        #: What the panels read and write; the settings tree is ``state.settings``.
        self.state = UiState(settings, self.messages, self.loader, RecentFiles.load(),
                             self.history, self.viewport_input,
                             RampEditor(lambda path: files.load_ramp_file(self.state, path),
                                        lambda path: files.save_ramp_file(self.state, path),
                                        ramp_browse),
                             self.dialogs.native, session_path=session_path)
        self.actions = Actions(self.state, self)
        self.state.watch.enabled = watch
        self.probe = TestProbe.from_environment()
        self.frames = 0
        self._shown_job: int | None = None
        #: The renderer holds a huge mesh's first picture (``LoadResult.preview``).
        self.previewing = False
        self.drawn_triangles: int | None = None
        self.loaded_at = 0.0  # when a load's result was last taken in, upload included (probe)
        self._scene_key: tuple | None = None
        self.viewport = Viewport(0, 0, *self.wnd.size)
        self._screenshot_requested = False
        self._drag_button: int | None = None
        self._pointer = (-1.0, -1.0)  # where it is now: ImGui's hover state is a frame old
        self._remembered_jobs: set[int] = set()
        #: Jobs whose mesh gets the first view and key light when it arrives.
        self._fresh_view_jobs: set[int] = set()
        #: The up axis the current mesh is turned for, and the one last asked of the loader.
        self._mesh_up = self._requested_up = settings.mesh.up
        self._last_autosave = time.monotonic()
        self._autosaved: dict[str, Any] | None = None

        # HiDPI: where the framebuffer is larger than the window (macOS) ImGui rasterises
        # at the framebuffer scale by itself; where the window is in device pixels with a
        # DPI scale (Windows, X11), scale the interface up. pyglet knows the DPI.
        create_imgui(max(getattr(self.wnd._window, "scale", 1.0) / self.pixel_ratio, 1.0))
        self.platform = ImGuiPlatform(self.wnd)
        self.imgui_renderer = ImGuiRenderer(self.ctx)
        self.thumbnails = self.state.thumbnails = Thumbnails(self.ctx, self.imgui_renderer.images)
        self.renderer = Renderer(self.ctx)
        self.uploads = MeshUploads(self.ctx)
        self.gizmos = GizmoRenderer(self.ctx)
        self.compare = CompareView(self.ctx)
        self._scene_colour: moderngl.Renderbuffer | None = None
        self._scene_depth: moderngl.Renderbuffer | None = None
        self._scene_framebuffer: moderngl.Framebuffer | None = None

        if settings.mesh.path:
            # A mesh named on the command line is worth remembering; the bundled scene is not.
            bundled = resolved(settings.mesh.path).is_relative_to(ASSETS_DIR)
            self.open_mesh(settings.mesh.path, settings.mesh.texture, remember=not bundled,
                           keep_view=True)
        self._update_title()

    @property
    def settings(self) -> Settings:
        """The settings tree every control edits (a loaded session replaces it)."""
        return self.state.settings

    @settings.setter
    def settings(self, settings: Settings) -> None:
        self.state.settings = settings

    # --- the loop ----------------------------------------------------------------------------

    def run_loop(self) -> None:
        """Draw a frame whenever one is due (``redraw``), and block on events between."""
        window, state = self.wnd, self.state
        previous = time.monotonic()
        while not window.is_closing:
            started = time.monotonic()
            self.render_frame(started - previous)
            if not window.is_closing:
                window._window.flip()  # swap_buffers() would also pump events: the wait does that
            previous = started
            spent = (time.monotonic() - started) * 1000.0
            state.frame_ms = spent if self.frames < 2 else 0.9 * state.frame_ms + 0.1 * spent
            self.frames += 1
            self.redraw.frame_drawn(started)
            self._schedule_animations()
            self.redraw.wait(started, window._window.dispatch_events, lambda: window.is_closing)

    def request_redraw(self, delay: float = 0.0) -> None:
        """Draw a frame soon: for anything that changes what the window shows without input
        (a file watcher, a loader thread). Safe from any thread."""
        self.redraw.request(delay)

    def _schedule_animations(self) -> None:
        """Frames that something on screen needs without input: the spinner, a message
        expiring, a native dialog's answer, a text cursor, a wheel zoom's full frame (the
        autosave's frame is asked for with each input, in ``_touch``)."""
        if self.loader.busy or self.derived.busy:  # the derived work: to show its result
            self.redraw.request(SPINNER_SECONDS)
        if self.dialogs.busy:
            self.redraw.request(DIALOG_POLL_SECONDS)
        fade = self.messages.next_change()
        if fade is not None:
            self.redraw.request(fade)
        if self.platform.wants_text:
            self.redraw.request(TEXT_CURSOR_SECONDS)  # the text cursor blinks
        restore = self.motion.restore_in()
        if restore is not None:
            self.redraw.request(restore)
        if self._turntable_busy():  # a frame of it per window frame; then the encoding's end
            run = self.state.turntable
            self.redraw.request(0.0 if run.status == "rendering" else TURNTABLE_POLL_SECONDS)
        if self.state.watch.enabled:
            self.redraw.request(watch.POLL_SECONDS)  # the mesh's files are polled in frames

    def render_frame(self, delta_time: float) -> None:
        self._poll_loader()
        self.derived.update(self.state.mesh, self.settings)
        self._poll_reduced()
        self._sync_up_axis()
        self._reload_if_changed()
        self.platform.new_frame(delta_time)
        imgui.new_frame()
        self.viewport = draw_panels(self.state, self.actions)
        self._poll_dialogs()  # inside the frame: the in-window browser draws here
        self._draw_scene()
        draw_overlays(self.state, self.viewport)
        draw_compare_labels(self.state, self.viewport)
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
        if self._screenshot_requested and not self.previewing:  # always the full mesh
            self._screenshot_requested = False
            self._take_screenshot()
        self._step_turntable()
        self._record_history()
        self._autosave()
        if self.probe is not None:
            self.probe.frame_drawn(self)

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
        # While the camera or a light moves: no MSAA and, above the triangle budget, the
        # simplified copy; the first frame after the release is the full one again.
        # A screenshot's frame is always a full one (it may include this frame's pixels).
        moving = not self._settled() and not self._screenshot_requested
        quality = self.motion.frame(self.settings, self.renderer, moving=moving,
                                    outlines=not self.previewing)
        self.state.reduced_frame = quality.label
        settings = quality.settings
        # Nothing changed since the last frame: the framebuffer still holds the picture.
        # Idle frames and GUI-only redraws then cost no scene work at all.
        state = self.state
        saved = state.compare_saved
        compare = saved_look_seen_now(saved, settings) if saved and comparing(state) else None
        scene_key = (size, repr(settings), self.renderer.mesh_generation, self.derived.generation,
                     self.state.show_gizmos, self.viewport_input.selected, ui_scale(),
                     quality.reduced_mesh, quality.fxaa, quality.analytic,
                     repr(compare), state.compare_mode, state.compare_split)
        if scene_key == self._scene_key:
            return
        self._scene_key = scene_key
        try:
            if compare is None:
                started = time.perf_counter()
                self.renderer.render(target, settings, size, reduced=quality.reduced_mesh,
                                     fxaa=quality.fxaa, analytic=quality.analytic)
                if quality.moving:  # its time picks the copy the next moving frames draw
                    self.ctx.finish()
                    self.motion.drawn(self.renderer, quality.reduced_mesh,
                                      time.perf_counter() - started)
            else:  # the two looks side by side: the full mesh, without reductions
                self.compare.render(self.renderer, target, settings, compare, size,
                                    state.compare_mode, state.compare_split)
            drawn = self.renderer.copy_mesh(quality.reduced_mesh) \
                if quality.reduced_mesh and compare is None else self.renderer.mesh
            self.drawn_triangles = drawn.triangle_count if drawn is not None else None
        except CelviewerError as error:
            self.messages.error(str(error))
        # side by side, the gizmos would stand over the wrong half
        if self.state.show_gizmos and not (compare and state.compare_mode == "side by side"):
            view = self.view()
            batch = build_gizmos(self.settings.lights, view, self.viewport_input.selected,
                                 ui_scale())
            self.gizmos.draw(target, batch, view.size)

    # --- meshes ----------------------------------------------------------------------------------

    def open_mesh(self, path: str, texture: str | None = None, *, remember: bool = True,
                  keep_view: bool = False) -> None:
        """Load ``path`` on the worker thread (the current mesh stays until it is ready, or for
        good if it fails); unless ``keep_view``, it arrives in the first view and key light."""
        up = self._requested_up = self.settings.mesh.up
        job = self.loader.open(str(Path(path).expanduser()), texture,
                               self.settings.mesh.crease_angle, up)
        if remember:
            self._remembered_jobs.add(job.number)
        if not keep_view:
            self._fresh_view_jobs.add(job.number)

    def attach_texture(self, texture: str) -> None:
        if self.state.mesh is None or not self.settings.mesh.path:
            self.messages.error("Open a mesh with UVs first, then attach a texture to it.")
            return
        self.open_mesh(self.settings.mesh.path, str(Path(texture).expanduser()), remember=False,
                       keep_view=True)

    def set_crease_angle(self, angle: float) -> None:
        if self.state.mesh is None:
            self.settings.mesh.crease_angle = angle
            return
        self.loader.rebuild(self.state.mesh.source, angle, self._mesh_up)

    def _reload_if_changed(self) -> None:
        """--watch: the mesh or its texture changed on disk; read it again, the look stays."""
        path = self.settings.mesh.path
        if self.loader.busy or self.state.mesh is None or not path:
            return
        if self.state.watch.poll():
            self.messages.info(f"{Path(path).name} changed on disk: reloading", topic="mesh")
            self.open_mesh(path, self.settings.mesh.texture, remember=False, keep_view=True)

    def _sync_up_axis(self) -> None:
        """Turn the mesh when ``mesh.up`` changed (View panel, undo, a session)."""
        up = self.settings.mesh.up
        if up == self._requested_up:
            return
        self._requested_up = up
        if self.state.mesh is not None:
            self.loader.reorient(self.state.mesh.source, self._mesh_up, up,
                                 self.settings.mesh.crease_angle)

    def _poll_loader(self) -> None:
        result = self.loader.poll(self.uploads.ready)
        if result is not None:
            self._finish_load(result)
            self.loaded_at = time.perf_counter()

    def _show_preview(self, result: LoadResult) -> None:
        """A huge mesh's first picture (no outlines) until the full build lands."""
        try:
            self.renderer.set_mesh(result.mesh)
        except CelviewerError:
            return  # the full mesh will say what went wrong
        self.previewing = True

    def _drop_preview(self) -> None:
        try:
            self.renderer.set_mesh(self.state.mesh)
        except CelviewerError:
            self.renderer.set_mesh(None)

    def _poll_reduced(self) -> None:
        reduced = self.loader.poll_reduced()
        if reduced is not None and reduced[0] == self._shown_job:
            self.renderer.set_reduced_mesh(reduced[1], reduced[2])

    def _finish_load(self, result: LoadResult) -> None:
        job = result.job
        if result.preview:
            self._show_preview(result)
            return
        if self.previewing:  # the full mesh or an error replaces the first picture
            self.previewing = False
            if result.mesh is None:
                self._drop_preview()
        if result.mesh is None:
            self._requested_up = self._mesh_up  # the up axis goes back to the mesh's own
            self.messages.error(result.error or f"{job.name}: could not be loaded.")
            if self.state.mesh is None:
                self.settings.mesh = MeshSettings(crease_angle=self.settings.mesh.crease_angle)
            self._update_title()
            return
        mesh = result.mesh
        try:
            self.uploads.set_mesh(self.renderer, mesh)  # the current mesh stays if it fails
        except CelviewerError as error:
            self.messages.error(str(error))
            if not has_outline_data(self.renderer.mesh or mesh):
                self._drop_preview()
            self._update_title()
            return
        self.state.mesh = mesh
        self._shown_job = job.number
        self.settings.mesh.crease_angle = job.crease_angle
        self._mesh_up = job.up
        self.messages.clear_errors()  # whatever failed before has been replaced
        if job.kind == "crease":
            self.messages.info(f"Normals rebuilt at a {job.crease_angle:g} degree crease angle",
                               topic="mesh")
            return
        if job.kind == "up":
            self.messages.info(f"Turned the model: its {job.up} axis is up", topic="mesh")
            return
        if job.number in self._fresh_view_jobs:
            self._fresh_view_jobs.discard(job.number)
            camera = self.settings.camera
            camera_math.reset(camera, self.aspect())
            self.settings.lights = [Light(vector=camera_math.key_light_vector(camera))]
            self.viewport_input.selected = None
        self.settings.mesh.path = str(Path(job.path).resolve())
        self.settings.mesh.texture = str(Path(job.texture).resolve()) if job.texture else None
        self.state.watch.track(watch.mesh_files(self.settings.mesh.path,
                                                self.settings.mesh.texture,
                                                mesh.source.texture_name))
        if job.number in self._remembered_jobs:
            self._remembered_jobs.discard(job.number)
            self._remember(job.path)
        for warning in [*mesh.source.warnings, *self.renderer.warnings]:
            self.messages.info(warning)
        self.renderer.warnings.clear()
        self.messages.info(opened_summary(mesh, self.settings.shading.mode), topic="mesh")
        self._update_title()

    def _remember(self, path: str) -> None:
        self.state.recent.add(path)
        try:
            self.state.recent.save()
        except OSError as error:
            self.messages.info(self.state.recent.save_problem(error), topic=RecentFiles.TOPIC)

    def _update_title(self) -> None:
        name = self.state.mesh.name if self.state.mesh is not None else "no mesh"
        self.wnd.title = f"celviewer - {name}"

    # --- native dialogs -----------------------------------------------------------------------

    def _poll_dialogs(self) -> None:
        answer = self.dialogs.poll()
        if answer is None:
            return
        purpose, path = answer
        state = self.state
        handlers: dict[str, Callable[[str], None]] = {
            "mesh": self.open_mesh, "texture": self.attach_texture,
            "ramp_load": partial(files.load_ramp_file, state),
            "ramp_save": partial(files.save_ramp_file, state),
            "session_load": partial(files.load_session_file, state, self),
            "session_save": partial(files.save_session_file, state),
            "look_load": partial(files.load_look_file, state),
            "look_save": partial(files.save_look_file, state),
            "screenshot_folder": state.set_screenshot_folder,
        }
        handlers[purpose](path)

    def _browse_ramp(self, which: str) -> None:
        self.browse("ramp_load" if which == "load" else "ramp_save")

    def browse(self, purpose: str) -> None:
        """Open the native dialog for ``purpose`` (see ``_poll_dialogs``)."""
        self.dialogs.open(purpose, *dialog_spec(purpose))

    # --- lights ----------------------------------------------------------------------------------

    def add_light(self, kind: str) -> None:
        if len(self.settings.lights) >= MAX_LIGHTS:
            self.messages.error(f"A scene holds at most {MAX_LIGHTS} lights.")
            return
        if kind == "point":
            view = self.view()
            position = view.camera.target + view.up * 0.6 - view.forward * 0.6 + view.right * 0.6
            x, y, z = (float(v) for v in position)
            light = Light(kind="point", vector=(x, y, z), radius=1.5)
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
        mesh, export = self.state.mesh, self.settings.export
        try:
            rgba, transparent = screenshot_pixels(
                self.ctx, self.wnd, self.renderer, self.settings, mesh,
                self.state.screenshot_at_window_size, self._viewport_pixels())
            stem = Path(mesh.name).stem if mesh is not None else "celviewer"
            path = save_screenshot(rgba, export.folder, stem, keep_alpha=transparent)
        except (CelviewerError, moderngl.Error) as error:
            self.messages.error(f"The screenshot failed: {error}")
            return
        except OSError as error:
            self.messages.error("The screenshot was not saved: "
                                f"{files.write_failure(export.folder, error)}")
            return
        self.state.last_screenshot = str(path)
        height, width = rgba.shape[:2]
        self.messages.info(f"Saved screenshot {path} ({width}x{height})")

    # --- turntable ---------------------------------------------------------------------------

    def _turntable_busy(self) -> bool:
        run = self.state.turntable
        return run is not None and run.busy

    def start_turntable(self) -> None:
        if self.state.mesh is not None and not self._turntable_busy():
            size = self._viewport_pixels() if self.state.screenshot_at_window_size else \
                self.settings.export.size
            start_turntable(self.state, size)

    def cancel_turntable(self) -> None:
        if self._turntable_busy():
            self.state.turntable.cancel()
            self.messages.info("Turntable cancelled; nothing was written")

    def _step_turntable(self) -> None:
        step_turntable(self.state, self.renderer)

    def _viewport_pixels(self) -> tuple[int, int]:
        ratio = self.pixel_ratio
        return (max(round(self.viewport.width * ratio), 1),
                max(round(self.viewport.height * ratio), 1))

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
                print(f"celviewer: {files.write_failure(last_session_path(), error)}")
            return
        self._autosaved = data

    # --- commands the actions and panels call (``actions.Commands``) ----------------------------

    def aspect(self) -> float:
        return self.viewport.width / max(self.viewport.height, 1.0)

    def quit(self) -> None:
        # End the loop; the window (and its GL context) closes after shutdown().
        self.wnd.is_closing = True

    # --- events (moderngl-window callbacks) --------------------------------------------------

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
        self._pointer = (x, y)
        self.platform.mouse_position(x, y)

    def on_mouse_press_event(self, x: int, y: int, button: int) -> None:
        self._touch()
        self._pointer = (x, y)
        self.platform.mouse_position(x, y)
        self.platform.mouse_button(button, True)
        if self.platform.wants_mouse or not self.viewport.contains(x, y):
            return
        if button not in BUTTON_NAMES or self.viewport_input.drag_mode is not None:
            return
        modifiers = self.wnd.modifiers
        self._drag_button = button
        self.viewport_input.press(self.settings, self.view(), self.viewport.local(x, y),
                                  BUTTON_NAMES[button], shift=bool(modifiers.shift),
                                  ctrl=bool(modifiers.ctrl), gizmos=self.state.show_gizmos)

    def on_mouse_drag_event(self, x: int, y: int, dx: int, dy: int) -> None:
        self._touch()
        self._pointer = (x, y)
        self.platform.mouse_position(x, y)
        if self.viewport_input.drag_mode is not None:
            self.viewport_input.move(self.settings, self.view(), self.viewport.local(x, y),
                                     ctrl=bool(self.wnd.modifiers.ctrl))

    def on_mouse_release_event(self, x: int, y: int, button: int) -> None:
        self._touch()
        self._pointer = (x, y)
        self.platform.mouse_position(x, y)
        self.platform.mouse_button(button, False)
        if self.viewport_input.drag_mode is not None and button == self._drag_button:
            self.viewport_input.release()
            self._drag_button = None

    def on_mouse_scroll_event(self, x_offset: float, y_offset: float) -> None:
        self._touch()
        held = self.viewport_input.holding_light
        # Decided by where the pointer is now: ImGui's hover state is a frame old, so a notch
        # right after the pointer crossed into the panel (or out of it) went the wrong way.
        # Over the viewport only an open menu or combo list takes the wheel.
        popup = imgui.is_popup_open("", imgui.PopupFlags_.any_popup)
        over_gui = popup or not self.viewport.contains(*self._pointer)
        if over_gui and not held:
            self.platform.mouse_wheel(x_offset, y_offset)
            return
        self.viewport_input.wheel(self.settings, y_offset)
        self.motion.wheel_turned()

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
        self._autosave(force=True)
        self.loader.shutdown()
        self._release_scene_target()
        self.gizmos.release()
        self.compare.release()
        self.renderer.release()
        self.thumbnails.release()
        self.imgui_renderer.release()
        implot.destroy_context()
        imgui.destroy_context()

