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

What the shader samples (``drawn_ramp``) is the N texels for an explicit texel list or a
quantised ramp, and for a ramp drawn from its stops the stops baked at full precision: at
least ``FULL_PRECISION_TEXELS`` texels, a whole multiple of N, so an edge on the N-texel grid
stays exactly where it was and any other is within half a texel of 1/1024 of its stop.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from celviewer.core.shading.ramp import PRESETS, Ramp, band_edge_rows
from celviewer.options import Color3, RampInterpolation, RampSettings, RampStop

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


#: A ramp drawn from its stops has at least this many texels (Blender's ColorRamp bakes 257
#: for its shader nodes): an edge lands within 1/2048 of N.L of its stop.
FULL_PRECISION_TEXELS = 1024


@dataclass(frozen=True, eq=False)
class DrawnRamp:
    """What the shader samples: ``texels`` (R, 3) float32, and per texel the band edges
    either side of it and how far a band-softness blend reaches from an edge (``edges``,
    (R, 3) float32, in texels: ``ramp.band_edge_rows``)."""

    texels: np.ndarray
    edges: np.ndarray

    @property
    def count(self) -> int:
        return int(self.texels.shape[0])

    def rows(self) -> np.ndarray:
        """Both rows as one (2, R, 3) float32 array: the ramp texture's contents."""
        return np.ascontiguousarray(np.stack([self.texels, self.edges]), dtype="f4")


def texel_ramp(texels: np.ndarray) -> DrawnRamp:
    """``texels`` drawn as they are: the article's N-texel map."""
    colours = np.ascontiguousarray(texels, dtype=np.float32).reshape(-1, 3)
    return DrawnRamp(colours, band_edge_rows(colours, 1, every_texel=True))


def stops_ramp(stops: Sequence[RampStop], interpolation: str, count: int) -> DrawnRamp:
    """Stops drawn at full precision for a ramp of ``count`` texels: baked at the first whole
    multiple of ``count`` of at least ``FULL_PRECISION_TEXELS`` texels."""
    per_texel = -(-FULL_PRECISION_TEXELS // count)
    baked = sample_stops(stops, interpolation, texel_centres(count * per_texel))
    colours = np.clip(baked, 0.0, 1.0).astype(np.float32)
    return DrawnRamp(colours, band_edge_rows(colours, per_texel))


def from_stops(ramp: RampSettings) -> bool:
    """Whether ``ramp`` is drawn from its stops at full precision: it has stops, is not
    quantised, and its texels are the stops' bake (texels edited by hand, or set without
    their stops, are drawn as they are)."""
    if not ramp.stops or ramp.quantize:
        return False
    return _texels_are_bake(_key(ramp))


def drawn_ramp(ramp: RampSettings) -> DrawnRamp:
    """The ramp the renderer uploads for ``ramp`` (made once per distinct ramp)."""
    return _drawn(_key(ramp), from_stops(ramp))


_Key = tuple[tuple[Color3, ...], tuple[RampStop, ...], str]


def _key(ramp: RampSettings) -> _Key:
    """``ramp`` as a hashable value (a session's lists become tuples)."""
    def colour(value: Sequence[float]) -> Color3:
        return (float(value[0]), float(value[1]), float(value[2]))

    return (tuple(colour(texel) for texel in ramp.texels),
            tuple((float(p), colour(c)) for p, c in ramp.stops), str(ramp.interpolation))


@lru_cache(maxsize=64)
def _texels_are_bake(key: _Key) -> bool:
    texels, stops, interpolation = key
    return bake(stops, interpolation, len(texels)) == Ramp.from_settings(texels)


@lru_cache(maxsize=64)
def _drawn(key: _Key, full: bool) -> DrawnRamp:
    texels, stops, interpolation = key
    return stops_ramp(stops, interpolation, len(texels)) if full else texel_ramp(
        np.asarray(texels, dtype=np.float32))
