"""Setting a program's uniforms: the one way every pass does it."""

from __future__ import annotations

from collections.abc import Mapping

import moderngl
import numpy as np

#: What a uniform takes: a number or tuple (set as its value), or bytes and arrays (matrices
#: through ``camera.gl_bytes``; uniform arrays: written as float32 rows).
UniformValue = bool | int | float | tuple[float, ...] | bytes | np.ndarray


def set_uniforms(program: moderngl.Program, values: Mapping[str, UniformValue]) -> None:
    """Write ``values`` into ``program``. A name the program lacks is skipped: drivers drop
    the uniforms a variant does not read, and one table of values serves every variant."""
    for name, value in values.items():
        uniform = program.get(name, None)
        if not isinstance(uniform, moderngl.Uniform):
            continue
        if isinstance(value, np.ndarray):
            uniform.write(np.ascontiguousarray(value, dtype="f4").tobytes())
        elif isinstance(value, bytes):
            uniform.write(value)
        else:
            uniform.value = value
