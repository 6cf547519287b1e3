"""The window's moving-frame policy (app/viewport/motion.py), without a window: MSAA dropped while
moving, and which simplified copy a moving frame draws, from the frame times measured."""

from __future__ import annotations

from types import SimpleNamespace

from test_app_redraw import Clock

from celviewer.app.viewport.motion import WHEEL_SETTLE_SECONDS, MotionQuality
from celviewer.options import Settings


class FakeRenderer:
    """The renderer as MotionQuality sees it: the mesh and its copies by level."""

    def __init__(self, full: int, copy: int | None = None, coarse: int | None = None) -> None:
        self.mesh = SimpleNamespace(triangle_count=full)
        self.copies = {level: SimpleNamespace(triangle_count=count)
                       for level, count in ((1, copy), (2, coarse)) if count}

    def copy_mesh(self, level: int) -> SimpleNamespace | None:
        return self.copies.get(level)


def renderer(full: int, copy: int | None, coarse: int | None = None) -> FakeRenderer:
    return FakeRenderer(full, copy, coarse)


def test_moving_frames_drop_msaa_and_draw_the_copy():
    motion = MotionQuality(Clock())
    settings = Settings()
    quality = motion.frame(settings, renderer(4_000_000, 300_000), moving=True)
    assert quality.reduced_mesh and quality.settings.view.msaa == 0 and not quality.fxaa
    assert quality.label == "no anti-aliasing, 300k of 4.0M triangles"
    assert settings.view.msaa is None  # the settings themselves are untouched
    still = motion.frame(settings, renderer(4_000_000, 300_000), moving=False)
    assert not still.reduced_mesh and still.label is None
    # the window's default, the exports': the lines' own anti-aliasing and one-pixel band
    # edges instead of MSAA (edge_aa.py)
    assert still.settings.view.msaa is None and still.analytic and not still.fxaa


def test_the_window_antialiasing_choices():
    motion = MotionQuality(Clock())
    settings = Settings()
    settings.view.window_aa = "fxaa"
    quality = motion.frame(settings, renderer(1000, None), moving=False)
    assert quality.fxaa and quality.settings.view.msaa == 0
    settings.view.window_aa = "msaa2"
    assert motion.frame(settings, renderer(1000, None), moving=False).settings.view.msaa == 2
    settings.view.window_aa = "export"
    settings.view.msaa = 4
    assert motion.frame(settings, renderer(1000, None), moving=False).settings.view.msaa == 4
    settings.view.msaa = 0
    settings.view.window_aa = "fxaa"
    assert not motion.frame(settings, renderer(1000, None), moving=False).fxaa


def test_a_wheel_zoom_is_motion_until_it_settles_and_adaptive_off_is_never():
    clock = Clock()
    motion = MotionQuality(clock)
    motion.wheel_turned()
    assert motion.frame(Settings(), renderer(1000, 100), moving=False).reduced_mesh
    assert abs(motion.restore_in() - WHEEL_SETTLE_SECONDS) < 1e-9
    clock.now += WHEEL_SETTLE_SECONDS
    assert not motion.frame(Settings(), renderer(1000, 100), moving=False).reduced_mesh
    assert motion.restore_in() is None
    off = Settings()
    off.view.adaptive = False
    assert not motion.frame(off, renderer(1000, 100), moving=True).reduced_mesh


def goal(ms: float) -> Settings:
    settings = Settings()
    settings.view.moving_frame_ms = ms
    return settings


def drag(motion: MotionQuality, scene: FakeRenderer, settings: Settings,
         seconds: dict[int, float], frames: int) -> list[int]:
    """The copy levels of a drag's frames, each taking ``seconds[level]``; then a release."""
    levels = []
    for _ in range(frames):
        quality = motion.frame(settings, scene, moving=True)
        levels.append(quality.reduced_mesh)
        motion.drawn(scene, quality.reduced_mesh, seconds[quality.reduced_mesh])
    motion.frame(settings, scene, moving=False)
    return levels


def test_a_slow_first_copy_steps_down_to_the_coarse_one_and_stays_for_the_drag():
    motion, scene = MotionQuality(Clock()), renderer(1_300_000, 300_000, 100_000)
    # 300k at 90 ms misses a 50 ms goal: the next frame draws 100k (40 ms: fits)
    assert drag(motion, scene, goal(50), {1: 0.09, 2: 0.04}, 4) == [1, 2, 2, 2]
    quality = motion.frame(goal(50), scene, moving=True)
    assert quality.label == "no anti-aliasing, 100k of 1.3M triangles"
    # the next drag starts on the coarse copy: 40 ms x 3 would not fit the finer one
    assert drag(motion, scene, goal(50), {1: 0.09, 2: 0.04}, 3) == [2, 2, 2]


def test_a_fast_first_copy_is_kept_and_a_new_drag_steps_back_up_when_it_would_fit():
    motion, scene = MotionQuality(Clock()), renderer(1_300_000, 300_000, 100_000)
    assert drag(motion, scene, goal(50), {1: 0.02, 2: 0.01}, 3) == [1, 1, 1]
    # the machine got slower: down within the drag, never back up during it
    assert drag(motion, scene, goal(50), {1: 0.08, 2: 0.01}, 3) == [1, 2, 2]
    # 10 ms x 3 = 30 ms is within 0.8 x 50 ms: the next drag tries the finer copy again
    assert drag(motion, scene, goal(50), {1: 0.08, 2: 0.01}, 2) == [1, 2]
    # a goal the finer copy meets keeps it
    assert drag(motion, scene, goal(100), {1: 0.08, 2: 0.01}, 3) == [1, 1, 1]


def test_below_the_budget_the_mesh_itself_moves_unless_its_frames_are_slow():
    motion, scene = MotionQuality(Clock()), renderer(200_000, None, 66_000)
    assert drag(motion, scene, goal(50), {0: 0.03, 2: 0.01}, 2) == [0, 0]
    assert drag(motion, scene, goal(50), {0: 0.07, 2: 0.02}, 3) == [0, 2, 2]
    # without a coarse copy there is nothing to step down to
    plain = renderer(200_000, None)
    assert drag(MotionQuality(Clock()), plain, goal(50), {0: 0.5}, 2) == [0, 0]


def test_a_new_mesh_forgets_the_old_frame_times():
    motion, scene = MotionQuality(Clock()), renderer(1_300_000, 300_000, 100_000)
    assert drag(motion, scene, goal(50), {1: 0.09, 2: 0.04}, 2) == [1, 2]
    loaded = renderer(1_300_000, 300_000, 100_000)  # a new load: new copies
    assert drag(motion, loaded, goal(50), {1: 0.03, 2: 0.01}, 2) == [1, 1]
