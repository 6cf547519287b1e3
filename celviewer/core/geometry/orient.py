"""The model's up axis: a mesh made Z-up (Blender, CAD) is turned so its up is +Y.

The turn is a rotation of the model by a multiple of 90 degrees (a signed permutation of
the axes, exact in floating point and keeping the triangles' winding), applied to the
source mesh before the render-mesh build; lights and the camera stay in the one world
convention (Y up, front +Z). Each turn also brings the model's front, as its up
convention usually has it, to +Z: a Z-up mesh faces -Y, which lands on +Z.
"""

from __future__ import annotations

import typing
from dataclasses import replace

import numpy as np

from celviewer.core.meshdata import SourceMesh
from celviewer.options import UpAxis

#: The model's possible up axes (``mesh.up``).
UP_AXES: tuple[str, ...] = typing.get_args(UpAxis)

#: Row-major rotations taking each up axis to +Y (determinant 1 each).
_TO_Y_UP: dict[str, tuple[tuple[int, int, int], ...]] = {
    "+y": ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    "-y": ((1, 0, 0), (0, -1, 0), (0, 0, -1)),
    "+z": ((1, 0, 0), (0, 0, 1), (0, -1, 0)),
    "-z": ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
    "+x": ((0, 1, 0), (-1, 0, 0), (0, 0, 1)),
    "-x": ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
}
assert set(_TO_Y_UP) == set(UP_AXES)


def up_rotation(up: str) -> np.ndarray:
    """The 3x3 rotation taking the model's ``up`` axis to +Y."""
    return np.array(_TO_Y_UP[up], dtype=np.float32)


def reorient(source: SourceMesh, from_up: str, to_up: str) -> SourceMesh:
    """``source`` (already turned for ``from_up``) turned for ``to_up`` instead; the
    same object when nothing changes."""
    if from_up == to_up:
        return source
    rotation = up_rotation(to_up) @ up_rotation(from_up).T

    def turn(rows: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(rows @ rotation.T, dtype=rows.dtype)

    normals = None if source.normals is None else turn(source.normals)
    tangents = None
    if source.tangents is not None:
        tangents = source.tangents.copy()
        tangents[:, :3] = turn(source.tangents[:, :3])
    return replace(source, positions=turn(source.positions), normals=normals,
                   tangents=tangents)


def orient(source: SourceMesh, up: str) -> SourceMesh:
    """A freshly read ``source`` (Y up as read) turned so that ``up`` points to +Y."""
    return reorient(source, "+y", up)
