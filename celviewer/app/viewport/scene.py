"""The scene in the viewport: the look drawn by the core renderer (or two looks, in the
Compare view) and the light gizmos over it, into a framebuffer the size of the viewport in
device pixels, which the window blits under its GUI.

A frame whose scene did not change (same settings, mesh, derived results, gizmos, selection
and Compare state) draws no scene at all: the framebuffer still holds the picture, so idle
frames and GUI-only redraws cost no scene work. A moving frame (an orbit, a light drag) is
drawn straight into the window's own framebuffer instead, under a scissor: the next one
changes the scene again, and the blit of the viewport cost llvmpipe about 10 ms of CPU a
frame (a sixth of a textured orbit's frame); the frame after it draws the kept picture again.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.app.gui.widgets import ui_scale
from celviewer.app.viewport.animation import AnimationClock
from celviewer.app.viewport.compare import CompareView, comparing, saved_look_seen_now
from celviewer.app.viewport.gizmos import GizmoRenderer, build_gizmos
from celviewer.app.viewport.kept_lines import KeptLines
from celviewer.app.viewport.reduced_resolution import (
    COARSEST,
    ReducedResolution,
    covered_box,
    line_margin,
    reduced_settings,
    reduced_size,
)
from celviewer.app.viewport.screen_target import SizedFramebuffer
from celviewer.core.errors import CelviewerError

if TYPE_CHECKING:
    from celviewer.app.loading.derived import DerivedWork
    from celviewer.app.state import UiState
    from celviewer.app.viewport.controller import ViewportController
    from celviewer.app.viewport.motion import FrameQuality
    from celviewer.core.meshdata import RenderMesh
    from celviewer.core.render.renderer import Renderer
    from celviewer.options import CameraSettings


class CameraWatch:
    """Tells a frame whether the camera or the viewport's size changed since the last frame
    (asked once a frame, every frame: each answer compares with the frame before). The
    camera counts its own changes (``CameraSettings.generation``, bumped by every assignment
    that changes a value: an orbit, a menu, a widget, the CLI), so a frame compares one
    integer, not the camera's repr."""

    def __init__(self) -> None:
        self._last: tuple[CameraSettings, int, tuple[int, int]] | None = None

    def moved(self, camera: CameraSettings, size: tuple[int, int]) -> bool:
        last, self._last = self._last, (camera, camera.generation, size)
        if last is None or last[2] != size:
            return True
        seen, generation, _ = last
        if seen is camera:
            return camera.generation != generation
        # another camera in its place (a session opened; a look applied copies the tree):
        # the last frame's values are the old camera's, unless it changed since
        return seen.generation != generation or seen != camera


