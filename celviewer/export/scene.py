"""The scene the exports that carry a whole scene (``blender``, ``threejs``) write: the mesh
and the settings as ``celviewer render`` draws them, made in one place so that each target's
picture is celviewer's."""

from __future__ import annotations

from typing import TYPE_CHECKING

from celviewer.core.geometry import build_render_mesh
from celviewer.core.geometry.lines import prepare
from celviewer.core.geometry.orient import orient
from celviewer.core.io.opening import apply_opening
from celviewer.core.meshdata import RenderMesh
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.export.request import ExportRequest


def export_scene(request: ExportRequest) -> tuple[Settings, RenderMesh]:
    """The request's mesh turned to its up axis and built (split normals, and what the look
    needs beyond: ``prepare``), and its settings with the first view's framing and key light
    (``apply_opening``) where the request asks for them (a copy then)."""
    settings = request.settings
    mesh = build_render_mesh(orient(request.mesh, settings.mesh.up), settings.mesh.crease_angle)
    prepare(mesh, settings)
    if request.framing is not None:  # the camera and key light ``celviewer render`` frames
        settings = settings.copy()
        width, height = settings.export.size
        apply_opening(settings, mesh, width / height, request.framing)
    return settings, mesh
