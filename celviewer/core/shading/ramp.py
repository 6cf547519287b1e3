"""The sharp lighting map (article 2.2.1): a 1D ramp of N texels that turns a shade
``d = max(N.L, 0)`` into a band colour.

One index formula is used everywhere (GPU shader, CPU per-vertex path, textured mode):
``i = min(floor(d * N), N - 1)`` with ``d`` clamped to [0, 1], so band ``k`` covers
``[k/N, (k+1)/N)``. The article's textured mode uses ``int(d * (N - 1))`` instead; the two
disagree (d = 0.5, N = 16: 8 against 7), which would put band edges in different places in
plain and textured cel modes. The GPU does the same with ``texelFetch`` of the computed
index, which samples texel centres and never wraps to texel 0 at ``d = 1``.

Ramp files: ``.png`` (an image row), ``.txt`` (NeHe lesson 37's ``Shader.txt``: one float per
line, or ``r g b`` per line) and ``.json`` (``{"format": "celviewer-ramp", "version": 1,
"texels": [[r, g, b], ...]}``). Every problem with a file is a ``RampError`` naming the file.
"""

from __future__ import annotations

import io
import json
import math
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, overload

import numpy as np
from PIL import Image, UnidentifiedImageError

from celviewer.core.errors import RampError, shown_value
from celviewer.core.files import atomic_write_bytes
from celviewer.core.userfiles import check_version, parse_json, read_user_file
from celviewer.options import ARTICLE_RAMP_RUNS, MAX_TEXELS, MIN_TEXELS

RAMP_FORMAT = "celviewer-ramp"
RAMP_VERSION = 1

#: File types ``load_ramp`` and ``save_ramp`` understand, by lower-case suffix.
SUFFIXES = (".png", ".txt", ".json")

#: A ramp file is a few hundred bytes; refuse to read anything absurdly large into memory.
MAX_FILE_BYTES = 64 * 1024 * 1024

Colour = tuple[float, float, float]

#: A ramp image is read along one row or column; a picture of more pixels than this is not a
#: ramp (256 x 4096, 4 MB decoded), and decoding it could take gigabytes.
MAX_RAMP_PIXELS = MAX_TEXELS * 4096


# --- the index formula --------------------------------------------------------------------------


@overload
def ramp_index(shade: float, count: int) -> int: ...
@overload
def ramp_index(shade: np.ndarray | Sequence[float], count: int) -> np.ndarray: ...


def ramp_index(shade: Any, count: int) -> Any:
    """The texel index for shade ``d``: ``min(floor(d * N), N - 1)``, ``d`` clamped to [0, 1].

    Band ``k`` covers ``d`` in ``[k/N, (k+1)/N)`` and starts exactly at ``band_edges(N)[k-1]``:
    ``floor(d * N)`` alone can be one ulp off at an edge (``1/49 * 49 < 1`` in floating
    point), so the result is corrected against the edge values themselves. NaN counts as
    0 (unlit), +inf as 1. A scalar gives an ``int``, an array an ``np.intp`` array.
    """
    n = int(count)
    if n < 1:
        raise ValueError(f"a ramp index needs a positive texel count, got {count!r}")
    d = np.nan_to_num(np.asarray(shade, dtype=np.float64), nan=0.0, posinf=1.0, neginf=0.0)
    d = np.clip(d, 0.0, 1.0)
    i = np.floor(d * n)
    i = np.where(i / n > d, i - 1, i)        # d*n rounded up onto an edge
    i = np.where((i + 1) / n <= d, i + 1, i)  # d*n rounded down below an edge
    i = np.clip(i, 0, n - 1).astype(np.intp)
    if i.ndim == 0:
        return int(i)
    return i


def band_edges(count: int) -> np.ndarray:
    """The ``N - 1`` shades where the index changes: ``k/N`` for ``k = 1 .. N-1`` (float64)."""
    n = int(count)
    return np.arange(1, n, dtype=np.float64) / n


