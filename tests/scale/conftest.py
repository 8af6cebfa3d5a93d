"""Fixtures of the scale tests: those of the command-line tests (``project``, ``invoke``), whose helpers
(``cli_helpers``) serve here too."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

CLI_TESTS = Path(__file__).resolve().parent.parent / "cli"
sys.path.insert(0, str(CLI_TESTS))
_spec = importlib.util.spec_from_file_location("cli_fixtures", CLI_TESTS / "conftest.py")
_fixtures = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_fixtures)
project, invoke = _fixtures.project, _fixtures.invoke
