"""GIMP gradients (``.ggr``) as ramps, and saving a ramp with the maps an engine uses.

A ``.ggr`` file is ``GIMP Gradient``, an optional ``Name:`` line, the segment count, then
one line per segment: ``left middle right`` (0..1), the left and right RGBA colours, the
blend type (0 linear, 1 curved, 2 sine, 3 sphere increasing, 4 sphere decreasing, 5 step)
and the colour type (0 RGB; 1 and 2 blend in HSV), optionally followed by the left and
right colour sources (0: the colour written in the file). The blend curves are Pillow's
(``PIL.GimpGradientFile``, derived from GIMP's own); the file is read by a strict reader of
its own here because Pillow's parser refuses the step blend and does not say which line of
a broken file is wrong. Alpha is read and dropped: a ramp is RGB.

A gradient whose segments are all flat colours (or steps) becomes constant stops, one whose
segments are all linear blends with the middle point centred becomes linear stops; any
other is sampled at the texel centres into an explicit texel list.
"""

from __future__ import annotations

import io
import itertools
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import GimpGradientFile, Image

from celviewer.core.errors import RampError
from celviewer.core.files import atomic_write_bytes
from celviewer.core.shading.ramp import (
    MAX_FILE_BYTES,
    PRESETS,
    Ramp,
    ramp_from_spec,
    ramp_index,
    save_ramp,
)
from celviewer.core.shading.stops import (
    LoadedRamp,
    bake,
    preset_stops,
    sample_stops,
    texel_centres,
)
from celviewer.core.userfiles import read_user_file
from celviewer.options import MAX_TEXELS, RampInterpolation, RampStop

#: A gradient of more segments than this is not a ramp anyone drew.
MAX_SEGMENTS = 4096
#: Width of the nearest-sampled gradient map written beside a saved ramp.
WIDE_MAP_WIDTH = 256


def _step(middle: float, pos: float) -> float:
    """GIMP's step blend: the left colour up to the middle point, the right one after."""
    return 1.0 if pos >= middle else 0.0


_BLENDS: tuple[tuple[str, Callable[[float, float], float]], ...] = (
    ("linear", GimpGradientFile.linear), ("curved", GimpGradientFile.curved),
    ("sine", GimpGradientFile.sine), ("sphere increasing", GimpGradientFile.sphere_increasing),
    ("sphere decreasing", GimpGradientFile.sphere_decreasing), ("step", _step))
_LINEAR, _SINE, _STEP = 0, 2, 5


@dataclass(frozen=True)
class Segment:
    left: float
    middle: float
    right: float
    left_colour: tuple[float, float, float]
    right_colour: tuple[float, float, float]
    blend: int

    @property
    def flat(self) -> bool:
        return self.left_colour == self.right_colour

    def factor(self, x: float) -> float:
        width = self.right - self.left
        if width < GimpGradientFile.EPSILON:
            return _BLENDS[self.blend][1](0.5, 0.5)
        return _BLENDS[self.blend][1]((self.middle - self.left) / width, (x - self.left) / width)


# --- reading -------------------------------------------------------------------------------------


