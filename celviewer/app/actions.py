"""The action table: every thing a key, a menu entry or the help overlay can do,
declared once.

Each :class:`Action` carries its name, its keys (with modifiers), its menu entry,
its help text and what it does. The window's key handler, the menu bar, the F1
overlay and the README's shortcut table (checked by a test) all read
:data:`ACTIONS`; nothing else lists action names.

An action does one of two things:

- ``edit(settings, aspect)``: change only the settings tree and return a short
  confirmation for the status toast (unit-tested without a window, see
  :func:`apply_settings_action`);
- ``command(state, commands)``: anything else, through the window's
  :class:`~celviewer.app.commands.Commands` and the shared
  :class:`~celviewer.app.state.UiState`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from celviewer.app.commands import Commands
from celviewer.app.documents import files
from celviewer.app.output.look_export import (
    SAVE_TARGETS,
    can_save,
    cannot_save,
    default_save_path,
)
from celviewer.app.state import UiState
from celviewer.app.viewport.input import MAX_OUTLINE_WIDTH
from celviewer.core.render import camera as camera_math
from celviewer.core.render.framing import frame_mesh
from celviewer.options import OutlineMethod, Settings, ShadingMode, spec

Edit = Callable[[Settings, float], str]
Command = Callable[[UiState, Commands], None]


@dataclass(frozen=True)
class Key:
    """One key binding. ``symbol`` is a pyglet key symbol name (``"F1"``, ``"NUM_5"``,
    ``"BRACKETLEFT"``); ``name`` is how the help writes the key itself."""

    symbol: str
    name: str = ""
    ctrl: bool = False
    shift: bool = False

    @property
    def label(self) -> str:
        """As the help overlay, the menus and the README write it: ``Ctrl+Shift+Z``."""
        return ("Ctrl+" if self.ctrl else "") + ("Shift+" if self.shift else "") + \
            (self.name or self.symbol)


@dataclass(frozen=True)
class MenuEntry:
    """Where an action sits in the menu bar. Entries appear in table order."""

    menu: str
    label: str | Callable[[UiState], str]
    separator_before: bool = False
    #: A check mark (None: a plain entry).
    checked: Callable[[UiState], bool] | None = None
    enabled: Callable[[UiState], bool] | None = None


@dataclass(frozen=True)
class Action:
    name: str
    help: str
    keys: tuple[Key, ...] = ()
    edit: Edit | None = None
    command: Command | None = None
    menu: MenuEntry | None = None
    #: Listed in the F1 help (actions folded into another's line are not).
    in_help: bool = True
    #: Toasts with the same topic replace each other ("Outline 4 px", "Outline 5 px").
    topic: str | None = None


# --- what the actions do ---------------------------------------------------------------------

_OUTLINE_METHODS: tuple[OutlineMethod, ...] = spec("outline.method").gui_items


def _frame(state: UiState, commands: Commands) -> None:
    """The mesh's projected bounds fill the viewport, seen as it is seen now."""
    frame_mesh(state.settings.camera, state.mesh, commands.aspect())
    state.messages.info("Framed the mesh", topic="frame")


def _reset_view(state: UiState, commands: Commands) -> None:
    """The first view (three-quarter front from above), framed."""
    camera_math.reset(state.settings.camera, commands.aspect())
    frame_mesh(state.settings.camera, state.mesh, commands.aspect())
    state.messages.info("Camera reset", topic="reset_view")


def _toggle_projection(settings: Settings, aspect: float) -> str:
    cam = settings.camera
    cam.projection = "orthographic" if cam.projection == "perspective" else "perspective"
    return f"{cam.projection.capitalize()} projection"


def _preset_view(azimuth: float, elevation: float, message: str) -> Edit:
    def edit(settings: Settings, aspect: float) -> str:
        settings.camera.azimuth, settings.camera.elevation = azimuth, elevation
        return message
    return edit


def _zoom(steps: float) -> Edit:
    def edit(settings: Settings, aspect: float) -> str:
        camera_math.zoom(settings.camera, steps)
        return f"Camera distance {settings.camera.distance:.2f}"
    return edit


