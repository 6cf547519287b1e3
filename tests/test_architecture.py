"""The import graph of ``celviewer/``: no cycles (imports under TYPE_CHECKING and inside
functions count too), imports that only go down the layers docs/architecture.md draws (the
project's, and the app's inside it), ``core`` depending on nothing above it, and no module
over 600 lines."""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "celviewer"

#: Window and GUI libraries core must never import.
GUI_LIBRARIES = ("moderngl_window", "imgui_bundle", "pyglet", "glfw", "sdl2", "PySide6",
                 "PyQt5", "PyQt6", "tkinter", "wx")
#: What core must never import from celviewer: the app, the CLI, session handling.
ABOVE_CORE = ("celviewer.app", "celviewer.cli", "celviewer.session", "celviewer.__main__",
              "celviewer.bench")

Layers = tuple[tuple[str, tuple[str, ...]], ...]

#: The project's layers, lowest first: a module imports modules of its own layer or below.
#: A module belongs to the layer of the longest prefix it has (``celviewer`` alone is the
#: package root: the version and the bundled assets' folder).
LAYERS: Layers = (
    ("options", ("celviewer", "celviewer.options")),
    ("core", ("celviewer.core",)),
    ("look, session, export", ("celviewer.look", "celviewer.session", "celviewer.export")),
    ("app, CLI, bench", ("celviewer.app", "celviewer.cli", "celviewer.cli_render",
                         "celviewer.cli_settings", "celviewer.cli_flags", "celviewer.cli_materials",
                         "celviewer.cli_values", "celviewer.cli_exit", "celviewer.cli_batch",
                         "celviewer.cli_export", "celviewer.bench", "celviewer.__main__",
                         "celviewer.console")),
)

#: The app's layers (names under ``celviewer.app``), lowest first. ImGui's glue; the parts'
#: machinery, which knows nothing of the panels' state; that state; what is a function of
#: the state and the action table (panels, actions, the files opened from them); the
#: controllers, one job each (and every module named ``controller``); the window.
APP_LAYERS: Layers = (
    ("gui", ("gui",)),
    ("parts", ("messages", "redraw", "commands", "viewport", "loading", "output", "documents",
               "editing", "panels.ramp_editor", "panels.ramp_stops", "panels.option_widgets")),
    ("state", ("state",)),
    ("panels and actions", ("panels", "actions", "documents.files", "viewport.compare",
                            "output.turntable", "output.look_export")),
    ("controllers", ("viewport.scene", "documents.autosave")),
    ("window", ("window", "probe", "launch")),
)

#: No module is longer.
MAX_LINES = 600


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def _imports(path: Path, name: str, known: set[str]) -> list[tuple[str, str | None]]:
    """(module, imported name or None) for every import in the file, resolved to celviewer
    modules where they are one (``from celviewer.core import camera`` is the module)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: list[tuple[str, str | None]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.extend((alias.name, None) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            for alias in node.names:
                child = f"{base}.{alias.name}"
                found.append((child, None) if child in known else (base, alias.name))
    return found


def _graph() -> tuple[dict[str, set[str]], dict[str, list[tuple[str, str | None]]]]:
    modules = _modules()
    known = set(modules)
    graph: dict[str, set[str]] = {}
    raw: dict[str, list[tuple[str, str | None]]] = {}
    for name, path in modules.items():
        raw[name] = _imports(path, name, known)
        graph[name] = {target for target, _ in raw[name] if target in known and target != name}
    return graph, raw


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle per strongly connected component of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(graph[node]):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_graph_sees_imports_inside_functions_and_under_type_checking() -> None:
    graph, _ = _graph()
    assert "celviewer.core.shading.ggr" in graph["celviewer.look"]  # inside a function
    assert "celviewer.core.meshdata" in graph["celviewer.core.render.renderer"]  # TYPE_CHECKING


def test_no_import_cycle_outside_the_app() -> None:
    graph, _ = _graph()
    outside = {name: {t for t in targets if not t.startswith("celviewer.app")}
               for name, targets in graph.items() if not name.startswith("celviewer.app")}
    assert _cycles(outside) == []


def test_no_import_cycle_anywhere() -> None:
    graph, _ = _graph()
    assert _cycles(graph) == []


def test_core_imports_nothing_above_it() -> None:
    _, raw = _graph()
    wrong = []
    for name, imports in raw.items():
        if not name.startswith("celviewer.core"):
            continue
        for target, imported in imports:
            top = target.split(".")[0]
            if top in GUI_LIBRARIES or target.startswith(ABOVE_CORE):
                wrong.append(f"{name} imports {target}{'.' + imported if imported else ''}")
    assert wrong == []


def test_options_import_no_celviewer_module() -> None:
    """The settings tree is the bottom layer: core, sessions, the CLI and the app build on it.
    It is a package (declare, tree, table); its modules import only each other."""
    _, raw = _graph()
    outside = [f"{name} imports {target}" for name, imports in raw.items()
               if name == "celviewer.options" or name.startswith("celviewer.options.")
               for target, _ in imports
               if target.startswith("celviewer") and not (
                   target == "celviewer.options" or target.startswith("celviewer.options."))]
    assert outside == []


def _layer(name: str, layers: Layers) -> int | None:
    """The index of ``name``'s layer: the one with its longest prefix (None: no layer)."""
    best: tuple[int, int] | None = None
    for index, (_, prefixes) in enumerate(layers):
        for prefix in prefixes:
            if (name == prefix or name.startswith(prefix + ".")) and \
                    (best is None or len(prefix) > best[0]):
                best = (len(prefix), index)
    return best[1] if best is not None else None


