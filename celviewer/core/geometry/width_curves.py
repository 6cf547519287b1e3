"""Line widths along a line (``--outline-width-by``): by distance to the camera, by a vertex
colour channel, or by a texture's brightness at the line's uvs.

Widths are evaluated at the two points of every drawn edge, from the face the edge lies on
(its vertex colours and uvs interpolated at the point, so an intersection segment's ends,
which lie inside faces, read what the surface holds there). The result is in pixels at the
reference height (``lines.reference_height``), as every line width.
"""

from __future__ import annotations

import numpy as np

from celviewer.core.meshdata import RenderMesh
from celviewer.options import WidthCurve


def barycentric(mesh: RenderMesh, faces: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(S, K, 3) weights of each of the K points of edge s in face ``faces[s]``' corners."""
    corners = np.asarray(mesh.positions, dtype=np.float64).take(
        mesh.faces.take(faces, axis=0), axis=0)  # (S, 3, 3)
    origin = corners[:, 0][:, None]
    e1 = (corners[:, 1] - corners[:, 0])[:, None]
    e2 = (corners[:, 2] - corners[:, 0])[:, None]
    d = points - origin
    d11, d12, d22 = (e1 * e1).sum(-1), (e1 * e2).sum(-1), (e2 * e2).sum(-1)
    p1, p2 = (d * e1).sum(-1), (d * e2).sum(-1)
    det = d11 * d22 - d12 * d12
    det = np.where(np.abs(det) < 1e-30, 1.0, det)
    v = (d22 * p1 - d12 * p2) / det
    w = (d11 * p2 - d12 * p1) / det
    weights: np.ndarray = np.stack([1.0 - v - w, v, w], axis=-1)
    return weights


def _interpolate(values: np.ndarray, mesh: RenderMesh, faces: np.ndarray,
                 points: np.ndarray) -> np.ndarray:
    """A per-vertex attribute (V, C) at the points (S, K, 3) of faces (S,): (S, K, C)."""
    weights = barycentric(mesh, faces, points)
    corner_values = np.asarray(values, dtype=np.float64).take(mesh.faces.take(faces, axis=0),
                                                              axis=0)  # (S, 3, C)
    result: np.ndarray = np.einsum("skc,scd->skd", weights, corner_values)
    return result


def distance_range(mesh: RenderMesh, eye: np.ndarray) -> tuple[float, float]:
    """The distances from ``eye`` to the mesh's nearest and farthest points (its vertices)."""
    distance = np.linalg.norm(np.asarray(mesh.positions, dtype=np.float64) - eye, axis=1)
    return (float(distance.min()), float(distance.max())) if len(distance) else (0.0, 1.0)


def texture_brightness(texture: np.ndarray, uvs: np.ndarray) -> np.ndarray:
    """Rec. 709 luma (0..1) of an (H, W, C) uint8 image, rows top-first, at uvs (..., 2)
    (glTF/OBJ convention: v up, repeating), nearest texel."""
    height, width = texture.shape[:2]
    u = np.mod(uvs[..., 0], 1.0)
    v = np.mod(uvs[..., 1], 1.0)
    column = np.minimum((u * width).astype(np.int64), width - 1)
    row = np.minimum(((1.0 - v) * height).astype(np.int64), height - 1)
    texel = texture[row, column].astype(np.float64) / 255.0
    if texture.shape[2] < 3:
        luma: np.ndarray = texel[..., 0]
        return luma
    luma = texel[..., 0] * 0.2126 + texel[..., 1] * 0.7152 + texel[..., 2] * 0.0722
    return np.asarray(luma)


def curve_widths(curve: WidthCurve, width: np.ndarray, mesh: RenderMesh, faces: np.ndarray,
                 points: np.ndarray, eye: np.ndarray,
                 texture: np.ndarray | None = None,
                 span: tuple[float, float] | None = None) -> np.ndarray:
    """(S, 2) widths in pixels at the points (S, 2, 3) of edges lying on ``faces``, whose
    own width is ``width`` (S,). ``span``: the distance curve's near and far distances where
    the curve names none (default: the mesh's nearest and farthest points from ``eye``)."""
    own = np.broadcast_to(np.asarray(width, dtype=np.float64)[:, None], points.shape[:2])
    if curve.kind == "distance":
        near, far = curve.near, curve.far
        if near is None or far is None:
            near, far = span if span is not None else distance_range(mesh, eye)
        distance = np.linalg.norm(points - eye, axis=-1)
        t = np.clip((distance - near) / max(far - near, 1e-12), 0.0, 1.0)
        result: np.ndarray = curve.near_px + (curve.far_px - curve.near_px) * t
        return result
    if curve.kind == "vertex-color":
        if mesh.colors is None:
            return np.array(own)
        colours = np.asarray(mesh.colors, dtype=np.float64)
        if colours.max(initial=0.0) > 1.0:  # stored as bytes
            colours = colours / 255.0
        if curve.channel >= colours.shape[1]:
            return np.array(own)
        factor = _interpolate(colours[:, curve.channel:curve.channel + 1], mesh, faces,
                              points)[..., 0]
        return np.asarray(own * np.clip(factor, 0.0, 1.0))
    if curve.kind == "texture":
        if texture is None or mesh.uvs is None:
            return np.array(own)
        uvs = _interpolate(mesh.uvs, mesh, faces, points)
        return np.asarray(own * texture_brightness(texture, uvs))
    return np.array(own)