def _mode(mode: ShadingMode) -> Edit:
    def edit(settings: Settings, aspect: float) -> str:
        settings.shading.mode = mode
        return f"{mode.capitalize()} shading"
    return edit


def _toggle_textured(settings: Settings, aspect: float) -> str:
    shading = settings.shading
    shading.mode = "cel" if shading.mode == "textured" else "textured"
    return f"{shading.mode.capitalize()} shading"


def _toggle_lighting_path(settings: Settings, aspect: float) -> str:
    shading = settings.shading
    shading.lighting = "vertex" if shading.lighting == "pixel" else "pixel"
    return f"Lighting per {shading.lighting}"


def _cycle_combine(settings: Settings, aspect: float) -> str:
    shading = settings.shading
    choices = spec("shading.combine").gui_items
    shading.combine = choices[(choices.index(shading.combine) + 1) % len(choices)]
    return f"Lights combine by {shading.combine}"


def _toggle_shadows(settings: Settings, aspect: float) -> str:
    shadows = settings.shadows
    shadows.enabled = not shadows.enabled
    return f"Cast shadows {'on' if shadows.enabled else 'off'}"


def _toggle_outline(settings: Settings, aspect: float) -> str:
    outline = settings.outline
    outline.enabled = not outline.enabled
    return f"Outline {'on' if outline.enabled else 'off'}"


def _outline_step(step: float) -> Edit:
    def edit(settings: Settings, aspect: float) -> str:
        outline = settings.outline
        outline.width = float(np.clip(round(outline.width) + step, 0.0, MAX_OUTLINE_WIDTH))
        outline.enabled = outline.width > 0 or outline.enabled
        return f"Outline {outline.width:g} px"
    return edit


def _cycle_outline_method(settings: Settings, aspect: float) -> str:
    outline = settings.outline
    index = _OUTLINE_METHODS.index(outline.method)
    outline.method = _OUTLINE_METHODS[(index + 1) % len(_OUTLINE_METHODS)]
    return f"Outline method: {outline.method}"


def _toggle_help(state: UiState, commands: Commands) -> None:
    state.show_help = not state.show_help


def _toggle_compare(state: UiState, commands: Commands) -> None:
    """The Compare view on and off; the first time, the current look is saved for it."""
    if state.compare_saved is None:
        state.compare_saved = state.settings.copy()
        state.messages.info("Saved the look for comparison; change it to compare")
        state.compare_mode = "split"
    else:
        state.compare_mode = "off" if state.compare_mode != "off" else "split"


def _toggle_gizmos(state: UiState, commands: Commands) -> None:
    state.show_gizmos = not state.show_gizmos


def _toggle_panel(state: UiState, commands: Commands) -> None:
    state.show_panel = not state.show_panel


def _toggle_watch(state: UiState, commands: Commands) -> None:
    state.watch.enabled = not state.watch.enabled
    state.messages.info("Reloading the mesh when its files change" if state.watch.enabled
                        else "No longer watching the mesh's files", topic="watch")


def _delete_light(state: UiState, commands: Commands) -> None:
    if state.ramp_editor.delete_selected_stop(state.settings):
        return  # the ramp strip was clicked last: Delete removes its selected stop
    if state.selected is not None:
        commands.remove_light(state.selected)


def _deselect(state: UiState, commands: Commands) -> None:
    state.selected = None
    state.show_help = False


def _browse_or_focus(purpose: str, field: str, section: str) -> Command:
    """The system's dialog where there is one; else the panel's typed path field (a key is
    for typing), with a word on the in-window browser the menu opens."""
    def command(state: UiState, commands: Commands) -> None:
        if state.native_dialogs:
            commands.browse(purpose)
        else:
            state.focus_field(field, section)
            state.messages.info("No system file dialog here (zenity or kdialog): type a path "
                                "and press Enter, or use File > Open mesh... (or the ... "
                                "button) to browse in the window.", topic="browse")
    return command


def _browse(purpose: str) -> Command:
    """The system's file dialog, or the file browser drawn in the window."""
    return lambda state, commands: commands.browse(purpose)