def band_edge_rows(texels: np.ndarray, per_texel: int, *, every_texel: bool = False) \
        -> np.ndarray:
    """Per texel of ``texels`` (R, 3): the band edges below and above it (texel indices
    where the colour changes; 0 and R where none is) and how far a band-softness blend may
    reach from an edge, half of ``per_texel`` (the texels per texel of the ramp's own grid):
    (R, 3) float32. ``every_texel``: every texel edge counts, as the N-texel map has it (a
    blend between equal texels changes nothing), so the softness of an N-texel ramp is what
    it was before ramps were drawn at full precision."""
    count = len(texels)
    index = np.arange(count)
    if every_texel:
        lower, upper = index, index + 1
    else:
        changes = np.flatnonzero(np.any(texels[1:] != texels[:-1], axis=1)) + 1
        edges = np.concatenate([[0], changes, [count]])
        upper_at = np.searchsorted(edges, index, side="right")
        lower, upper = edges[upper_at - 1], edges[upper_at]
    rows = np.empty((count, 3), dtype=np.float32)
    rows[:, 0], rows[:, 1], rows[:, 2] = lower, upper, 0.5 * per_texel
    return rows


def _short(value: float) -> float:
    """A float32 value as the shortest Python float that maps back to it (0.2, not
    0.20000000298023224), so settings and saved files read like the numbers a person typed."""
    return float(np.format_float_positional(np.float32(value), unique=True, trim="0"))


# --- the ramp ------------------------------------------------------------------------------------


def _count_problem(n: int) -> str | None:
    if n < MIN_TEXELS or n > MAX_TEXELS:
        plural = "texel" if n == 1 else "texels"
        return f"has {n} {plural}; a ramp needs {MIN_TEXELS} to {MAX_TEXELS}"
    return None


@dataclass(frozen=True, eq=False)
class Ramp:
    """An immutable ramp: ``texels`` is a read-only (N, 3) float32 array in [0, 1].

    A 1D array of N greys is accepted too and becomes N grey RGB texels. Read-only because
    ramps (the presets above all) are shared: to edit, build a new one, e.g. with
    ``with_texel``.
    """

    texels: np.ndarray

    def __post_init__(self) -> None:
        try:
            values = np.array(self.texels, dtype=np.float64)
        except (TypeError, ValueError):
            raise RampError("ramp texels must be numbers.") from None
        if values.ndim == 1:
            values = np.repeat(values[:, None], 3, axis=1)
        if values.ndim != 2 or values.shape[1] != 3:
            raise RampError(f"ramp texels must be an (N, 3) array of RGB values, "
                            f"got shape {values.shape}.")
        problem = _count_problem(values.shape[0])
        if problem:
            raise RampError(f"the ramp {problem}.")
        bad = np.argwhere(~np.isfinite(values))
        if bad.size:
            k, c = bad[0]
            raise RampError(f"ramp texel {k} is {values[k, c]}, not a finite number.")
        bad = np.argwhere((values < 0.0) | (values > 1.0))
        if bad.size:
            k, c = bad[0]
            raise RampError(f"ramp texel {k} has value {values[k, c]:g}, outside 0..1.")
        texels = np.ascontiguousarray(values, dtype=np.float32)
        texels.flags.writeable = False
        object.__setattr__(self, "texels", texels)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Ramp):
            return NotImplemented
        return bool(np.array_equal(self.texels, other.texels))

    __hash__ = None  # type: ignore[assignment]

    @property
    def count(self) -> int:
        return int(self.texels.shape[0])

    @property
    def is_greyscale(self) -> bool:
        t = self.texels
        return bool(np.all(t[:, 0] == t[:, 1]) and np.all(t[:, 1] == t[:, 2]))

    def index(self, shade: Any) -> Any:
        """``ramp_index(shade, self.count)``."""
        return ramp_index(shade, self.count)

    def sample(self, shade: Any) -> np.ndarray:
        """The band colour for each shade: shape ``shade.shape + (3,)``, float32."""
        colours: np.ndarray = self.texels[ramp_index(shade, self.count)]
        return colours

    def to_settings(self) -> list[Colour]:
        """Texels as ``RampSettings.texels``: a list of RGB tuples of short Python floats."""
        return [(_short(r), _short(g), _short(b)) for r, g, b in self.texels]

    @classmethod
    def from_settings(cls, texels: Sequence[Sequence[float]]) -> Ramp:
        """The ramp stored in ``RampSettings.texels``; a bad list raises ``RampError``."""
        return cls(texels)  # type: ignore[arg-type]

    def resized(self, count: int) -> Ramp:
        """The ramp with ``count`` texels, each taking the colour the old ramp has at the
        new texel's centre. Every old band edge moves to the nearest new edge (at most half
        a new band away); a band narrower than a new texel can disappear."""
        n = int(count)
        problem = _count_problem(n)
        if problem:
            raise RampError(f"the resized ramp {problem}.")
        centres = (np.arange(n, dtype=np.float64) + 0.5) / n
        return Ramp(self.texels[ramp_index(centres, self.count)])

    def with_texel(self, index: int, colour: float | Sequence[float]) -> Ramp:
        """A copy with texel ``index`` set to ``colour`` (a grey or an RGB triple)."""
        texels = np.array(self.texels, dtype=np.float64)
        texels[index] = colour
        return Ramp(texels)

    def distinct_bands(self) -> list[tuple[float, float, Colour]]:
        """Runs of equal neighbouring texels as ``(d_start, d_end, colour)``, in order.

        The article preset gives three bands: [0, 4/16), [4/16, 10/16), [10/16, 1].
        """
        n = self.count
        t = self.texels
        starts = [0, *(k for k in range(1, n) if not np.array_equal(t[k], t[k - 1]))]
        ends = [*starts[1:], n]
        return [(s / n, e / n, (_short(t[s, 0]), _short(t[s, 1]), _short(t[s, 2])))
                for s, e in zip(starts, ends, strict=True)]


