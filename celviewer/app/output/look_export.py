"""The Output tab's Export: the look written for another program by a target of
``export.targets`` (what ``celviewer export --to TARGET`` writes), into the screenshot
folder as ``STEM-TARGET-NNNN.SUFFIX`` with the first free number, so nothing is overwritten.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from celviewer.app.documents.files import write_failure
from celviewer.core.errors import CelviewerError
from celviewer.core.files import make_folder, next_free_path

if TYPE_CHECKING:
    from celviewer.app.state import UiState


def export_look(state: UiState, target_name: str) -> Path | None:
    """Write the shown mesh's look for ``target_name``; says how it went in a message."""
    from celviewer.core.geometry.orient import reorient
    from celviewer.core.io.opening import opening_look
    from celviewer.export.targets import TARGETS, ExportRequest
    from celviewer.options import Settings

    mesh, settings = state.mesh, state.settings
    if mesh is None or settings.mesh.path is None:
        state.messages.error("Open a mesh first: there is no look to export.")
        return None
    target = TARGETS[target_name]
    # the shown mesh is turned to its up axis already; a target turns it itself
    source = reorient(mesh.source, settings.mesh.up, "+y")
    try:
        folder = make_folder(Path(settings.export.folder).expanduser())
    except OSError as error:
        failure = write_failure(settings.export.folder, error)
        state.messages.error(f"The export was not saved: {failure}")
        return None
    output = next_free_path(folder, f"{Path(source.name).stem}-{target_name}",
                            target.suffixes[0])
    request = ExportRequest(Path(settings.mesh.path), output, settings.copy(),
                            opening_look(Settings(), source), source)
    problem = target.refuses(request)
    if problem:
        state.messages.error(f"{source.name} {problem}.")
        return None
    try:
        warnings = target.write(request)
    except CelviewerError as error:
        state.messages.error(f"The export failed: {error}")
        return None
    except OSError as error:
        state.messages.error(f"The export was not saved: {write_failure(output, error)}")
        return None
    state.last_export = str(output)
    note = f"; {len(warnings)} things are not carried over (its header lists them)" \
        if warnings else ""
    state.messages.info(f"Exported the look for {target_name}: {output}{note}")
    return output
