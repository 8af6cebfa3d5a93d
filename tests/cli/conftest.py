"""Fixtures of the command-line tests: a clean working directory and click's runner."""

from __future__ import annotations

import pytest
from cli_helpers import ENVIRONMENT
from click.testing import CliRunner

from avalint.cli import cli


@pytest.fixture
def project(tmp_path, monkeypatch):
    """An empty working directory with no configuration above it that counts."""
    monkeypatch.chdir(tmp_path)
    for name in ENVIRONMENT:
        monkeypatch.delenv(name, raising=False)
    return tmp_path


@pytest.fixture
def invoke():
    """Run ``avalint ARGS`` in-process with click's runner (stdout and stderr apart)."""

    def run(*args, input=None, env=None):
        return CliRunner().invoke(cli, [str(a) for a in args], input=input, env=env, catch_exceptions=False)

    return run
