"""The import graph of ``celviewer/``: no cycles (imports under TYPE_CHECKING and inside
functions count too), and ``core`` depends on nothing above it."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "celviewer"

#: Window and GUI libraries core must never import.
GUI_LIBRARIES = ("moderngl_window", "imgui_bundle", "pyglet", "glfw", "sdl2", "PySide6",
                 "PyQt5", "PyQt6", "tkinter", "wx")
#: What core must never import from celviewer: the app, the CLI, session handling.
ABOVE_CORE = ("celviewer.app", "celviewer.cli", "celviewer.session", "celviewer.__main__",
              "celviewer.bench")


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


def test_no_module_is_over_700_lines() -> None:
    long = {name: len(path.read_text(encoding="utf-8").splitlines())
            for name, path in _modules().items()}
    assert {name: count for name, count in long.items() if count > 700} == {}