def _save_session(state: UiState, commands: Commands) -> None:
    if state.session_path:
        files.save_session_file(state, state.session_path)
    else:
        state.focus_field("session", "Session")


def _save_model(target: str) -> Command:
    """Save as VRM / GLB: the system's save dialog where there is one; else the Export
    section's typed path, offering a free name in the screenshot folder."""
    def command(state: UiState, commands: Commands) -> None:
        problem = cannot_save(state, target)
        if problem:
            state.messages.error(problem)
        elif state.native_dialogs:
            commands.browse(f"{target}_save")
        else:
            field = state.fields.model
            if not field.path.lower().endswith(SAVE_TARGETS[target][1]):
                field.text = default_save_path(state, target)
            state.focus_field("model", "Export")
    return command


def _history_label(verb: str, label: Callable[[UiState], str | None]) -> Callable[[UiState], str]:
    return lambda state: f"{verb} {label(state) or ''}".strip()


def _undo_label(state: UiState) -> str | None:
    return state.history.undo_label


def _redo_label(state: UiState) -> str | None:
    return state.history.redo_label


# --- the table -------------------------------------------------------------------------------

#: Every action, in the order the help overlay lists them and the menus show them.
ACTIONS: tuple[Action, ...] = (
    Action("help", "Show or hide this help", (Key("F1"),), command=_toggle_help,
           menu=MenuEntry("Help", "Shortcuts", checked=lambda s: s.show_help)),
    Action("frame", "Frame the mesh", (Key("F"),), command=_frame,
           menu=MenuEntry("View", "Frame the mesh")),
    Action("reset_view", "Reset the camera", (Key("HOME", "Home"),), command=_reset_view,
           menu=MenuEntry("View", "Reset the camera")),
    Action("compare", "Compare with the saved look (the first time, save this one)",
           (Key("C"),), command=_toggle_compare,
           menu=MenuEntry("View", "Compare with the saved look",
                          checked=lambda s: s.compare_saved is not None
                          and s.compare_mode != "off")),
    Action("toggle_projection", "Perspective / orthographic",
           (Key("NUM_5", "Numpad 5"), Key("P")), edit=_toggle_projection,
           menu=MenuEntry("View", "Perspective / orthographic")),
    Action("view_front", "View from the front (Ctrl: back)", (Key("NUM_1", "Numpad 1"),),
           edit=_preset_view(0.0, 0.0, "View from the front")),
    Action("view_back", "View from the back", (Key("NUM_1", "Numpad 1", ctrl=True),),
           edit=_preset_view(180.0, 0.0, "View from the back"), in_help=False),
    Action("view_right", "View from the right (Ctrl: left)", (Key("NUM_3", "Numpad 3"),),
           edit=_preset_view(90.0, 0.0, "View from the right")),
    Action("view_left", "View from the left", (Key("NUM_3", "Numpad 3", ctrl=True),),
           edit=_preset_view(-90.0, 0.0, "View from the left"), in_help=False),
    Action("view_top", "View from the top (Ctrl: bottom)", (Key("NUM_7", "Numpad 7"),),
           edit=_preset_view(0.0, 89.9, "View from the top")),
    Action("view_bottom", "View from the bottom", (Key("NUM_7", "Numpad 7", ctrl=True),),
           edit=_preset_view(0.0, -89.9, "View from the bottom"), in_help=False),
    Action("zoom_in", "Zoom in", (Key("NUM_ADD", "Numpad +"),), edit=_zoom(1.0)),
    Action("zoom_out", "Zoom out", (Key("NUM_SUBTRACT", "Numpad -"),), edit=_zoom(-1.0)),
    Action("mode_flat", "Flat colours, no lighting", (Key("_1", "1"),), edit=_mode("flat")),
    Action("mode_cel", "Cel shading (cartoon bands)", (Key("_2", "2"),), edit=_mode("cel")),
    Action("mode_textured", "Textured cel shading", (Key("_3", "3"),),
           edit=_mode("textured")),
    Action("toggle_textured", "Toggle textured / cel", (Key("T"),), edit=_toggle_textured),
    Action("toggle_lighting_path", "Lighting per pixel / per vertex", (Key("L"),),
           edit=_toggle_lighting_path),
    Action("toggle_combine", "Combine lights: max / sum / merged / key", (Key("M"),),
           edit=_cycle_combine),
    Action("toggle_shadows", "Cast shadows on / off", (Key("D"),), edit=_toggle_shadows),
    Action("toggle_outline", "Outline on / off", (Key("O"),), edit=_toggle_outline),
    Action("outline_thinner", "Thinner outline",
           (Key("BRACKETLEFT", "["), Key("DOWN", "Down"), Key("MINUS", "-")),
           edit=_outline_step(-1.0), topic="outline"),
    Action("outline_wider", "Thicker outline",
           (Key("BRACKETRIGHT", "]"), Key("UP", "Up"), Key("EQUAL", "="), Key("PLUS", "+")),
           edit=_outline_step(1.0), topic="outline"),
    Action("cycle_outline_method", "Outline method: backface / silhouette / hull", (Key("B"),),
           edit=_cycle_outline_method),
    Action("toggle_gizmos", "Show / hide light gizmos", (Key("G"),), command=_toggle_gizmos,
           menu=MenuEntry("View", "Light gizmos", checked=lambda s: s.show_gizmos)),
    Action("toggle_panel", "Show / hide the side panel", (Key("H"),), command=_toggle_panel,
           menu=MenuEntry("View", "Side panel", checked=lambda s: s.show_panel)),
    Action("toggle_watch", "Reload the mesh when its files change", command=_toggle_watch,
           menu=MenuEntry("View", "Reload on change", checked=lambda s: s.watch.enabled)),
    Action("delete_light", "Remove the selected light (or ramp stop)", (Key("DELETE", "Delete"),),
           command=_delete_light),
    Action("deselect", "Deselect the light", (Key("ESCAPE", "Esc"),), command=_deselect),
    Action("undo", "Undo", (Key("Z", ctrl=True),), command=lambda s, c: c.undo(),
           menu=MenuEntry("Edit", _history_label("Undo", _undo_label),
                          enabled=lambda s: _undo_label(s) is not None)),
    Action("redo", "Redo", (Key("Z", ctrl=True, shift=True), Key("Y", ctrl=True)),
           command=lambda s, c: c.redo(),
           menu=MenuEntry("Edit", _history_label("Redo", _redo_label),
                          enabled=lambda s: _redo_label(s) is not None)),
    Action("open_mesh", "Open a mesh", (Key("O", ctrl=True),),
           command=_browse_or_focus("mesh", "open", "File")),
    Action("browse_mesh", "Open a mesh with a file dialog", command=_browse("mesh"),
           menu=MenuEntry("File", "Open mesh...")),
    Action("attach_texture", "Attach a texture to the mesh", command=_browse("texture"),
           menu=MenuEntry("File", "Attach texture...", enabled=lambda s: s.mesh is not None)),
    Action("load_session", "Load a session", command=_browse("session_load"),
           menu=MenuEntry("File", "Load session...", separator_before=True)),
    Action("save_session", "Save the session", (Key("S", ctrl=True),), command=_save_session,
           menu=MenuEntry("File", "Save session")),
    Action("save_session_as", "Save the session as", command=_browse("session_save"),
           menu=MenuEntry("File", "Save session as...")),
    Action("restore_last_session", "Restore the last session",
           command=files.restore_last_session,
           menu=MenuEntry("File", "Restore last session")),
    Action("load_look", "Load a look (shading, ramp, light colours, outline)",
           command=_browse_or_focus("look_load", "look", "Look"),
           menu=MenuEntry("File", "Load look...", separator_before=True)),
    Action("save_look", "Save the look (shading, ramp, light colours, outline)",
           command=_browse_or_focus("look_save", "look", "Look"),
           menu=MenuEntry("File", "Save look...")),
    Action("screenshot", "Screenshot (PNG)", (Key("F12"),),
           command=lambda s, c: c.request_screenshot(),
           menu=MenuEntry("File", "Screenshot", separator_before=True)),
    Action("turntable", "Turntable (Output tab: frames, format, Cancel)",
           (Key("F12", shift=True),), command=lambda s, c: c.start_turntable(),
           menu=MenuEntry("File", "Turntable...")),
    Action("export_look", "Export the look for another program (Output tab, Export section)",
           command=lambda s, c: c.export_look(s.export_target),
           menu=MenuEntry("File", "Export look")),
    Action("save_vrm", "Save the VRM with its edited materials (Output tab, Export section)",
           command=_save_model("vrm"),
           menu=MenuEntry("File", "Save as VRM...", enabled=lambda s: can_save(s, "vrm"))),
    Action("save_glb", "Save the GLB with its edited materials as MToon (Output tab, "
           "Export section)", command=_save_model("gltf"),
           menu=MenuEntry("File", "Save as GLB...", enabled=lambda s: can_save(s, "gltf"))),
    Action("quit", "Quit (the session is kept)", (Key("Q", ctrl=True),),
           command=lambda s, c: c.quit(),
           menu=MenuEntry("File", "Quit", separator_before=True)),
)

