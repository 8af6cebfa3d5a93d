"""Fixtures of the baseline tests: a clean project directory and click's runner."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from avalint.cli import cli

ENVIRONMENT = ("NO_COLOR", "FORCE_COLOR", "AVALINT_OUTPUT_FORMAT", "AVALINT_NO_CACHE")


@pytest.fixture
def project(tmp_path, monkeypatch):
    """An empty working directory with its own configuration, so nothing above it counts."""
    monkeypatch.chdir(tmp_path)
    for name in ENVIRONMENT:
        monkeypatch.delenv(name, raising=False)
    (tmp_path / "avalint.toml").write_text('fail-on = "warning"\n')
    return tmp_path


@pytest.fixture
def invoke():
    """Run ``avalint ARGS`` in-process (stdout and stderr apart)."""

    def run(*args, input=None):
        return CliRunner().invoke(cli, [str(a) for a in args], input=input, catch_exceptions=False)

    return run
