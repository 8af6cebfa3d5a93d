"""The fixer and salvage depend one way: salvage builds on the fixer, the fixer names only the report."""

from __future__ import annotations

import ast
from pathlib import Path

REPAIR = Path(__file__).resolve().parents[2] / "avalint" / "repair"
SALVAGE = sorted(REPAIR.glob("salvage*.py"))


def imported(path: Path) -> list[tuple[str, bool]]:
    """(module, inside a function) of every import of a module file."""
    found: list[tuple[str, bool]] = []

    def visit(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inside = in_function or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            if isinstance(child, ast.ImportFrom) and child.module:
                found.append((child.module, inside))
            elif isinstance(child, ast.Import):
                found.extend((alias.name, inside) for alias in child.names)
            visit(child, inside)

    visit(ast.parse(path.read_text()), False)
    return found


def test_no_module_of_the_fixer_or_salvage_imports_inside_a_function():
    for path in [REPAIR / "fixer.py", REPAIR / "content.py", REPAIR / "changes.py", *SALVAGE]:
        assert [module for module, inside in imported(path) if inside] == [], path.name


def test_the_fixer_and_the_report_do_not_depend_on_salvage():
    for path in (REPAIR / "fixer.py", REPAIR / "salvage_report.py"):
        below = [module for module, _ in imported(path) if module.startswith("avalint.repair.salvage")]
        assert below in ([], ["avalint.repair.salvage_report"]), path.name
    for path in SALVAGE:
        if path.name != "salvage.py":
            assert "avalint.repair.fixer" not in [module for module, _ in imported(path)], path.name
