"""Fixtures of the scale tests: a clean working directory, click's runner, a real process, sample files."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from avalint import dumps, samples
from avalint.cli import cli

ONLY = ["--isolated", "--select", "AVA100,AVA105"]
ENVIRONMENT = ("NO_COLOR", "FORCE_COLOR", "AVALINT_OUTPUT_FORMAT")


def clean_bytes() -> bytes:
    return dumps(samples.grid(2, 2))


def end_id_bytes() -> bytes:
    """A grid whose closing id differs from the header's: AVA105."""
    data = bytearray(clean_bytes())
    data[-4:] = b"XXXX"
    return bytes(data)


def files_of(stdout: str) -> list[str]:
    """The files of a json-lines report, in order, each once."""
    seen: list[str] = []
    for line in stdout.splitlines():
        name = json.loads(line)["file"]
        if name not in seen:
            seen.append(name)
    return seen


def run_avalint(*args, cwd, input: bytes | None = None, env: dict | None = None, timeout: float = 300):
    """``python -m avalint ARGS`` as a real process."""
    environment = {k: v for k, v in os.environ.items() if k not in ENVIRONMENT}
    environment.update(env or {})
    return subprocess.run(
        [sys.executable, "-m", "avalint", *map(str, args)],
        cwd=cwd, input=input, capture_output=True, env=environment, timeout=timeout,
    )


def write(path: Path, data: bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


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
