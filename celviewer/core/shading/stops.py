"""Ramp stops: a ramp as an artist writes it, baked to the N-texel map the shader samples.

A stop is ``(position, colour)`` with position in 0..1 along N.L. The interpolation
follows Blender's ColorRamp (``BKE_colorband_evaluate``):

- before the first stop a point takes the first stop's colour, after the last the last's;
- ``constant``: a point takes the colour of the nearest stop at or below it;
- ``linear``: the colours of the stops either side blend by the distance between them;
- ``ease``: the same blend through ``3f^2 - 2f^3`` (smoothstep), as Blender's Ease.

Baking samples each texel at its centre ``(i + 0.5) / N``, the shade that the index
formula ``i = min(floor(d * N), N - 1)`` maps to texel ``i``. A stop at position ``p`` so
starts a band at the texel edge nearest to ``p`` (the first texel whose centre is at or
past ``p``), and three constant stops give exactly three tones. Several stops may share a
position: the last one listed there wins from that position on, a hard step in a linear
ramp.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from celviewer.core.shading.ramp import PRESETS, Ramp
from celviewer.options import RampInterpolation, RampSettings, RampStop

INTERPOLATIONS: tuple[RampInterpolation, ...] = ("constant", "linear", "ease")


def sample_stops(stops: Sequence[RampStop], interpolation: str,
                 positions: np.ndarray | Sequence[float]) -> np.ndarray:
    """The colour at each position: shape ``(len(positions), 3)``, float64."""
    if not stops:
        raise ValueError("a ramp needs at least one stop to be sampled")
    order = sorted(range(len(stops)), key=lambda k: stops[k][0])  # stable for equal positions
    where = np.array([stops[k][0] for k in order], dtype=np.float64)
    colours = np.array([stops[k][1] for k in order], dtype=np.float64)
    x = np.asarray(positions, dtype=np.float64)
    after = np.searchsorted(where, x, side="right")  # Blender: the first stop past x
    left = np.clip(after - 1, 0, len(where) - 1)
    if interpolation == "constant":
        return colours[left]
    right = np.clip(after, 0, len(where) - 1)
    span = where[right] - where[left]
    f = np.divide(x - where[left], span, out=np.zeros_like(x), where=span > 0)
    f = np.clip(f, 0.0, 1.0)
    if interpolation == "ease":
        f = f * f * (3.0 - 2.0 * f)
    elif interpolation != "linear":
        raise ValueError(f"unknown ramp interpolation {interpolation!r}")
    return colours[left] + f[:, None] * (colours[right] - colours[left])


def texel_centres(count: int) -> np.ndarray:
    return (np.arange(count, dtype=np.float64) + 0.5) / count


def bake(stops: Sequence[RampStop], interpolation: str, count: int) -> Ramp:
    """The ``count``-texel ramp of ``stops``, each texel sampled at its centre."""
    colours = sample_stops(stops, interpolation, texel_centres(count))
    return Ramp(np.clip(colours, 0.0, 1.0))


def stops_of_ramp(ramp: Ramp) -> list[RampStop]:
    """Constant stops that bake back to ``ramp`` at its own texel count: one per band, at
    the band's first texel edge."""
    return [(start, colour) for start, _end, colour in ramp.distinct_bands()]


def preset_stops(name: str) -> tuple[list[RampStop], RampInterpolation]:
    """A preset as stops: constant stops at its band edges, or for a ramp of all-distinct
    texels a linear ramp through the first and last texel centres when that bakes back
    exactly; else no stops (the preset is an explicit texel list)."""
    ramp = PRESETS[name]
    bands = ramp.distinct_bands()
    if len(bands) < ramp.count:
        return stops_of_ramp(ramp), "constant"
    n = ramp.count
    ends = ramp.to_settings()
    linear: list[RampStop] = [(0.5 / n, ends[0]), ((n - 0.5) / n, ends[-1])]
    if bake(linear, "linear", n) == ramp:
        return linear, "linear"
    return [], "constant"


def sync_texels(ramp: RampSettings) -> None:
    """Re-bake ``ramp.texels`` from its stops at the current texel count (stops win)."""
    if ramp.stops:
        ramp.texels = bake(ramp.stops, ramp.interpolation, len(ramp.texels)).to_settings()


def set_stops(ramp: RampSettings, stops: list[RampStop], interpolation: str | None = None,
              count: int | None = None) -> None:
    """Give ``ramp`` these stops (sorted), optionally a new interpolation and texel count,
    and bake its texels."""
    ramp.stops = sorted(stops, key=lambda stop: stop[0])
    if interpolation is not None:
        ramp.interpolation = interpolation  # type: ignore[assignment]
    n = len(ramp.texels) if count is None else count
    ramp.texels = bake(ramp.stops, ramp.interpolation, n).to_settings()


def resize(ramp: RampSettings, count: int) -> None:
    """Change the texel count: a re-bake where stops exist (lossless both ways), else a
    resample of the explicit texels at the new texel centres."""
    if ramp.stops:
        set_stops(ramp, ramp.stops, count=count)
    else:
        ramp.texels = Ramp.from_settings(ramp.texels).resized(count).to_settings()


@dataclass(frozen=True)
class LoadedRamp:
    """A ramp as a preset or a file gives it: texels, and stops where it has them."""

    ramp: Ramp
    stops: list[RampStop]
    interpolation: RampInterpolation


def apply_loaded(ramp: RampSettings, loaded: LoadedRamp, source: str) -> None:
    """Put a loaded ramp into the settings, labelled ``source``."""
    ramp.source = source
    ramp.stops = list(loaded.stops)
    ramp.interpolation = loaded.interpolation
    ramp.texels = loaded.ramp.to_settings()