def parse_ggr(name: str, data: bytes) -> list[Segment]:
    """The segments of a ``.ggr`` file; every problem is a ``RampError`` naming the file."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise RampError(name, "is not a text file, so not a GIMP gradient") from None
    lines = text.splitlines()
    if not lines or lines[0].strip() != "GIMP Gradient":
        raise RampError(name, "is not a GIMP gradient (its first line is not \"GIMP Gradient\")")
    at = 2 if len(lines) > 1 and lines[1].startswith("Name:") else 1
    try:
        count = int(lines[at])
    except (IndexError, ValueError):
        raise RampError(name, f"line {at + 1} must be the number of segments") from None
    if not 1 <= count <= MAX_SEGMENTS:
        raise RampError(name, f"has {count} segments; a gradient needs 1 to {MAX_SEGMENTS}")
    rows = lines[at + 1:at + 1 + count]
    if len(rows) < count:
        raise RampError(name, f"says it has {count} segments but holds {len(rows)}")
    segments = [_segment(name, at + 2 + k, k, row) for k, row in enumerate(rows)]
    _check_layout(name, segments)
    return segments


def _segment(name: str, line: int, k: int, row: str) -> Segment:
    words = row.split()
    if len(words) not in (13, 15):
        raise RampError(name, f"line {line} has {len(words)} fields; a segment has 13 or 15")
    try:
        numbers = [float(w) for w in words[:11]]
        blend, colour_type = int(words[11]), int(words[12])
        sources = [int(w) for w in words[13:]]
    except ValueError:
        raise RampError(name, f"line {line} holds a field that is not a number") from None
    if not all(math.isfinite(v) and 0.0 <= v <= 1.0 for v in numbers):
        raise RampError(name, f"line {line} has a position or colour outside 0..1")
    if not 0 <= blend < len(_BLENDS):
        raise RampError(name, f"segment {k} has blend type {blend}; known are 0 to "
                        f"{len(_BLENDS) - 1} (linear to step)")
    if colour_type != 0:
        raise RampError(name, f"segment {k} blends in HSV (colour type {colour_type}); only "
                        "RGB segments are supported")
    if any(sources):
        raise RampError(name, f"segment {k} takes a colour from GIMP's foreground or "
                        "background colour, which the file does not hold; only fixed "
                        "colours are supported")
    left, middle, right = numbers[0:3]
    if not left <= middle <= right:
        raise RampError(name, f"segment {k} must have left <= middle <= right, got "
                        f"{left:g} {middle:g} {right:g}")
    return Segment(left, middle, right, (numbers[3], numbers[4], numbers[5]),
                   (numbers[7], numbers[8], numbers[9]), blend)


def _check_layout(name: str, segments: list[Segment]) -> None:
    tolerance = 1e-4
    if abs(segments[0].left) > tolerance or abs(segments[-1].right - 1.0) > tolerance:
        raise RampError(name, "must cover 0..1 (its segments start after 0 or end before 1)")
    for k in range(1, len(segments)):
        if abs(segments[k].left - segments[k - 1].right) > tolerance:
            raise RampError(name, f"segment {k} does not start where segment {k - 1} ends")


def sample_ggr(segments: Sequence[Segment], positions: Sequence[float] | np.ndarray) \
        -> np.ndarray:
    """The gradient's RGB at each position (GIMP's rule: the first segment that reaches
    the position), shape ``(len(positions), 3)``."""
    rights = np.array([s.right for s in segments])
    out = np.empty((len(positions), 3), dtype=np.float64)
    for i, x in enumerate(positions):
        s = segments[min(int(np.searchsorted(rights, x, side="left")), len(segments) - 1)]
        f = s.factor(float(x))
        out[i] = np.add(s.left_colour, np.multiply(f, np.subtract(s.right_colour, s.left_colour)))
    return out


def _as_stops(segments: list[Segment]) -> tuple[list[RampStop], RampInterpolation] | None:
    """Stops that draw the same gradient, where its segments are flat, steps or centred
    linear blends."""
    if all(s.flat or s.blend == _STEP for s in segments):
        stops: list[RampStop] = []
        for s in segments:
            stops.append((s.left, s.left_colour))
            if not s.flat:
                stops.append((s.middle, s.right_colour))
        merged = [stop for k, stop in enumerate(stops) if k == 0 or stop[1] != stops[k - 1][1]]
        return merged, "constant"
    centred = all(s.flat or (s.blend == _LINEAR and math.isclose(
        s.middle - s.left, s.right - s.middle, abs_tol=1e-9)) for s in segments)
    if centred:
        stops = []
        for s in segments:
            for stop in ((s.left, s.left_colour), (s.right, s.right_colour)):
                if not stops or stops[-1] != stop:
                    stops.append(stop)
        return stops, "linear"
    return None


def ggr_to_loaded(segments: list[Segment], count: int) -> LoadedRamp:
    """Stops where they draw the same gradient (checked at 1024 texel centres) and are no
    more than a ramp can hold, else the gradient sampled at ``count`` texel centres."""
    candidate = _as_stops(segments)
    if candidate is not None and len(candidate[0]) <= MAX_TEXELS:  # more: a ramp holds no more
        # stops than texels, so such a gradient is kept as its sampled texels
        stops, interpolation = candidate
        probe = texel_centres(1024)
        if np.max(np.abs(sample_stops(stops, interpolation, probe)
                         - sample_ggr(segments, probe))) < 1e-6:
            return LoadedRamp(bake(stops, interpolation, count), stops, interpolation)
    colours = sample_ggr(segments, texel_centres(count))
    return LoadedRamp(Ramp(np.clip(colours, 0.0, 1.0)), [], "constant")


def load_ggr(path: str | os.PathLike[str], count: int = 16) -> LoadedRamp:
    source = Path(path).expanduser()
    if not 2 <= count <= MAX_TEXELS:
        raise RampError(source.name, f"cannot be sampled into {count} texels")
    data = read_user_file(source, RampError, "gradient file", max_bytes=MAX_FILE_BYTES)
    return ggr_to_loaded(parse_ggr(source.name, data), count)


def load_ramp_spec(spec: str, count: int = 16) -> LoadedRamp:
    """What ``--ramp`` and the editor's Load read: a preset (with its stops), a GIMP
    ``.ggr`` gradient (stops where its segments are constant or linear, else texels
    sampled at ``count`` texel centres) or a texel file (.png, .txt, .json)."""
    key = spec.strip().lower()
    if key in PRESETS:
        stops, interpolation = preset_stops(key)
        return LoadedRamp(PRESETS[key], stops, interpolation)
    if key.endswith(".ggr"):
        return load_ggr(spec, count)
    return LoadedRamp(ramp_from_spec(spec), [], "constant")



# --- writing -------------------------------------------------------------------------------------


def _segments_of(ramp: Ramp, stops: Sequence[RampStop], interpolation: str) -> list[Segment]:
    if not stops:
        return [Segment(a, (a + b) / 2, b, colour, colour, _LINEAR)
                for a, b, colour in ramp.distinct_bands()]
    ordered = sorted(stops, key=lambda stop: stop[0])
    if interpolation == "constant":
        edges = [0.0, *(p for p, _c in ordered[1:]), 1.0]
        return [Segment(a, (a + b) / 2, b, c, c, _LINEAR)
                for a, b, (_p, c) in zip(edges[:-1], edges[1:], ordered, strict=True) if b > a]
    # GIMP has no smoothstep blend; sine is the nearest (within 0.02 of Blender's Ease).
    blend = _LINEAR if interpolation == "linear" else _SINE
    segments = []
    first, last = ordered[0], ordered[-1]
    if first[0] > 0.0:
        segments.append(Segment(0.0, first[0] / 2, first[0], first[1], first[1], _LINEAR))
    for (a, ca), (b, cb) in itertools.pairwise(ordered):
        if b > a:
            segments.append(Segment(a, (a + b) / 2, b, ca, cb, blend))
    if last[0] < 1.0 or not segments:
        segments.append(Segment(last[0] if segments else 0.0, (last[0] + 1.0) / 2, 1.0,
                                last[1], last[1], _LINEAR))
    return segments


def encode_ggr(ramp: Ramp, stops: Sequence[RampStop], interpolation: str,
               name: str = "celviewer ramp") -> bytes:
    """GIMP's text format; positions and colours written exactly (``repr``)."""
    lines = ["GIMP Gradient", f"Name: {name}"]
    segments = _segments_of(ramp, stops, interpolation)
    lines.append(str(len(segments)))
    for s in segments:
        numbers = [s.left, s.middle, s.right, *s.left_colour, 1.0, *s.right_colour, 1.0]
        lines.append(" ".join(repr(float(v)) for v in numbers) + f" {s.blend} 0 0 0")
    return ("\n".join(lines) + "\n").encode("utf-8")