# --- presets -------------------------------------------------------------------------------------


def _runs(*runs: tuple[int, float | Colour]) -> Ramp:
    """A ramp from ``(length, grey or RGB)`` runs."""
    texels: list[Colour] = []
    for length, value in runs:
        colour = (value, value, value) if isinstance(value, (int, float)) else value
        texels.extend([colour] * length)
    return Ramp(np.array(texels))


#: Built-in ramps, by name, in the order the GUI lists them. None of the greyscale ones is
#: pure black: the article warns that black bands clash with the outlines.
PRESETS: dict[str, Ramp] = {
    # Article 2.2.1: 1x16, three tones; RampSettings' default texels come from the same runs.
    "article": _runs(*ARTICLE_RAMP_RUNS),
    # NeHe lesson 37's Shader.txt: 32 texels.
    "nehe": _runs((4, 0.2), (10, 0.5), (18, 1.0)),
    "two-tone": _runs((8, 0.4), (8, 1.0)),
    "four-tone": _runs((4, 0.2), (4, 0.45), (4, 0.7), (4, 1.0)),
    # Five small steps: a gentler, more painterly look.
    "soft": _runs((3, 0.45), (3, 0.6), (3, 0.73), (3, 0.86), (4, 1.0)),
    # Dark shadow, wide mid tone, small highlight.
    "anime": _runs((3, 0.25), (11, 0.65), (2, 1.0)),
    # Mostly in shadow, with a thin bright band where the light hits head-on.
    "rim": _runs((10, 0.3), (4, 0.6), (2, 1.0)),
    # Cool blue shadow, neutral mid, warm light.
    "warm-cool": _runs((5, (0.25, 0.3, 0.55)), (6, (0.65, 0.65, 0.72)), (5, (1.0, 0.93, 0.78))),
    # 16 even steps from 0.2 to 1: an almost smooth gradient, to compare against.
    "smooth": Ramp(np.linspace(0.2, 1.0, 16)),
}


def preset_names() -> list[str]:
    return list(PRESETS)


# --- files ---------------------------------------------------------------------------------------


def _finish(name: str, texels: list[Colour], what: str) -> Ramp:
    problem = _count_problem(len(texels))
    if problem:
        raise RampError(name, problem.replace("texel", what))
    try:
        return Ramp(np.array(texels, dtype=np.float64))
    except RampError as error:  # already checked value by value; kept as a safety net
        raise RampError(name, error.problem.removesuffix(".")) from None


def _check_value(name: str, where: str, value: float, text: str | None = None) -> float:
    shown = text if text is not None else repr(value)
    if not math.isfinite(value):
        raise RampError(name, f"{where}: {shown} is not a finite number")
    if not 0.0 <= value <= 1.0:
        raise RampError(name, f"{where}: value {shown} is outside 0..1")
    return value


