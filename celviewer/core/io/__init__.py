"""Mesh files: one module per format, one loader table, and the public entry points.

``load_mesh`` (read then build), ``read_mesh`` (a file into a ``SourceMesh``),
``build_render_mesh`` (a ``SourceMesh`` into the ``RenderMesh`` the GPU draws) and
``SUPPORTED_EXTENSIONS``. Laid out like trimesh's ``exchange/``: ``obj``, ``stl``, ``ply``,
``off``, ``gltf`` each declare their row of the table (``table.FORMATS``), ``scene`` reads
through trimesh inside the mesh's folder, ``textures`` reads images, ``preflight`` holds the
checks every format shares.
"""

from celviewer.core.geometry import build_render_mesh
from celviewer.core.io.reading import load_mesh, read_mesh
from celviewer.core.io.table import FORMATS, SUPPORTED_EXTENSIONS
from celviewer.core.meshdata import RenderMesh, SourceMesh

__all__ = ["FORMATS", "SUPPORTED_EXTENSIONS", "RenderMesh", "SourceMesh", "build_render_mesh",
           "load_mesh", "read_mesh"]
