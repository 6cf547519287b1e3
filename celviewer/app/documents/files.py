"""Files of every kind the user opens or saves from the GUI: whatever is dropped, typed or
picked in a file dialog (mesh, texture, ramp, session or look), ramp, session and look files.

Functions of the panels' state and the window's commands, like the panels;
every failure becomes an error banner naming the file, never an exception.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Literal

from PIL import Image

from celviewer.app.commands import Commands
from celviewer.app.documents.config import last_session_path
from celviewer.app.state import UiState
from celviewer.core.errors import CelviewerError, format_error
from celviewer.core.files import write_problem
from celviewer.core.io import SUPPORTED_EXTENSIONS
from celviewer.core.io.textures import IMAGE_SUFFIXES
from celviewer.core.shading.ggr import load_ggr, save_ramp_files
from celviewer.core.shading.ramp import Ramp, load_ramp
from celviewer.core.shading.stops import LoadedRamp, apply_loaded, from_stops
from celviewer.core.userfiles import open_user_file
from celviewer.look import LOOK_PRESETS, apply_look, load_look, save_look
from celviewer.options import Settings
from celviewer.session import load_session, save_session


def open_any(state: UiState, commands: Commands, path: str) -> None:
    """A file dropped on the window or typed: mesh, texture, ramp or session."""
    kind = dropped_file_kind(path, SUPPORTED_EXTENSIONS)
    if kind == "mesh":
        commands.open_mesh(path)
    elif kind == "texture":
        commands.attach_texture(path)
    elif kind == "ramp":
        load_ramp_file(state, path)
    elif kind == "session":
        load_session_file(state, commands, path)
    elif kind == "look":
        load_look_file(state, path)
    else:
        known = " ".join(SUPPORTED_EXTENSIONS)
        state.messages.error(f"{Path(path).name}: not a file celviewer opens (meshes: {known}; "
                             "ramps: .png .txt .json .ggr; sessions and looks: .json).")


FileKind = Literal["mesh", "texture", "ramp", "session", "look"]


def dropped_file_kind(path: str, mesh_suffixes: tuple[str, ...]) -> FileKind | None:
    """What a file dropped on the window (or typed into the open field) is.

    By extension, with two ambiguities settled by content: a PNG one pixel high or
    wide is a ramp (article 2.2.1's 1x16 map), any other image a texture; a JSON
    file is a session or a look if it says so, otherwise a ramp.
    """
    suffix = Path(path).suffix.lower()
    if suffix in mesh_suffixes:
        return "mesh"
    if suffix in (".txt", ".ggr"):
        return "ramp"
    if suffix == ".json":
        try:  # a regular file only, and only its head: a FIFO or /dev/zero must not hang it
            handle, _ = open_user_file(Path(path).expanduser(), CelviewerError, "file")
            with handle:
                head = handle.read(4096).decode("utf-8", errors="replace")
        except (CelviewerError, OSError):
            return "ramp"  # the ramp loader reports the problem, naming the file
        if '"celviewer-look"' in head:
            return "look"
        return "session" if '"celviewer-session"' in head else "ramp"
    if suffix in IMAGE_SUFFIXES:
        if suffix == ".png" and _is_strip(path):
            return "ramp"
        return "texture"
    return None


def _is_strip(path: str) -> bool:
    try:
        handle, _ = open_user_file(Path(path).expanduser(), CelviewerError, "file")
        with handle, Image.open(handle) as image:
            return min(image.size) == 1
    except Exception:  # unreadable, or not a regular file: let the texture loader say why
        return False


def answer_dialog(state: UiState, commands: Commands, purpose: str, path: str,
                  confirmed: bool = False) -> None:
    """A file dialog's answer, for the ``purpose`` it was opened for (``gui.dialogs``);
    ``confirmed``: the dialog itself asked before a file there is replaced
    (``FileDialogs.asks_before_replacing``), so Save as may replace it."""
    handlers: dict[str, Callable[[str], None]] = {
        "mesh": commands.open_mesh, "texture": commands.attach_texture,
        "ramp_load": partial(load_ramp_file, state),
        "ramp_save": partial(save_ramp_file, state),
        "session_load": partial(load_session_file, state, commands),
        "session_save": partial(save_session_file, state),
        "look_load": partial(load_look_file, state),
        "look_save": partial(save_look_file, state),
        "screenshot_folder": state.set_screenshot_folder,
        "vrm_save": partial(commands.save_model, "vrm", replace=confirmed),
        "gltf_save": partial(commands.save_model, "gltf", replace=confirmed),
    }
    handlers[purpose](path)


def load_ramp_file(state: UiState, path: str) -> None:
    """A ramp file; a .ggr keeps its stops where it has them, sampled at the current
    texel count otherwise."""
    source = Path(path).expanduser()
    try:
        if source.suffix.lower() == ".ggr":
            loaded = load_ggr(source, len(state.settings.ramp.texels))
        else:
            loaded = LoadedRamp(load_ramp(source), [], "constant")
    except CelviewerError as error:
        state.messages.error(str(error))
        return
    apply_loaded(state.settings.ramp, loaded, str(source.resolve()))
    state.ramp_replaced()
    stops = f", {len(loaded.stops)} stops" if loaded.stops else ""
    state.messages.info(f"Loaded ramp {source.name} ({loaded.ramp.count} texels{stops})")


def save_ramp_file(state: UiState, path: str) -> None:
    ramp = state.settings.ramp
    try:
        # the stops where the ramp is drawn from them (not quantised, texels not edited)
        written = save_ramp_files(path, Ramp.from_settings(ramp.texels),
                                  ramp.stops if from_stops(ramp) else [], ramp.interpolation)
    except CelviewerError as error:
        state.messages.error(str(error))
        return
    state.messages.info("Saved ramp " + ", ".join(str(p) for p in written))


def load_session_file(state: UiState, commands: Commands, path: str) -> None:
    try:
        loaded = load_session(Path(path).expanduser())
    except CelviewerError as error:
        state.messages.error(str(error))
        return
    wanted = loaded.mesh
    loaded.mesh = state.settings.mesh  # until the session's mesh has loaded
    state.settings = loaded
    state.selected = None
    state.session_path = str(Path(path).expanduser())
    state.ramp_replaced()
    state.fields.screenshot_folder.text = loaded.export.folder
    current = state.settings.mesh
    current.up = wanted.up  # turned by the window, or with the session's mesh
    if wanted.path and (wanted.path, wanted.texture) != (current.path, current.texture):
        state.settings.mesh.crease_angle = wanted.crease_angle
        commands.open_mesh(wanted.path, wanted.texture, keep_view=True)
    elif wanted.crease_angle != current.crease_angle:
        commands.set_crease_angle(wanted.crease_angle)
    state.messages.info(f"Loaded session {Path(path).name}")


def _save_json(state: UiState, path: str, save: Callable[[Settings, Path], None]) -> Path | None:
    """Write a session or look to ``path`` (``.json`` added where missing); the file written,
    or None after showing the sentence the CLI would give for the same OS error."""
    target = Path(path).expanduser()
    if target.suffix.lower() != ".json":
        target = target.with_suffix(".json")
    try:
        save(state.settings, target)
    except OSError as error:
        state.messages.error(write_failure(target.name, error))
        return None
    return target


def write_failure(path: str | Path, error: OSError) -> str:
    """The sentence for an OS error while writing ``path`` (a file, or a folder to write
    into), worded as the CLI words it: "shots: cannot be written, because shots is a file,
    not a folder."."""
    return format_error(str(path), write_problem(error))


def save_session_file(state: UiState, path: str) -> None:
    target = _save_json(state, path, save_session)
    if target is None:
        return
    state.session_path = str(target)
    state.messages.clear_errors()  # an earlier failure (a Load of a missing file) is over
    state.messages.info(f"Saved session {target}")


def apply_look_preset(state: UiState, name: str) -> None:
    state.settings = apply_look(state.settings, LOOK_PRESETS[name], name)
    state.ramp_replaced()
    state.messages.info(f"Look: {name}")


def load_look_file(state: UiState, path: str) -> None:
    """Apply a look file: shading, ramp, light colours, outline; the mesh and camera stay."""
    source = Path(path).expanduser()
    try:
        state.settings = apply_look(state.settings, load_look(source), source.name)
    except CelviewerError as error:
        state.messages.error(str(error))
        return
    state.ramp_replaced()
    state.messages.info(f"Loaded look {source.name}")


def save_look_file(state: UiState, path: str) -> None:
    target = _save_json(state, path, save_look)
    if target is None:
        return
    state.messages.info(f"Saved look {target}")


def restore_last_session(state: UiState, commands: Commands) -> None:
    path = last_session_path()
    if not path.is_file():
        state.messages.info("There is no last session yet.")
        return
    load_session_file(state, commands, str(path))