def _app_layer(name: str) -> int | None:
    if name.rpartition(".")[2] == "controller":
        return next(index for index, (label, _) in enumerate(APP_LAYERS)
                    if label == "controllers")
    return _layer(name.removeprefix("celviewer.app."), APP_LAYERS)


def _upward(graph: dict[str, set[str]], layer: Callable[[str], int | None],
            names: list[str]) -> list[str]:
    """``name imports target`` for each import of a higher layer among ``names``."""
    upward = []
    for name in names:
        own = layer(name)
        for target in sorted(graph[name]):
            above = layer(target) if target in names else None
            if own is not None and above is not None and above > own:
                upward.append(f"{name} imports {target}")
    return upward


def test_every_module_has_a_layer() -> None:
    graph, _ = _graph()
    assert [name for name in graph if _layer(name, LAYERS) is None] == []
    app = [name for name in graph if name.startswith("celviewer.app.")]
    assert [name for name in app if _app_layer(name) is None] == []


def test_imports_go_down_the_layers() -> None:
    graph, _ = _graph()
    assert _upward(graph, lambda name: _layer(name, LAYERS), sorted(graph)) == []


def test_app_imports_go_down_its_layers() -> None:
    """Panels never reach a controller or the window; the parts never reach the panels'
    state; ImGui's glue imports nothing else of the app."""
    graph, _ = _graph()
    app = sorted(name for name in graph if name.startswith("celviewer.app."))
    assert _upward(graph, _app_layer, app) == []


def test_the_layer_checks_see_an_upward_import() -> None:
    graph = {"celviewer.app.gui.widgets": {"celviewer.app.state"}, "celviewer.app.state": set(),
             "celviewer.core.io": {"celviewer.look"}, "celviewer.look": set()}
    assert _upward(graph, _app_layer, ["celviewer.app.gui.widgets", "celviewer.app.state"]) \
        == ["celviewer.app.gui.widgets imports celviewer.app.state"]
    assert _upward(graph, lambda name: _layer(name, LAYERS),
                   ["celviewer.core.io", "celviewer.look"]) == [
        "celviewer.core.io imports celviewer.look"]


def test_the_loading_child_imports_no_window_or_gui_library() -> None:
    """``python -m celviewer.app.loading.load_child`` starts for every large load (and as a
    spare): ImGui, pyglet or moderngl-window there would cost its start and a display."""
    graph, raw = _graph()
    seen, todo = set(), ["celviewer.app.loading.load_child"]
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo.extend(graph[name])
    wrong = sorted(f"{name} imports {target}" for name in seen for target, _ in raw[name]
                   if target.split(".")[0] in GUI_LIBRARIES)
    assert wrong == []


def test_no_module_is_over_600_lines() -> None:
    long = {}
    for name, path in _modules().items():
        count = len(path.read_text(encoding="utf-8").splitlines())
        if count > MAX_LINES:
            long[name] = count
    assert long == {}
