"""The ImGui panels: menu bar, side panel, and the overlays on the viewport
(messages, loading spinner, help, light labels).

Panels are functions of ``(state, actions)``, in the way of imgui-bundle's demos
(``gui(app_state)``): every widget edits the :class:`~celviewer.app.state.UiState`
(its settings tree in place) or runs an action from the table; nothing here
sees the window or draws the scene.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from imgui_bundle import imgui

from celviewer.app.actions import MENUS, Actions, menu_actions, menu_shortcut, shortcut_help
from celviewer.app.documents import files
from celviewer.app.gui.widgets import (
    last_rect,
    slider_float,
    tooltip,
    ui_scale,
)
from celviewer.app.output.look_export import SAVE_TARGETS, can_save
from celviewer.app.output.turntable import draw_turntable
from celviewer.app.panels.lights import draw_lights_section
from celviewer.app.panels.lines import draw_lines_section, draw_outline_section
from celviewer.app.panels.look import (
    draw_highlight_rim_section,
    draw_look_section,
    draw_shade_colour,
)
from celviewer.app.panels.materials import draw_materials_section, draw_texture_list
from celviewer.app.panels.option_widgets import (
    checkbox_option,
    colour_option,
    combo_option,
    drag_option,
    radio_option,
    size_option,
    slider_option,
)
from celviewer.app.state import UiState
from celviewer.app.viewport.compare import draw_compare_section
from celviewer.app.viewport.input import (
    MOUSE_HELP,
    Viewport,
    ViewportView,
    light_handles,
)
from celviewer.core.errors import shown_name
from celviewer.core.userfiles import resolved
from celviewer.options import RENDER_PASSES, spec

# Pixels at 100 % display scale.
PANEL_MIN_WIDTH = 300.0
PANEL_DEFAULT_WIDTH = 360.0
#: The share of a panel row a widget takes; its label has the rest.
WIDGET_SHARE = 0.64
ERROR_COLOUR = (0.62, 0.1, 0.1, 0.94)
INFO_COLOUR = (0.1, 0.1, 0.12, 0.88)
_FIXED = (imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_collapse
          | imgui.WindowFlags_.no_saved_settings)
_OVERLAY = (imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.always_auto_resize
            | imgui.WindowFlags_.no_saved_settings | imgui.WindowFlags_.no_focus_on_appearing
            | imgui.WindowFlags_.no_nav | imgui.WindowFlags_.no_move)


Section = Callable[[UiState, Actions], None]


def _refused(state: UiState, problem: str | None, label: str | None = None) -> None:
    """Show the sentence that refused a typed value (the one the CLI and sessions give)."""
    if problem:
        state.messages.error(f"{label} {problem}." if label else f"{problem}.")


# --- layout -------------------------------------------------------------------------------------


def draw_panels(state: UiState, actions: Actions) -> Viewport:
    """Menu bar and side panel; returns the rectangle left for the scene."""
    width, height = imgui.get_io().display_size
    top = _draw_menu_bar(state, actions)
    right = width
    state.shown_tab = None
    if state.show_panel:
        right = width - _draw_side_panel(state, actions, top, width, height)
    return Viewport(0.0, top, max(right, 1.0), max(height - top, 1.0))


def _draw_menu_bar(state: UiState, actions: Actions) -> float:
    if not imgui.begin_main_menu_bar():
        return 0.0
    for menu in MENUS:
        if not imgui.begin_menu(menu):
            continue
        for action in menu_actions(menu):
            entry = action.menu
            assert entry is not None
            if entry.separator_before:
                imgui.separator()
            label = entry.label if isinstance(entry.label, str) else entry.label(state)
            checked = entry.checked(state) if entry.checked is not None else False
            enabled = entry.enabled(state) if entry.enabled is not None else True
            if imgui.menu_item(label, menu_shortcut(action), checked, enabled)[0]:
                actions.run(action.name)
            if action.name == "browse_mesh":
                _draw_recent_menu(state, actions)
        imgui.end_menu()
    status = f"{state.frame_ms_shown:5.1f} ms/frame"
    if state.reduced_frame:
        status = f"reduced while moving ({state.reduced_frame})   {status}"
    if state.mesh is not None:
        status = f"{state.mesh.name}  {state.mesh.triangle_count:,} triangles   {status}"
    imgui.same_line(max(imgui.get_window_width() - imgui.calc_text_size(status).x - 16, 0))
    imgui.text_disabled(status)
    height = imgui.get_window_height()
    imgui.end_main_menu_bar()
    return height


def _draw_recent_menu(state: UiState, actions: Actions) -> None:
    """File > Open recent: one entry per remembered file (not actions: they come and go)."""
    if imgui.begin_menu("Open recent", bool(state.recent.paths)):
        for path in state.recent.paths:
            if imgui.menu_item(Path(path).name, "", False)[0]:
                actions.commands.open_mesh(path)
            tooltip(path)
        imgui.end_menu()


def _draw_side_panel(state: UiState, actions: Actions, top: float, width: float,
                     height: float) -> float:
    if state.panel_width is None:
        state.panel_width = PANEL_DEFAULT_WIDTH * ui_scale()
    panel_height = max(height - top, 1.0)
    imgui.set_next_window_pos((width - state.panel_width, top))
    imgui.set_next_window_size((state.panel_width, panel_height))
    minimum = PANEL_MIN_WIDTH * ui_scale()
    imgui.set_next_window_size_constraints((minimum, panel_height),
                                           (max(width * 0.7, minimum), panel_height))
    flags = _FIXED | imgui.WindowFlags_.no_title_bar
    if imgui.begin("celviewer##panel", None, flags)[0]:
        # widgets take a share of the room left of a scrollbar, not of the panel (ImGui's
        # default), so a scrolling tab's labels stay whole
        imgui.push_item_width(imgui.get_content_region_avail().x * WIDGET_SHARE)
        _draw_tabs(state, actions)
        imgui.pop_item_width()
    state.panel_width = imgui.get_window_width()
    imgui.end()
    return state.panel_width


def panel_tabs() -> list[tuple[str, list[tuple[str, Section, bool]]]]:
    """The side panel's tabs and their sections, in order: the tabs of ``_TABS`` with the
    sections of ``_SECTIONS`` they name, then a tab of its own for every other section."""
    by_name = {row[0]: row for row in _SECTIONS}
    tabs = [(tab, [by_name[name] for name in names if name in by_name]) for tab, names in _TABS]
    placed = {name for _, names in _TABS for name in names}
    tabs += [(row[0], [row]) for row in _SECTIONS if row[0] not in placed]
    return [(tab, rows) for tab, rows in tabs if rows]


def _draw_tabs(state: UiState, actions: Actions) -> None:
    """One tab bar; a tab shows its sections one under another, always open, so nothing
    moves under the pointer when another part of the panel changes."""
    if not imgui.begin_tab_bar("##panel_tabs", imgui.TabBarFlags_.fitting_policy_shrink):
        return
    wanted = state.open_section
    if not state.tab_rects:  # the first frame: show what is marked to see first
        wanted = wanted or next((row[0] for row in _SECTIONS if row[2]), None)
    for tab, rows in panel_tabs():
        flags = 0
        if wanted is not None and any(row[0] == wanted for row in rows):
            flags = imgui.TabItemFlags_.set_selected
            state.open_section = None
        selected = imgui.begin_tab_item_simple(tab, flags)
        state.tab_rects[tab] = last_rect()
        if not selected:
            continue
        state.shown_tab = tab
        for index, (name, draw, _) in enumerate(rows):
            if len(rows) > 1 or name != tab:
                if index:
                    imgui.spacing()
                imgui.separator_text(name)
            imgui.push_id(name)
            draw(state, actions)
            imgui.pop_id()
        imgui.end_tab_item()
    imgui.end_tab_bar()


# --- sections -----------------------------------------------------------------------------------


def _draw_file_section(state: UiState, actions: Actions) -> None:
    commands = actions.commands
    fields = state.fields
    browse = True  # the system's dialog, or the browser drawn in the window
    clicked_action = fields.open.draw(("Open",), browse)
    if clicked_action == "Open":
        files.open_any(state, commands, fields.open.path)
    elif clicked_action == "browse":
        commands.browse("mesh")
    if state.recent.paths:
        imgui.text_disabled("Recent")
        for path in state.recent.paths[:6]:
            clicked = imgui.selectable(f"{Path(path).name}##{path}", False)[0]
            tooltip(path)
            if clicked:
                commands.open_mesh(path)
    mesh = state.mesh
    imgui.separator()
    if mesh is None:
        imgui.text_disabled("No mesh. Drop a file on the window or open one above.")
        return
    uvs = "with UVs" if mesh.uvs is not None else "no UVs"
    imgui.text(f"{mesh.name}: {mesh.triangle_count:,} triangles, {uvs}")
    draw_texture_list(state, mesh)
    if mesh.uvs is not None:
        clicked_action = fields.texture.draw(("Attach",), browse)
        if clicked_action == "Attach":
            commands.attach_texture(fields.texture.path)
        elif clicked_action == "browse":
            commands.browse("texture")
    value = state.crease_edit if state.crease_edit is not None else \
        state.settings.mesh.crease_angle
    low, high = spec("mesh.crease_angle").gui_range
    value = slider_float("crease angle", value, low, high, "%.0f deg")
    tooltip("Split normals at edges sharper than this, so hard edges stay hard "
            "(0 turns it off). Rebuilt in the background.")
    state.crease_edit = value
    if imgui.is_item_deactivated_after_edit():
        problem = spec("mesh.crease_angle").problem(float(value))
        _refused(state, problem, "crease angle")
        if problem is None:
            commands.set_crease_angle(float(value))
    if not imgui.is_item_active():
        state.crease_edit = None


def _draw_ramp_section(state: UiState, actions: Actions) -> None:
    state.ramp_editor.draw(state.settings)


def _draw_shading_section(state: UiState, actions: Actions) -> None:
    settings = state.settings
    _refused(state, radio_option(settings, "shading.mode", "mode"))
    if settings.shading.mode == "textured" and (state.mesh is None or state.mesh.texture is None):
        imgui.text_colored(imgui.ImVec4(1.0, 0.75, 0.3, 1.0),
                           "no texture on this mesh: drawn as cel")
    _refused(state, radio_option(settings, "shading.lighting", "lighting",
                                 ("per pixel", "per vertex")))
    _refused(state, radio_option(settings, "shading.combine", "lights",
                                 ("brightest", "sum", "merged", "key")))
    tooltip("Several lights: the brightest wins (as the article does); sum, then quantise "
            "once; merged: one light of their weighted direction, so no extra band edges; "
            "key: the light of the largest N.L x intensity decides the band, the others tint")
    _refused(state, colour_option(settings, "shading.base_color", "base colour"))
    draw_shade_colour(state)
    _refused(state, slider_option(settings, "shading.band_softness", "band softness",
                                  "%.1f px"))
    tooltip("Anti-alias the band edges over this many pixels (0: hard edges, as in the "
            "article)")




def _draw_view_section(state: UiState, actions: Actions) -> None:
    settings = state.settings
    _refused(state, colour_option(settings, "view.background", "background"))
    _refused(state, combo_option(settings, "view.msaa", "anti-aliasing",
                                 ("analytic", "off", "MSAA 2x", "MSAA 4x")))
    if settings.view.msaa != 0:
        _refused(state, radio_option(settings, "view.window_aa", "in the window",
                                     ("MSAA 2", "FXAA", "analytic", "as exports")))
    _refused(state, checkbox_option(settings, "view.adaptive", "reduce quality while moving"))
    if settings.view.adaptive:
        _refused(state, slider_option(settings, "view.moving_frame_ms", "moving frame goal",
                                      "%.0f ms"))
        tooltip("While moving, a frame slower than this draws a coarser copy of a large mesh")
    _refused(state, radio_option(settings, "camera.projection", "projection"))
    _refused(state, slider_option(settings, "camera.fov", "field of view", "%.0f deg"))
    _refused(state, drag_option(settings, "camera.azimuth", "azimuth", 0.5, "%.1f"))
    _refused(state, drag_option(settings, "camera.elevation", "elevation", 0.5, "%.1f"))
    _refused(state, drag_option(settings, "camera.distance", "distance", 0.01, "%.2f"))
    _refused(state, combo_option(settings, "mesh.up", "model up axis"))
    tooltip("The model's up axis: +z stands a Z-up mesh (Blender, CAD) upright. The model "
            "turns; lights and camera keep Y up and the front at +Z")
    if imgui.button("Frame (F)"):
        actions.run("frame")
    imgui.same_line()
    if imgui.button("Reset (Home)"):
        actions.run("reset_view")
    imgui.same_line()
    _, state.show_gizmos = imgui.checkbox("gizmos (G)", state.show_gizmos)


def _draw_screenshot_section(state: UiState, actions: Actions) -> None:
    export = state.settings.export
    folder = state.fields.screenshot_folder
    imgui.text("folder")
    imgui.same_line()
    clicked_action = folder.draw(("Set",), True)
    if clicked_action == "Set":
        export.folder = folder.path
    elif clicked_action == "browse":
        actions.commands.browse("screenshot_folder")
    imgui.text_disabled(f"saving into {resolved(Path(export.folder).expanduser())}")
    if imgui.radio_button("window size", state.screenshot_at_window_size):
        state.screenshot_at_window_size = True
    imgui.same_line()
    if imgui.radio_button("chosen size", not state.screenshot_at_window_size):
        state.screenshot_at_window_size = False
    if state.screenshot_at_window_size:
        _refused(state, checkbox_option(state.settings, "export.include_gui",
                                        "include the interface"))
    else:
        _refused(state, size_option(state.settings, "export.size", "size (px)"))
        tooltip("Rendered offscreen at exactly this size, not scaled from the window")
    imgui.begin_disabled(state.screenshot_at_window_size and export.include_gui)
    _refused(state, checkbox_option(state.settings, "view.transparent",
                                    "transparent background"))
    imgui.end_disabled()
    _draw_pass_choice(state)
    if imgui.button("Take screenshot (F12)"):
        actions.run("screenshot")
    if state.last_screenshot:
        imgui.text_wrapped(f"last: {state.last_screenshot}")
    draw_turntable(state, actions)


def _draw_pass_choice(state: UiState) -> None:
    """``export.passes``: the render passes F12 writes, one file each (none: the picture)."""
    export = state.settings.export
    imgui.text("render passes")
    tooltip(spec("export.passes").help)
    for k, name in enumerate(RENDER_PASSES):
        if k % 3:
            imgui.same_line()
        changed, _ = imgui.checkbox(f"{name}##pass", name in export.passes)
        if changed:
            chosen = set(export.passes) ^ {name}
            export.passes = [item for item in RENDER_PASSES if item in chosen]


def _draw_export_section(state: UiState, actions: Actions) -> None:
    """The look written for another program, as ``celviewer export --to`` writes it."""
    from celviewer.export.targets import TARGETS

    names = list(TARGETS)
    current = names.index(state.export_target) if state.export_target in names else 0
    changed, picked = imgui.combo("program", current, names)
    if changed:
        state.export_target = names[picked]
    tooltip(TARGETS[names[picked if changed else current]].help)
    imgui.text_disabled(f"into {resolved(Path(state.settings.export.folder).expanduser())}")
    if imgui.button("Export look"):
        actions.run("export_look")
    _draw_save_model(state, actions)
    if state.last_export:
        imgui.text_wrapped(f"last: {state.last_export}")


def _draw_save_model(state: UiState, actions: Actions) -> None:
    """Save as VRM / GLB: the shown file with its edited materials, at a typed path."""
    targets = [name for name in SAVE_TARGETS if can_save(state, name)]
    if not targets:
        return
    imgui.separator_text("save the edited file")
    labels = {f"Save as {SAVE_TARGETS[name][0]}": name for name in targets}
    clicked = state.fields.model.draw(tuple(labels), True)
    if clicked == "browse":
        actions.run("save_vrm" if targets[0] == "vrm" else "save_glb")
    elif clicked is not None:
        actions.commands.save_model(labels[clicked], state.fields.model.path)
    tooltip("The file with only its materials' edited values changed; a typed name of a file "
            "already there is refused (the system's dialog, \"...\", asks before replacing one)")


def _draw_session_section(state: UiState, actions: Actions) -> None:
    commands = actions.commands
    field = state.fields.session
    if state.session_path:
        imgui.text_wrapped(f"session: {state.session_path}")
    clicked_action = field.draw(("Load", "Save"), True)
    if clicked_action == "Load":
        files.load_session_file(state, commands, field.path)
    elif clicked_action == "Save":
        files.save_session_file(state, field.path)
    elif clicked_action == "browse":
        imgui.open_popup("session_browse")
    if imgui.begin_popup("session_browse"):
        if imgui.selectable("Load a session...", False)[0]:
            commands.browse("session_load")
        if imgui.selectable("Save the session as...", False)[0]:
            commands.browse("session_save")
        imgui.end_popup()
    if imgui.button("Restore last session"):
        actions.run("restore_last_session")
    tooltip("The state the viewer had when it last closed")


#: The side panel's sections: name, draw function, and whether it is among the first things
#: to see (the first tab holding such a section is the one shown at start). ``_TABS`` places
#: every one of them (tests/app/test_panel_tabs.py checks); a section in no tab would get a
#: tab of its own, after those, and crowd the tab bar.
_SECTIONS: tuple[tuple[str, Section, bool], ...] = (
    ("File", _draw_file_section, False),
    ("Ramp", _draw_ramp_section, True),
    ("Look", draw_look_section, True),
    ("Shading", _draw_shading_section, True),
    ("Highlight and rim", draw_highlight_rim_section, False),
    ("Lights", draw_lights_section, True),
    ("Outline", draw_outline_section, True),
    ("Lines", draw_lines_section, False),
    ("Materials", draw_materials_section, False),
    ("View", _draw_view_section, False),
    ("Screenshot", _draw_screenshot_section, False),
    ("Compare", draw_compare_section, False),
    ("Session", _draw_session_section, False),
    ("Export", _draw_export_section, False),
)

#: The side panel's tabs, left to right, and the sections each shows, top to bottom, grouped
#: as a toon-shading artist looks for them: the ramp on its own; everything about how the
#: surface and its lines look in Shading (a look preset first, as Blender's material panel
#: starts with the material and MToon's inspector runs lit and shade colour, rim, outline);
#: the lights; what is shown and how it is seen in Scene (the mesh, its materials, the
#: camera); and in Output what is made of the current look (screenshots and turntables, the
#: look beside a saved one, sessions). Five short labels fit the narrowest panel; each tab
#: fits a 1280x800 window without scrolling, at the defaults and with every look preset.
_TABS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Ramp", ("Ramp",)),
    ("Shading", ("Look", "Shading", "Highlight and rim", "Outline", "Lines")),
    ("Lights", ("Lights",)),
    ("Scene", ("File", "View", "Materials")),
    ("Output", ("Screenshot", "Compare", "Session", "Export")),
)


# --- overlays -----------------------------------------------------------------------------------


def draw_overlays(state: UiState, viewport: Viewport) -> None:
    """What is drawn over the scene: light numbers, toasts, the loading spinner, help."""
    _draw_light_labels(state, viewport)
    _draw_messages(state, viewport)
    _draw_loading(state, viewport)
    if state.mesh is None and not state.loader.busy:
        _centre_text(viewport, "Drop a mesh on the window, or press Ctrl+O")
    if state.show_help:
        _draw_help(state)


def _draw_light_labels(state: UiState, viewport: Viewport) -> None:
    if not state.show_gizmos:
        return
    draw = imgui.get_background_draw_list()
    view = ViewportView.of(state.settings.camera, viewport.size)
    for handle in light_handles(state.settings.lights, view, state.selected):
        if handle.part == "radius":
            continue
        scale = ui_scale()
        x = handle.pixel[0] + viewport.x + 9 * scale
        y = handle.pixel[1] + viewport.y - 20 * scale
        text = str(handle.light + 1)
        draw.add_text((x + 1, y + 1), imgui.get_color_u32(imgui.ImVec4(0, 0, 0, 0.8)), text)
        draw.add_text((x, y), imgui.get_color_u32(imgui.ImVec4(1, 1, 1, 1)), text)


def _draw_messages(state: UiState, viewport: Viewport) -> None:
    y = viewport.y + 10
    wrap = min(viewport.width - 40, 560 * ui_scale())
    for number, message in enumerate(state.messages.visible()):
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
            state.messages.dismiss(message)
        y += imgui.get_window_height() + 6
        imgui.end()
        imgui.pop_style_color()


def _draw_loading(state: UiState, viewport: Viewport) -> None:
    job = state.loader.job
    if job is None:
        return
    verb = "Rebuilding normals of" if job.kind == "crease" else "Loading"
    stage = state.loader.stage
    text = f"{verb} {shown_name(job.name)}: {stage}...  {job.elapsed:.1f} s"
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
    imgui.same_line()
    clicked = imgui.small_button("Cancel##loading")
    state.cancel_load_rect = (*imgui.get_item_rect_min(), *imgui.get_item_rect_max())
    if clicked:
        # the mesh shown stays; a child process loading it is killed
        cancelled = state.loader.cancel()
        if cancelled is not None:
            state.messages.info(f"Stopped loading {cancelled.name}; the mesh shown stays.",
                                topic="mesh")
    imgui.end()


def _centre_text(viewport: Viewport, text: str) -> None:
    size = imgui.calc_text_size(text)
    draw = imgui.get_background_draw_list()
    draw.add_text((viewport.x + (viewport.width - size.x) / 2,
                   viewport.y + (viewport.height - size.y) / 2),
                  imgui.get_color_u32(imgui.ImVec4(1, 1, 1, 0.7)), text)


def _draw_help(state: UiState) -> None:
    width, height = imgui.get_io().display_size
    imgui.set_next_window_pos((width / 2, height / 2), 0, (0.5, 0.5))
    imgui.set_next_window_bg_alpha(0.95)
    opened, keep = imgui.begin("Shortcuts (F1)", True,
                               imgui.WindowFlags_.always_auto_resize
                               | imgui.WindowFlags_.no_collapse
                               | imgui.WindowFlags_.no_saved_settings)
    if opened:
        imgui.text_disabled("Keyboard")
        _help_table("keys", shortcut_help())
        imgui.spacing()
        imgui.text_disabled("Mouse")
        _help_table("mouse", list(MOUSE_HELP))
    imgui.end()
    if not keep:
        state.show_help = False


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
