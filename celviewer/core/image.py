"""PNG export that never overwrites silently and never leaves half a file."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
from PIL import Image

from celviewer.core.errors import CelviewerError
from celviewer.core.files import atomic_write_bytes, write_problem


class ExistsError(CelviewerError):
    """The export target exists and overwriting was not asked for."""


class WriteError(CelviewerError):
    """The export target could not be written: the sentence says what the OS said."""


def encode_png(rgba: np.ndarray, *, keep_alpha: bool = True) -> bytes:
    image = Image.fromarray(np.ascontiguousarray(rgba), "RGBA")
    if not keep_alpha:
        image = image.convert("RGB")
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    return buffer.getvalue()


def encode_png_with_text(pixels: np.ndarray, text: dict[str, str], *,
                         keep_alpha: bool = True) -> bytes:
    """``pixels`` as a PNG with ``text`` in its text chunks: (H, W, 4) uint8 as RGBA (RGB
    without ``keep_alpha``), (H, W) uint16 as 16-bit grey (a render pass's depth)."""
    from PIL.PngImagePlugin import PngInfo

    info = PngInfo()
    for key, value in text.items():
        info.add_itxt(key, value)
    if pixels.dtype == np.uint16:
        image = Image.fromarray(np.ascontiguousarray(pixels, dtype="<u2"))  # 16-bit grey
    else:
        image = Image.fromarray(np.ascontiguousarray(pixels), "RGBA")
        if not keep_alpha:
            image = image.convert("RGB")
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", pnginfo=info)
    return buffer.getvalue()


def save_png(path: str | os.PathLike[str], rgba: np.ndarray, *, overwrite: bool = False,
             keep_alpha: bool = True) -> Path:
    """Write ``rgba`` (H, W, 4 uint8, rows top-first) as a PNG, atomically.

    Without ``overwrite`` an existing file is never replaced, even if it appears
    while encoding (see ``atomic_write_bytes``).
    """
    target = Path(path)
    if not overwrite and target.exists():
        raise ExistsError(target.name, "already exists; not overwritten")
    data = encode_png(rgba, keep_alpha=keep_alpha)
    try:
        atomic_write_bytes(target, data, overwrite=overwrite)
    except FileExistsError:
        raise ExistsError(target.name, "already exists; not overwritten") from None
    except OSError as error:  # a folder, a full disk, a size limit, a read-only place...
        raise WriteError(target.name or str(target), write_problem(error)) from None
    return target
