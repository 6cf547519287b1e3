"""A huge mesh's face indices in several index buffers, drawn as one.

A GL buffer's memory is allocated, and on llvmpipe filled, in the one call that makes it:
120 MB of indices at 10M triangles took 50 ms, and up to 200 ms in a virtual machine right
after another process had let go of gigabytes (fresh pages faulted in from the host). The
window spreads a huge mesh's upload over frames (``staging.py``), so no single allocation
may take a frame's time; the faces are therefore cut into buffers of at most
``FACES_PER_CHUNK`` triangles, and :class:`ChunkedVertexArray` draws a range of faces across
them as a vertex array draws a range of one.
"""

from __future__ import annotations

from collections.abc import Sequence

import moderngl
import numpy as np

#: Triangles per index buffer: 24 MB of indices.
FACES_PER_CHUNK = 2_000_000


def face_chunks(faces: np.ndarray, per_chunk: int | None = None) -> list[np.ndarray]:
    """Row slices of ``faces`` (views, not copies), in order, of at most ``per_chunk``
    (default ``FACES_PER_CHUNK``)."""
    per_chunk = max(int(per_chunk or FACES_PER_CHUNK), 1)
    return [faces[start:start + per_chunk] for start in range(0, max(len(faces), 1), per_chunk)]


class ChunkedVertexArray:
    """Vertex arrays over consecutive index buffers; :meth:`render` takes ``vertices`` and
    ``first`` in index units of the whole, as ``moderngl.VertexArray.render`` does."""

    def __init__(self, parts: Sequence[tuple[moderngl.VertexArray, int, int]]) -> None:
        #: (vertex array, first index of the whole it holds, how many indices).
        self.parts = list(parts)
        self.total = sum(count for _vao, _first, count in self.parts)

    def render(self, mode: int, vertices: int = -1, first: int = 0) -> None:
        end = self.total if vertices < 0 else first + vertices
        for vao, start, count in self.parts:
            low, high = max(first, start), min(end, start + count)
            if low < high:
                vao.render(mode, vertices=high - low, first=low - start)

    def release(self) -> None:
        for vao, _first, _count in self.parts:
            vao.release()
        self.parts.clear()


def chunked_vertex_array(ctx: moderngl.Context, program: moderngl.Program,
                         content: Sequence[tuple[moderngl.Buffer | str, ...]],
                         chunks: Sequence[tuple[moderngl.Buffer, int, int]],
                         per_index: int = 3) -> ChunkedVertexArray:
    """A vertex array per index buffer of ``chunks`` ((buffer, first face, faces)), each
    reading ``content``; ``per_index`` indices a face (3 for triangles)."""
    return ChunkedVertexArray([
        (ctx.vertex_array(program, content, index_buffer=buffer, index_element_size=4),
         per_index * first, per_index * count) for buffer, first, count in chunks])
