"""Plain-text (Markdown) tables for the benchmark report."""

from __future__ import annotations

import math
from collections.abc import Sequence


def table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A Markdown table with padded columns, readable as plain text too."""
    cells = [[str(c) for c in header]] + [[_text(c) for c in row] for row in rows]
    widths = [max(len(row[i]) for row in cells) for i in range(len(header))]

    def line(row: list[str]) -> str:
        return "| " + " | ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) + " |"

    rule = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join([line(cells[0]), rule, *(line(r) for r in cells[1:])])


def _text(value: object) -> str:
    if value is None:
        return "—"
    if isinstance(value, float) and math.isnan(value):
        return "—"
    return str(value)


def ms(seconds: float | None, digits: int = 1) -> str:
    if seconds is None or math.isnan(seconds):
        return "—"
    return f"{seconds * 1e3:.{digits}f}"


def ratio(value: float | None) -> str:
    if value is None or math.isnan(value):
        return "—"
    return f"{value:.2f}x"


def percent(value: float) -> str:
    if math.isnan(value):
        return "—"
    return f"{value * 100:.3f}%"


def size_text(size: tuple[int, int]) -> str:
    return f"{size[0]}x{size[1]}"
