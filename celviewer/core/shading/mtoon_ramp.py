"""MToon's shading as a ramp, and a ramp as MToon's shading.

VRMC_materials_mtoon-1.0 shades by ``linearstep(-1 + toony, 1 - toony, N.L + shift)``. In the
half-Lambert domain ``x = N.L * 0.5 + 0.5`` that is ``linearstep(x0, x1, x)`` with
``x0 = (toony - shift) / 2`` and ``x1 = 1 - (toony + shift) / 2``: a ramp of linear stops from
black at ``x0`` to white at ``x1`` (clipped to 0..1), so a material's MToon look is a
celviewer ramp with nothing lost. The other way (``fit_shading``), any ramp is fitted by the
linearstep closest to its tones, and what MToon cannot hold (more than two tones, colours in
the ramp) is said once.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from celviewer.options import RampStop

#: Where a toony of 1 puts its hard edge apart, in the half-Lambert domain.
_HARD = 1e-6


def edges(shift: float, toony: float) -> tuple[float, float]:
    """The half-Lambert positions where MToon's shading leaves 0 and reaches 1."""
    return (toony - shift) / 2.0, 1.0 - (toony + shift) / 2.0


def mtoon_shading(x: np.ndarray, shift: float, toony: float) -> np.ndarray:
    """MToon's shading value at half-Lambert positions ``x``."""
    low, high = edges(shift, toony)
    if high - low <= _HARD:
        return (np.asarray(x) >= (low + high) / 2.0).astype(np.float64)
    return np.clip((np.asarray(x, dtype=np.float64) - low) / (high - low), 0.0, 1.0)


def mtoon_stops(shift: float, toony: float) -> list[RampStop]:
    """Linear stops (in the half-Lambert domain) that are MToon's shading exactly."""
    low, high = edges(shift, toony)
    if high - low <= _HARD:
        edge = float(np.clip((low + high) / 2.0, 0.0, 1.0))
        return [(edge, (0.0, 0.0, 0.0)), (edge, (1.0, 1.0, 1.0))]
    points = sorted({0.0, 1.0, float(np.clip(low, 0.0, 1.0)), float(np.clip(high, 0.0, 1.0))})
    values = mtoon_shading(np.array(points), shift, toony)
    stops: list[RampStop] = []
    for position, value in zip(points, values, strict=True):
        grey = float(value)
        stops.append((position, (grey, grey, grey)))
    # a stop between two of its own value adds nothing
    kept = [stop for k, stop in enumerate(stops)
            if k in (0, len(stops) - 1) or not (stops[k - 1][1] == stop[1] == stops[k + 1][1])]
    return kept


@dataclass(frozen=True)
class ShadingFit:
    """A ramp as MToon's shading: shift and toony, and the ramp's darkest and lightest tones
    (what the shade and lit colours are multiplied by), with why the fit is not exact."""

    shift: float
    toony: float
    dark: tuple[float, float, float]
    light: tuple[float, float, float]
    #: How many distinct tones the ramp has (MToon holds two and the gradient between).
    bands: int
    #: The largest difference between the ramp's tone and the fitted shading, 0..1.
    error: float


def tones_along(texels: Sequence[Sequence[float]], domain: str, x: np.ndarray,
                stops: Sequence[RampStop] = (), interpolation: str = "constant") -> np.ndarray:
    """The ramp's tones (RGB) at half-Lambert positions ``x`` (a clamped ramp is indexed by
    max(N.L, 0), so the unlit half takes its first texel); from its stops where it has them
    (at full precision), else from its texels."""
    along = x if domain == "half-lambert" else np.clip(2.0 * x - 1.0, 0.0, 1.0)
    if stops:
        from celviewer.core.shading.stops import sample_stops

        return sample_stops(stops, interpolation, along)
    table = np.asarray(texels, dtype=np.float64).reshape(-1, 3)
    index = np.clip(np.floor(along * len(table)).astype(int), 0, len(table) - 1)
    return np.asarray(table[index])


def fit_shading(texels: Sequence[Sequence[float]], domain: str = "half-lambert",
                stops: Sequence[RampStop] = (), interpolation: str = "constant") -> ShadingFit:
    """The shift and toony whose shading is closest (least squares over N.L) to the ramp's
    tones (its stops' where it has them), each tone put on 0..1 between the ramp's darkest
    and lightest."""
    return _fit(tuple(tuple(float(c) for c in t) for t in texels), domain,
                tuple((float(p), tuple(float(c) for c in colour)) for p, colour in stops),
                interpolation)


@functools.lru_cache(maxsize=64)
def _fit(texels: tuple[tuple[float, ...], ...], domain: str,
         stops: tuple[RampStop, ...], interpolation: str) -> ShadingFit:
    x = (np.arange(1024) + 0.5) / 1024
    tones = tones_along(texels, domain, x, stops, interpolation)
    grey = tones.mean(axis=1)
    dark_index, light_index = int(np.argmin(grey)), int(np.argmax(grey))
    low, high = float(grey[dark_index]), float(grey[light_index])
    bands = len({tuple(np.round(t, 4)) for t in (
        np.asarray([colour for _, colour in stops], dtype=np.float64) if stops
        else np.asarray(texels, dtype=np.float64))})
    target = (grey - low) / (high - low) if high > low else np.ones_like(grey)
    best = (np.inf, 0.0, 0.9)
    # x0 <= x1 over a grid, then finer around the best
    for step in (1 / 64, 1 / 1024):
        centre_low, centre_high = (edges(best[1], best[2]) if np.isfinite(best[0])
                                   else (0.5, 0.5))
        span = 1.0 if step > 1 / 100 else 1 / 32
        lows = np.arange(centre_low - span, centre_low + span + step / 2, step)
        highs = np.arange(centre_high - span, centre_high + span + step / 2, step)
        for edge_low in lows:
            for edge_high in highs[highs >= edge_low]:
                toony = float(np.clip(1.0 - (edge_high - edge_low), 0.0, 1.0))
                shift = float(np.clip(1.0 - edge_low - edge_high, -1.0, 1.0))
                error = float(np.mean((mtoon_shading(x, shift, toony) - target) ** 2))
                if error < best[0] - 1e-12:
                    best = (error, shift, toony)
    _error, shift, toony = best
    worst = float(np.max(np.abs(mtoon_shading(x, shift, toony) - target)))
    dark = tuple(float(c) for c in tones[dark_index])
    light = tuple(float(c) for c in tones[light_index])
    return ShadingFit(round(shift, 4), round(toony, 4), dark, light, bands,  # type: ignore[arg-type]
                      worst)
