"""Shared pieces of the safety tests: sample files and a real ``avalint`` process."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

import avalint
from avalint.format import samples

ENVIRONMENT = ("NO_COLOR", "FORCE_COLOR", "AVALINT_OUTPUT_FORMAT", "AVALINT_NO_CACHE")


def clean() -> bytes:
    return avalint.dumps(samples.grid(2, 2))


def broken() -> bytes:
    """A grid with a non-finite vertex: AVA202, an error no fix repairs."""
    model = samples.grid(2, 2)
    model.vertices[3, 0] = np.nan
    return avalint.dumps(model)


def fixable() -> bytes:
    """A grid whose closing id differs from its header's: AVA105, a safe fix."""
    data = bytearray(clean())
    data[-4:] = b"XXXX"
    return bytes(data)


def avalint_process(
    *args, cwd, input: bytes | None = None, timeout: float = 120, **kwargs
) -> subprocess.CompletedProcess:
    """Run ``python -m avalint ARGS`` as a real process (a hang fails after ``timeout`` seconds)."""
    environment = {k: v for k, v in os.environ.items() if k not in ENVIRONMENT}
    return subprocess.run(
        [sys.executable, "-m", "avalint", *map(str, args)],
        cwd=cwd,
        input=input,
        capture_output=True,
        env=environment,
        timeout=timeout,
        **kwargs,
    )


def run(*args, input: bytes | None = None):
    """``avalint ARGS`` in-process with click's runner (stdout and stderr apart)."""
    from click.testing import CliRunner

    from avalint.cli import cli

    return CliRunner().invoke(cli, [str(a) for a in args], input=input, catch_exceptions=False)
