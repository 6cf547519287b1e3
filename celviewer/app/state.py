"""What the panels read and write: one object the window owns.

The panels are functions of this state and of the action table
(:mod:`celviewer.app.actions`); they never see the window. The window keeps it
current (the mesh, frame time, loader status) and reads back what the user
changed (settings, flags, typed paths). The widgets that keep state across
frames (typed path fields, the ramp editor) live here too, so the window talks
to them through this object and not through the panels.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from celviewer.app.documents.config import RecentFiles
from celviewer.app.editing.undo import UndoHistory
from celviewer.app.gui.widgets import PathField
from celviewer.app.loading.loader import MeshLoader
from celviewer.app.loading.watch import FileWatch
from celviewer.app.messages import Messages
from celviewer.app.panels.ramp_editor import RampEditor
from celviewer.app.viewport.input import ViewportInput
from celviewer.core.io import RenderMesh
from celviewer.core.meshdata import Material
from celviewer.options import Settings


class ThumbnailSource(Protocol):
    """What the Materials panel asks for a material's thumbnail (``Thumbnails``)."""

    def __call__(self, mesh: object, material: Material) -> int | None: ...

    def release(self) -> None: ...

@dataclass
class PathFields:
    """The panels' typed paths: the way to name a file that works without a native dialog."""

    open: PathField = field(default_factory=lambda: PathField(
        "open_mesh", "mesh, texture, ramp or session file"))
    texture: PathField = field(default_factory=lambda: PathField(
        "texture", "texture image for a mesh with UVs"))
    session: PathField = field(default_factory=lambda: PathField("session", "session.json"))
    look: PathField = field(default_factory=lambda: PathField("look", "look.json"))
    screenshot_folder: PathField = field(default_factory=lambda: PathField(
        "screenshot_folder", "folder"))
    #: Where Save as VRM / GLB writes the shown file with its edited materials.
    model: PathField = field(default_factory=lambda: PathField("model", "edited.vrm"))
    #: A ramp file for the material whose look is open (app/panels/materials.py).
    material_ramp: PathField = field(default_factory=lambda: PathField(
        "material_ramp", "ramp file for this material (.png .txt .json .ggr)"))


@dataclass(eq=False)
class UiState:
    settings: Settings
    messages: Messages
    loader: MeshLoader
    recent: RecentFiles
    history: UndoHistory
    viewport_input: ViewportInput
    ramp_editor: RampEditor
    #: Whether a native file dialog exists (else the typed path fields are the way).
    native_dialogs: bool
    session_path: str | None = None
    mesh: RenderMesh | None = None
    frame_ms: float = 0.0
    #: The frame time the menu bar shows, renewed every ``STATUS_SECONDS``: a number
    #: renewed every frame cannot be read, and redrew the menu bar in every frame.
    frame_ms_shown: float = 0.0
    #: What a moving frame left out ("no MSAA", "300k of 4M triangles"); None: a full frame.
    reduced_frame: str | None = None
    show_help: bool = False
    show_gizmos: bool = True
    show_panel: bool = True
    screenshot_at_window_size: bool = True
    last_screenshot: str | None = None
    #: The Output tab's Export: the program chosen (``export.targets``), the last file written.
    export_target: str = "blender"
    last_export: str | None = None
    #: The window's Turntable... (celviewer.app.output.turntable): the run under way or last run,
    #: and its options.
    turntable: Any = None
    turntable_open: bool = False
    turntable_frames: int = 72
    turntable_format: str = ".gif"
    #: The Compare view (celviewer.app.viewport.compare): the saved look, how it is shown.
    compare_saved: Settings | None = None
    compare_mode: str = "off"
    compare_split: float = 0.5
    fields: PathFields = field(default_factory=PathFields)
    #: A panel section whose tab to show on the next frame.
    open_section: str | None = None
    #: The side panel's width as the user left it (None: not drawn yet).
    panel_width: float | None = None
    #: The mesh's files, reloaded when they change (--watch, View > Reload on change).
    watch: FileWatch = field(default_factory=FileWatch)
    #: Where each panel tab's label was drawn (x, y, width, height), for the test probe.
    tab_rects: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    #: The loading overlay's Cancel button (x0, y0, x1, y1) when it was last drawn (tests).
    cancel_load_rect: tuple[float, ...] = ()
    #: The panel tab on show in the last frame (None: the panel is hidden or not drawn yet).
    shown_tab: str | None = None
    #: The crease-angle slider's value while it is dragged (applied on release).
    crease_edit: float | None = None
    #: Where each Materials-panel widget was last drawn, by "material/option" (and
    #: "material/option/inherit" for its inherit button), for the tests.
    material_rects: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    #: Where the Outline and Lines sections' widgets were last drawn, by option name, for
    #: the tests.
    line_rects: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    #: Where the Lights section's Shadows box ("shadows") and each light's "casts a shadow"
    #: box ("casts/INDEX") were last drawn, for the tests.
    light_rects: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    #: (mesh, material) -> GL name of a thumbnail of its texture (app/panels/materials.py).
    thumbnails: ThumbnailSource | None = None
    #: The material last found by Alt+click (``viewport.controller``), and until when
    #: (``time.monotonic``) the Materials panel highlights it; ``picked_shown``: the panel
    #: has scrolled to it and opened its look.
    picked_material: str | None = None
    picked_until: float = 0.0
    picked_shown: bool = True

    def __post_init__(self) -> None:
        self.fields.screenshot_folder.text = self.settings.export.folder
        if self.recent.problem:  # something odd in the list's place: said once, at start
            self.messages.info(self.recent.problem, topic=self.recent.TOPIC)

    @property
    def selected(self) -> int | None:
        """The selected light's index (the viewport's drag state machine keeps it)."""
        return self.viewport_input.selected

    @selected.setter
    def selected(self, index: int | None) -> None:
        self.viewport_input.selected = index

    def focus_field(self, name: str, section: str) -> None:
        """Show the panel section holding path field ``name`` and put the cursor in it
        (Ctrl+O and the menus, where no native dialog exists)."""
        self.show_panel = True
        self.open_section = section
        getattr(self.fields, name).focus_requested = True

    def ramp_replaced(self) -> None:
        """A ramp came from a file or a session: edit it as its texels say (grey or RGB)."""
        self.ramp_editor.colour_mode = None

    def set_screenshot_folder(self, folder: str) -> None:
        self.settings.export.folder = folder
        self.fields.screenshot_folder.text = folder
