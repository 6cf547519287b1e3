"""The options package shares only public names: what it re-exports, and what any module
(its own, the rest of celviewer's, the tests') imports from it, carries no leading
underscore."""

from __future__ import annotations

import ast

import celviewer.options as options

from paths import REPO

SOURCES = [*sorted((REPO / "celviewer").rglob("*.py")), *sorted((REPO / "tests").rglob("*.py"))]


def test_the_package_exports_no_private_name() -> None:
    assert [name for name in options.__all__ if name.startswith("_")] == []
    assert sorted(options.__all__) == sorted(set(options.__all__))


def test_no_module_imports_a_private_name_of_the_package() -> None:
    private = []
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                    "celviewer.options"):
                private += [f"{path.relative_to(REPO)}: {node.module}.{alias.name}"
                            for alias in node.names if alias.name.startswith("_")]
    assert private == []
