"""What happens when a mesh loads: opened (named on the command line, in a session, dropped,
typed or picked in a dialog), rebuilt at another crease angle, turned for another up axis, or
reloaded because its files changed; then, when the loader's result arrives, in this order:
a huge mesh's first picture, the upload, the settings' mesh, what a freshly opened file gets
(the look it opens in, the first view framed, the key light from the camera), the watched
files, the recent-files list and the messages.

What a file opens in is the loading path's one rule (``core.io.opening``), as on the command
line: a newly opened file's MToon materials open in their MToon look, over what an earlier
file or edit left under the same material name, and its textured materials in textured cel
mode; the options the command line gave (``given``) and its ``--material`` values still win.
A session's mesh, a reload and a rebuild keep the look and view they have; an attached
texture keeps the view and switches the mode only. Opening a file is not an undo step.

The loader (:mod:`.loader`) runs the steps off the GL thread; the window calls
:meth:`LoadingController.update` at the start of every frame, which takes in what arrived.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Collection, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from celviewer.app.editing.undo import take_snapshot
from celviewer.app.loading import watch
from celviewer.app.loading.derived import DerivedWork
from celviewer.app.loading.loader import LoadJob, LoadResult, opened_summary
from celviewer.app.redraw import SPINNER_SECONDS
from celviewer.core.errors import CelviewerError
from celviewer.core.geometry.simplify import has_outline_data
from celviewer.core.io.opening import Opening
from celviewer.options import MaterialLook, MeshSettings, UpAxis

if TYPE_CHECKING:
    from celviewer.app.loading.uploads import MeshUploads
    from celviewer.app.redraw import RedrawScheduler
    from celviewer.app.state import UiState
    from celviewer.core.meshdata import RenderMesh
    from celviewer.core.render.renderer import Renderer
    from celviewer.options import Settings


#: A newly opened mesh's arrival: (mesh, what is left to it, seen from the first view, the
#: command line's material looks); returns the materials that took their file's own look.
FirstView = Callable[["RenderMesh", Opening, bool, Mapping[str, MaterialLook]], list[str]]


class LoadingController:
    """``first_view`` gives a newly opened mesh what its opening leaves to it (its look, the
    first view framed, the key light: ``core.io.opening``); a reload, a rebuild or a
    session's mesh keeps the view. ``given``: the options (dotted names) the command line
    set explicitly, which win over a file's look; the state's material looks at the start
    are then the command line's ``--material`` values, which win too. None: the state is a
    session's, whose material looks a file opened later replaces."""

    def __init__(self, state: UiState, renderer: Renderer, uploads: MeshUploads,
                 first_view: FirstView, given: Collection[str] | None = ()) -> None:
        self.state = state
        self.given = tuple(given or ())
        self._flag_materials = {} if given is None else {
            name: MaterialLook(look.values) for name, look in state.settings.materials.items()}
        self.renderer = renderer
        self.uploads = uploads
        self.first_view = first_view
        #: Smoothed normals and intersection lines, computed off this thread.
        self.derived = DerivedWork()
        #: The renderer holds a huge mesh's first picture (``LoadResult.preview``).
        self.previewing = False
        #: When a load's result was last taken in, upload included (``perf_counter``; probe).
        self.loaded_at = 0.0
        self._shown_job: int | None = None
        self._remembered_jobs: set[int] = set()
        #: Jobs whose mesh gets an opening when it arrives, and whether from the first view.
        self._openings: dict[int, tuple[Opening, bool]] = {}
        #: The up axis the current mesh is turned for, and the one last asked of the loader.
        self._mesh_up: UpAxis = state.settings.mesh.up
        self._requested_up: UpAxis = self._mesh_up

    @property
    def settings(self) -> Settings:
        return self.state.settings

    @property
    def shown_up(self) -> UpAxis:
        """The up axis the mesh shown is turned for (``mesh.up`` may be ahead of it: the
        turned mesh is built off this thread)."""
        return self._mesh_up

    # --- what asks for a mesh -------------------------------------------------------------------

    def open_mesh(self, path: str, texture: str | None = None, *, remember: bool = True,
                  keep_view: bool = False, opening: Opening | None = None) -> None:
        """Load ``path`` off this thread (the current mesh stays until it is ready, or for
        good if it fails); unless ``keep_view``, it arrives in the first view with the
        opening a fresh file gets; with ``opening``, it gets that one from the camera as it
        is (a mesh named on the command line)."""
        up = self._requested_up = self.settings.mesh.up
        job = self.state.loader.open(str(Path(path).expanduser()), texture,
                                     self.settings.mesh.crease_angle, up)
        if remember:
            self._remembered_jobs.add(job.number)
        if opening is not None:
            self._openings[job.number] = (opening, False)
        elif not keep_view:
            self._openings[job.number] = (Opening(given=self.given), True)

    def attach_texture(self, texture: str) -> None:
        """The mesh again with ``texture``: the view stays; the look follows the opening
        rule (a textured material opens in textured cel mode)."""
        if self.state.mesh is None or not self.settings.mesh.path:
            self.state.messages.error("Open a mesh with UVs first, then attach a texture to it.")
            return
        self.open_mesh(self.settings.mesh.path, str(Path(texture).expanduser()), remember=False,
                       opening=Opening(given=self.given, file_looks=False, zoom=None,
                                       key_light=False))

    def set_crease_angle(self, angle: float) -> None:
        if self.state.mesh is None:
            self.settings.mesh.crease_angle = angle
            return
        self.state.loader.rebuild(self.state.mesh.source, angle, self._mesh_up)

    # --- every frame ----------------------------------------------------------------------------

    def update(self) -> None:
        """Take in what the loader finished, start what the settings need of the mesh, and
        ask for a turned or reloaded mesh when the settings or its files changed."""
        result = self.state.loader.poll(self.uploads.ready)
        if result is not None:
            self._take_in(result)
            self.loaded_at = time.perf_counter()
        self.derived.update(self.state.mesh, self.settings)
        reduced = self.state.loader.poll_reduced()
        if reduced is not None and reduced[0] == self._shown_job:
            self.renderer.set_reduced_mesh(reduced[1], reduced[2])
        self._sync_up_axis()
        self._reload_if_changed()

    def request_frames(self, redraw: RedrawScheduler) -> None:
        """Frames without input: the spinner's (a load or the derived work runs, and shows
        its result when it ends) and the watched files' polls."""
        if self.state.loader.busy or self.derived.busy:
            redraw.request(SPINNER_SECONDS)
        if self.state.watch.enabled:
            redraw.request(watch.POLL_SECONDS)

    def _sync_up_axis(self) -> None:
        """Turn the mesh when ``mesh.up`` changed (View panel, undo, a session)."""
        up = self.settings.mesh.up
        if up == self._requested_up:
            return
        self._requested_up = up
        if self.state.mesh is not None:
            self.state.loader.reorient(self.state.mesh.source, self._mesh_up, up,
                                       self.settings.mesh.crease_angle)

    def _reload_if_changed(self) -> None:
        """--watch: the mesh or its texture changed on disk; read it again, the look stays."""
        path = self.settings.mesh.path
        if self.state.loader.busy or self.state.mesh is None or not path:
            return
        if self.state.watch.poll():
            self.state.messages.info(f"{Path(path).name} changed on disk: reloading",
                                     topic="mesh")
            self.open_mesh(path, self.settings.mesh.texture, remember=False, keep_view=True)

    # --- a result arrives -----------------------------------------------------------------------

    def _take_in(self, result: LoadResult) -> None:
        if result.preview:
            self._show_preview(result)
            return
        if self.previewing:  # the full mesh or an error replaces the first picture
            self.previewing = False
            if result.mesh is None:
                self._drop_preview()
        if result.mesh is None:
            self._openings.pop(result.job.number, None)
            self._failed(result)
        elif self._upload(result.mesh):
            self._arrived(result.job, result.mesh)

    def _show_preview(self, result: LoadResult) -> None:
        """A huge mesh's first picture (no outlines) until the full build lands."""
        try:
            self.renderer.set_mesh(result.mesh)
        except CelviewerError:
            return  # the full mesh will say what went wrong
        self.previewing = True

    def _drop_preview(self) -> None:
        try:
            self.renderer.set_mesh(self.state.mesh)
        except CelviewerError:
            self.renderer.set_mesh(None)

    def _failed(self, result: LoadResult) -> None:
        """The mesh shown before stays (or none, and the settings name no mesh)."""
        self._requested_up = self._mesh_up  # the up axis goes back to the mesh's own
        self.state.messages.error(result.error or f"{result.job.name}: could not be loaded.")
        if self.state.mesh is None:
            self.settings.mesh = MeshSettings(crease_angle=self.settings.mesh.crease_angle)

    def _upload(self, mesh: RenderMesh) -> bool:
        """Hand ``mesh`` to the renderer; on failure the current mesh stays."""
        try:
            self.uploads.set_mesh(self.renderer, mesh)
        except CelviewerError as error:
            self.state.messages.error(str(error))
            if not has_outline_data(self.renderer.mesh or mesh):
                self._drop_preview()
            return False
        return True

    def _arrived(self, job: LoadJob, mesh: RenderMesh) -> None:
        """The renderer holds ``mesh``: the settings, the view, the watched files, the
        recent-files list and the messages follow."""
        messages, settings = self.state.messages, self.settings
        self.state.mesh = mesh
        self._shown_job = job.number
        settings.mesh.crease_angle = job.crease_angle
        self._mesh_up = job.up
        messages.clear_errors()  # whatever failed before has been replaced
        if job.kind == "crease":
            messages.info(f"Normals rebuilt at a {job.crease_angle:g} degree crease angle",
                          topic="mesh")
            return
        if job.kind == "up":
            messages.info(f"Turned the model: its {job.up} axis is up", topic="mesh")
            return
        opened = self._openings.pop(job.number, None)
        file_look = self._open(mesh, *opened) if opened is not None else None
        settings.mesh.path = str(Path(job.path).resolve())
        settings.mesh.texture = str(Path(job.texture).resolve()) if job.texture else None
        self.state.watch.track(watch.mesh_files(settings.mesh.path, settings.mesh.texture,
                                                mesh.source.texture_name))
        if job.number in self._remembered_jobs:
            self._remembered_jobs.discard(job.number)
            self._remember(job.path)
        for warning in [*mesh.source.warnings, *self.renderer.warnings]:
            messages.info(warning)
        self.renderer.warnings.clear()
        messages.info(opened_summary(mesh, settings.shading.mode), topic="mesh")
        if file_look:
            messages.info(file_look, topic="file look")

    def _open(self, mesh: RenderMesh, opening: Opening, from_first: bool) -> str | None:
        """What ``opening`` leaves to ``mesh`` (``first_view``): each material with a look of
        its file's own takes it (the command line's options and ``--material`` values over
        it), in place of what an earlier file or edit left under its name; not an undo step
        (an edit not yet recorded stays one of its own). The sentence that names the
        materials in their file's look (None: none is)."""
        history = self.state.history
        history.observe(take_snapshot(self.settings))
        named = self.first_view(mesh, opening, from_first, self._flag_materials)
        history.rebase(take_snapshot(self.settings))
        if not named:
            return None
        return (f"{len(named)} of its {len(mesh.source.materials)} materials open in their "
                f"MToon look (the Materials panel shows it)")

    def _remember(self, path: str) -> None:
        """First in File > Open recent; a list that cannot be saved is said, not fatal."""
        recent = self.state.recent
        recent.add(path)
        try:
            recent.save()
        except OSError as error:
            self.state.messages.info(recent.save_problem(error), topic=recent.TOPIC)