def _parse_txt(name: str, data: bytes) -> Ramp:
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise RampError(name, "is not a text file, so not a .txt ramp") from None
    texels: list[Colour] = []
    for number, line in enumerate(text.splitlines(), start=1):
        words = line.split("#", 1)[0].replace(",", " ").split()
        if not words:
            continue
        if len(words) not in (1, 3):
            raise RampError(name, f"line {number} has {len(words)} numbers; expected 1 "
                            f"(a grey) or 3 (r g b)")
        values = []
        for word in words:
            try:
                value = float(word)
            except ValueError:
                raise RampError(name, f"line {number}: {word!r} is not a number") from None
            values.append(_check_value(name, f"line {number}", value, word))
        texels.append((values[0], values[0], values[0]) if len(values) == 1
                      else (values[0], values[1], values[2]))
        if len(texels) > MAX_TEXELS:  # too many: count the rest without parsing them
            rest = text.splitlines()[number:]
            extra = sum(1 for rest_line in rest if rest_line.split("#", 1)[0].strip())
            raise RampError(name, f"has {len(texels) + extra} values; a ramp needs "
                            f"{MIN_TEXELS} to {MAX_TEXELS}")
    if not texels:
        raise RampError(name, "has no values, only blank lines and comments")
    return _finish(name, texels, "value")