ACTIONS_BY_NAME: dict[str, Action] = {action.name: action for action in ACTIONS}
MENUS: tuple[str, ...] = ("File", "Edit", "View", "Help")


# --- views of the table ----------------------------------------------------------------------


@dataclass(frozen=True)
class Shortcut:
    """One key binding of one action, flattened out of the table."""

    action: str
    key: str
    label: str
    ctrl: bool = False
    shift: bool = False


SHORTCUTS: tuple[Shortcut, ...] = tuple(
    Shortcut(action.name, key.symbol, key.label, key.ctrl, key.shift)
    for action in ACTIONS for key in action.keys)

#: What each key does: the help text of every action that has a key.
ACTION_DESCRIPTIONS: dict[str, str] = {action.name: action.help
                                       for action in ACTIONS if action.keys}


def find_action(key: str, *, ctrl: bool = False, shift: bool = False) -> str | None:
    """The action bound to ``key`` with these modifiers, if any.

    Shift only matters where a binding asks for it, so Shift+= (``+`` on many
    layouts) still widens the outline.
    """
    exact = [s for s in SHORTCUTS if s.key == key and s.ctrl == ctrl and s.shift == shift]
    if exact:
        return exact[0].action
    loose = [s for s in SHORTCUTS if s.key == key and s.ctrl == ctrl and not s.shift]
    return loose[0].action if loose else None


