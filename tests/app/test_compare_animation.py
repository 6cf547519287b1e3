"""The Compare view plays a UV animation by the window's clock, as the main view does: both
sides at the same moment. The scene view is driven by a fake clock; each side of a frame
drawn 0.5 s into it is the still of its look 0.5 s later, and the frames move."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from celviewer.app.messages import Messages
from celviewer.app.viewport.animation import AnimationClock
from celviewer.app.viewport.compare import CompareView, saved_look_seen_now
from celviewer.app.viewport.motion import FrameQuality
from celviewer.app.viewport.scene import SceneView
from celviewer.core.io import load_mesh
from celviewer.core.io.opening import opening_look
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.options import Settings

from paths import DATA

pytestmark = pytest.mark.gl

UV_TEST = DATA / "vrm" / "vrmspec_mtoon_uv_animation_test" / \
    "VRMC_materials_mtoon_UV_Animation_Test.vrm"
SIZE = (200, 120)


class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def _viewport(state: SimpleNamespace) -> SimpleNamespace:
    """What the scene view asks of the viewport: its size and each frame's quality."""
    motion = SimpleNamespace(frame=lambda settings, renderer, moving, outlines:
                             FrameQuality(settings, 0, None))
    return SimpleNamespace(pixels=lambda: SIZE, motion=motion)


def _still(ctx, renderer, current: Settings, saved: Settings, seconds: float,
           mode: str) -> np.ndarray:
    """Both looks as stills ``seconds`` after their ``export.time``, side by side."""
    stills = []
    for look in (current, saved):
        still = look.copy()
        still.export.time += seconds
        stills.append(still)
    target = OffscreenTarget(ctx, SIZE)
    view = CompareView(ctx)
    try:
        view.render(renderer, target.framebuffer, stills[0], stills[1], SIZE, mode, 0.5)
        return np.frombuffer(target.framebuffer.read(components=4), np.uint8) \
            .reshape(SIZE[1], SIZE[0], 4).astype(int)
    finally:
        view.release()
        target.release()


@pytest.mark.parametrize("mode", ["side by side", "split"])
def test_both_sides_of_the_compare_view_play_by_the_window_clock(ctx, renderer, window_frames,
                                                                mode) -> None:
    """(``window_frames``: an ImGui context, whose scale the scene view reads.)"""
    mesh = load_mesh(UV_TEST)
    current = opening_look(Settings(), mesh.source)
    current.view.msaa = 0
    current.camera.azimuth = current.camera.elevation = 0.0
    saved = current.copy()
    saved.outline.color = (0.9, 0.1, 0.1, 1.0)  # another look, animated too
    for name in saved.materials:
        saved.materials[name].set("outline.color", (0.9, 0.1, 0.1, 1.0))
    renderer.set_mesh(mesh)
    clock = FakeClock()
    state = SimpleNamespace(settings=current, compare_saved=saved, compare_mode=mode,
                            compare_split=0.5, show_gizmos=False, selected=None,
                            reduced_frame=None, messages=Messages())
    scene = SceneView(ctx, renderer, state, _viewport(state),  # type: ignore[arg-type]
                      SimpleNamespace(generation=0),  # type: ignore[arg-type]
                      AnimationClock(clock))
    try:
        def frame() -> np.ndarray:
            scene.draw(moving=False, outlines=True)
            assert scene._picture.current is not None
            return np.frombuffer(scene._picture.current.read(components=4), np.uint8) \
                .reshape(SIZE[1], SIZE[0], 4).astype(int)

        first = frame()
        assert scene.animation.playing, "the Compare view's looks were not seen to move"
        clock.now += 0.5
        later = frame()
        assert scene.animation.elapsed == pytest.approx(0.5)
        shown = saved_look_seen_now(saved, current)
        off = (later != _still(ctx, renderer, current, shown, 0.5, mode)).any(axis=2).sum()
        assert off == 0, f"{off} pixels differ from the two looks' stills 0.5 s later"
        moved = np.abs(later - first).max(axis=2) > 8
        half = SIZE[0] // 2
        for side, pixels in (("current", moved[:, :half]), ("saved", moved[:, half:])):
            assert pixels.sum() > 20, f"the {side} side did not move: {pixels.sum()} pixels"
    finally:
        scene.release()
