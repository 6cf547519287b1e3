"""Timing that survives a noisy machine: interleaved rounds, medians, ratios.

Every measurement is a closure that draws one frame; :func:`frame_seconds`
brackets it with ``ctx.finish()`` so the GPU work (here: llvmpipe threads) is
inside the time. :class:`Rounds` runs several closures in interleaved rounds
(the order rotates every round), so a slow spell on the machine hits the
baseline and its variants alike and cancels out of their ratio.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import moderngl

Draw = Callable[[], None]


def frame_seconds(ctx: moderngl.Context, draw: Draw) -> float:
    """Wall time of ``draw`` up to the moment the driver has finished it."""
    ctx.finish()
    start = time.perf_counter()
    draw()
    ctx.finish()
    return time.perf_counter() - start


def median(values: list[float]) -> float:
    return statistics.median(values) if values else float("nan")


def interleaved_medians(ctx: moderngl.Context, names: list[str],
                        draw: Callable[[str], None], rounds: int,
                        before: Callable[[str, int], None] = lambda _name, _round: None,
                        ) -> dict[str, tuple[float, float]]:
    """Median (CPU, wall) seconds per frame of each variant in ``names``, drawn by ``draw``
    in ``rounds`` rounds whose order rotates, so that a slow spell of the shared machine
    falls on every variant alike; ``before(name, round)`` runs off the clock before each
    frame. The caller draws each variant once first (programs compiled, images read)."""
    cpu: dict[str, list[float]] = {name: [] for name in names}
    wall: dict[str, list[float]] = {name: [] for name in names}
    for index in range(rounds):
        for name in names[index % len(names):] + names[:index % len(names)]:
            before(name, index)
            ctx.finish()
            cpu_start, wall_start = time.process_time(), time.perf_counter()
            draw(name)
            ctx.finish()
            cpu[name].append(time.process_time() - cpu_start)
            wall[name].append(time.perf_counter() - wall_start)
    return {name: (median(cpu[name]), median(wall[name])) for name in names}


@dataclass
class Series:
    """The frame times of one closure."""

    name: str
    draw: Draw
    wanted: int
    timer: Callable[[Draw], float] | None = None  # default: frame_seconds on the context
    seconds: list[float] = field(default_factory=list)

    @property
    def median(self) -> float:
        return median(self.seconds)

    @property
    def done(self) -> bool:
        return len(self.seconds) >= self.wanted


class Rounds:
    """Interleaved measurement of several closures.

    ``wanted`` may differ per closure (a very slow variant can take fewer
    frames than its baseline); a round draws each closure that still wants
    frames, starting one place later every round.
    """

    def __init__(self, ctx: moderngl.Context, warmup: int = 2,
                 before: Callable[[], None] | None = None) -> None:
        self.ctx = ctx
        self.warmup = warmup
        self.series: dict[str, Series] = {}
        self._before = before

    def add(self, name: str, draw: Draw, wanted: int,
            timer: Callable[[Draw], float] | None = None) -> Series:
        series = Series(name, draw, wanted, timer)
        self.series[name] = series
        return series

    def run(self) -> dict[str, Series]:
        entries = list(self.series.values())
        for _ in range(self.warmup):
            for series in entries:
                self._time(series)
        turn = 0
        while not all(s.done for s in entries):
            pending = [s for s in entries if not s.done]
            shift = turn % len(pending)
            for series in pending[shift:] + pending[:shift]:
                series.seconds.append(self._time(series))
            turn += 1
        return self.series

    def _time(self, series: Series) -> float:
        if self._before is not None:
            self._before()
        if series.timer is not None:
            return series.timer(series.draw)
        return frame_seconds(self.ctx, series.draw)


def probe_seconds(ctx: moderngl.Context, draw: Draw) -> float:
    """One warm frame's time: enough to decide how many frames a closure can afford."""
    frame_seconds(ctx, draw)
    return frame_seconds(ctx, draw)
