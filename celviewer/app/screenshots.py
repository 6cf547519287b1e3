"""Screenshot files: numbered PNGs in a folder, never overwriting one."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from celviewer.core.files import next_free_path
from celviewer.core.image import ExistsError, save_png

#: Another program may take the free name between the check and the write.
_ATTEMPTS = 5


def save_screenshot(rgba: np.ndarray, folder: str, stem: str, *, keep_alpha: bool) -> Path:
    """Write ``rgba`` as ``folder/stem-NNNN.png`` with the first free number.

    A relative ``folder`` is relative to the working directory; it is created if
    needed. Raises ``OSError`` if it cannot be written.
    """
    target_folder = Path(folder).expanduser()
    target_folder.mkdir(parents=True, exist_ok=True)
    for _ in range(_ATTEMPTS):
        path = next_free_path(target_folder, stem, ".png")
        try:
            return save_png(path, rgba, keep_alpha=keep_alpha).resolve()
        except ExistsError:
            continue
    raise FileExistsError(f"{target_folder}: no free screenshot name after {_ATTEMPTS} tries")
