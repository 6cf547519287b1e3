"""What a window frame draws with while the user moves the camera or a light.

A moving frame drops MSAA and, where the loader made them, draws a simplified copy of the
mesh: the first copy (``simplify.TRIANGLE_BUDGET``) or, when that copy's frames take longer
than the goal ``view.moving_frame_ms``, a coarser one (a third of it). The copy's frame time
is measured in the window, so a fast driver keeps the finer copy and llvmpipe on a small
machine gets the coarser one. A drag may step down after a slow frame; it steps back up only
when a new motion starts and the coarser copy's frames say the finer one would fit, so one
drag never alternates between the two.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from celviewer.options import Settings

#: A wheel zoom counts as motion this long after its last step.
WHEEL_SETTLE_SECONDS = 0.15
#: A finer copy is tried again when the coarser one's frames predict it within this share of
#: the goal (frame time taken as proportional to the triangles drawn).
STEP_UP_SHARE = 0.8


@dataclass(frozen=True)
class FrameQuality:
    """What one frame draws with: ``settings`` (MSAA dropped while moving or replaced by
    FXAA), the level of the simplified copy that stands in for the mesh (0: none, the mesh
    itself; ``Renderer.render(reduced=)``), and what the menu bar says (None: a full
    frame)."""

    settings: Settings
    reduced_mesh: int
    label: str | None
    #: The post-process pass instead of MSAA (``view.window_aa``; never while moving).
    fxaa: bool = False
    #: The lines' own anti-aliasing instead of MSAA (``view.window_aa = "analytic"``).
    analytic: bool = False
    #: A moving frame (its render time is measured: :meth:`MotionQuality.drawn`).
    moving: bool = False


class MotionQuality:
    """Decides each frame whether it is a moving frame and how it is reduced.

    A moving frame: a drag in the viewport or of a panel widget (camera, light), or a
    wheel turned in the last ``WHEEL_SETTLE_SECONDS``. The frame after the motion ends
    is a full one: a release is an event, and a wheel's end is a scheduled frame
    (:meth:`restore_in`)."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._wheel_at: float | None = None
        self._reduced = False
        #: The copy level moving frames draw now, and the last measured frame time of each
        #: level, with the identity of the mesh it drew (a new load starts again; an id, so
        #: a replaced mesh is not kept alive here).
        self._level = 0
        self._seconds: dict[int, tuple[tuple[int, int], float]] = {}

    def wheel_turned(self) -> None:
        self._wheel_at = self._clock()

    def _wheeling(self) -> bool:
        return self._wheel_at is not None and \
            self._clock() - self._wheel_at < WHEEL_SETTLE_SECONDS

    def restore_in(self) -> float | None:
        """Seconds until the full frame after a wheel zoom is due, while one is pending."""
        if not self._reduced or self._wheel_at is None:
            return None
        return max(self._wheel_at + WHEEL_SETTLE_SECONDS - self._clock(), 0.0)

    def frame(self, settings: Settings, renderer: Any, *, moving: bool,
              outlines: bool = True) -> FrameQuality:
        """The quality of this frame; ``renderer`` tells which simplified copies exist;
        ``outlines`` False while a first picture without outline data is shown."""
        if not outlines:  # a first picture: as cheap as a moving frame, without outlines
            settings = replace(settings, outline=replace(settings.outline, enabled=False))
            moving = True
        moving = bool(settings.view.adaptive) and (moving or self._wheeling())
        starting = moving and not self._reduced
        self._reduced = moving
        if not moving:
            return _window_antialias(settings)
        parts = []
        if settings.view.msaa != 0:
            settings = replace(settings, view=replace(settings.view, msaa=0))
            parts.append("no anti-aliasing")
        full = renderer.mesh
        level = self._choose(settings, renderer, starting) if full is not None else 0
        if level:
            copy = renderer.copy_mesh(level)
            parts.append(f"{_count(copy.triangle_count)} of {_count(full.triangle_count)} "
                         "triangles")
        return FrameQuality(settings, level, ", ".join(parts) or None, moving=True)

    def drawn(self, renderer: Any, level: int, seconds: float) -> None:
        """A moving frame of copy ``level`` (0: the mesh) took ``seconds`` to render."""
        mesh = renderer.copy_mesh(level) if level else renderer.mesh
        if mesh is not None:
            self._seconds[level] = (_identity(mesh), seconds)

    def _estimate(self, renderer: Any, level: int) -> float | None:
        mesh = renderer.copy_mesh(level) if level else renderer.mesh
        known = self._seconds.get(level)
        if known is None or mesh is None or known[0] != _identity(mesh):
            return None
        return known[1]

    def _choose(self, settings: Settings, renderer: Any, starting: bool) -> int:
        """The copy level of a moving frame: the first copy (or the mesh, below the budget)
        unless its frames miss the goal and a coarser copy exists."""
        finer = 1 if renderer.copy_mesh(1) is not None else 0
        coarse = renderer.copy_mesh(2)
        if coarse is None:
            self._level = finer
            return finer
        goal = float(settings.view.moving_frame_ms) / 1000.0
        if self._level not in (finer, 2) or starting:
            self._level = finer if self._step_up_fits(renderer, finer, coarse, goal) else 2
        elif self._level == finer:  # this drag's last frame drew it
            slow = self._estimate(renderer, finer)
            if slow is not None and slow > goal:
                self._level = 2
        return self._level

    def _step_up_fits(self, renderer: Any, finer: int, coarse: Any, goal: float) -> bool:
        measured = self._estimate(renderer, finer)
        if measured is None or measured <= goal:
            return True  # not measured yet, or it fits: draw it
        coarse_seconds = self._estimate(renderer, 2)
        if coarse_seconds is None:
            return False
        finer_mesh = renderer.copy_mesh(finer) if finer else renderer.mesh
        scale = finer_mesh.triangle_count / max(coarse.triangle_count, 1)
        return coarse_seconds * scale <= STEP_UP_SHARE * goal


def _identity(mesh: Any) -> tuple[int, int]:
    return id(mesh), int(mesh.triangle_count)


def _window_antialias(settings: Settings) -> FrameQuality:
    """A full window frame: its anti-aliasing as ``view.window_aa`` says."""
    view = settings.view
    if view.msaa != 0 and view.window_aa == "fxaa":
        return FrameQuality(replace(settings, view=replace(view, msaa=0)), 0, None, True)
    if view.msaa != 0 and view.window_aa == "analytic":
        # the exports' default: the lines' own coverage and one-pixel band edges
        return FrameQuality(replace(settings, view=replace(view, msaa=None)), 0, None,
                            analytic=True)
    if (view.msaa is None or view.msaa > 2) and view.window_aa == "msaa2":
        return FrameQuality(replace(settings, view=replace(view, msaa=2)), 0, None)
    return FrameQuality(settings, 0, None)  # as exports: view.msaa (None: analytic)


def _count(triangles: int) -> str:
    if triangles >= 1_000_000:
        return f"{triangles / 1e6:.1f}M"
    return f"{triangles / 1e3:.0f}k" if triangles >= 1000 else str(triangles)
