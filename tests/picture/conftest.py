"""Fixtures of the picture tests: a clean working directory and click's runner."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from avalint.cli import cli


@pytest.fixture
def project(tmp_path, monkeypatch):
    """An empty working directory, no configuration above it that counts."""
    monkeypatch.chdir(tmp_path)
    for name in ("AVALINT_OUTPUT_FORMAT", "AVALINT_NO_CACHE", "NO_COLOR", "FORCE_COLOR"):
        monkeypatch.delenv(name, raising=False)
    return tmp_path


@pytest.fixture
def invoke():
    """Run ``avalint ARGS`` in-process (stdout and stderr apart, stdout as bytes)."""

    def run(*args, input=None):
        return CliRunner().invoke(cli, [str(a) for a in args], input=input, catch_exceptions=False)

    return run
