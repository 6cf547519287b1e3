"""Comparison sheets: one picture with a labelled cell per variant (a look, a ramp), every
cell rendered with the same camera at the same size."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from celviewer.options import Settings


@dataclass
class Variant:
    """One cell of a sheet: its label and the settings it is rendered with."""

    label: str
    settings: Settings


def sheet_columns(count: int) -> int:
    """Up to four cells side by side in one row; more wrap into a near-square grid."""
    return count if count <= 4 else math.ceil(math.sqrt(count))


def label_height(cell_height: int) -> int:
    return max(12, min(48, cell_height // 10))


def sheet_size(cell: tuple[int, int], count: int) -> tuple[int, int]:
    """The width and height of a sheet of ``count`` cells of ``cell`` pixels."""
    columns = sheet_columns(count)
    rows = math.ceil(count / columns)
    return columns * cell[0], rows * (cell[1] + label_height(cell[1]))


def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError):  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def _fitted(draw: ImageDraw.ImageDraw, label: str, font: ImageFont.ImageFont |
            ImageFont.FreeTypeFont, width: int) -> str:
    """``label``, cut short with an ellipsis where it is wider than its cell."""
    text = label
    while text and draw.textlength(text, font=font) > width:
        text = text[:-1]
        if draw.textlength(text + "…", font=font) <= width:
            return text + "…"
    return text


def compose_sheet(cells: Sequence[np.ndarray], labels: Sequence[str],
                  background: tuple[int, int, int, int] = (40, 40, 40, 255),
                  ink: tuple[int, int, int, int] = (240, 240, 240, 255)) -> np.ndarray:
    """Cells (H, W, 4 uint8, all one size) in a grid, each with its label in a strip
    below it; returns the sheet as (H', W', 4) uint8."""
    height, width = cells[0].shape[:2]
    columns = sheet_columns(len(cells))
    rows = math.ceil(len(cells) / columns)
    strip = label_height(height)
    sheet = Image.new("RGBA", (columns * width, rows * (height + strip)), background)
    draw = ImageDraw.Draw(sheet)
    font = _font(max(8, strip * 3 // 4))
    for k, (cell, label) in enumerate(zip(cells, labels, strict=True)):
        x, y = (k % columns) * width, (k // columns) * (height + strip)
        sheet.paste(Image.fromarray(np.ascontiguousarray(cell), "RGBA"), (x, y))
        label = _fitted(draw, label, font, width - 4)
        left, top, right, bottom = draw.textbbox((0, 0), label, font=font)
        text_x = x + max(2, (width - (right - left)) // 2) - left
        text_y = y + height + (strip - (bottom - top)) // 2 - top
        draw.text((text_x, text_y), label, fill=ink, font=font)
    return np.asarray(sheet).copy()
