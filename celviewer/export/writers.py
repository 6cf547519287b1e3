"""Encoders per output format. Each encodes into memory and writes the finished bytes with
``core.files.atomic_write_bytes``, so an interrupted export never leaves half a file and,
without ``overwrite``, never replaces one that appeared meanwhile."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from celviewer.core.errors import CelviewerError
from celviewer.core.files import atomic_write_bytes, write_problem
from celviewer.core.image import ExistsError, WriteError

VIDEO_HINT = "install the video extra: pip install 'celviewer[video]'"


def write_bytes(path: Path, data: bytes, *, overwrite: bool) -> None:
    try:
        atomic_write_bytes(path, data, overwrite=overwrite)
    except FileExistsError:
        raise ExistsError(path.name, "already exists; not overwritten") from None
    except OSError as error:  # a folder, a full disk, a size limit: one sentence naming it
        raise WriteError(path.name or str(path), write_problem(error)) from None


def frame_duration_ms(fps: float) -> int:
    return max(1, round(1000.0 / fps))


def encode_animated(frames: Sequence[np.ndarray], suffix: str, fps: float, *,
                    keep_alpha: bool) -> bytes:
    """A looping GIF, APNG or WebP of ``frames`` (H, W, 4 uint8) through Pillow."""
    mode = "RGBA" if keep_alpha else "RGB"
    images = [Image.fromarray(np.ascontiguousarray(f), "RGBA").convert(mode) for f in frames]
    options: dict[str, object] = {"save_all": True, "append_images": images[1:], "loop": 0,
                                  "duration": frame_duration_ms(fps)}
    if suffix == ".gif":
        # Every frame kept whole: Pillow would otherwise merge frames it finds equal.
        options.update(optimize=False, disposal=2)
        fmt = "GIF"
    elif suffix == ".webp":
        options.update(lossless=True)
        fmt = "WEBP"
    else:
        fmt = "PNG"
    buffer = io.BytesIO()
    images[0].save(buffer, format=fmt, **options)
    return buffer.getvalue()


def video_problem(name: str, size: tuple[int, int]) -> CelviewerError | None:
    """Why a video cannot be written here (missing extra, odd size), checked up front."""
    try:
        import imageio.v3  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return CelviewerError(name, f"writing video needs imageio and imageio-ffmpeg; "
                                    f"{VIDEO_HINT}")
    if size[0] % 2 or size[1] % 2:
        # H.264 and VP9 in the usual yuv420p need even sides; resizing would change the size.
        return CelviewerError(name, f"a video needs an even width and height, got "
                                    f"{size[0]}x{size[1]}")
    return None


def encode_video(frames: Sequence[np.ndarray], suffix: str, fps: float) -> bytes:
    """An H.264 MP4 or VP9 WebM through imageio-ffmpeg (``pip install celviewer[video]``)."""
    import imageio.v3 as iio

    codec = "libx264" if suffix == ".mp4" else "libvpx-vp9"
    rgb = np.stack([np.ascontiguousarray(f[..., :3]) for f in frames])
    return iio.imwrite("<bytes>", rgb, extension=suffix, plugin="FFMPEG", fps=fps, codec=codec,
                       macro_block_size=1, pixelformat="yuv420p",
                       ffmpeg_log_level="error")