def shortcut_help() -> list[tuple[str, str]]:
    """``(keys, description)`` rows for the help overlay: every action with keys once,
    with all of its keys."""
    return [(", ".join(key.label for key in action.keys), action.help)
            for action in ACTIONS if action.keys and action.in_help]


def menu_shortcut(action: Action) -> str:
    """The key a menu entry shows: the action's first."""
    return action.keys[0].label if action.keys else ""


def menu_actions(menu: str) -> list[Action]:
    return [action for action in ACTIONS if action.menu is not None and action.menu.menu == menu]


def apply_settings_action(settings: Settings, action: str, aspect: float) -> str | None:
    """Perform an action that only edits ``settings``; returns a short confirmation
    for the status toast, or None if ``action`` is not one of these."""
    found = ACTIONS_BY_NAME.get(action)
    if found is None or found.edit is None:
        return None
    return found.edit(settings, aspect)


class Actions:
    """The table bound to one window: what panels and the key handler run."""

    def __init__(self, state: UiState, commands: Commands) -> None:
        self.state = state
        self.commands = commands

    def run(self, name: str) -> None:
        action = ACTIONS_BY_NAME[name]
        if action.edit is not None:
            message = action.edit(self.state.settings, self.commands.aspect())
            self.state.messages.info(message, topic=action.topic or action.name)
        elif action.command is not None:
            action.command(self.state, self.commands)

    def key(self, key: str, *, ctrl: bool, shift: bool) -> None:
        """Run whatever ``key`` is bound to, if anything."""
        name = find_action(key, ctrl=ctrl, shift=shift)
        if name is not None:
            self.run(name)
