"""What the settings need of the mesh beyond its build, computed off the GL thread.

Smoothed shading normals (one result per smoothing value) and intersection lines take from
tens of milliseconds to seconds on large meshes, so each frame asks :meth:`DerivedWork.update`
whether the current mesh has what the settings want; if not, a worker thread runs
``core.geometry.lines.prepare`` and the renderer picks the results up (they are kept with the
mesh) on the frame after they arrive. Until then the previous normals and lines stay.
"""

from __future__ import annotations

import threading

from celviewer.core.geometry.lines import missing, prepare
from celviewer.core.meshdata import RenderMesh
from celviewer.options import Settings


class DerivedWork:
    """One worker at a time; ``generation`` counts finished computations, so the window can
    redraw a scene whose settings did not change."""

    def __init__(self) -> None:
        self.generation = 0
        self._thread: threading.Thread | None = None
        self._finished = threading.Event()

    @property
    def busy(self) -> bool:
        return self._thread is not None

    def update(self, mesh: RenderMesh | None, settings: Settings) -> bool:
        """Start what ``settings`` need of ``mesh`` if nothing runs; True on the frame after
        a computation ended (redraw then)."""
        ended = False
        if self._thread is not None and self._finished.is_set():
            self._thread = None
            self.generation += 1
            ended = True
        if self._thread is None and mesh is not None and missing(mesh, settings):
            wanted = settings.copy()
            self._finished.clear()

            def run() -> None:
                try:
                    prepare(mesh, wanted)
                finally:
                    self._finished.set()

            self._thread = threading.Thread(target=run, name="mesh-derived", daemon=True)
            self._thread.start()
        return ended
