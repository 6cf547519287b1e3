"""A huge mesh's upload spread over frames before the loader hands it over (issue 16).

The window's thread copies every array of a render mesh into the driver; for 10M triangles
that is about a gigabyte and a third of a second on llvmpipe, one frame the window would
not answer in. :class:`MeshUploads` is ``MeshLoader.poll``'s ``prepare``: for a mesh from
``MIN_BYTES`` on it writes the buffers a time slice per frame (``core/render/staging.py``)
while the job still shows its spinner and Cancel, then lets the result through; its
:meth:`set_mesh` hands the written buffers to the renderer.
"""

from __future__ import annotations

import moderngl

from celviewer.app.loading.loader import LoadResult
from celviewer.core.meshdata import RenderMesh
from celviewer.core.render.renderer import Renderer
from celviewer.core.render.staging import STAGED, StagedBuffers

#: Meshes smaller than this upload in one frame (64 MB: about 0.03 s on llvmpipe).
MIN_BYTES = 64 * 2 ** 20
#: The upload's share of each frame.
SLICE_SECONDS = 0.02


def mesh_bytes(mesh: RenderMesh) -> int:
    arrays = (getattr(mesh, name) for name, _dtype in STAGED)
    return sum(array.nbytes for array in arrays if array is not None)


class MeshUploads:
    """At most one mesh being written; on the GL thread, with the window's context current."""

    def __init__(self, ctx: moderngl.Context, min_bytes: int = MIN_BYTES,
                 seconds: float = SLICE_SECONDS) -> None:
        self.ctx, self.min_bytes, self.seconds = ctx, min_bytes, seconds
        self._staged: StagedBuffers | None = None

    def ready(self, result: LoadResult | None) -> bool:
        """True once ``result``'s mesh may be handed over; None drops a staged upload."""
        mesh = result.mesh if result is not None else None
        if mesh is None:
            self._drop()
            return True
        if self._staged is None or self._staged.mesh is not mesh:
            self._drop()
            if mesh_bytes(mesh) < self.min_bytes:
                return True
            self._staged = StagedBuffers(self.ctx, mesh)
            return False  # the first slices in the next frame
        return self._staged.step(self.seconds)

    def set_mesh(self, renderer: Renderer, mesh: RenderMesh) -> None:
        """``renderer.set_mesh(mesh)`` with the buffers written for it; the rest are freed."""
        staged = self._staged if self._staged is not None and self._staged.mesh is mesh \
            else None
        try:
            renderer.set_mesh(mesh, staged)
        finally:
            if staged is not None:
                self._drop()

    def _drop(self) -> None:
        if self._staged is not None:
            self._staged.release()
            self._staged = None
