"""The workspace modules that find and open inputs import one way: no cycle, counting the imports made
inside functions, and none of them hidden in a function."""

from __future__ import annotations

import ast
from pathlib import Path

import avalint.workspace

WORKSPACE = Path(avalint.workspace.__file__).parent
MODULES = ("discovery", "sources", "archives", "walking", "inputs")


def _imports(module: str) -> tuple[set[str], set[str]]:
    """The ``avalint.workspace`` modules ``module`` imports: at its top level, and inside functions."""
    tree = ast.parse((WORKSPACE / f"{module}.py").read_text())
    top: set[str] = set()
    inner: set[str] = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module, *(f"{node.module}.{alias.name}" for alias in node.names)]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        found = {name.split(".")[2] for name in names if name.startswith("avalint.workspace.") and
                 name.split(".")[2] in MODULES}
        (top if node in tree.body else inner).update(found)
    return top, inner


def test_discovery_sources_archives_and_walks_import_one_way():
    graph = {module: set.union(*_imports(module)) - {module} for module in MODULES}
    order: list[str] = []
    while graph:
        ready = sorted(module for module, needs in graph.items() if needs <= set(order))
        assert ready, f"an import cycle among {sorted(graph)}: {graph}"
        order += ready
        for module in ready:
            del graph[module]
    assert order.index("sources") < order.index("discovery")


def test_none_of_them_imports_another_inside_a_function():
    assert {module: _imports(module)[1] for module in MODULES} == {module: set() for module in MODULES}
