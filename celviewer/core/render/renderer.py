"""The moderngl renderer: draws a mesh, cel-shaded, into any framebuffer.

A frame is an explicit list of passes (:meth:`Renderer.plan`, ``frame.py``): the casting
lights' shadow maps where they changed (``shadow_pass.py``), clear, the fill (2.1 flat,
2.2-2.3 cel, 3.1 textured, one draw per material: ``fill_pass.py``), the outline (2.4,
``outline_pass.py``), the line types (``lines.py``), then with MSAA the
resolve of the multisampled scene, and with FXAA the post pass (``postaa.py``). Every pass
reads the :class:`~frame.Frame` it is given, made once per call: the scene's settings, each
material's look (:func:`~material_looks.material_look`), the mesh drawn, the camera and the
targets by name.

A light drag's frames can skip the fill: :meth:`Renderer.keep_surfaces` keeps the surfaces a
frame sees and :meth:`Renderer.relight` lights them again with the moved lights, one pass
per material over its pixels, the same shader code (``relight.py``).

It reads everything from the settings on each call and uploads only what changed since the
last frame: a ramp edit writes N texels, a light move writes uniforms (per-pixel path) or
one float per vertex (per-vertex path). Mesh buffers are uploaded once, in
:meth:`Renderer.set_mesh`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.core.errors import RenderError, first_line
from celviewer.core.render.camera import camera_matrices
from celviewer.core.render.edge_aa import applies
from celviewer.core.render.fill_pass import FillPass, fill_variant
from celviewer.core.render.frame import (
    ALL_LAYERS,
    BUFFER_FORMATS,
    Frame,
    FrameLayer,
    FramePlan,
    MaterialDraw,
    RenderPass,
    TargetSpec,
    check_plan,
)
from celviewer.core.render.lines import LinePass
from celviewer.core.render.material_looks import material_look
from celviewer.core.render.materials import MaterialResources
from celviewer.core.render.mesh_gpu import MeshGpu, Releasable, release_all, upload_mesh
from celviewer.core.render.outline_pass import OutlinePass, outline_faces
from celviewer.core.render.postaa import FxaaPass
from celviewer.core.render.programs import MeshVariant, Programs
from celviewer.core.render.relight import Relighter
from celviewer.core.render.screen_edges import ScreenEdgePass
from celviewer.core.render.shadow_pass import ShadowPass
from celviewer.core.render.staging import StagedBuffers
from celviewer.core.render.strokes import StrokePass
from celviewer.core.render.targets import ClearPass, ErasePass, ResolvePass, TargetPool
from celviewer.core.shading.lights import PackedLights, pack_lights
from celviewer.core.shading.outline import OutlineMethod as CandidateMethod
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.core.meshdata import RenderMesh
    from celviewer.core.shading.stops import DrawnRamp

#: Samples of a frame of ``view.msaa`` None where the lines' own coverage cannot be drawn.
AUTO_SAMPLES = 4


class Renderer:
    """Draws one mesh with the settings it is given; owns its GL objects."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._mesh: MeshGpu | None = None
        #: Simplified copies of the mesh for moving frames, by level (``render(reduced=1)``
        #: the first, 2 a coarser one).
        self._copies: dict[int, MeshGpu] = {}
        self.programs = Programs(ctx, evicted=self._forget_variant)
        # The default configuration now, so a driver that cannot compile the mesh
        # shaders says so when the renderer is made, not at the first frame.
        self.programs.mesh(MeshVariant())
        self.max_samples = int(ctx.max_samples)
        self.max_texture_size = int(ctx.info.get("GL_MAX_TEXTURE_SIZE", 8192))
        #: Counts set_mesh calls, so callers can tell "same picture" without keeping meshes.
        self.mesh_generation = 0
        self._lights_key: tuple[object, ...] | None = None
        self._packed_lights = pack_lights([])
        self.warnings: list[str] = []
        #: Per-material ramps and the white stand-in texture.
        self.materials = MaterialResources(ctx)
        self.materials.warnings = self.warnings  # an image a look names that cannot be read
        self.targets = TargetPool(ctx)
        #: The casting lights' shadow maps, drawn when they change (shadow_pass.py).
        self.shadows = ShadowPass(ctx)
        self.fill = FillPass(ctx, self.programs, self.materials)
        self.outline = OutlinePass(ctx, self.programs, self.materials)
        #: Crease, boundary, material and intersection lines (core/render/lines.py).
        self.lines = LinePass(ctx)
        #: Lines with tapered ends or width curves (core/render/strokes.py).
        self.strokes = StrokePass(ctx)
        self._fxaa: FxaaPass | None = None  # made for the first frame that asks for it
        #: The screen-space outline (core/render/screen_edges.py), made when first used.
        self._screen: ScreenEdgePass | None = None
        self._plans: dict[tuple[int, bool, bool, FrameLayer], FramePlan] = {}
        #: A light drag's kept surfaces and their relight (core/render/relight.py).
        self.relighter = Relighter(ctx, self.fill, self.shadows)

    # --- resources --------------------------------------------------------------------------

    @property
    def mesh(self) -> RenderMesh | None:
        return self._mesh.mesh if self._mesh else None

    def set_mesh(self, mesh: RenderMesh | None, staged: StagedBuffers | None = None) -> None:
        """Upload a mesh once; replaces (and frees) the previous one. ``staged`` holds buffers
        of its arrays already written (``staging.py``), which are taken instead.

        If the GPU cannot hold it (OpenGL runs out of memory), raises ``RenderError`` and the
        previous mesh stays."""
        uploaded = None
        if mesh is not None:
            created: list[Releasable] = []
            try:
                uploaded = self._upload(mesh, created, staged=staged)
            except moderngl.Error as error:
                problem = first_line(error, "error")
                release_all(created)
                raise RenderError(mesh.name, f"could not be uploaded to the GPU "
                                  f"({problem})") from None
            # moderngl does not raise when a buffer does not fit; OpenGL only sets the flag
            if self.ctx.error == "GL_OUT_OF_MEMORY":
                release_all(created)
                raise RenderError(mesh.name, f"is too large for the GPU's memory "
                                  f"({mesh.triangle_count:,} triangles)")
        for level in list(self._copies):
            self._release_copy(level)
        if self._mesh is not None:
            self._mesh.release()
        self.lines.forget_mesh()
        self.relighter.forget()
        self.mesh_generation += 1
        self._mesh = uploaded

    def set_reduced_mesh(self, mesh: RenderMesh | None, level: int = 1) -> None:
        """Upload the simplified copy ``render(reduced=level)`` draws (1: the first copy, 2: a
        coarser one); ``set_mesh`` drops them. A copy the GPU cannot hold is simply not used."""
        self._release_copy(level)
        if mesh is None:
            return
        created: list[Releasable] = []
        try:
            self._copies[level] = self._upload(mesh, created, shared=self._mesh)
        except moderngl.Error:
            release_all(created)
            return
        if self.ctx.error == "GL_OUT_OF_MEMORY":
            self._release_copy(level)

    def copy_mesh(self, level: int) -> RenderMesh | None:
        """The simplified copy of ``level``, if there is one."""
        copy = self._copies.get(level)
        return copy.mesh if copy is not None else None

    @property
    def reduced_mesh(self) -> RenderMesh | None:
        return self.copy_mesh(1)

    @property
    def coarse_mesh(self) -> RenderMesh | None:
        return self.copy_mesh(2)

    def drawn(self, reduced: int = 0) -> MeshGpu | None:
        """What ``render(reduced=...)`` draws: that simplified copy where there is one, else
        the mesh."""
        copy = self._copies.get(int(reduced)) if reduced else None
        return copy if copy is not None else self._mesh

    def _release_copy(self, level: int) -> None:
        copy = self._copies.pop(level, None)
        if copy is not None:
            copy.release()

    def _upload(self, mesh: RenderMesh, created: list[Releasable], shared: MeshGpu | None = None,
                staged: StagedBuffers | None = None) -> MeshGpu:
        return upload_mesh(self.ctx, mesh, self.programs.outline["hull"], created,
                           self.max_texture_size, self.warnings, shared=shared, staged=staged)

    def _forget_variant(self, variant: MeshVariant) -> None:
        """A mesh program was dropped from the cache: so are the vertex arrays made for it."""
        for mesh in (self._mesh, *self._copies.values()):
            if mesh is not None:
                mesh.release_vaos(variant)

    def set_ramp(self, ramp: DrawnRamp) -> None:
        """Upload the scene's ramp (``stops.drawn_ramp``); the texture is only recreated
        when its width changes."""
        self.fill.set_ramp(ramp)

    def mesh_program(self, settings: Settings) -> moderngl.Program:
        """The mesh program the mesh's first material draws with under these settings (for
        tools that time its uniforms)."""
        frame = self.frame(settings, (1, 1))
        if frame.mesh is None:
            raise ValueError("mesh_program needs a mesh: call set_mesh first")
        return self.programs.mesh(fill_variant(frame, frame.mesh, frame.looks[0]))

    def release(self) -> None:
        for level in list(self._copies):
            self._release_copy(level)
        if self._mesh is not None:
            self._mesh.release()
            self._mesh = None
        self.targets.release()
        if self._fxaa is not None:
            self._fxaa.release()
            self._fxaa = None
        if self._screen is not None:
            self._screen.release()
            self._screen = None
        self._plans.clear()
        self.relighter.release()
        self.lines.release()
        self.strokes.release()
        self.shadows.release()
        self.fill.release()
        self.materials.release()
        self.programs.release()

    # --- the frame --------------------------------------------------------------------------

    def plan(self, samples: int, fxaa: bool, screen_edges: bool = False,
             layer: FrameLayer = ALL_LAYERS) -> FramePlan:
        """The passes of a frame drawn with ``samples`` (0: no MSAA), ``fxaa`` and the
        screen-space outline, in order, and the targets they draw into (checked once:
        ``frame.check_plan``). The screen outline's scene target holds the normal and
        material buffers the fill writes, so it is a target of its own even without MSAA;
        so does a ``layer`` that asks for them. ``layer`` leaves out the lines, or the fills'
        colour (``frame.FrameLayer``: the render passes for compositing)."""
        key = (samples, fxaa, screen_edges, layer)
        plan = self._plans.get(key)
        if plan is not None:
            return plan
        targets: dict[str, TargetSpec | str] = {}
        passes: list[RenderPass] = [self.shadows, ClearPass("scene"), self.fill]
        if layer.fills_under is not None:
            passes.append(ErasePass("scene", layer.fills_under))
        if screen_edges and layer.lines:
            if self._screen is None:
                self._screen = ScreenEdgePass(self.ctx)
            passes.append(self._screen)
            targets["edges"] = TargetSpec(sampled=True)
        if layer.lines:
            passes += [self.outline, self.lines, self.strokes]
        after = "post" if fxaa else "output"
        with_buffers = screen_edges or layer.buffers
        if samples or with_buffers:
            targets["scene"] = TargetSpec(samples=samples, buffers=tuple(BUFFER_FORMATS)
                                          if with_buffers else ())
            passes.append(ResolvePass("scene", after))
        else:
            targets["scene"] = after
        if fxaa:
            if self._fxaa is None:
                self._fxaa = FxaaPass(self.ctx, "post", "output")
            targets["post"] = TargetSpec(sampled=True)
            passes.append(self._fxaa)
        plan = FramePlan(passes, targets)
        check_plan(plan)
        self._plans[key] = plan
        return plan

    def frame_looks(self, settings: Settings, mesh: MeshGpu | None,
                    given: Mapping[str, Settings] | None = None) -> list[MaterialDraw]:
        """Each material of ``mesh`` with the look it draws with: the one place the renderer
        reads a material's look (``material_looks.material_look``)."""
        if mesh is None:
            return []
        return [MaterialDraw(part, material_look(settings, part.material.name, given))
                for part in mesh.passes]

    def frame(self, settings: Settings, size: tuple[int, int], *, reduced: int = 0,
              analytic: bool = False, band_aa: bool = False, moving: bool = False,
              material_looks: Mapping[str, Settings] | None = None,
              elapsed: float = 0.0) -> Frame:
        """What a frame of these settings draws from (its targets are bound by ``render``)."""
        width, height = max(int(size[0]), 1), max(int(size[1]), 1)
        mesh = self.drawn(reduced)
        packed = self._sync_lights(settings)
        return Frame(self.ctx, settings, (width, height),
                     camera_matrices(settings.camera, width / height), mesh,
                     self.frame_looks(settings, mesh, material_looks), packed,
                     self._lights_key, analytic=analytic and applies(settings),
                     band_aa=band_aa, moving=moving, elapsed=elapsed)

    def animated(self, settings: Settings) -> bool:
        """Whether the shown mesh changes with time in these settings (a material's UV
        animation): a window showing it draws frames while its clock runs."""
        return any(any((uv.scroll_x, uv.scroll_y, uv.rotation))
                   for uv in (draw.look.uv_animation
                              for draw in self.frame_looks(settings, self.drawn(0))))

    def render(self, target: moderngl.Framebuffer, settings: Settings,
               size: tuple[int, int], *, reduced: int = 0, fxaa: bool = False,
               analytic: bool = False, moving: bool = False,
               material_looks: Mapping[str, Settings] | None = None,
               elapsed: float = 0.0) -> None:
        """Draw the scene into ``target``: :meth:`draw` of the whole picture."""
        self.draw(target, settings, size, reduced=reduced, fxaa=fxaa, analytic=analytic,
                  moving=moving, material_looks=material_looks, elapsed=elapsed)

    def draw(self, target: moderngl.Framebuffer, settings: Settings,
             size: tuple[int, int], *, reduced: int = 0, fxaa: bool = False,
             analytic: bool = False, moving: bool = False,
             material_looks: Mapping[str, Settings] | None = None,
             layer: FrameLayer = ALL_LAYERS, elapsed: float = 0.0) -> Frame:
        """Draw the scene into ``target`` (``size`` pixels) as ``settings`` describe it.

        ``reduced`` draws the simplified copy of that level where there is one (moving
        frames; True is the first copy, 2 a coarser one); ``fxaa`` adds the post-process
        anti-aliasing pass (``postaa``); ``analytic`` anti-aliases the outline and lines from
        their own geometry (``edge_aa``); ``moving``: a frame of a drag, whose shadow maps a
        moved light changed are drawn as drafts (``shadow_pass``). ``settings.view.msaa``
        None (the default) does that and blends band edges over a pixel, multisampling only
        where the lines' coverage cannot be drawn (a transparent background).
        ``material_looks``: resolved settings by material name, which those materials draw
        with (the others: ``settings`` with their ``settings.materials`` entry applied).
        ``layer``: what of the frame is drawn (the render passes for compositing).
        ``elapsed``: seconds a running clock adds to ``settings.export.time``. Returns the
        frame drawn, whose targets and buffers stay readable until the next call."""
        frame, samples = self._drawn_frame(settings, size, reduced, analytic, moving,
                                           material_looks, elapsed)
        plan = self.plan(samples if samples >= 2 else 0, fxaa,
                         settings.outline.method == "screen", layer)
        frame.targets["output"] = target
        for name in plan.targets:
            made = plan.resolve(name)
            if made == "output":
                frame.targets[name] = target
                continue
            spec = plan.targets[made]
            assert isinstance(spec, TargetSpec)
            frame.targets[name], texture = self.targets.framebuffer(made, spec, frame.size)
            if texture is not None:
                frame.textures[name] = texture
            for key, found in self.targets.buffers(made).items():
                alias = name + key[len(made):]
                if isinstance(found, moderngl.Framebuffer):
                    frame.buffers[alias] = found
                else:
                    frame.textures[alias] = found
        for render_pass in plan.passes:
            render_pass.run(frame)
        return frame

    def _drawn_frame(self, settings: Settings, size: tuple[int, int], reduced: int,
                     analytic: bool, moving: bool, material_looks: Mapping[str, Settings] | None,
                     elapsed: float) -> tuple[Frame, int]:
        """The frame ``draw`` draws, and its samples a pixel (below 2: none)."""
        msaa = settings.view.msaa
        band_aa = msaa is None and applies(settings)
        if msaa is None:
            analytic = True
            msaa = 0 if band_aa else AUTO_SAMPLES
        frame = self.frame(settings, size, reduced=reduced, analytic=analytic,
                           band_aa=band_aa, moving=moving, material_looks=material_looks,
                           elapsed=elapsed)
        return frame, min(int(msaa), self.max_samples)

    # --- a light drag: kept surfaces, relit -------------------------------------------------

    def keep_surfaces(self, settings: Settings, size: tuple[int, int], key: object, *,
                      reduced: int = 0, analytic: bool = False,
                      material_looks: Mapping[str, Settings] | None = None,
                      elapsed: float = 0.0) -> str | None:
        """Keep the surfaces of the moving frame ``draw`` would draw (a light drag's start,
        ``key``: what the caller's view is, everything but the lights), so that
        :meth:`relight` draws the frames after it; None, or why the frame cannot be relit
        (``relight.refusal``: those frames are drawn forward)."""
        frame, samples = self._drawn_frame(settings, size, reduced, analytic, True,
                                           material_looks, elapsed)
        if samples >= 2:
            self.relighter.forget()
            return "multisampled"
        found = self.relighter.keep(frame, key, reduced)
        if isinstance(found, str):
            self.relighter.forget()
            return found
        return None

    def relight(self, target: moderngl.Framebuffer, settings: Settings,
                size: tuple[int, int], key: object, *, reduced: int = 0,
                analytic: bool = False, material_looks: Mapping[str, Settings] | None = None,
                elapsed: float = 0.0) -> str | None:
        """Draw the fills of the moving frame of ``settings`` into ``target`` from the
        surfaces :meth:`keep_surfaces` kept for ``key`` (only the lights may differ); None,
        or why not (then nothing is drawn: the caller draws the frame forward)."""
        kept = self.relighter.kept
        if kept is None or kept.key != key or kept.reduced != reduced:
            return "no surfaces kept for this view"
        frame, samples = self._drawn_frame(settings, size, reduced, analytic, True,
                                           material_looks, elapsed)
        if samples >= 2:
            return "multisampled"
        return self.relighter.draw(target, frame)

    def _sync_lights(self, settings: Settings) -> PackedLights:
        key = tuple((light.kind, tuple(light.vector), light.radius, light.enabled,
                     tuple(light.color), light.intensity, light.shadow)
                    for light in settings.lights)
        if key != self._lights_key:
            self._lights_key = key
            self._packed_lights = pack_lights(settings.lights)
        return self._packed_lights

    def _outline_faces(self, method: CandidateMethod, view_projection: np.ndarray) -> int:
        """How many candidate faces draw ``method``'s outline from this view (uploaded:
        core/render/outline_pass.py)."""
        assert self._mesh is not None
        return outline_faces(self.ctx, self._mesh, method, view_projection)
