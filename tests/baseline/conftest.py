"""Fixtures of the baseline tests: ``project`` (tests/conftest.py) with a configuration failing on warnings."""

from __future__ import annotations

import pytest


@pytest.fixture
def project(project):
    """The clean working directory with its own configuration, so nothing above it counts."""
    (project / "avalint.toml").write_text('fail-on = "warning"\n')
    return project
