"""What ``celviewer export --to TARGET`` asks of a target (``targets``): its own module, so
that the targets' writers can name it without importing the table of targets."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from celviewer.core.meshdata import SourceMesh
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.core.io.opening import Opening


@dataclass(frozen=True)
class ExportRequest:
    input: Path
    output: Path
    settings: Settings
    #: The look the input opens in (``core.io.opening``): what the user did not change.
    opened: Settings
    mesh: SourceMesh
    force: bool = False
    #: The first view ``celviewer render`` would give the mesh (its framing and key light:
    #: ``core.io.opening.apply_opening``) for targets that carry a camera; None where the
    #: settings' camera is already the one to carry (the window's).
    framing: Opening | None = None
