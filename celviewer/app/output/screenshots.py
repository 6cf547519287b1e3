"""Screenshot files: numbered PNGs in a folder, never overwriting one; the window's
pixels, interface included."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from celviewer.core.files import make_folder, next_free_path
from celviewer.core.image import ExistsError, save_png
from celviewer.core.render.offscreen import render_image
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.core.meshdata import RenderMesh
    from celviewer.core.render.renderer import Renderer

#: Another program may take the free name between the check and the write.
_ATTEMPTS = 5


def save_screenshot(rgba: np.ndarray, folder: str, stem: str, *, keep_alpha: bool) -> Path:
    """Write ``rgba`` as ``folder/stem-NNNN.png`` with the first free number.

    A relative ``folder`` is relative to the working directory; it is created if
    needed. Raises ``OSError`` if it cannot be written.
    """
    target_folder = make_folder(Path(folder).expanduser())
    for _ in range(_ATTEMPTS):
        path = next_free_path(target_folder, stem, ".png")
        try:
            return save_png(path, rgba, keep_alpha=keep_alpha).resolve()
        except ExistsError:
            continue
    raise FileExistsError(f"{target_folder}: no free screenshot name after {_ATTEMPTS} tries")


def save_pass_screenshots(files: dict[str, bytes], folder: str, stem: str) -> list[Path]:
    """Write each render pass's PNG as ``folder/stem-NNNN-PASS.png``, with the first number
    free for all of them. Raises ``OSError`` if one cannot be written."""
    from celviewer.core.files import atomic_write_bytes

    target_folder = make_folder(Path(folder).expanduser())
    for _ in range(_ATTEMPTS):
        first = next_free_path(target_folder, stem, f"-{next(iter(files))}.png")
        number = first.name[len(stem) + 1:len(stem) + 5]
        paths = {name: target_folder / f"{stem}-{number}-{name}.png" for name in files}
        if any(path.exists() for path in paths.values()):
            continue
        written: list[Path] = []
        try:
            for name, data in files.items():
                atomic_write_bytes(paths[name], data, overwrite=False)
                written.append(paths[name].resolve())
        except FileExistsError:
            continue
        return written
    raise FileExistsError(f"{target_folder}: no free screenshot name after {_ATTEMPTS} tries")


def screenshot_settings(settings: Settings, at_window_size: bool,
                        viewport: tuple[int, int]) -> tuple[Settings, tuple[int, int]]:
    """The settings and size an offscreen screenshot renders with: lines as thick, for the
    picture's height, as in the window."""
    size = viewport if at_window_size else settings.export.size
    if not at_window_size and not settings.lines.reference_height:
        settings = settings.copy()
        settings.lines.reference_height = float(viewport[1])
    return settings, size


def pass_screenshot_files(renderer: Renderer, settings: Settings, at_window_size: bool,
                          viewport: tuple[int, int]) -> dict[str, bytes]:
    """The screenshot's render passes (``export.passes``) as PNG files, by pass."""
    from celviewer.core.image import encode_png_with_text
    from celviewer.core.render.render_passes import render_passes

    drawn, size = screenshot_settings(settings, at_window_size, viewport)
    images = render_passes(renderer, drawn, size, list(settings.export.passes))
    return {name: encode_png_with_text(image.pixels, image.text, keep_alpha=image.alpha)
            for name, image in images.items()}


def read_window(ctx: moderngl.Context, window: Any) -> np.ndarray:
    """The window's pixels (RGBA, top row first), GUI included. Blitted into a framebuffer
    of our own first: moderngl reads through colour attachment 0, which the window's
    default framebuffer does not have (GL_INVALID_OPERATION)."""
    size = window.buffer_size
    colour = ctx.renderbuffer(size, 4)
    copy = ctx.framebuffer([colour])
    try:
        ctx.copy_framebuffer(copy, window.fbo)
        data = copy.read(components=4, alignment=1)
    finally:
        copy.release()
        colour.release()
    rgba = np.frombuffer(data, dtype=np.uint8).reshape(size[1], size[0], 4)
    rgba = np.ascontiguousarray(np.flipud(rgba))
    rgba[..., 3] = 255
    return rgba


def screenshot_pixels(ctx: moderngl.Context, wnd: Any, renderer: Renderer, settings: Settings,
                      mesh: RenderMesh | None, at_window_size: bool,
                      viewport: tuple[int, int], elapsed: float = 0.0) -> tuple[np.ndarray, bool]:
    """The screenshot's RGBA pixels and whether they keep their alpha: the window as shown
    (with its interface), or the scene rendered offscreen at the window's or a chosen size,
    at the moment the window shows (``elapsed``: its UV animation's clock)."""
    if at_window_size and settings.export.include_gui:
        return read_window(ctx, wnd), False
    settings, size = screenshot_settings(settings, at_window_size, viewport)
    return render_image(settings, mesh, size, renderer=renderer, elapsed=elapsed), \
        settings.view.transparent
