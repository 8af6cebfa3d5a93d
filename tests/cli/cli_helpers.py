"""Sample files and a subprocess runner for the command-line tests.

The sample files are built with ``avalint.format.samples`` and ``dumps``, plus byte
edits that trigger AVA105 (the end id) and decoder anomalies, so these tests do
not depend on what the other rules find: most runs select AVA100 and AVA105 only.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from avalint import dumps
from avalint.format import samples

ONLY = ["--isolated", "--select", "AVA100,AVA105"]
ENVIRONMENT = ("NO_COLOR", "FORCE_COLOR", "AVALINT_OUTPUT_FORMAT")


def clean_bytes(nx: int = 2, ny: int = 2) -> bytes:
    return dumps(samples.grid(nx, ny))


def end_id_bytes(nx: int = 2, ny: int = 2, end_id: bytes = b"XXXX") -> bytes:
    """A grid whose closing id differs from the header's (AVA105 at the last four bytes)."""
    data = bytearray(clean_bytes(nx, ny))
    data[-4:] = end_id
    return bytes(data)


def cut_bytes() -> bytes:
    """A grid cut inside its vertex list: the decoder stops there (AVA103 or AVA104)."""
    return clean_bytes()[:50]


def write(path: Path, data: bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


def avalint(*args, cwd, input: bytes | None = None, env: dict | None = None) -> subprocess.CompletedProcess:
    """Run ``python -m avalint ARGS`` as a real process."""
    environment = {k: v for k, v in os.environ.items() if k not in ENVIRONMENT}
    environment.update(env or {})
    return subprocess.run(
        [sys.executable, "-m", "avalint", *map(str, args)],
        cwd=cwd, input=input, capture_output=True, env=environment, timeout=300,
    )
