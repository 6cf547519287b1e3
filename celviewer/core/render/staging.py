"""A huge mesh's vertex and index buffers, written a slice at a time.

Uploading a render mesh is one memory copy per array into the driver, about 0.35 s for
the 940 MB of a 10M-triangle mesh on llvmpipe: a window that did it in one frame would
stop answering for that long. :class:`StagedBuffers` allocates the buffers up front and
writes them in slices within a time budget per call, so the window spreads the copy over
frames; ``Renderer.set_mesh(mesh, staged)`` then takes the written buffers instead of
uploading the arrays again (matched by the array's memory, so any array the renderer
converts on upload is simply uploaded as before).
"""

from __future__ import annotations

import time

import moderngl
import numpy as np

from celviewer.core.meshdata import RenderMesh
from celviewer.core.render.chunked import face_chunks

#: The arrays the renderer uploads, with the dtype it uploads them as.
STAGED = (("positions", "f4"), ("normals", "f4"), ("smooth_normals", "f4"), ("uvs", "f4"),
          ("colors", "f4"), ("faces", "u4"))
SLICE_BYTES = 8 * 2 ** 20


def _key(array: np.ndarray) -> tuple[int, int, str]:
    return array.__array_interface__["data"][0], array.nbytes, array.dtype.str


class StagedBuffers:
    """The buffers of ``mesh``'s large arrays; :meth:`step` makes and writes more of them.

    Each buffer is allocated in a step of its own: the driver touches all of a new buffer's
    memory (0.05 s per 100 MB here), so allocating them all at once would be the stall this
    class exists to avoid."""

    def __init__(self, ctx: moderngl.Context, mesh: RenderMesh) -> None:
        self.ctx, self.mesh = ctx, mesh
        #: Written buffers by array; an array the renderer uploads twice (the normals, when
        #: they are also the smooth normals, which smoothing does not rewrite) has two.
        self._buffers: dict[tuple[int, int, str], list[moderngl.Buffer]] = {}
        #: (bytes, buffer once allocated) of each array, in upload order.
        self._pending: list[tuple[np.ndarray, moderngl.Buffer | None]] = []
        #: Kept alive while the buffers wait: a converted copy's memory must not be reused
        #: by another array the renderer converts, or the keys would match the wrong buffer.
        self._arrays: list[np.ndarray] = []
        for name, dtype in STAGED:
            array = getattr(mesh, name)
            if array is None or array.nbytes == 0:
                continue
            array = np.ascontiguousarray(array, dtype=dtype)
            self._arrays.append(array)
            # the renderer keeps the faces in buffers of FACES_PER_CHUNK (chunked.py)
            for part in face_chunks(array) if name == "faces" else [array]:
                self._pending.append((part, None))
        self._offset = 0
        #: The farthest vertex's distance from the origin, found slice by slice as the
        #: positions are written (the renderer's own pass over them would be one more stall).
        self.radius: float | None = None
        self._positions = self._arrays[0] if self._arrays and mesh.positions.size else None
        self._farthest = 0.0

    @property
    def done(self) -> bool:
        return not self._pending

    def step(self, seconds: float) -> bool:
        """Allocate the next buffer, or write slices for about ``seconds`` (at least one);
        True once everything is written."""
        until = time.perf_counter() + seconds
        while self._pending:
            array, buffer = self._pending[0]
            if buffer is None:
                buffer = self.ctx.buffer(reserve=array.nbytes)
                self._pending[0] = (array, buffer)
                self._buffers.setdefault(_key(array), []).append(buffer)
                break
            data = array.reshape(-1).view(np.uint8)
            end = min(self._offset + SLICE_BYTES, len(data))
            buffer.write(data[self._offset:end], offset=self._offset)
            if array is self._positions:
                rows = array[self._offset // 12:-(-end // 12)]  # (N, 3) float32: 12 bytes
                self._farthest = max(self._farthest, float(np.einsum("ij,ij->i", rows,
                                                                     rows).max()))
                if end == len(data):
                    self.radius = float(np.sqrt(self._farthest))
            self._offset = end
            if end == len(data):
                self._pending.pop(0)
                self._offset = 0
            if time.perf_counter() >= until:
                break
        return self.done

    def take(self, array: np.ndarray) -> moderngl.Buffer | None:
        """The written buffer holding ``array`` (it then belongs to the caller), or None."""
        if self._pending:
            return None
        written = self._buffers.get(_key(array))
        if not written:
            return None
        buffer = written.pop(0)
        if not written:
            del self._buffers[_key(array)]
        return buffer

    def release(self) -> None:
        """Free the buffers nobody took."""
        for written in self._buffers.values():
            for buffer in written:
                buffer.release()
        self._buffers.clear()
        self._pending.clear()
        self._arrays.clear()
