"""Texture images: the suffixes taken for images, the size limit, and reading one into RGBA."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from celviewer.core.errors import MeshLoadError, describe_error
from celviewer.core.userfiles import check_user_file, file_name

#: File suffixes read as images (textures a mesh refers to, images dropped on the window).
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tga", ".tif", ".tiff", ".gif", ".webp")

#: Textures above this many pixels are refused before they are decoded (8192 x 8192 RGBA is
#: 256 MB; GPUs commonly allow 16384 x 16384, which would be 1 GB).
MAX_TEXTURE_PIXELS = 8192 * 8192


def texture_size_problem(width: int, height: int) -> str | None:
    """Why an image of this size is refused as a texture, if it is."""
    if width * height > MAX_TEXTURE_PIXELS:
        side = int(MAX_TEXTURE_PIXELS ** 0.5)
        return (f"is {width}x{height} pixels, larger than the {side}x{side} celviewer "
                "accepts for a texture")
    return None


def image_to_array(image: Any) -> np.ndarray:
    """A PIL image as (H, W, 4) uint8, rows top-first."""
    if image.mode not in ("RGBA", "RGB", "L", "LA", "P", "PA", "CMYK", "YCbCr", "1"):
        # 16-bit and float images: scale down to 8 bits before adding channels
        array = np.asarray(image, dtype=np.float64)
        top = array.max() if array.size else 1.0
        array = np.clip(array / (top if top > 0 else 1.0) * 255.0, 0, 255).astype(np.uint8)
        from PIL import Image

        image = Image.fromarray(array)
    return np.ascontiguousarray(np.asarray(image.convert("RGBA"), dtype=np.uint8))


def read_texture(texture: str | os.PathLike[str]) -> tuple[np.ndarray, str]:
    """A texture image the user named, as (H, W, 4) uint8 rows top-first, and its name."""
    path = check_user_file(texture, MeshLoadError, "texture image")
    name = file_name(path)
    try:
        from PIL import Image

        with Image.open(path) as image:
            problem = texture_size_problem(*image.size)
            if problem:
                raise MeshLoadError(name, problem)
            image.load()
            return image_to_array(image), name
    except MeshLoadError:
        raise
    except Image.DecompressionBombError:
        raise MeshLoadError(name, "is far too large an image to use as a texture") from None
    except MemoryError:
        raise MeshLoadError(name, "the texture image is too large to load") from None
    except Image.UnidentifiedImageError:
        raise MeshLoadError(name, "is not an image (or not in a format celviewer "
                            "reads)") from None
    except Exception as error:
        raise MeshLoadError(name, f"is not a readable image ({describe_error(error)})") from None


#: MTL texture options and how many arguments each takes at most (``-s u [v [w]]``).
_MAP_OPTIONS = {"-s": 3, "-o": 3, "-t": 3, "-mm": 2, "-bm": 1, "-boost": 1, "-texres": 1,
                "-imfchan": 1, "-blendu": 1, "-blendv": 1, "-clamp": 1, "-cc": 1, "-type": 1}


def split_map_options(text: str) -> tuple[str, dict[str, list[str]]]:
    """An MTL map statement's file name and its options: ``"-s 2 2 skin.png"`` ->
    ``("skin.png", {"-s": ["2", "2"]})``. Numeric options take up to their count of numbers."""
    tokens = text.split()
    options: dict[str, list[str]] = {}
    index = 0
    while index < len(tokens) and tokens[index].lower() in _MAP_OPTIONS:
        key = tokens[index].lower()
        index += 1
        values: list[str] = []
        while index < len(tokens) - 1 and len(values) < _MAP_OPTIONS[key]:
            token = tokens[index]
            if key in ("-s", "-o", "-t", "-mm", "-bm", "-boost", "-texres", "-imfchan") \
                    and not _is_number(token) and key != "-imfchan":
                break
            values.append(token)
            index += 1
        options[key] = values
    return " ".join(tokens[index:]) or text.strip(), options


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
