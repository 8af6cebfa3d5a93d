"""The scale tests use the command-line tests' helpers (``cli_helpers``); ``project`` and ``invoke`` are
tests/conftest.py's."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "cli"))