def _json_number(name: str, where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RampError(name, f"{where} must be a number, got {json.dumps(value)[:40]}")
    try:
        number = float(value)
    except OverflowError:
        raise RampError(name, f"{where} is a huge number, not a value in 0..1") from None
    return _check_value(name, where, number)


def _parse_json(name: str, data: bytes) -> Ramp:
    parsed = parse_json(name, data, RampError, not_text="is not a text file, so not a .json ramp")
    if isinstance(parsed, dict):
        check_version(name, parsed, RampError, format_key=RAMP_FORMAT, kind="ramp",
                      current=RAMP_VERSION, show_current=True)
        if "texels" not in parsed:
            raise RampError(name, "has no \"texels\" list")
        entries = parsed["texels"]
    elif isinstance(parsed, list):
        entries = parsed
    else:
        raise RampError(name, f"must hold a celviewer ramp object or a list of greys, "
                        f"not a {type(parsed).__name__}")
    if not isinstance(entries, list):
        raise RampError(name, f"\"texels\" must be a list, not a {type(entries).__name__}")
    problem = _count_problem(len(entries))
    if problem:
        raise RampError(name, problem)
    texels: list[Colour] = []
    for k, entry in enumerate(entries):
        where = f"texel {k}"
        if isinstance(entry, list):
            if len(entry) != 3:
                raise RampError(name, f"{where} must be a grey or [r, g, b], got a list of "
                                f"{len(entry)}")
            r, g, b = (_json_number(name, where, v) for v in entry)
            texels.append((r, g, b))
        else:
            grey = _json_number(name, where, entry)
            texels.append((grey, grey, grey))
    return _finish(name, texels, "texel")


def _parse_png(name: str, data: bytes) -> Ramp:
    """Any image PIL can read. A 1-pixel-wide image is read down its column; anything else
    along its middle row. 8-bit values are divided by 255 (article 3.1.4), 16-bit ones by
    65535; alpha is dropped."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # DecompressionBombWarning: the size check follows
            image = Image.open(io.BytesIO(data))
            width, height = image.size
            length = height if width == 1 else width
            problem = _count_problem(length)
            if problem:
                raise RampError(name, f"is {width}x{height} pixels, so it {problem}")
            if width * height > MAX_RAMP_PIXELS:  # decoding it would take gigabytes for one row
                raise RampError(name, f"is {width}x{height} pixels, far more than a ramp of "
                                f"{length} texels needs (a ramp image is one row or column; "
                                f"at most {MAX_RAMP_PIXELS:,} pixels are read)")
            image.load()
            if image.mode in ("I;16", "I;16B", "I;16L", "I"):
                pixels = np.asarray(image, dtype=np.float64) / 65535.0
                pixels = np.repeat(pixels[..., None], 3, axis=2)
            else:
                pixels = np.asarray(image.convert("RGB"), dtype=np.float64) / 255.0
    except RampError:
        raise
    except Image.DecompressionBombError:
        raise RampError(name, f"is far too large an image to be a ramp "
                        f"(a ramp is at most {MAX_TEXELS} pixels wide)") from None
    except UnidentifiedImageError:
        if data.startswith(_PNG_SIGNATURE):
            raise RampError(name, "is a damaged PNG image (its header cannot be read)"
                            ) from None
        raise RampError(name, "is not a PNG image") from None
    except Exception as error:  # PIL's decoders raise OSError, SyntaxError, ValueError, ...
        reason = (str(error).strip().rstrip(".") or type(error).__name__).lower()
        what = "a damaged PNG image" if data.startswith(_PNG_SIGNATURE) else "an unreadable image"
        raise RampError(name, f"is {what} ({reason})") from None
    line = pixels[:, 0, :] if width == 1 else pixels[height // 2, :, :]
    return Ramp(np.clip(line, 0.0, 1.0))


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

_PARSERS = {".png": _parse_png, ".txt": _parse_txt, ".json": _parse_json}


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in _PARSERS:
        shown = f"'{path.suffix}'" if path.suffix else "without an extension"
        raise RampError(path.name, f"unsupported ramp file type {shown} "
                        f"(use .png, .txt, .json or .ggr)")
    return suffix


def load_ramp(path: str | os.PathLike[str]) -> Ramp:
    """Read a ramp file, by extension. Every problem is a ``RampError`` naming the file."""
    source = Path(path)
    parser = _PARSERS[_suffix(source)]
    data = read_user_file(source, RampError, "ramp file", max_bytes=MAX_FILE_BYTES)
    return parser(source.name, data)


def _encode_txt(ramp: Ramp) -> bytes:
    """NeHe's format (one grey per line, no comments, so NeHe's own reader can load it) for
    greyscale ramps; ``r g b`` per line otherwise."""
    if ramp.is_greyscale:
        lines = [f"{r!r}" for r, _, _ in ramp.to_settings()]
    else:
        lines = [f"{r!r} {g!r} {b!r}" for r, g, b in ramp.to_settings()]
    return ("\n".join(lines) + "\n").encode("utf-8")


def _encode_json(ramp: Ramp) -> bytes:
    rows = ",\n".join(f"    [{r!r}, {g!r}, {b!r}]" for r, g, b in ramp.to_settings())
    text = (f"{{\n  \"format\": \"{RAMP_FORMAT}\",\n  \"version\": {RAMP_VERSION},\n"
            f"  \"texels\": [\n{rows}\n  ]\n}}\n")
    return text.encode("utf-8")


def _encode_png(ramp: Ramp) -> bytes:
    """8-bit RGB, N pixels wide and 1 high."""
    pixels = np.round(ramp.texels.astype(np.float64) * 255.0).astype(np.uint8)
    buffer = io.BytesIO()
    Image.fromarray(pixels[None, :, :], mode="RGB").save(buffer, format="PNG")
    return buffer.getvalue()


_ENCODERS = {".png": _encode_png, ".txt": _encode_txt, ".json": _encode_json}


def save_ramp(ramp: Ramp, path: str | os.PathLike[str], *, overwrite: bool = True) -> None:
    """Write ``ramp`` by extension, atomically (a crash mid-save leaves the old file)."""
    target = Path(path)
    data = _ENCODERS[_suffix(target)](ramp)
    if not overwrite and target.exists():
        raise RampError(target.name, "already exists, not overwriting it")
    try:
        atomic_write_bytes(target, data)
    except OSError as error:
        raise RampError(target.name, f"cannot be written ({error.strerror or error})") from None


def ramp_from_spec(spec: str) -> Ramp:
    """A preset name (case-insensitive) or a ramp file path, as given to ``--ramp``."""
    key = spec.strip().lower()
    if key in PRESETS:
        return PRESETS[key]
    names = ", ".join(PRESETS)
    if not key:
        raise RampError(f"no ramp given: name a preset ({names}) or a ramp file.")
    path = Path(spec).expanduser()
    try:
        is_file = path.is_file()
    except (OSError, ValueError):  # e.g. a NUL byte or an over-long name
        is_file = False
    if is_file or path.suffix.lower() in _PARSERS:
        return load_ramp(path)
    raise RampError(f"{shown_value(spec)} is neither a ramp preset ({names}) "
                    f"nor an existing ramp file.")
