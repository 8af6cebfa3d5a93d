"""The safety tests run in a clean working directory with no configuration above it."""

from __future__ import annotations

import pytest

from tests.security.safety_helpers import ENVIRONMENT


@pytest.fixture
def project(tmp_path, monkeypatch):
    """``tmp_path/project`` as the working directory; ``tmp_path`` itself is "outside"."""
    here = tmp_path / "project"
    here.mkdir()
    monkeypatch.chdir(here)
    for name in ENVIRONMENT:
        monkeypatch.delenv(name, raising=False)
    return here
