"""What a bench run measures: its settings from the command line (``BenchConfig``), the
sections and sizes, and which frame variants each mesh gets (``frame_plan``).

Every variant at every resolution for meshes up to 200k triangles, fewer variants at one
resolution above that, so the default run fits in about a quarter of an hour on two cores
(``--all`` measures everything everywhere, and takes hours on llvmpipe).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from celviewer.bench.frames import VARIANTS

SECTIONS = ("frames", "targets", "why", "edits", "files", "f3d", "lines", "materials",
            "export", "prepare", "startup", "export-frame")
DEFAULT_SIZES = "10k,100k,1.3m,4m"
QUICK_SIZES = "10k"
DEFAULT_RESOLUTIONS = "1280x720,1920x1080"
TARGET_SIZE = "1.3m"
HUGE_SIZE = 10_000_000
FORMATS = ("obj", "ply", "glb")
#: Real models at least this big (bytes) take part in the file-to-first-frame table.
REAL_FILE_MIN_BYTES = 1_000_000

#: Variant columns by plan tier; "all" is every variant.
FULL_KEYS = tuple(VARIANTS)
MID_KEYS = ("cel/px", "textured", "+backface", "+silhouette")
BUMPY_KEYS = ("cel/px", "+backface", "+silhouette", "+hull")
LARGE_KEYS = ("cel/px", "+backface", "+silhouette", "+hull", "cel/px ms0", "+look", "+look ms0")
HUGE_KEYS = ("cel/px ms0", "+backface ms0")
REAL_KEYS = ("cel/px", "textured", "+silhouette")
QUICK_KEYS = ("cel/px", "+backface", "+silhouette")
#: Measured in the targets section at the target size, so the frame table leaves them out there.
TARGET_KEYS = ("+backface", "+silhouette")
#: The real models of the frame table (all of them with --all): the five of the shared
#: README's main table and the largest.
REAL_FRAME_MODELS = ("suzanne", "teapot", "spot", "fandisk", "stanford-bunny", "ogre")
#: Above this many triangles the end-to-end edit frames are skipped (direct costs only).
EDIT_FRAMES_MAX_TRIANGLES = 20_000

#: How much of each section a run measures: --quick, the default, or --all.
Tier = Literal["quick", "default", "all"]


@dataclass
class BenchConfig:
    """One run's settings, as the sections read them (``bench.run`` makes it from the command
    line)."""

    #: Generated mesh sizes, in triangles.
    sizes: list[int]
    #: Frame sizes; large meshes use the first only.
    resolutions: list[tuple[int, int]]
    #: Triangles of the mesh the targets, the why and the look sections measure.
    target_size: int
    cache: Path
    models: Path
    frames: int = 20
    quick: bool = False
    tier: Tier = "default"
    #: The real models that are present (none under --quick).
    real: list[Path] = field(default_factory=list)
    f3d: bool = False
    #: The targets section runs: the frame table then leaves its columns out there.
    run_targets: bool = False
    #: Only these frame columns (None: all).
    variants: list[str] | None = None
    #: File formats of the file-to-first-frame section.
    formats: tuple[str, ...] = FORMATS


def frame_plan(triangles: int, kind: str, resolutions: Sequence[tuple[int, int]],
               plan: str) -> list[tuple[tuple[int, int], tuple[str, ...]]]:
    """Which variants a mesh gets at which resolution.

    ``kind``: sphere, bumpy or real; ``plan``: quick, default or all. The default keeps
    every variant where frames are cheap and the informative few where one frame takes
    seconds (llvmpipe at millions of triangles), so the run fits in about 15 minutes.
    """
    first, rest = resolutions[0], list(resolutions[1:])
    if plan == "all":
        return [(size, FULL_KEYS) for size in resolutions]
    if kind == "real":
        return [(first, REAL_KEYS)]
    if plan == "quick":
        if kind == "bumpy":
            return [(first, QUICK_KEYS)] if triangles <= 20_000 else []
        return [(first, FULL_KEYS if triangles <= 20_000 else QUICK_KEYS)]
    if kind == "bumpy":
        return [(first, BUMPY_KEYS)] if triangles <= 200_000 else []
    if triangles <= 20_000:
        return [(first, FULL_KEYS)] + [(size, MID_KEYS) for size in rest]
    if triangles <= 200_000:
        return [(first, FULL_KEYS)] + [(size, MID_KEYS) for size in rest]
    if triangles <= 2_000_000:
        return [(first, LARGE_KEYS)]
    return [(first, HUGE_KEYS)]

