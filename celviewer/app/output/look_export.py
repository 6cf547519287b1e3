"""The Output tab's Export: the look written for another program by a target of
``export.targets`` (what ``celviewer export --to TARGET`` writes), into the screenshot
folder as ``STEM-TARGET-NNNN.SUFFIX`` with the first free number, so nothing is overwritten;
and Save as VRM / Save as GLB: the shown file with its materials' edited values (the
``vrm`` and ``gltf`` targets' writer, ``export.gltf_write``) at a path the user names,
written whole or not at all, over a file that is there only where the system's save dialog
asked "replace?" and the user said yes.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from celviewer.app.documents.files import write_failure
from celviewer.core.errors import CelviewerError
from celviewer.core.files import make_folder, next_free_path

if TYPE_CHECKING:
    from celviewer.app.state import UiState
    from celviewer.export.request import ExportRequest

#: What Save as writes, by target: the menu's word for it and the file's suffix.
SAVE_TARGETS: dict[str, tuple[str, str]] = {"vrm": ("VRM", ".vrm"), "gltf": ("GLB", ".glb")}


def _request(state: UiState, output: Path, replace: bool = False) -> ExportRequest | None:
    """The request a target writes for the shown mesh (``replace``: over a file that is
    there, still atomically); None (with a message) without one."""
    from celviewer.core.geometry.orient import reorient
    from celviewer.core.io.opening import opening_look
    from celviewer.export.request import ExportRequest
    from celviewer.options import Settings

    mesh, settings = state.mesh, state.settings
    if mesh is None or settings.mesh.path is None:
        state.messages.error("Open a mesh first: there is no look to export.")
        return None
    # the shown mesh is turned to its up axis already; a target turns it itself
    source = reorient(mesh.source, settings.mesh.up, "+y")
    return ExportRequest(Path(settings.mesh.path), output, settings.copy(),
                         opening_look(Settings(), source), source, force=replace)


def _write(state: UiState, target_name: str, request: ExportRequest) -> list[str] | None:
    """Run the target's writer; its warnings, or None after a message saying why not."""
    from celviewer.export.targets import TARGETS

    target = TARGETS[target_name]
    problem = target.refuses(request)
    if problem:
        state.messages.error(f"{request.mesh.name} {problem}.")
        return None
    try:
        return target.write(request)
    except CelviewerError as error:
        state.messages.error(f"The export failed: {error}")
    except OSError as error:
        state.messages.error(f"The export was not saved: {write_failure(request.output, error)}")
    return None


def export_look(state: UiState, target_name: str) -> Path | None:
    """Write the shown mesh's look for ``target_name``; says how it went in a message."""
    from celviewer.export.targets import TARGETS

    if state.mesh is None:
        state.messages.error("Open a mesh first: there is no look to export.")
        return None
    try:
        folder = make_folder(Path(state.settings.export.folder).expanduser())
    except OSError as error:
        failure = write_failure(state.settings.export.folder, error)
        state.messages.error(f"The export was not saved: {failure}")
        return None
    output = next_free_path(folder, f"{Path(state.mesh.name).stem}-{target_name}",
                            TARGETS[target_name].suffixes[0])
    request = _request(state, output)
    warnings = _write(state, target_name, request) if request is not None else None
    if warnings is None:
        return None
    state.last_export = str(output)
    note = f"; {len(warnings)} things are not carried over (its header lists them)" \
        if warnings else ""
    state.messages.info(f"Exported the look for {target_name}: {output}{note}")
    return output


def cannot_save(state: UiState, target_name: str) -> str | None:
    """Why the shown file cannot be saved by ``target_name`` (Save as VRM: a VRM avatar;
    Save as GLB: a .glb or .vrm file), in a sentence; None: it can."""
    mesh, path = state.mesh, state.settings.mesh.path
    if target_name == "vrm":
        fits = mesh is not None and mesh.source.kind in ("vrm0", "vrm1")
        what = "a VRM avatar"
    else:
        fits = mesh is not None and path is not None and \
            Path(path).suffix.lower() in (".glb", ".vrm")
        what = "a .glb or .vrm file"
    if fits and path is not None:
        return None
    return f"Save as {SAVE_TARGETS[target_name][0]} saves {what}: open one first."


def can_save(state: UiState, target_name: str) -> bool:
    return cannot_save(state, target_name) is None


def default_save_path(state: UiState, target_name: str) -> str:
    """Where Save as offers to write: ``STEM-edited-NNNN`` in the screenshot folder."""
    suffix = SAVE_TARGETS[target_name][1]
    stem = Path(state.mesh.name).stem if state.mesh is not None else "model"
    folder = Path(state.settings.export.folder).expanduser()
    return str(next_free_path(folder, f"{stem}-edited", suffix))


def save_model(state: UiState, target_name: str, path: str,
               replace: bool = False) -> Path | None:
    """Save the shown file with its materials' edited values at ``path`` (the target's
    suffix added where it has none of its own). A file already there is replaced (whole, at
    once) only with ``replace``: the system's save dialog asked the user and they said yes;
    a name typed in the Export section is never written over."""
    from celviewer.export.targets import TARGETS

    problem = cannot_save(state, target_name)
    if problem:
        state.messages.error(problem)
        return None
    output = Path(path.strip().strip('"')).expanduser().absolute()
    if output.suffix.lower() not in TARGETS[target_name].suffixes:
        output = output.with_name(output.name + SAVE_TARGETS[target_name][1])
    if not replace and (output.exists() or output.is_symlink()):
        state.messages.error(f"{output.name} already exists, so it was not overwritten: "
                             f"choose another name.")
        return None
    request = _request(state, output, replace)
    warnings = _write(state, target_name, request) if request is not None else None
    if warnings is None:
        return None
    state.last_export = str(output)
    state.messages.clear_errors()
    state.messages.info(f"Saved {output}" + (f" ({' '.join(warnings)})" if warnings else ""))
    return output
