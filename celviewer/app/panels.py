"""The ImGui panels: menu bar, side panel, and the overlays on the viewport
(messages, loading spinner, help, light labels).

Every widget edits ``app.settings`` in place or calls one of the app's actions;
nothing here draws the scene.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from imgui_bundle import imgui

from celviewer.app.input import (
    MAX_LIGHT_RADIUS,
    MAX_OUTLINE_WIDTH,
    MIN_LIGHT_RADIUS,
    MOUSE_HELP,
    Viewport,
    light_handles,
    shortcut_help,
)
from celviewer.app.ramp_editor import RampEditor
from celviewer.app.widgets import (
    PathField,
    choice_row,
    colour_edit,
    drag_float,
    drag_vector,
    section_header,
    slider_float,
    tooltip,
    ui_scale,
)
from celviewer.core.render.camera import MAX_DISTANCE, MIN_DISTANCE
from celviewer.options import MAX_LIGHTS, LightKind

if TYPE_CHECKING:
    from celviewer.app.window import ViewerApp

# Pixels at 100 % display scale.
PANEL_MIN_WIDTH = 300.0
PANEL_DEFAULT_WIDTH = 360.0
ERROR_COLOUR = (0.62, 0.1, 0.1, 0.94)
INFO_COLOUR = (0.1, 0.1, 0.12, 0.88)
_FIXED = (imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_collapse
          | imgui.WindowFlags_.no_saved_settings)
_OVERLAY = (imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.always_auto_resize
            | imgui.WindowFlags_.no_saved_settings | imgui.WindowFlags_.no_focus_on_appearing
            | imgui.WindowFlags_.no_nav | imgui.WindowFlags_.no_move)


class Panels:
    """Draws the GUI for one :class:`ViewerApp` each frame."""

    def __init__(self, app: ViewerApp) -> None:
        self.app = app
        self.panel_width = PANEL_DEFAULT_WIDTH * ui_scale()
        self.open_field = PathField("open_mesh", "mesh, texture, ramp or session file")
        self.texture_field = PathField("texture", "texture image for a mesh with UVs")
        self.session_field = PathField("session", "session.json")
        self.screenshot_folder = PathField("screenshot_folder", "folder",
                                           app.settings.export.folder)
        self.ramp_editor = RampEditor(app.load_ramp_file, app.save_ramp_file,
                                      self._browse_ramp if app.dialogs.available else None)
        self._open_section: str | None = None
        self._crease_edit: float | None = None

    def _browse_ramp(self, which: str) -> None:
        self.app.browse("ramp_load" if which == "load" else "ramp_save")

    def focus_open_field(self) -> None:
        """Ctrl+O without a native dialog: type the path instead."""
        self.show_panel_section("File")
        self.open_field.focus_requested = True

    def focus_session_field(self) -> None:
        self.show_panel_section("Session")
        self.session_field.focus_requested = True

    def show_panel_section(self, name: str) -> None:
        self.app.show_panel = True
        self._open_section = name

    # --- layout -----------------------------------------------------------------------------------

    def draw(self) -> Viewport:
        """Menu bar and side panel; returns the rectangle left for the scene."""
        width, height = imgui.get_io().display_size
        top = self._draw_menu_bar()
        right = width
        if self.app.show_panel:
            right = width - self._draw_side_panel(top, width, height)
        return Viewport(0.0, top, max(right, 1.0), max(height - top, 1.0))

    def _draw_menu_bar(self) -> float:
        app = self.app
        if not imgui.begin_main_menu_bar():
            return 0.0
        if imgui.begin_menu("File"):
            if imgui.menu_item("Open mesh...", "Ctrl+O", False)[0]:
                app.perform("open_mesh")
            if imgui.begin_menu("Open recent", bool(app.recent.paths)):
                for path in app.recent.paths:
                    if imgui.menu_item(Path(path).name, "", False)[0]:
                        app.open_mesh(path)
                    tooltip(path)
                imgui.end_menu()
            if imgui.menu_item("Attach texture...", "", False, app.mesh is not None)[0]:
                self._browse_or_focus("texture", self.texture_field, "File")
            imgui.separator()
            if imgui.menu_item("Load session...", "", False)[0]:
                self._browse_or_focus("session_load", self.session_field, "Session")
            if imgui.menu_item("Save session", "Ctrl+S", False)[0]:
                app.perform("save_session")
            if imgui.menu_item("Save session as...", "", False)[0]:
                self._browse_or_focus("session_save", self.session_field, "Session")
            if imgui.menu_item("Restore last session", "", False)[0]:
                app.restore_last_session()
            imgui.separator()
            if imgui.menu_item("Screenshot", "F12", False)[0]:
                app.request_screenshot()
            imgui.separator()
            if imgui.menu_item("Quit", "Ctrl+Q", False)[0]:
                app.perform("quit")
            imgui.end_menu()
        if imgui.begin_menu("Edit"):
            undo, redo = app.history.undo_label, app.history.redo_label
            if imgui.menu_item(f"Undo {undo or ''}".strip(), "Ctrl+Z", False, undo is not None)[0]:
                app.undo()
            if imgui.menu_item(f"Redo {redo or ''}".strip(), "Ctrl+Shift+Z", False,
                               redo is not None)[0]:
                app.redo()
            imgui.end_menu()
        if imgui.begin_menu("View"):
            for label, action, keys in (("Frame the mesh", "frame", "F"),
                                        ("Reset the camera", "reset_view", "Home"),
                                        ("Perspective / orthographic", "toggle_projection",
                                         "Numpad 5")):
                if imgui.menu_item(label, keys, False)[0]:
                    app.perform(action)
            if imgui.menu_item("Light gizmos", "G", app.show_gizmos)[0]:
                app.perform("toggle_gizmos")
            if imgui.menu_item("Side panel", "H", app.show_panel)[0]:
                app.perform("toggle_panel")
            imgui.end_menu()
        if imgui.begin_menu("Help"):
            if imgui.menu_item("Shortcuts", "F1", app.show_help)[0]:
                app.perform("help")
            imgui.end_menu()
        status = f"{app.frame_ms:5.1f} ms/frame"
        if app.mesh is not None:
            status = f"{app.mesh.name}  {app.mesh.triangle_count:,} triangles   {status}"
        imgui.same_line(max(imgui.get_window_width() - imgui.calc_text_size(status).x - 16, 0))
        imgui.text_disabled(status)
        height = imgui.get_window_height()
        imgui.end_main_menu_bar()
        return height

    def _browse_or_focus(self, purpose: str, field: PathField, section: str) -> None:
        if self.app.dialogs.available:
            self.app.browse(purpose)
        else:
            self.show_panel_section(section)
            field.focus_requested = True

    def _draw_side_panel(self, top: float, width: float, height: float) -> float:
        panel_height = max(height - top, 1.0)
        imgui.set_next_window_pos((width - self.panel_width, top))
        imgui.set_next_window_size((self.panel_width, panel_height))
        minimum = PANEL_MIN_WIDTH * ui_scale()
        imgui.set_next_window_size_constraints((minimum, panel_height),
                                               (max(width * 0.7, minimum), panel_height))
        flags = _FIXED | imgui.WindowFlags_.no_title_bar
        if imgui.begin("celviewer##panel", None, flags)[0]:
            self._section("File", self._draw_file_section)
            self._section("Ramp", self._draw_ramp_section, open_by_default=True)
            self._section("Shading", self._draw_shading_section, open_by_default=True)
            self._section("Lights", self._draw_lights_section, open_by_default=True)
            self._section("Outline", self._draw_outline_section, open_by_default=True)
            self._section("View", self._draw_view_section)
            self._section("Screenshot", self._draw_screenshot_section)
            self._section("Session", self._draw_session_section)
        self.panel_width = imgui.get_window_width()
        imgui.end()
        return self.panel_width

    def _section(self, name: str, draw: Callable[[], None], *,
                 open_by_default: bool = False) -> None:
        if self._open_section == name:
            imgui.set_next_item_open(True)
            imgui.set_scroll_here_y()
            self._open_section = None
        if section_header(name, open_by_default=open_by_default):
            imgui.push_id(name)
            draw()
            imgui.pop_id()
            imgui.spacing()

    # --- sections -------------------------------------------------------------------------------

    def _draw_file_section(self) -> None:
        app = self.app
        browse = app.dialogs.available
        action = self.open_field.draw(("Open",), browse)
        if action == "Open":
            app.open_any(self.open_field.path)
        elif action == "browse":
            app.browse("mesh")
        if app.recent.paths:
            imgui.text_disabled("Recent")
            for path in app.recent.paths[:6]:
                clicked = imgui.selectable(f"{Path(path).name}##{path}", False)[0]
                tooltip(path)
                if clicked:
                    app.open_mesh(path)
        mesh = app.mesh
        imgui.separator()
        if mesh is None:
            imgui.text_disabled("No mesh. Drop a file on the window or open one above.")
            return
        uvs = "with UVs" if mesh.uvs is not None else "no UVs"
        texture = app.settings.mesh.texture or mesh.source.texture_name
        imgui.text(f"{mesh.name}: {mesh.triangle_count:,} triangles, {uvs}")
        imgui.text_disabled(f"texture: {Path(texture).name if texture else 'none'}")
        if mesh.uvs is not None:
            action = self.texture_field.draw(("Attach",), browse)
            if action == "Attach":
                app.attach_texture(self.texture_field.path)
            elif action == "browse":
                app.browse("texture")
        value = self._crease_edit if self._crease_edit is not None else \
            app.settings.mesh.crease_angle
        value = slider_float("crease angle", value, 0.0, 180.0, "%.0f deg")
        tooltip("Split normals at edges sharper than this, so hard edges stay hard "
                "(0 turns it off). Rebuilt in the background.")
        self._crease_edit = value
        if imgui.is_item_deactivated_after_edit():
            app.set_crease_angle(float(value))
        if not imgui.is_item_active():
            self._crease_edit = None

    def _draw_ramp_section(self) -> None:
        self.ramp_editor.draw(self.app.settings)

    def _draw_shading_section(self) -> None:
        shading = self.app.settings.shading
        shading.mode = choice_row("mode", shading.mode, ("flat", "cel", "textured"))
        if shading.mode == "textured" and (self.app.mesh is None or
                                           self.app.mesh.texture is None):
            imgui.text_colored(imgui.ImVec4(1.0, 0.75, 0.3, 1.0),
                               "no texture on this mesh: drawn as cel")
        shading.lighting = choice_row("lighting", shading.lighting, ("pixel", "vertex"),
                                      ("per pixel", "per vertex"))
        shading.combine = choice_row("lights", shading.combine, ("max", "sum"),
                                     ("brightest", "sum"))
        tooltip("Several lights: the brightest wins (article 6), or sum then quantise once")
        shading.base_color = colour_edit("base colour", shading.base_color)

    def _draw_lights_section(self) -> None:
        app = self.app
        lights = app.settings.lights
        full = len(lights) >= MAX_LIGHTS
        imgui.begin_disabled(full)
        if imgui.button("+ directional"):
            app.add_light("directional")
        imgui.same_line()
        if imgui.button("+ point"):
            app.add_light("point")
        imgui.end_disabled()
        if not lights:
            imgui.text_disabled("No lights: everything is in the darkest band.")
        remove: int | None = None
        for index, light in enumerate(lights):
            imgui.push_id(f"light{index}")
            selected = app.viewport_input.selected == index
            _, light.enabled = imgui.checkbox("##on", light.enabled)
            tooltip("On / off")
            imgui.same_line()
            label = f"{index + 1}  {'point' if light.kind == 'point' else 'directional'}"
            if imgui.selectable(label, selected, 0,
                                (imgui.get_content_region_avail().x - 30, 0))[0]:
                app.viewport_input.selected = None if selected else index
            imgui.same_line()
            if imgui.small_button("x"):
                remove = index
            tooltip("Remove this light")
            if selected:
                imgui.indent()
                kinds: tuple[LightKind, ...] = ("directional", "point")
                changed, kind_index = imgui.combo("kind", kinds.index(light.kind), list(kinds))
                if changed:
                    light.kind = kinds[kind_index]
                name = "position" if light.kind == "point" else "toward light"
                light.vector = drag_vector(name, light.vector, 0.01, -20.0, 20.0)
                if light.kind == "directional":
                    if not any(light.vector):
                        light.vector = (0.0, 0.0, 1.0)
                    if imgui.small_button("normalise"):
                        x, y, z = light.vector
                        length = math.sqrt(x * x + y * y + z * z)
                        light.vector = (x / length, y / length, z / length)
                else:
                    light.radius = max(drag_float("radius", light.radius, 0.01, MIN_LIGHT_RADIUS,
                                                  MAX_LIGHT_RADIUS),
                                       MIN_LIGHT_RADIUS)
                imgui.unindent()
            imgui.pop_id()
        if remove is not None:
            app.remove_light(remove)

    def _draw_outline_section(self) -> None:
        outline = self.app.settings.outline
        _, outline.enabled = imgui.checkbox("outline (O)", outline.enabled)
        imgui.same_line()
        imgui.set_next_item_width(imgui.get_content_region_avail().x * 0.6)
        outline.width = slider_float("px ([ ])", outline.width, 0.0, MAX_OUTLINE_WIDTH, "%.1f")
        outline.color = colour_edit("outline colour", outline.color, alpha=True)
        outline.method = choice_row("method", outline.method,
                                    ("backface", "silhouette", "hull"))
        if outline.method == "hull":
            outline.hull_units = choice_row("hull width in", outline.hull_units,
                                            ("screen", "world"), ("pixels", "world units"))
            if outline.hull_units == "world":
                outline.hull_world_width = slider_float("hull width", outline.hull_world_width,
                                                        0.0, 0.1, "%.4f")

    def _draw_view_section(self) -> None:
        app = self.app
        view, cam = app.settings.view, app.settings.camera
        view.background = colour_edit("background", view.background)
        options = (0, 2, 4)
        current = options.index(view.msaa) if view.msaa in options else 0
        changed, picked = imgui.combo("MSAA", current, ["off", "2x", "4x"])
        if changed:
            view.msaa = options[picked]
        cam.projection = choice_row("projection", cam.projection,
                                    ("perspective", "orthographic"))
        cam.fov = slider_float("field of view", cam.fov, 10.0, 100.0, "%.0f deg")
        cam.azimuth = drag_float("azimuth", cam.azimuth, 0.5, -180.0, 180.0, "%.1f")
        cam.elevation = drag_float("elevation", cam.elevation, 0.5, -89.9, 89.9, "%.1f")
        cam.distance = drag_float("distance", cam.distance, 0.01, MIN_DISTANCE, MAX_DISTANCE,
                                  "%.2f")
        if imgui.button("Frame (F)"):
            app.perform("frame")
        imgui.same_line()
        if imgui.button("Reset (Home)"):
            app.perform("reset_view")
        imgui.same_line()
        _, app.show_gizmos = imgui.checkbox("gizmos (G)", app.show_gizmos)

    def _draw_screenshot_section(self) -> None:
        app = self.app
        export = app.settings.export
        imgui.text("folder")
        imgui.same_line()
        action = self.screenshot_folder.draw(("Set",), app.dialogs.available)
        if action == "Set":
            export.folder = self.screenshot_folder.path
        elif action == "browse":
            app.browse("screenshot_folder")
        imgui.text_disabled(f"saving into {Path(export.folder).expanduser().resolve()}")
        if imgui.radio_button("window size", app.screenshot_at_window_size):
            app.screenshot_at_window_size = True
        imgui.same_line()
        if imgui.radio_button("chosen size", not app.screenshot_at_window_size):
            app.screenshot_at_window_size = False
        if app.screenshot_at_window_size:
            _, export.include_gui = imgui.checkbox("include the interface", export.include_gui)
        else:
            changed, size = imgui.input_int2("size (px)", list(export.size))
            if changed:
                export.size = (int(np.clip(size[0], 1, 16384)), int(np.clip(size[1], 1, 16384)))
            tooltip("Rendered offscreen at exactly this size, not scaled from the window")
        imgui.begin_disabled(app.screenshot_at_window_size and export.include_gui)
        _, app.settings.view.transparent = imgui.checkbox("transparent background",
                                                          app.settings.view.transparent)
        imgui.end_disabled()
        if imgui.button("Take screenshot (F12)"):
            app.request_screenshot()
        if app.last_screenshot:
            imgui.text_wrapped(f"last: {app.last_screenshot}")

    def _draw_session_section(self) -> None:
        app = self.app
        if app.session_path:
            imgui.text_wrapped(f"session: {app.session_path}")
        action = self.session_field.draw(("Load", "Save"), app.dialogs.available)
        if action == "Load":
            app.load_session_file(self.session_field.path)
        elif action == "Save":
            app.save_session_file(self.session_field.path)
        elif action == "browse":
            imgui.open_popup("session_browse")
        if imgui.begin_popup("session_browse"):
            if imgui.selectable("Load a session...", False)[0]:
                app.browse("session_load")
            if imgui.selectable("Save the session as...", False)[0]:
                app.browse("session_save")
            imgui.end_popup()
        if imgui.button("Restore last session"):
            app.restore_last_session()
        tooltip("The state the viewer had when it last closed")

    # --- overlays ---------------------------------------------------------------------------------

    def draw_overlays(self, viewport: Viewport) -> None:
        self._draw_light_labels(viewport)
        self._draw_messages(viewport)
        self._draw_loading(viewport)
        if self.app.mesh is None and not self.app.loader.busy:
            self._centre_text(viewport, "Drop a mesh on the window, or press Ctrl+O")
        if self.app.show_help:
            self._draw_help()

    def _draw_light_labels(self, viewport: Viewport) -> None:
        app = self.app
        if not app.show_gizmos:
            return
        draw = imgui.get_background_draw_list()
        for handle in light_handles(app.settings.lights, app.view(), app.viewport_input.selected):
            if handle.part == "radius":
                continue
            scale = ui_scale()
            x = handle.pixel[0] + viewport.x + 9 * scale
            y = handle.pixel[1] + viewport.y - 20 * scale
            text = str(handle.light + 1)
            draw.add_text((x + 1, y + 1), imgui.get_color_u32(imgui.ImVec4(0, 0, 0, 0.8)), text)
            draw.add_text((x, y), imgui.get_color_u32(imgui.ImVec4(1, 1, 1, 1)), text)

    def _draw_messages(self, viewport: Viewport) -> None:
        y = viewport.y + 10
        wrap = min(viewport.width - 40, 560 * ui_scale())
        for number, message in enumerate(self.app.messages.visible()):
            error = message.level == "error"
            imgui.set_next_window_pos((viewport.x + viewport.width / 2, y), 0, (0.5, 0.0))
            imgui.set_next_window_bg_alpha(1.0)
            imgui.push_style_color(imgui.Col_.window_bg,
                                   imgui.ImVec4(*(ERROR_COLOUR if error else INFO_COLOUR)))
            imgui.begin(f"##message{number}", None, _OVERLAY)
            imgui.push_text_wrap_pos(imgui.get_cursor_pos_x() + wrap)
            imgui.text_unformatted(message.text)
            imgui.pop_text_wrap_pos()
            if error and imgui.small_button("Dismiss"):
                self.app.messages.dismiss(message)
            y += imgui.get_window_height() + 6
            imgui.end()
            imgui.pop_style_color()

    def _draw_loading(self, viewport: Viewport) -> None:
        job = self.app.loader.job
        if job is None:
            return
        verb = "Rebuilding normals of" if job.kind == "crease" else "Loading"
        stage = self.app.loader.stage
        text = f"{verb} {job.name}: {stage}...  {job.elapsed:.1f} s"
        imgui.set_next_window_pos((viewport.x + viewport.width / 2,
                                   viewport.y + viewport.height - 16), 0, (0.5, 1.0))
        imgui.begin("##loading", None, _OVERLAY)
        radius = imgui.get_text_line_height() * 0.45
        origin = imgui.get_cursor_screen_pos()
        centre = (origin.x + radius, origin.y + imgui.get_text_line_height() / 2)
        draw = imgui.get_window_draw_list()
        start = time.monotonic() * 6.0
        draw.path_arc_to(centre, radius, start, start + 4.5, 24)
        draw.path_stroke(imgui.get_color_u32(imgui.ImVec4(1.0, 0.75, 0.2, 1.0)), 2.5)
        imgui.dummy((radius * 2 + 6, imgui.get_text_line_height()))
        imgui.same_line()
        imgui.text(text)
        imgui.end()

    def _centre_text(self, viewport: Viewport, text: str) -> None:
        size = imgui.calc_text_size(text)
        draw = imgui.get_background_draw_list()
        draw.add_text((viewport.x + (viewport.width - size.x) / 2,
                       viewport.y + (viewport.height - size.y) / 2),
                      imgui.get_color_u32(imgui.ImVec4(1, 1, 1, 0.7)), text)

    def _draw_help(self) -> None:
        width, height = imgui.get_io().display_size
        imgui.set_next_window_pos((width / 2, height / 2), 0, (0.5, 0.5))
        imgui.set_next_window_bg_alpha(0.95)
        opened, keep = imgui.begin("Shortcuts (F1)", True,
                                   imgui.WindowFlags_.always_auto_resize
                                   | imgui.WindowFlags_.no_collapse
                                   | imgui.WindowFlags_.no_saved_settings)
        if opened:
            imgui.text_disabled("Keyboard")
            self._help_table("keys", shortcut_help())
            imgui.spacing()
            imgui.text_disabled("Mouse")
            self._help_table("mouse", list(MOUSE_HELP))
        imgui.end()
        if not keep:
            self.app.show_help = False

    @staticmethod
    def _help_table(name: str, rows: list[tuple[str, str]]) -> None:
        """Rows in two side-by-side column pairs, to fit small windows."""
        half = (len(rows) + 1) // 2
        flags = imgui.TableFlags_.row_bg | imgui.TableFlags_.borders_inner_v
        if not imgui.begin_table(name, 4, flags):
            return
        for index in range(half):
            imgui.table_next_row()
            for keys, description in (rows[index], rows[index + half] if index + half < len(rows)
                                      else ("", "")):
                imgui.table_next_column()
                imgui.text_colored(imgui.ImVec4(1.0, 0.8, 0.35, 1.0), keys)
                imgui.table_next_column()
                imgui.text(description)
        imgui.end_table()
