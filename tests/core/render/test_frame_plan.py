"""The frame is an explicit list of passes with declared inputs and outputs: every plan the
renderer makes reads only what the frame brings or an earlier pass wrote, a plan that breaks
this is refused, and the frame draws the mesh the caller chose (no buffers swapped in)."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.render.frame import Frame, FramePlan, TargetSpec, check_plan
from celviewer.core.render.offscreen import render_image
from celviewer.core.render.targets import ClearPass, ResolvePass
from celviewer.options import Settings


class _Reads:
    """A pass that only declares what it reads and writes."""

    def __init__(self, name: str, reads: tuple[str, ...], writes: tuple[str, ...]) -> None:
        self.name, self.reads, self.writes = name, reads, writes

    def run(self, frame: Frame) -> None:
        raise AssertionError("not run")


@pytest.mark.parametrize(("samples", "fxaa", "names", "scene"), [
    (0, False, ["shadows", "clear", "fill", "outline", "lines", "strokes"], "output"),
    (4, False, ["shadows", "clear", "fill", "outline", "lines", "strokes", "resolve"], "scene"),
    (0, True, ["shadows", "clear", "fill", "outline", "lines", "strokes", "fxaa"], "post"),
    (4, True, ["shadows", "clear", "fill", "outline", "lines", "strokes", "resolve", "fxaa"],
     "scene"),
])
def test_the_renderers_plans(renderer, samples, fxaa, names, scene) -> None:
    plan = renderer.plan(samples, fxaa)
    assert [p.name for p in plan.passes] == names
    assert plan.resolve("scene") == scene
    check_plan(plan)


@pytest.mark.parametrize("samples", [0, 4])
def test_the_screen_outline_reads_the_scene_buffers(renderer, samples) -> None:
    plan = renderer.plan(samples, False, screen_edges=True)
    names = [p.name for p in plan.passes if p.name != "shadows"]  # first, where it is
    assert names == ["clear", "fill", "screen edges", "outline", "lines", "strokes", "resolve"]
    scene = plan.targets["scene"]
    assert isinstance(scene, TargetSpec) and scene.buffers == ("normal", "material")
    assert scene.samples == samples  # read as drawn: never resolved before the edge pass
    check_plan(plan)


def test_a_pass_reading_what_nothing_wrote_is_refused() -> None:
    # a post pass before the scene it reads has been resolved into its target
    plan = FramePlan([ClearPass("scene"), _Reads("blur", ("post.color",), ("output.color",)),
                      ResolvePass("scene", "post")],
                     {"scene": TargetSpec(samples=4), "post": TargetSpec(sampled=True)})
    with pytest.raises(ValueError, match=r"'blur' reads 'post\.color'"):
        check_plan(plan)
    # the shadow maps: a resource the shadow pass makes, read by the fill after it only
    shadow = FramePlan([_Reads("shadows", ("mesh", "lights"), ("shadow_maps",)),
                        _Reads("fill", ("mesh", "shadow_maps"), ("scene.color",))],
                       {"scene": "output"})
    check_plan(shadow)
    with pytest.raises(ValueError, match="'fill' reads 'shadow_maps'"):
        check_plan(FramePlan(shadow.passes[::-1], {"scene": "output"}))
    undeclared = FramePlan([_Reads("fill", ("mesh",), ("gbuffer.color",))], {})
    with pytest.raises(ValueError, match="target 'gbuffer'"):
        check_plan(undeclared)


def test_aliases_are_the_target_they_name() -> None:
    plan = FramePlan([ClearPass("scene"), _Reads("edges", ("output.depth",), ("output.color",))],
                     {"scene": "output"})
    check_plan(plan)  # the clear wrote the output's depth under the name "scene"
    assert plan.resolve("scene") == "output"


def test_the_frame_draws_the_copy_the_caller_asked_for(renderer, data_dir) -> None:
    from celviewer.core.io import load_mesh

    full = load_mesh(data_dir / "meshes" / "suzanne.obj")
    copy = load_mesh(data_dir / "meshes" / "fandisk.obj")
    renderer.set_mesh(full)
    renderer.set_reduced_mesh(copy, 1)
    settings = Settings()
    settings.view.msaa = 0
    assert renderer.frame(settings, (8, 8), reduced=1).mesh.mesh is copy
    assert renderer.frame(settings, (8, 8)).mesh.mesh is full
    assert renderer.frame(settings, (8, 8), reduced=2).mesh.mesh is full  # no such copy
    drawn_copy = render_image(settings, None, (64, 48), renderer=renderer, reduced=1)
    drawn_full = render_image(settings, None, (64, 48), renderer=renderer)
    # nothing was left swapped: the full mesh draws as it did before the copy's frame
    assert not np.array_equal(drawn_copy, drawn_full)
    assert np.array_equal(drawn_full, render_image(settings, full, (64, 48), ctx=renderer.ctx))
