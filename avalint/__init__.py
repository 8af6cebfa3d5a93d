"""avalint: validate and repair AVA v1 3D-model files.

The public API (SPEC §6)::

    model = avalint.load("robot.ava")      # or avalint.loads(data)
    data = avalint.dumps(model)            # bytes; identical to an untouched input
    diagnostics = avalint.check("robot.ava")
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from avalint._version import __version__

if TYPE_CHECKING:
    from avalint.model import Model

__all__ = ["__version__", "load", "loads", "dumps", "check", "fix"]


def loads(data: bytes, *, max_texture_pixels: int = 16_777_216) -> "Model":
    """Decode AVA v1 bytes. Anomalies are recorded in ``model.anomalies``, never raised."""
    from avalint.codec.decode import loads as _loads

    return _loads(data, max_texture_pixels=max_texture_pixels)


def load(path: str | os.PathLike, *, max_texture_pixels: int = 16_777_216) -> "Model":
    """Read and decode an AVA v1 file."""
    with open(path, "rb") as handle:
        return loads(handle.read(), max_texture_pixels=max_texture_pixels)


def dumps(model: "Model") -> bytes:
    """Encode a model as AVA v1 bytes; for an untouched decoded file, its exact input."""
    from avalint.codec.encode import dumps as _dumps

    return _dumps(model)


def check(path: str | os.PathLike, *, settings=None) -> list:
    """Check one file with the default rules (or ``settings``): a list of ``Diagnostic``."""
    from avalint.engine import check_file

    return check_file(path, settings)
