"""Strokes cut at a MASK material's holes, as every outline method cuts its lines there.

The outline shaders discard a line's fragment where the material's alpha at the fragment's uv
(nearest texel) is below the cut-off (``shaders/outline.frag``). Strokes are chained and
tapered on the CPU, so they are cut there instead, before chaining: an edge on a face of a
MASK material is sampled about every pixel along its length, the runs that lie on holes are
dropped, and what is left of it are new edges, so a stroke running into a hole ends at its
rim and tapers there, as at any end (Blender's Line Art cuts its strokes at masks alike).
"""

from __future__ import annotations

import numpy as np

from celviewer.core.geometry.width_curves import barycentric
from celviewer.core.meshdata import Material, RenderMesh

#: Samples along one edge at most (an edge across the whole picture is cut to this).
MAX_SAMPLES = 512


def cuts_holes(material: Material) -> bool:
    """Whether ``material``'s lines stop at its holes: a MASK material with a texture, or
    whose colour's alpha alone is below its cut-off (then it is all hole)."""
    return material.alpha_mode == "MASK" and (
        material.texture is not None or material.color[3] < material.alpha_cutoff)


def alpha_at(material: Material, uvs: np.ndarray) -> np.ndarray:
    """The material's alpha (colour alpha times the texture's) at ``uvs`` (..., 2), as
    ``outline.frag`` reads it: the uv transform, mirrored axes folded, coordinates outside
    0..1 wrapped, then the nearest texel (rows top-first in ``Material.texture``; v = 0 is the
    image's bottom row)."""
    if material.texture is None:
        return np.full(uvs.shape[:-1], float(material.color[3]))
    uv = uvs * np.asarray(material.uv_scale) + np.asarray(material.uv_offset)
    for axis, wrap in enumerate(material.wrap):
        if wrap == "mirror":
            uv[..., axis] = 1.0 - np.abs(np.mod(uv[..., axis], 2.0) - 1.0)
    outside = (uv < 0.0) | (uv > 1.0)
    uv = np.where(outside, uv - np.floor(uv), uv)
    texture = material.texture
    height, width = texture.shape[:2]
    column = np.clip((uv[..., 0] * width).astype(np.int64), 0, width - 1)
    row = height - 1 - np.clip((uv[..., 1] * height).astype(np.int64), 0, height - 1)
    alpha = texture[row, column, 3].astype(np.float64) / 255.0 if texture.ndim == 3 and \
        texture.shape[2] == 4 else np.ones(row.shape)
    result: np.ndarray = material.color[3] * alpha
    return result


def cut_at_holes(mesh: RenderMesh, points: np.ndarray, faces: np.ndarray,
                 pixels: np.ndarray, material_of_face: np.ndarray,
                 materials: list[Material]) -> tuple[np.ndarray, np.ndarray] | None:
    """What is left of edges ((S, 2, 3) ``points`` on ``faces``, ``pixels`` long on screen)
    where the material of their face (``material_of_face``: an index into ``materials`` per
    face, -1 for none) has holes: (P,) the edge each piece comes from and (P, 2) the fractions
    along it where the piece starts and ends. None when nothing is cut (the edges stay as
    they are). An edge that keeps all its samples stays one piece from 0 to 1."""
    holed = [index for index, material in enumerate(materials) if cuts_holes(material)]
    if mesh.uvs is None:  # no uvs: only the materials cut away whole
        holed = [index for index in holed if materials[index].texture is None]
    if not holed or not len(points):
        return None
    owner_material = material_of_face.take(faces)
    tested = np.flatnonzero(np.isin(owner_material, holed))
    if not len(tested):
        return None
    samples = np.clip(np.ceil(pixels.take(tested)), 1, MAX_SAMPLES).astype(np.int64)
    # the sample at the middle of each of an edge's ``samples`` equal parts
    edge = np.repeat(tested, samples)
    first = np.cumsum(samples) - samples
    step = np.arange(len(edge)) - np.repeat(first, samples)
    middle = (step + 0.5) / np.repeat(samples, samples)
    ends = points.take(edge, axis=0)
    at = ends[:, 0] + (ends[:, 1] - ends[:, 0]) * middle[:, None]
    weights = barycentric(mesh, faces.take(edge), at[:, None])[:, 0]  # (N, 3)
    uvs = np.zeros((len(edge), 2))
    if mesh.uvs is not None:
        corner_uvs = np.asarray(mesh.uvs, dtype=np.float64).take(
            mesh.faces.take(faces.take(edge), axis=0), axis=0)  # (N, 3, 2)
        uvs = np.einsum("nk,nkc->nc", weights, corner_uvs)
    solid = np.ones(len(edge), dtype=bool)
    for index in holed:
        rows = np.flatnonzero(owner_material.take(edge) == index)
        material = materials[index]
        solid[rows] = alpha_at(material, uvs[rows]) >= material.alpha_cutoff
    if solid.all():
        return None
    # runs of solid samples, per edge: a run starts where a solid sample follows a hole or
    # the edge's start, and ends where a hole or the edge's end follows
    start_of_edge = np.zeros(len(edge), dtype=bool)
    start_of_edge[first] = True
    begins = solid & (start_of_edge | ~np.r_[False, solid[:-1]])
    end_of_edge = np.r_[start_of_edge[1:], True]
    finishes = solid & (end_of_edge | ~np.r_[solid[1:], False])
    run_edge = edge.compress(begins)
    total = np.repeat(samples, samples)
    run_start = step.compress(begins) / total.compress(begins)
    run_end = (step.compress(finishes) + 1) / total.compress(finishes)
    untouched = np.ones(len(points), dtype=bool)
    untouched[tested] = False
    kept = np.flatnonzero(untouched)
    owner = np.concatenate([kept, run_edge])
    fractions = np.concatenate([np.stack([np.zeros(len(kept)), np.ones(len(kept))], axis=1),
                                np.stack([run_start, run_end], axis=1)])
    order = np.argsort(owner, kind="stable")
    return owner.take(order), fractions.take(order, axis=0)
