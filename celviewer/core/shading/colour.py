"""The sRGB transfer function, both ways.

celviewer's colours and textures are sRGB-encoded, as the picture is, and its ramp's tones
multiply them as they are (the article's convention). glTF and MToon give their colour
factors in linear light (VRMC_materials_mtoon-1.0, "Types"): those are encoded when read
and decoded when written, and terms that add light (MToon's rim, matcap, emission and
ambient) are added in linear light (``shaders/mtoon.glsl`` has the same two functions).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def srgb_to_linear(values: np.ndarray | Sequence[float]) -> np.ndarray:
    """sRGB-encoded values in 0..1 to linear light (IEC 61966-2-1)."""
    c = np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(values: np.ndarray | Sequence[float]) -> np.ndarray:
    """Linear light in 0..1 to sRGB-encoded values (above 1: clipped to 1)."""
    c = np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1.0 / 2.4) - 0.055)