def wide_map(ramp: Ramp, width: int = WIDE_MAP_WIDTH, stops: Sequence[RampStop] = (),
             interpolation: str = "constant") -> bytes:
    """A ``width`` x 1 PNG of the ramp as it is drawn, for an engine's gradient-map slot:
    its ``stops`` sampled at each pixel's centre (a stop off the texel grid keeps its place,
    to a pixel), else its texels sampled nearest (the N-texel map's bands)."""
    centres = texel_centres(width)
    texels = (np.clip(sample_stops(stops, interpolation, centres), 0.0, 1.0) if stops
              else ramp.texels[ramp_index(centres, ramp.count)])
    pixels = np.round(texels.astype(np.float64) * 255.0).astype(np.uint8)
    buffer = io.BytesIO()
    Image.fromarray(pixels[None, :, :], mode="RGB").save(buffer, format="PNG")
    return buffer.getvalue()


def save_ramp_files(path: str | os.PathLike[str], ramp: Ramp, stops: Sequence[RampStop],
                    interpolation: str) -> list[Path]:
    """Save the ramp by extension (.ggr as well as .png, .txt, .json); beside a .ggr also
    the N-texel PNG, and beside a .ggr or a .png the ``WIDE_MAP_WIDTH`` x 1 gradient map
    ``NAME-256.png``. ``stops``: those the ramp is drawn from (none where its texels are
    drawn), which the .ggr and the gradient map carry at full precision. Returns the files
    written."""
    target = Path(path).expanduser()
    written = [target]
    if target.suffix.lower() == ".ggr":
        _write(target, encode_ggr(ramp, stops, interpolation, target.stem))
        written.append(target.with_suffix(".png"))
        save_ramp(ramp, written[-1])
    else:
        save_ramp(ramp, target)
    if target.suffix.lower() in (".ggr", ".png"):
        written.append(target.with_name(f"{target.stem}-{WIDE_MAP_WIDTH}.png"))
        _write(written[-1], wide_map(ramp, WIDE_MAP_WIDTH, stops, interpolation))
    return written


def _write(target: Path, data: bytes) -> None:
    try:
        atomic_write_bytes(target, data)
    except OSError as error:
        raise RampError(target.name, f"cannot be written ({error.strerror or error})") from None
