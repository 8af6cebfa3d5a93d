"""The workspace layer (settings, discovery, the run pipeline, the cluster) imports nothing above it:
neither ``avalint.api`` nor ``avalint.cli``, not even inside a function or for type checkers."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

WORKSPACE = Path(__file__).resolve().parents[1] / "avalint" / "workspace"
ABOVE = ("avalint.api", "avalint.cli")


def _imported(path: Path) -> list[str]:
    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module)
        elif isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names)
    return names


@pytest.mark.parametrize("path", sorted(WORKSPACE.glob("*.py")), ids=lambda path: path.name)
def test_a_workspace_module_imports_nothing_above_it(path):
    above = [name for name in _imported(path) if name.startswith(ABOVE)]
    assert above == [], f"{path.name} imports {above}"

