"""The layers of the package: the contracts of pyproject.toml hold, and a function-level import says why.

``lint-imports`` (import-linter, in the test extra) holds the layers cli > api >
workspace > reporting | repair > analysis > format > core, the rules in the
analysis layer, and no import cycle between sibling modules, counting the imports
made inside functions. With no cycle to dodge, an import inside a function is
there for start-up time only, and the comment above it says so.
"""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted([*ROOT.glob("avalint/**/*.py"), *ROOT.glob("rules/*.py")])


def test_the_import_contracts_hold():
    command = shutil.which("lint-imports", path=str(Path(sys.executable).parent))
    assert command is not None, "lint-imports is missing: pip install -e '.[test]' installs import-linter"
    result = subprocess.run([command, "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    assert "3 kept, 0 broken" in result.stdout


def _import_or_blank(line: str) -> bool:
    stripped = line.strip()
    return not stripped or stripped.startswith(("import ", "from "))


def _unexplained(path: Path) -> list[int]:
    """The lines of function-level imports with no start-up comment above their block of imports."""
    lines = path.read_text(encoding="utf-8").splitlines()
    found = []
    for function in ast.walk(ast.parse("\n".join(lines))):
        if not isinstance(function, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        for node in ast.walk(function):
            if isinstance(node, ast.Import | ast.ImportFrom):
                above = node.lineno - 2
                # Up through the block of imports (isort's groups split by blank lines) to the line above it.
                while above >= 0 and _import_or_blank(lines[above]):
                    above -= 1
                said = "start-up" in lines[node.lineno - 1] or (above >= 0 and "start-up" in lines[above])
                if not said:
                    found.append(node.lineno)
    return found


@pytest.mark.parametrize("path", SOURCES, ids=lambda path: str(path.relative_to(ROOT)))
def test_an_import_inside_a_function_says_it_is_there_for_start_up_time(path):
    assert _unexplained(path) == [], f"{path.relative_to(ROOT)}: imports inside functions without a reason"
