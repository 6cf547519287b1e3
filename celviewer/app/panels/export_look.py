"""The Output tab's Export section: ``celviewer export --to TARGET`` from the window, for the
mesh shown in its current look (``export.targets.TARGETS``, the command's one table).

The output is a typed path; empty, it is ``FOLDER/STEM`` with the target's first suffix in
the screenshot folder. An output that exists is never overwritten from here: the sentence
says so and nothing is written.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from imgui_bundle import imgui

from celviewer.app.documents.files import write_failure
from celviewer.app.gui.widgets import tooltip
from celviewer.core.errors import CelviewerError

if TYPE_CHECKING:
    from celviewer.app.actions import Actions
    from celviewer.app.state import UiState


def export_path(state: UiState, target: str) -> Path:
    """Where the Export button writes: the typed path, else the screenshot folder's
    ``STEM.SUFFIX``."""
    from celviewer.export.targets import TARGETS

    typed = state.fields.export_output.text.strip()
    if typed:
        return Path(typed).expanduser()
    stem = Path(state.mesh.name).stem if state.mesh is not None else "celviewer"
    folder = Path(state.settings.export.folder).expanduser()
    return folder / f"{stem}{TARGETS[target].suffixes[0]}"


def export_look(state: UiState, target: str, output: Path) -> list[Path] | None:
    """Write the mesh shown, in the window's look, with ``target``; say what happened in the
    messages. Returns the file named (None: nothing written)."""
    from celviewer.core.io.opening import opening_look
    from celviewer.export.targets import TARGETS, ExportRequest
    from celviewer.options import Settings

    mesh = state.mesh
    source = state.settings.mesh.path
    if mesh is None or source is None:
        state.messages.error("Nothing to export: open a mesh file first")
        return None
    row = TARGETS[target]
    if output.suffix.lower() not in row.suffixes:
        state.messages.error(f"{output.name} cannot be written by the {target} export; it "
                             f"writes {' or '.join(row.suffixes)} files")
        return None
    request = ExportRequest(Path(source), output, state.settings.copy(),
                            opening_look(Settings(), mesh.source), mesh.source, force=False)
    try:
        problem = row.refuses(request)
        if problem:
            raise CelviewerError(Path(source).name, problem)
        output.parent.mkdir(parents=True, exist_ok=True)
        warnings = row.write(request)
    except CelviewerError as error:
        state.messages.error(f"The export failed: {error}")
        return None
    except OSError as error:
        state.messages.error(f"The export was not written: {write_failure(str(output), error)}")
        return None
    for warning in dict.fromkeys(warnings):
        state.messages.info(warning)
    state.messages.info(f"Exported {output}")
    return [output]


def draw_export_section(state: UiState, actions: Actions) -> None:
    """A target, the output and the Export button."""
    from celviewer.export.targets import TARGETS

    names = list(TARGETS)
    current = names.index(state.export_target) if state.export_target in names else 0
    changed, chosen = imgui.combo("target##export", current, names)
    if changed:
        state.export_target = names[chosen]
    tooltip(TARGETS[names[current]].help)
    field = state.fields.export_output
    clicked = field.draw(("Export",), False)
    target = state.export_target if state.export_target in names else names[0]
    imgui.text_disabled(f"writes {export_path(state, target)}")
    if clicked == "Export":
        export_look(state, target, export_path(state, target))
