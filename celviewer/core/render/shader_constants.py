"""Numbers both the Python side and the shaders use, defined once, here.

Every shader stage gets them as generated ``#define``s after its ``#version`` line
(``glsl.expand_includes``), so a shader names ``LINE_BOUNDARY`` where it once wrote ``2``
beside a Python table that had to agree with it by hand.
``tests/core/render/test_shader_constants.py`` fails when a shader compares a uniform that
carries one of these codes with a bare number, or defines one of these names itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from celviewer.options import MAX_LIGHTS, MAX_SHADOW_LIGHTS

#: The faces of a cube shadow map (``shadow_maps.CUBE_AXES``).
CUBE_FACES = 6


class LineKind(IntEnum):
    """``u_kind`` of ``shaders/lines.geom``: which facing test a line type's edges take."""

    CREASE = 0
    MATERIAL = 1
    BOUNDARY = 2
    INTERSECTION = 3


class AaPass(IntEnum):
    """``u_aa_pass`` of the outline and line shaders (``edge_aa.coverage_passes``)."""

    OFF = 0
    COVERAGE = 1  # the uncovered share of each pixel into alpha
    COLOUR = 2  # the line colour mixed in by that share


def line_kind(kind: str) -> LineKind:
    """The code of line type ``kind`` (one of ``options.LINE_TYPES``)."""
    return LineKind[kind.upper()]


@dataclass(frozen=True)
class SharedConstant:
    name: str
    value: int
    #: The uniforms a shader compares this code with: a bare number beside one of them is a
    #: hand-made copy. A constant without carriers may not appear as a bare number at all.
    carriers: tuple[str, ...] = ()


SHADER_CONSTANTS: tuple[SharedConstant, ...] = (
    *(SharedConstant(f"LINE_{kind.name}", int(kind), ("u_kind",)) for kind in LineKind),
    *(SharedConstant(f"AA_PASS_{step.name}", int(step), ("u_aa_pass",)) for step in AaPass),
    # the light arrays are sized per variant; more than this is never packed (shading/lights)
    SharedConstant("MAX_LIGHTS", MAX_LIGHTS),
    # the shadow atlas's tiles: a cube light has six (core/render/shadow_maps.py)
    SharedConstant("CUBE_FACES", CUBE_FACES, ("tiles.y",)),
    SharedConstant("MAX_SHADOW_TILES", MAX_SHADOW_LIGHTS * CUBE_FACES, ("tile",)),
)

def constant_defines() -> list[str]:
    """The ``#define`` lines of :data:`SHADER_CONSTANTS`."""
    return [f"#define {constant.name} {constant.value}" for constant in SHADER_CONSTANTS]
