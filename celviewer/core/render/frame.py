"""The frame as an explicit list of passes.

:class:`Frame` is everything one ``Renderer.render`` call draws from, made once per call and
handed to every pass: the scene's settings, each material's resolved look, the mesh drawn
(the full one or a simplified copy, chosen by the caller, never swapped in behind it), the
camera, and the frame's targets by name. A pass (:class:`RenderPass`) declares what it
reads and writes by name; :func:`check_plan` refuses a plan in which a pass reads what no
earlier pass wrote and the frame does not bring.

Names: the frame's inputs are :data:`FRAME_INPUTS`; a target ``T`` is written and read as
``T.color`` and ``T.depth``. ``output`` is the caller's framebuffer; every other target is
declared by the plan (:class:`TargetSpec`) and made by :class:`~targets.TargetPool`, or is
another target under a second name (an alias: without MSAA the scene is drawn straight into
the output). A name without a dot is a resource a pass makes for later ones: the shadow pass
writes ``shadow_maps`` (an atlas of its own size, kept across frames: ``Frame.shadows``) and
the fill reads it. A later pass slots in by declaring its target and names: a
depth/normal/material-ID buffer is a single-sample target with more attachments, a
screen-space edge pass reads it and writes ``scene.color``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import moderngl

from celviewer.core.render.camera import CameraMatrices
from celviewer.core.shading.lights import PackedLights
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.core.render.materials import MaterialPass
    from celviewer.core.render.mesh_gpu import MeshGpu
    from celviewer.core.render.shadow_maps import ShadowMaps

#: What a frame brings before any pass runs.
FRAME_INPUTS = frozenset({"mesh", "looks", "lights", "camera"})


@dataclass(frozen=True)
class MaterialDraw:
    """One material of the drawn mesh: its share of the faces and GL objects, and its look
    (the scene's settings with the material's own values applied)."""

    part: MaterialPass
    look: Settings


#: The buffers a target may hold beside its colour and depth, by name, as (components,
#: dtype): the view-space normal with the view depth in w, and the material's index + 1 (0:
#: nothing drawn). The fill writes them; the screen-space edge pass reads them, not
#: multisample-resolved (sample 0 of each pixel); a render-passes export reads them too.
BUFFER_FORMATS: dict[str, tuple[int, str]] = {"normal": (4, "f2"), "material": (1, "f4")}


@dataclass(frozen=True)
class FrameLayer:
    """What of a frame is drawn: everything (the picture), or a render pass's share of it.
    ``lines`` False leaves the outline and line passes out (the fills pass);
    ``fills_under`` set replaces the fills' colour by that RGBA after they are drawn,
    keeping their depth, so the lines that follow are hidden where the mesh is in front of
    them and lie over that colour alone (the lines pass: one frame over black, one over
    white give each pixel's colour and coverage); ``buffers`` makes the scene target hold
    the normal and material buffers (:data:`BUFFER_FORMATS`)."""

    lines: bool = True
    fills_under: tuple[float, float, float, float] | None = None
    buffers: bool = False


#: The whole picture.
ALL_LAYERS = FrameLayer()


@dataclass(frozen=True)
class TargetSpec:
    """A framebuffer the frame needs, at the frame's size: colour and depth attachments.

    ``samples`` >= 2 makes multisampled renderbuffers; ``sampled`` makes the colour a
    texture that a later pass reads (``Frame.texture``). ``buffers`` names attachments of
    :data:`BUFFER_FORMATS` the target holds beside them, as textures of its sample count
    (``Frame.texture("scene.normal")``); the target's framebuffer draws into the colour
    alone, ``Frame.buffers[name]`` into colour and buffers (the fill)."""

    samples: int = 0
    sampled: bool = False
    buffers: tuple[str, ...] = ()


@dataclass
class Frame:
    """What one ``Renderer.render`` call draws from; every pass reads it, none keeps it."""

    ctx: moderngl.Context
    settings: Settings
    size: tuple[int, int]
    camera: CameraMatrices
    #: The mesh drawn (None: the frame is the background alone).
    mesh: MeshGpu | None
    #: One entry per material of ``mesh``, in the mesh's order.
    looks: list[MaterialDraw]
    lights: PackedLights
    #: Equal for frames with equal lights (what the light uniforms were written for).
    lights_key: object = None
    #: Anti-alias the outline and line quads from their own geometry (edge_aa.py).
    analytic: bool = False
    #: Blend band edges over a pixel (at least: a look's own band softness may be wider),
    #: the fill's part of anti-aliasing without multisampling.
    band_aa: bool = False
    #: A frame of a drag (the camera or a light moving): a shadow map the moving light
    #: changed is drawn as a draft (``shadow_pass.py``); the still frame after it is whole.
    moving: bool = False
    targets: dict[str, moderngl.Framebuffer] = field(default_factory=dict)
    textures: dict[str, moderngl.Texture] = field(default_factory=dict)
    #: Targets with buffers (``TargetSpec.buffers``): their framebuffer of colour and every
    #: buffer, and of the buffers alone (``NAME.buffers``, for clearing them).
    buffers: dict[str, moderngl.Framebuffer] = field(default_factory=dict)
    #: The casting lights' shadow maps, set by the shadow pass (``shadow_maps``; None: no
    #: light casts a shadow in this frame).
    shadows: ShadowMaps | None = None
    #: Seconds a running clock adds to ``settings.export.time`` (the window's, while a UV
    #: animation plays; 0 for a still).
    elapsed: float = 0.0
    #: A light drag's kept surfaces (``relight.py``): "write", the fill keeps the surfaces
    #: of the materials a relight relights (the blended are left out); "read", the relight
    #: pass lit them and the fill draws the blended materials alone over them.
    surfaces: str = ""

    @property
    def width(self) -> int:
        return self.size[0]

    @property
    def height(self) -> int:
        return self.size[1]

    @property
    def time(self) -> float:
        """The moment drawn, in seconds (what moves with time: MToon's UV animation)."""
        return float(self.settings.export.time) + self.elapsed

    def target(self, name: str) -> moderngl.Framebuffer:
        return self.targets[name]

    def texture(self, name: str) -> moderngl.Texture:
        """The colour texture of a ``sampled`` target, or a buffer's (``scene.normal``)."""
        return self.textures[name]


class RenderPass(Protocol):
    """One step of the frame. ``reads`` and ``writes`` are names of :data:`FRAME_INPUTS` and
    of targets' attachments (``scene.color``, ``scene.depth``)."""

    @property
    def name(self) -> str: ...

    @property
    def reads(self) -> tuple[str, ...]: ...

    @property
    def writes(self) -> tuple[str, ...]: ...

    def run(self, frame: Frame) -> None: ...


@dataclass
class FramePlan:
    """The passes of a frame in order, and the targets they draw into: a spec the frame
    makes, or the name of another target this one is."""

    passes: list[RenderPass]
    targets: dict[str, TargetSpec | str]

    def resolve(self, name: str) -> str:
        """The target a name stands for, through aliases."""
        seen = {name}
        entry = self.targets.get(name, name)
        while isinstance(entry, str) and entry != name:
            name, entry = entry, self.targets.get(entry, entry)
            if name in seen:
                raise ValueError(f"target {name!r} is an alias of itself")
            seen.add(name)
        return name


def check_plan(plan: FramePlan) -> None:
    """Raise ``ValueError`` where a pass reads what no earlier pass wrote and no frame input
    is, or draws into a target the plan does not declare."""
    declared = {"output", *plan.targets}
    available = set(FRAME_INPUTS)
    for render_pass in plan.passes:
        for name in (*render_pass.reads, *render_pass.writes):
            target, dot, _ = name.partition(".")
            if dot and target not in declared:
                raise ValueError(f"pass {render_pass.name!r} uses target {target!r}, "
                                 f"which the plan does not declare")

        def canonical(name: str) -> str:
            target, dot, attachment = name.partition(".")
            return f"{plan.resolve(target)}.{attachment}" if dot else name

        missing = [name for name in render_pass.reads if canonical(name) not in available]
        if missing:
            raise ValueError(f"pass {render_pass.name!r} reads {missing[0]!r}, which nothing "
                             f"before it writes")
        available.update(canonical(name) for name in render_pass.writes)