class SceneView:
    """Owns the scene's framebuffer and the GL objects drawn only in the viewport."""

    def __init__(self, ctx: moderngl.Context, renderer: Renderer, state: UiState,
                 viewport: ViewportController, derived: DerivedWork,
                 animation: AnimationClock | None = None) -> None:
        self.ctx = ctx
        self.renderer = renderer
        self.state = state
        self.viewport = viewport
        self.derived = derived
        #: The clock a UV animation plays by (in the Compare view both looks play by it).
        self.animation = animation if animation is not None else AnimationClock()
        self.gizmos = GizmoRenderer(ctx)
        self.compare = CompareView(ctx)
        #: A light drag's outline and lines, drawn once for its view (kept_lines.py).
        self.kept_lines = KeptLines(ctx)
        #: An orbit's frames of the coarsest copy, at half resolution (reduced_resolution.py).
        self.reduced = ReducedResolution(ctx)
        #: Whether the camera moved since the last frame, and whether this motion has.
        self._camera = CameraWatch()
        self._orbiting = False
        self._mesh_bounds: tuple[RenderMesh, np.ndarray, np.ndarray] | None = None
        #: Triangles the last scene render drew (the simplified copy's while moving).
        self.drawn_triangles: int | None = None
        #: The last ``draw`` drew into the window's framebuffer, not the kept one.
        self.drew_on_screen = False
        #: The picture kept between frames, and what it was drawn of (``_render``'s key).
        self._picture = SizedFramebuffer(ctx, sampled=False)
        self._key: tuple | None = None

    def draw(self, *, moving: bool, outlines: bool,
             screen: moderngl.Framebuffer | None = None) -> None:
        """Render the scene and the gizmos if anything they show changed. While the camera
        or a light moves (``moving``): no MSAA and, above the triangle budget, the simplified
        copy; the first frame after the release is the full one again. ``outlines`` False:
        a huge mesh's first picture, which has no outline data. ``screen``: the window's
        framebuffer, already cleared, into which a moving frame is drawn in place of the
        kept one (``drew_on_screen`` says so; ``copy_to`` then copies nothing)."""
        size = self.viewport.pixels()
        state, renderer = self.state, self.renderer
        quality = self.viewport.motion.frame(state.settings, renderer, moving=moving,
                                             outlines=outlines)
        direct = screen is not None and quality.moving and not comparing(state)
        # a motion that moved the camera is drawn reduced to its end, not in the frames alone
        # whose view changed: a drag's frames would alternate between the two
        moved = self._camera.moved(state.settings.camera, size)  # asked in still frames too
        self._orbiting = quality.moving and (self._orbiting or moved)
        self.drew_on_screen = False
        if direct:
            assert screen is not None
            self._key = None  # the kept picture is not this frame's: the next draws it
            screen.scissor = (0, 0, *size)
            try:
                if quality.reduced_mesh == COARSEST and self._orbiting:
                    self._render_reduced(screen, size, quality)
                else:
                    self._render(screen, size, quality)
            finally:
                screen.scissor = None  # type: ignore[assignment]  # None: no scissor (stubs)
            self.drew_on_screen = True
            return
        self._render(self._picture.framebuffer(size), size, quality)

    def _render_reduced(self, screen: moderngl.Framebuffer, size: tuple[int, int],
                        quality: FrameQuality) -> None:
        """An orbit's frame at half resolution, filtered up, the gizmos over it."""
        small = reduced_size(size)
        label = f"{quality.label}, half resolution" if quality.label else "half resolution"
        quality = replace(quality, settings=reduced_settings(quality.settings, size[1]),
                          label=label)
        self._render(self.reduced.target(small), small, quality, gizmos=False, timed=False)
        settings = quality.settings
        box = None
        mesh = self.renderer.copy_mesh(quality.reduced_mesh)
        if mesh is not None:
            low, high = self._bounds(mesh)
            outline = settings.outline
            reach = outline.hull_world_width if outline.hull_units == "world" else 0.0
            box = covered_box(low, high, self.viewport.view().view_projection, size,
                              line_margin(settings, size[1]), reach)
        view = settings.view
        self.reduced.upscale(screen, size, box, (*view.background[:3], 0.0 if view.transparent
                                                 else view.background[3]))
        self._draw_gizmos(screen)

    def _bounds(self, mesh: RenderMesh) -> tuple[np.ndarray, np.ndarray]:
        """The box of a mesh's vertices (kept for the mesh last asked about)."""
        if self._mesh_bounds is None or self._mesh_bounds[0] is not mesh:
            self._mesh_bounds = (mesh, mesh.positions.min(axis=0), mesh.positions.max(axis=0))
        return self._mesh_bounds[1], self._mesh_bounds[2]

    def _render(self, target: moderngl.Framebuffer, size: tuple[int, int],
                quality: FrameQuality, gizmos: bool = True,
                timed: bool = True) -> None:
        """Draw the scene into ``target``, and the gizmos over it where ``gizmos``.
        ``timed``: the frame's time tells the motion which copy to draw (a reduced frame's
        does not: it would call the finer copy fast enough)."""
        state, renderer = self.state, self.renderer
        state.reduced_frame = quality.label
        settings = quality.settings
        saved = state.compare_saved if comparing(state) else None
        compare = saved_look_seen_now(saved, settings) if saved is not None else None
        # one clock for both sides of the Compare view: their moments are the same
        elapsed = self.animation.frame(renderer.animated(settings) or (
            compare is not None and renderer.animated(compare)))
        key = (elapsed, size, repr(settings), renderer.mesh_generation, self.derived.generation,
               state.show_gizmos, state.selected, ui_scale(),
               quality.reduced_mesh, quality.fxaa, quality.analytic, quality.moving,
               repr(compare), state.compare_mode, state.compare_split)
        if key == self._key:
            return
        if target is self._picture.current:
            self._key = key
        try:
            if compare is None and quality.moving:
                started = time.perf_counter()
                self.kept_lines.render(renderer, target, size, quality,
                                       (renderer.mesh_generation, self.derived.generation),
                                       elapsed)
                if timed:
                    self.ctx.finish()  # its time picks the copy the next moving frames draw
                    self.viewport.motion.drawn(renderer, quality.reduced_mesh,
                                               time.perf_counter() - started)
            elif compare is None:
                self.kept_lines.forget()
                self.renderer.render(target, settings, size, reduced=quality.reduced_mesh,
                                     fxaa=quality.fxaa, analytic=quality.analytic,
                                     elapsed=elapsed)
            else:  # the two looks side by side: the full mesh, without reductions
                self.compare.render(renderer, target, settings, compare, size,
                                    state.compare_mode, state.compare_split, elapsed)
            drawn = renderer.copy_mesh(quality.reduced_mesh) \
                if quality.reduced_mesh and compare is None else renderer.mesh
            self.drawn_triangles = drawn.triangle_count if drawn is not None else None
        except CelviewerError as error:
            state.messages.error(str(error))
        # side by side, the gizmos would stand over the wrong half
        if gizmos and not (compare and state.compare_mode == "side by side"):
            self._draw_gizmos(target)

    def _draw_gizmos(self, target: moderngl.Framebuffer) -> None:
        state = self.state
        if state.show_gizmos:
            view = self.viewport.view()
            batch = build_gizmos(state.settings.lights, view, state.selected, ui_scale())
            self.gizmos.draw(target, batch, view.size)

    def copy_to(self, screen: moderngl.Framebuffer) -> None:
        """The viewport is the window's bottom-left corner (menu bar above, panel to the
        right), where a blit puts it; far cheaper on llvmpipe than a textured quad. Nothing
        when this frame's scene was drawn there already."""
        if self.drew_on_screen:
            return
        assert self._picture.current is not None
        self.ctx.copy_framebuffer(screen, self._picture.current)

    def release(self) -> None:
        self._picture.release()
        self.gizmos.release()
        self.compare.release()
        self.kept_lines.release()
        self.reduced.release()
