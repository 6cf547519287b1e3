"""The viewport's offscreen pictures (``app/viewport/screen_target.py``: the scene's kept
picture, an orbit's half-size frame, a light drag's kept lines) hold one framebuffer at a
time: a window resized again and again leaves no texture, renderbuffer or framebuffer behind,
and a release leaves nothing."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import moderngl
import numpy as np
import pytest

from celviewer.app.viewport.kept_lines import KeptLines
from celviewer.app.viewport.reduced_resolution import ReducedResolution
from celviewer.app.viewport.screen_target import ScreenTarget, SizedFramebuffer
from celviewer.core.render.offscreen import OffscreenTarget

KINDS = ("texture", "renderbuffer", "depth_renderbuffer", "framebuffer", "program",
         "vertex_array")
SIZES = [(64, 48), (64, 48), (80, 60), (33, 17), (80, 60), (64, 48)]
UPSCALE = Path(__file__).parents[2] / "celviewer" / "app" / "viewport" / "shaders" / \
    "upscale.frag"


@pytest.fixture
def made(ctx, monkeypatch) -> dict[str, list]:
    """What the shared context makes from here on, by kind (the context's own methods)."""
    objects: dict[str, list] = {kind: [] for kind in KINDS}

    def recording(make: Callable, into: list) -> Callable:
        def record(*args, **kwargs):
            made = make(*args, **kwargs)
            into.append(made)
            return made
        return record

    for kind in KINDS:
        monkeypatch.setattr(ctx, kind, recording(getattr(ctx, kind), objects[kind]))
    return objects


def live(made: dict[str, list]) -> dict[str, int]:
    return {kind: sum(not isinstance(made.mglo, moderngl.InvalidObject) for made in objects)
            for kind, objects in made.items()}


@pytest.mark.parametrize("sampled", [True, False])  # a moving frame's; the scene's picture
def test_a_resized_target_keeps_one_framebuffer_and_a_release_leaves_nothing(ctx, made,
                                                                             sampled):
    target = ScreenTarget(ctx, "upscale", UPSCALE, sampler="u_frame") if sampled \
        else SizedFramebuffer(ctx, sampled=False)
    one = {"texture": int(sampled), "renderbuffer": int(not sampled), "depth_renderbuffer": 1,
           "framebuffer": 1, "program": int(sampled), "vertex_array": int(sampled)}
    last = None
    for size in SIZES:
        framebuffer = target.framebuffer(size)
        assert framebuffer.size == size and target.current is framebuffer
        assert (framebuffer is last) == (size == getattr(last, "size", None)), \
            "a framebuffer remade at the same size, or kept at another"
        assert live(made) == one, f"at {size}: {live(made)}"
        last = framebuffer
    assert len(made["framebuffer"]) == 5  # one a size change
    if sampled:
        assert target.texture.size == SIZES[-1]
    target.release()
    assert live(made) == dict.fromkeys(KINDS, 0)


def test_the_target_draws_its_picture_back(ctx):
    """The kept lines' pass: the texel under each pixel, as it was drawn."""
    target = ScreenTarget(ctx, "kept lines", UPSCALE.with_name("kept_lines.frag"),
                          sampler="u_layer")
    screen = OffscreenTarget(ctx, (33, 17))  # parks the binding when released
    try:
        picture = np.random.default_rng(3).integers(0, 256, (17, 33, 4), dtype=np.uint8)
        target.framebuffer((33, 17))
        target.texture.write(picture.tobytes())
        screen.framebuffer.use()
        ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST)
        target.draw_back()
        assert np.array_equal(screen.read(), np.flipud(picture))  # read() is top row first
    finally:
        screen.release()
        target.release()


@pytest.mark.parametrize("owner", [ReducedResolution, KeptLines])
def test_the_moving_frames_release_all_they_made(ctx, made, owner):
    drawn = owner(ctx)
    targets = drawn._small if owner is ReducedResolution else drawn._layer_target
    for size in SIZES:
        targets.framebuffer(size)
    assert live(made) == {**dict.fromkeys(KINDS, 1), "renderbuffer": 0}
    drawn.release()
    assert live(made) == dict.fromkeys(KINDS, 0)
